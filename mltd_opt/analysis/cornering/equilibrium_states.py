"""Many steady states of the equilibrium at once: Newton on its balance rows, batched.

At a given condition (v, a_x, a_y, zeta) the steady-turn equilibrium
(:class:`~mltd_opt.analysis.cornering.equilibrium.EquilibriumProblem`) is no optimisation: its
equality rows (the longitudinal, lateral and yaw balances, the four tyre loads and, with the
Magic Formula, the driven wheels' drive-force rows) are exactly as many as its other unknowns
(beta, delta, F_trac, the four loads and the Magic Formula's slip ratios). So the state is a
small square root-finding problem. :func:`equilibrium_states` solves it for N conditions at
once: the rows and their Jacobian are one CasADi function mapped over the points, each Newton
step is one batched ``numpy.linalg.solve``, and a point's step is halved until its residual
falls. The state is the same one Ipopt's :meth:`~.equilibrium.EquilibriumProblem.solve_state`
finds (same rows, same tolerance on them); a point where Newton does not converge is handed to
that solve, and a point whose state breaks an inequality row (a friction circle, the slip
bound, the steering lock) is reported not ``ok``: no steady state within the tyres.

This is what a drive cycle needs (one state a time step, thousands of steps): on the paper
case a cycle's 1,400 steps take about 0.1 s, against about 20 ms a step for Ipopt.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

import mltd_opt.numeric as mnp
from mltd_opt.analysis.cornering.equilibrium import _DELTA

__all__ = ["EquilibriumStates", "equilibrium_states", "NEWTON_TOL"]

#: Largest scaled residual of a converged state (the rows are forces over m g) [-].
NEWTON_TOL = 1e-10
_MAX_ITER = 40
_MAX_HALVINGS = 12


@dataclass(frozen=True)
class EquilibriumStates:
    """N steady states of the equilibrium (left-turn frame).

    Attributes
    ----------
    ok : ndarray of bool
        (N,) the state exists within every row (balances, friction circles, steering lock).
    x : ndarray
        (N, nx) the variables by :attr:`~.equilibrium.EquilibriumProblem.variable_names`.
    outputs : dict
        Output name -> (N, k) array, as :meth:`~.equilibrium.EquilibriumProblem.evaluate`.
    fallback : int
        Points Newton left to Ipopt.
    beyond_lock : ndarray of bool, optional
        (N,) the state is within every row and bound but the steering lock: a turn tighter
        than the car's smallest radius at that speed, not a question of the tyres.
    """

    ok: np.ndarray
    x: np.ndarray
    outputs: dict
    fallback: int
    beyond_lock: np.ndarray | None = None


def _functions(problem):
    """(rows and Jacobian in the unknowns, outputs) as CasADi functions, cached on the problem."""
    cached = getattr(problem, "_batched_functions", None)
    if cached is not None:
        return cached
    x, p, g = problem.symbols
    eq = np.flatnonzero(problem._lbg == problem._ubg)
    unknown = np.array([i for i in range(problem.nx) if i not in (0, 1)])  # not a_y, zeta
    if eq.size != unknown.size:
        raise RuntimeError(
            f"the equilibrium has {eq.size} equality rows for {unknown.size} unknowns"
        )
    g_eq = g[eq.tolist()]
    x_u = ca.vertcat(*[x[int(i)] for i in unknown])
    rows = ca.Function("equilibrium_rows", [x, p], [g_eq, ca.jacobian(g_eq, x_u)])
    residuals = ca.Function("equilibrium_residuals", [x, p], [g_eq])
    problem._batched_functions = (rows, residuals, unknown)
    return problem._batched_functions


def equilibrium_states(
    problem, speed_mps, ax_mps2, mu, lateral_accel_mps2, zeta, mass_kg=None, x0=None
):
    """The equilibrium's steady states at N conditions (left turns, a_y >= 0).

    Parameters
    ----------
    problem : EquilibriumProblem
        The case's equilibrium (:func:`~.equilibrium.equilibrium_problem`; its machine rows,
        if any, are checked as inequality rows).
    speed_mps, ax_mps2, mu, lateral_accel_mps2, zeta : array
        Conditions, broadcast to (N,): v [m/s], a_x [m/s^2], mu_p [-], a_y [m/s^2] (>= 0)
        and the split zeta [-] in the turn's frame.
    mass_kg : float or array, optional
        Vehicle mass [kg] (default the vehicle's).
    x0 : array, optional
        (N, nx) starting points (e.g. the states at another split); rows that are not finite,
        and by default all, start from the linear bicycle
        (:meth:`~.equilibrium.EquilibriumProblem.initial_guesses`).

    Returns
    -------
    EquilibriumStates
    """
    m0 = problem.vehicle.mass_kg if mass_kg is None else mass_kg
    v, ax, mu_, ay, z, m = (
        a.ravel().astype(float)
        for a in np.broadcast_arrays(
            *(np.asarray(a, float) for a in (speed_mps, ax_mps2, mu, lateral_accel_mps2, zeta)),
            np.asarray(m0, float),
        )
    )
    n = v.size
    if np.any(ay < 0) or np.any(~np.isfinite(ay)):
        raise ValueError("lateral_accel_mps2 must be finite and >= 0 (a left turn)")
    rows, residuals, unknown = _functions(problem)
    p = np.column_stack([v, ax, mu_, m, np.ones(n)])
    x = problem.initial_guesses(v, ax, mu_, m, ay0=ay) if n else np.zeros((0, problem.nx))
    if x0 is not None and n:
        x0 = np.asarray(x0, float).reshape(n, problem.nx)
        good = np.all(np.isfinite(x0), axis=1)
        x[good] = x0[good]
    x[:, 0], x[:, 1] = ay, z
    lbx, ubx = problem._bounds(1.0)
    res = np.full(n, np.inf)
    todo = np.ones(n, bool)
    for _ in range(_MAX_ITER):
        idx = np.flatnonzero(todo)
        if idx.size == 0:
            break
        r_i, jac = _evaluate(rows, x[idx], p[idx], unknown.size)
        res[idx] = np.max(np.abs(r_i), axis=1)
        keep = res[idx] > NEWTON_TOL
        idx, r_i, jac = idx[keep], r_i[keep], jac[keep]
        todo[:] = False
        if idx.size == 0:
            break
        step = _solve(jac, r_i)
        t = np.ones(idx.size)
        moved = np.zeros(idx.size, bool)
        for _ in range(_MAX_HALVINGS):  # halve each point's step until its residual falls
            left = ~moved
            trial = x[idx[left]].copy()
            trial[:, unknown] -= t[left, None] * step[left]
            r_t = _evaluate(residuals, trial, p[idx[left]], unknown.size)
            better = np.max(np.abs(r_t), axis=1) < res[idx[left]]
            sel = idx[left][better]
            x[sel] = trial[better]
            moved[np.flatnonzero(left)[better]] = True
            if moved.all():
                break
            t[~moved] *= 0.5
        todo[idx[moved]] = True  # the points that stalled go to Ipopt
    rows_res = _evaluate(residuals, x, p, unknown.size) if n else np.zeros((0, 0))
    res = np.max(np.abs(rows_res), axis=1) if n else res
    converged = res <= NEWTON_TOL
    fallback = 0
    for i in np.flatnonzero(~converged):  # Ipopt's state where Newton failed
        fallback += 1
        _, xi, _ = problem.solve_state(v[i], ax[i], mu_[i], ay[i], z[i], mass_kg=m[i])
        x[i] = xi
    outs = mnp.mapped(problem.outputs, n)(x.T, p.T) if n else []
    names = problem._out_names
    outputs = {k: np.array(o).T for k, o in zip(names, outs, strict=True)}
    if not n:
        outputs = {k: np.zeros((0, 1)) for k in names}
    viol = np.max(
        np.maximum(problem._lbg[None, :] - outputs["g"], outputs["g"] - problem._ubg[None, :]),
        axis=1,
        initial=0.0,
    )
    within = (x >= lbx - 1e-9) & (x <= ubx + 1e-9)
    inside = np.all(within, axis=1)
    rows_ok = (viol <= 1e-6) & np.all(np.isfinite(x), axis=1)
    ok = rows_ok & inside
    delta = _DELTA
    others = np.all(np.delete(within, delta, axis=1), axis=1)
    beyond_lock = rows_ok & others & ~within[:, delta] & converged
    return EquilibriumStates(ok=ok, x=x, outputs=outputs, fallback=fallback,
                             beyond_lock=beyond_lock)  # fmt: skip


def _evaluate(f, x, p, nu):
    """Residuals (N, nu), with the Jacobians (N, nu, nu) if ``f`` gives them, of f mapped."""
    n = x.shape[0]
    if n == 0:
        return np.zeros((0, nu)) if f.n_out() == 1 else (np.zeros((0, nu)), np.zeros((0, nu, nu)))
    out = mnp.mapped(f, n)(x.T, p.T)
    if f.n_out() == 1:
        return np.array(out).T
    g, j = out
    return np.array(g).T, np.array(j).reshape(nu, n, nu).transpose(1, 0, 2)


def _solve(jac, r):
    """Newton steps J^-1 r per point (NaN where a Jacobian is singular or not finite)."""
    step = np.full(r.shape, np.nan)
    good = np.all(np.isfinite(jac), axis=(1, 2)) & np.all(np.isfinite(r), axis=1)
    try:
        step[good] = np.linalg.solve(jac[good], r[good][..., None])[..., 0]
    except np.linalg.LinAlgError:  # a singular Jacobian: the points one by one
        for i in np.flatnonzero(good):
            try:
                step[i] = np.linalg.solve(jac[i], r[i])
            except np.linalg.LinAlgError:
                pass
    return np.nan_to_num(step)
