"""Torque-vectoring policies along a drive cycle: the split zeta at every traction sample.

A policy picks, for every sample at once (batched, no Python loop per sample), the torque
vectoring ratio zeta = (T_wr - T_wl)/(T_wr + T_wl) within what the drivetrain can command:

``zero`` (the default)
    No vectoring: zeta = 0 everywhere.
``max_grip``
    The split that maximises the remaining lateral grip margin (:func:`grip_margin_mps2`) at
    the sample's (v, a_x, a_y), within the actuator's limits.
``min_energy``
    The split that minimises the machines' electrical input (:func:`machine_input_w`) at the
    sample, within the actuator's limits. zeta = 0 is always a candidate, so it is never worse
    than ``zero`` (a vectoring actuator that only costs energy is left idle).

On the steady-turn equilibrium (``vehicle.turn_model``, the default) a split moves the step's
state, so the cycle passes the policies the states the split makes
(:class:`~mltd_opt.analysis.cycle_equilibrium.SplitStates`), and the grip margin and
:func:`beyond_grip` are the equilibrium's own (one check, the model of the energy).

The actuator's limits: zeta within the drivetrain's ``zeta_bounds`` and every machine that
carries the split (:func:`split_machine_names`: the vectoring actuator, e.g. the MLTD's DM; for
twin motors both motors, since zeta moves torque from one to the other) inside its
torque-speed envelope. A drivetrain that cannot vector (``zeta_bounds == (0, 0)``) gets
zeta = 0 from every policy.

Method of both optimising policies (measured on nds-30, see ``benchmarks/bench_cycle_sim.py``):
a grid of :data:`GRID_POINTS` splits over the bounds (zeta = 0 added) evaluated on all samples
as one (samples x splits) array, then a vectorised golden-section polish of
:data:`POLISH_ITERATIONS` steps in the bracket around each sample's best grid point; the polished
split is kept only where it is feasible and at least as good as the best grid point. A sample is
*actuator-limited* when the best split over the whole range [-1, 1] (ignoring the actuator's
envelope and bounds) is better than the best admissible one by more than the policy's tolerance.

Where the fast cornering solver serves, and where it does not (decision):

* The policies solve a 1-D problem in zeta at the sample's *given* a_y (least input power, or
  largest grip margin), with the machines' envelopes as admissibility. The fast solver
  (:mod:`mltd_opt.analysis.cornering.fast`) solves a different problem: the *largest* a_y over
  zeta at (v, a_x). Its optimum is not the policies' optimum (at a_y < a_y* the best-grip or
  least-energy split is not zeta*), so it cannot replace the search; the batched 1-D search
  is the right method and is verified against an independent one (scipy's bounded Brent per
  sample, ``tests/test_cycle_kinds.py``: never worse by more than 0.5 W or 1e-3 m/s^2).
* The question the fast solver does answer is whether a sample is beyond the grip at *every*
  split: |a_y| > a_y*(v, a_x). :func:`beyond_grip` asks it, in one batched fast sweep over the
  samples beyond the grip at their applied split (the only ones that can be), for the
  ``beyond_grip`` share of :mod:`mltd_opt.analysis.cycle_sim`. Its NLP also bounds the tyre
  loads (F_z >= 0), which the grip margin does not, so it is the more complete reference
  (tested against the 1-D search: they differ only where the search's split lifts a wheel).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mltd_opt.analysis.cruise_points import machine_powers
from mltd_opt.case import resolve
from mltd_opt.drivetrain import traction_machine_names
from mltd_opt.vehicle import cornering_state, road_loads

__all__ = [
    "POLICIES",
    "GRID_POINTS",
    "POLISH_ITERATIONS",
    "PolicySplit",
    "check_policy",
    "actuator_names",
    "split_machine_names",
    "machine_input_w",
    "grip_margin_mps2",
    "choose_split",
    "best_grip_margin_mps2",
    "beyond_grip",
]

POLICIES = ("zero", "max_grip", "min_energy")
"""Names of the torque-vectoring policies."""

GRID_POINTS = 41
"""Splits of the grid over the zeta bounds (plus zeta = 0)."""

POLISH_ITERATIONS = 24
"""Golden-section steps of the polish around the best grid point."""

_ENERGY_TOL_W = 0.5  # [W] a better split by less than this does not count as limited
_GRIP_TOL_MPS2 = 1e-3  # [m/s^2] the same for the grip margin
_TIE_BREAK = 1e-6  # objective units per unit |zeta|: flat objectives choose zeta closest to 0
_GOLDEN = (np.sqrt(5.0) - 1.0) / 2.0


def check_policy(name: str) -> str:
    """A policy name of :data:`POLICIES`, or a one-line ValueError listing the valid ones.

    Parameters
    ----------
    name : str
        Policy name.

    Returns
    -------
    str
        The name, unchanged.

    Raises
    ------
    ValueError
        ``policy = 'x' is not known; valid: zero, max_grip, min_energy``.
    """
    if name in POLICIES:
        return name
    raise ValueError(f"policy = {name!r} is not known; valid: {', '.join(POLICIES)}")


def actuator_names(dt) -> tuple:
    """Names of a drivetrain's own vectoring machines: every machine but the traction motors.

    Parameters
    ----------
    dt : Drivetrain
        The drivetrain model (its ``machines``).

    Returns
    -------
    tuple of str
        ``("dm",)`` for the MLTD; ``()`` for the open differential, the brake and clutch
        kinds (their actuators draw no electrical power of their own) and the twin motors
        (the traction motors vector themselves).
    """
    traction = traction_machine_names(dt.machines)
    return tuple(name for name in dt.machines if name not in traction)


def split_machine_names(dt) -> tuple:
    """The machines whose envelopes bound the split: the actuators, or several traction motors.

    Parameters
    ----------
    dt : Drivetrain
        A drivetrain model.

    Returns
    -------
    tuple of str
        :func:`actuator_names`, plus the traction motors where there is more than one (the
        twin motors carry the split: zeta moves torque from one to the other).
    """
    traction = traction_machine_names(dt.machines)
    return actuator_names(dt) + (traction if len(traction) > 1 else ())


def machine_input_w(dt, op) -> np.ndarray:
    """Electrical input of all machines, sum of T omega + loss(T, omega) at the DC bus [W].

    Includes each machine's loss at zero torque (the spinning DM's no-load loss).

    Parameters
    ----------
    dt : Drivetrain
        The drivetrain (its ``electric_machines``).
    op : DrivetrainOperatingPoint
        Machine torques [N m] and speeds [rad/s] (arrays broadcasting together).

    Returns
    -------
    ndarray
        Sum of the machines' electrical powers [W] (negative: generating).
    """
    electrical, _ = machine_powers(dt.electric_machines, op.torque, op.speed)
    return sum(electrical.values())


def _actuator_ok(dt, op) -> np.ndarray:
    ok = np.asarray(True)
    for k in split_machine_names(dt):
        m = dt.electric_machines[k]
        t, w = np.broadcast_arrays(np.asarray(op.torque[k], float), np.asarray(op.speed[k], float))
        ok = ok & m.in_envelope(t, w, margin=-1e-9)
    return ok


def _grade_force_n(veh, v, ax, grade):
    """Tractive force on the grade minus on the level at the same (v, a_x) [N]."""
    return np.asarray(road_loads(veh, v, ax, grade).tractive) - np.asarray(
        road_loads(veh, v, ax, 0.0).tractive
    )


def grip_margin_mps2(cfg, speed_mps, ax_mps2, ay_mps2, grade_rad, zeta) -> np.ndarray:
    """Remaining lateral grip: the smaller axle's lateral capacity minus its lateral force [m/s^2].

    On the paper's model from :func:`mltd_opt.vehicle.cornering_state` (the steady-state model
    the cornering NLP constrains) with the config's tyre model and road adhesion
    (``cfg.cycle.road_adhesion``): ``min(front limit - |F_yf|, rear limit - |F_yr|) / m``. On
    the equilibrium (``vehicle.turn_model``) the same difference of the sample's own steady
    state at its split (the state whose forces feed the energy,
    :func:`~mltd_opt.analysis.cruise_equilibrium.equilibrium_condition_points`): each axle's
    friction-circle capacity minus its tyres' lateral force; it is 0 at the equilibrium's
    limit turn a_y*(zeta) (the saturated axle), and ``-inf`` where the sample has no steady
    state within the tyres (beyond a_y*(zeta)). A right turn (a_y < 0) is the
    mirror of the left turn (zeta negated). The grade enters through the tractive force: the
    model is evaluated at the a_x that gives the same tractive force on the level. Where a
    front wheel's drive force exceeds its grip the margin is ``-inf``. Negative: the sample's
    (a_x, a_y) is beyond the tyres' grip at that split.

    Parameters
    ----------
    cfg : Config
        Design case (vehicle, tyre model, ``cycle.road_adhesion``).
    speed_mps, ax_mps2, ay_mps2, grade_rad : ndarray
        Speed [m/s] (> 0), longitudinal and signed lateral acceleration [m/s^2], grade [rad].
    zeta : ndarray
        Torque vectoring ratio [-] (broadcast with the others).

    Returns
    -------
    ndarray
        The margin [m/s^2].
    """
    veh = cfg.vehicle
    v, ax, ay, grade, z = np.broadcast_arrays(
        *(np.asarray(a, float) for a in (speed_mps, ax_mps2, ay_mps2, grade_rad, zeta))
    )
    if resolve(cfg).on_equilibrium:
        return _equilibrium_margin(cfg, v, ax, ay, grade, z)
    ax_level = ax + _grade_force_n(veh, v, ax, grade) / veh.mass_kg
    side = np.where(ay < 0, -1.0, 1.0)
    with np.errstate(invalid="ignore"):
        st = cornering_state(
            veh,
            v,
            ax_level,
            np.abs(ay),
            side * z,
            cfg.cycle.road_adhesion,
            tyre=resolve(cfg).tyre,
        )
        front = np.asarray(st.front_lateral_limit) - np.abs(np.asarray(st.front_lateral_force))
        rear = np.asarray(st.rear_lateral_limit) - np.abs(np.asarray(st.rear_lateral_force))
    margin = np.minimum(front, rear) / veh.mass_kg
    return np.where(np.isnan(margin), -np.inf, margin)


def _equilibrium_margin(cfg, v, ax, ay, grade, zeta):
    """:func:`grip_margin_mps2` on the equilibrium: the smaller axle's margin of each state."""
    from mltd_opt.analysis.conditions import Conditions
    from mltd_opt.analysis.cruise_equilibrium import equilibrium_condition_points

    shape = v.shape
    flat = [np.asarray(a, float).ravel() for a in (v, ax, ay, grade, zeta)]
    cond = Conditions.create(flat[0], flat[1], flat[2] / flat[0] ** 2, flat[3])
    pts = equilibrium_condition_points(cfg, cond, flat[4])
    return np.minimum(pts["grip_margin_front_mps2"], pts["grip_margin_rear_mps2"]).reshape(shape)


@dataclass(frozen=True)
class PolicySplit:
    """The splits a policy chose.

    Attributes
    ----------
    zeta : ndarray
        Torque vectoring ratio per sample [-].
    actuator_limited : ndarray of bool
        Whether the actuator's envelope or bounds kept the policy from a better split.
    """

    zeta: np.ndarray
    actuator_limited: np.ndarray


def _objective(policy, cfg, dt, samples, zeta, states=None):
    """Cost to minimise at splits ``zeta`` (broadcast with the samples) and admissibility."""
    wl, wr, t_w, v, ax, ay, grade = samples
    if states is not None:  # the state moves with the split
        wl, wr, t_w = states.at(zeta)
    op = dt.operating_point(wl, wr, t_w, zeta)
    admissible = _actuator_ok(dt, op)
    if policy == "min_energy":
        cost = machine_input_w(dt, op)
    elif states is not None:
        cost = -states.margin(zeta)
    else:
        cost = -grip_margin_mps2(cfg, v, ax, ay, grade, zeta)
    cost = np.broadcast_to(cost, np.broadcast_shapes(np.shape(cost), np.shape(zeta))).copy()
    cost = np.where(np.isfinite(cost), cost, np.inf) + _TIE_BREAK * np.abs(zeta)
    return cost, np.broadcast_to(admissible, cost.shape)


def _grid_best(cost, admissible):
    masked = np.where(admissible, cost, np.inf)
    k = np.argmin(masked, axis=1)
    rows = np.arange(cost.shape[0])
    return k, masked[rows, k]


def _golden_minimise(f, lo, hi):
    """Vectorised golden-section minimisation of ``f`` on [lo, hi] per sample."""
    a, b = lo.copy(), hi.copy()
    x1 = b - _GOLDEN * (b - a)
    x2 = a + _GOLDEN * (b - a)
    f1, f2 = f(x1), f(x2)
    for _ in range(POLISH_ITERATIONS):
        left = f1 <= f2  # the minimum lies in [a, x2]: drop (x2, b], else drop [a, x1)
        b = np.where(left, x2, b)
        a = np.where(left, a, x1)
        x_new = np.where(left, b - _GOLDEN * (b - a), a + _GOLDEN * (b - a))
        f_new = f(x_new)
        x1, x2 = np.where(left, x_new, x2), np.where(left, x1, x_new)
        f1, f2 = np.where(left, f_new, f2), np.where(left, f1, f_new)
    best = np.where(f1 <= f2, x1, x2)
    return best, np.minimum(f1, f2)


def _golden_polish(policy, cfg, dt, samples, lo, hi, states=None):
    """Golden-section polish of a policy's cost on [lo, hi] per sample; inadmissible = inf."""

    def f(z):
        c, ok = _objective(policy, cfg, dt, samples, z, states)
        return np.where(ok, c, np.inf)

    return _golden_minimise(f, lo, hi)


def _grid_then_golden(f_grid, f, grid):
    """Best of a grid (``f_grid`` on samples x grid), then golden polish in its bracket."""
    cost = f_grid(grid[None, :])
    k = np.argmin(cost, axis=1)
    best = cost[np.arange(cost.shape[0]), k]
    z, c = _golden_minimise(f, grid[np.maximum(k - 1, 0)], grid[np.minimum(k + 1, grid.size - 1)])
    return np.where(c < best, z, grid[k]), np.minimum(c, best)


def best_grip_margin_mps2(cfg, dt, speed_mps, ax_mps2, ay_mps2, grade_rad):
    """The largest grip margin over the drivetrain's zeta bounds (batched 1-D search) [m/s^2].

    The tyres' question alone (no machine envelope): a grid of :data:`GRID_POINTS` splits over
    ``dt.zeta_bounds`` (zeta = 0 added), then a golden-section polish around the best.

    Parameters
    ----------
    cfg : Config
        Design case.
    dt : Drivetrain
        Its drivetrain (its ``zeta_bounds``).
    speed_mps, ax_mps2, ay_mps2, grade_rad : ndarray
        The samples (1-D): v [m/s], a_x and signed a_y [m/s^2], grade [rad].

    Returns
    -------
    tuple of ndarray
        (zeta [-], margin [m/s^2]) per sample: the split of the largest margin and the margin.
    """
    lo, hi = (float(b) for b in dt.zeta_bounds)
    col = lambda a: np.asarray(a, float).reshape(-1, 1)  # noqa: E731
    cols = [col(a) for a in (speed_mps, ax_mps2, ay_mps2, grade_rad)]
    flat = [c[:, 0] for c in cols]
    grid = np.unique(np.concatenate([np.linspace(lo, hi, GRID_POINTS), [0.0]]))
    z, c = _grid_then_golden(
        lambda g: -grip_margin_mps2(cfg, *cols, g), lambda x: -grip_margin_mps2(cfg, *flat, x), grid
    )
    return z, -c


def beyond_grip(cfg, dt, speed_mps, ax_mps2, ay_mps2, grade_rad, candidates, solver=None):
    """Whether each sample is beyond the tyres' grip at every split within the zeta bounds.

    Only the ``candidates`` are examined (the steps beyond the grip at their applied split:
    a step within the grip at some split is not beyond it at every split); the others are
    False. Two methods for the same question:

    ``"fast"`` (default where it covers the tyre model, the friction circle)
        The fast exact cornering solver (:func:`mltd_opt.analysis.cornering.sweep.sweep`,
        ``solver="fast"``, Ipopt where it cannot certify) gives a_y*(v, a_x) over zeta in the
        bounds, without machine limits (the tyres' question), at the level-equivalent a_x of
        :func:`grip_margin_mps2` and mu = ``cycle.road_adhesion``: beyond where |a_y| > a_y*,
        or where the straight-driving screen finds no turn at all.
    ``"search"``
        :func:`best_grip_margin_mps2` < 0 (the batched 1-D search of the ``max_grip`` policy).
    ``"equilibrium"`` (default on the equilibrium, ``vehicle.turn_model``)
        The equilibrium's own limit turn: |a_y| > a_y*(v, a_x) of
        :meth:`~mltd_opt.analysis.cornering.equilibrium.EquilibriumProblem.solve` over the zeta
        bounds without machine rows (Ipopt, one solve per candidate), at the level-equivalent
        a_x and ``cycle.road_adhesion``; the search where a sample is outside its range or
        the solve fails, beyond where the straight-driving screen finds no turn.

    Samples outside the cornering model's range (v < 0.5 m/s, |a_x| > 10 m/s^2) and turns
    tighter than the wheelbase (v^2/|a_y| < L, where the NLP's turn-radius row, a geometric
    limit, would bound a_y* below |a_y|) use the search.

    Parameters
    ----------
    cfg : Config
        Design case (vehicle, tyre model, ``cycle.road_adhesion``).
    dt : Drivetrain
        Its drivetrain, whose ``zeta_bounds`` bound the splits.
    speed_mps, ax_mps2, ay_mps2, grade_rad : ndarray
        Per sample (1-D): v [m/s], a_x and signed a_y [m/s^2], grade [rad].
    candidates : ndarray of bool
        The samples to examine.
    solver : {"fast", "search", "equilibrium"}, optional
        Method (default as above).

    Returns
    -------
    ndarray of bool
        Beyond the grip at every admissible split.
    """
    from mltd_opt.analysis import cornering
    from mltd_opt.analysis.cornering import fast
    from mltd_opt.analysis.cornering.sweep import sweep
    from mltd_opt.status import Status

    out = np.zeros(np.shape(candidates), bool)
    idx = np.flatnonzero(candidates)
    if idx.size == 0:
        return out
    v, ax, ay, grade = (np.asarray(a, float)[idx] for a in (speed_mps, ax_mps2, ay_mps2, grade_rad))
    if resolve(cfg).on_equilibrium and solver is None:
        solver = "equilibrium"
    if solver == "equilibrium":
        out[idx] = _beyond_on_equilibrium(cfg, dt, v, ax, ay, grade)
        return out
    problem = cornering.problem_for(cfg, machine_limits=False)
    if solver is None:
        solver = "fast" if fast.covers(problem) else "search"
    if solver not in ("fast", "search"):
        raise ValueError(f"solver must be 'fast', 'search' or 'equilibrium', got {solver!r}")
    ax_level = ax + _grade_force_n(cfg.vehicle, v, ax, grade) / cfg.vehicle.mass_kg
    in_range = (v >= 0.5) & (v <= 100.0) & (np.abs(ax_level) <= 10.0)
    # a turn tighter than the wheelbase: the NLP's radius row, not the tyres, bounds a_y*
    in_range &= v * v >= cfg.vehicle.wheelbase_m * np.abs(ay)
    beyond = np.zeros(idx.size, bool)
    search = ~in_range if solver == "fast" else np.ones(idx.size, bool)
    if solver == "fast" and in_range.any():
        s = in_range
        res = sweep(
            problem,
            v[s],
            ax_level[s],
            cfg.cycle.road_adhesion,
            turn=np.where(ay[s] < 0, -1.0, 1.0),
            solver="fast",
        )
        status = np.array([str(x) for x in res.status])
        ay_star = np.asarray(res.ay_max_mps2, float)
        solved = np.isin(status, (str(Status.OK), str(Status.LIMITED)))
        beyond[s] = np.where(solved, np.abs(ay[s]) > ay_star, status == str(Status.INFEASIBLE))
        failed = np.zeros(idx.size, bool)
        failed[s] = ~solved & (status != str(Status.INFEASIBLE))
        search |= failed
    if search.any():
        _, m = best_grip_margin_mps2(cfg, dt, v[search], ax[search], ay[search], grade[search])
        beyond[search] = m < 0.0
    out[idx] = beyond
    return out


def _beyond_on_equilibrium(cfg, dt, v, ax, ay, grade):
    """``beyond_grip``'s ``"equilibrium"`` method on the candidates (1-D arrays)."""
    from mltd_opt.analysis.cornering.equilibrium import equilibrium_problem
    from mltd_opt.status import Status

    prob = equilibrium_problem(cfg, machine_limits=False)
    ax_level = ax + _grade_force_n(cfg.vehicle, v, ax, grade) / cfg.vehicle.mass_kg
    mu = cfg.cycle.road_adhesion
    beyond = np.zeros(v.size, bool)
    search = np.zeros(v.size, bool)
    for i in range(v.size):
        try:
            r = prob.solve(v[i], ax_level[i], mu, turn="right" if ay[i] < 0 else "left")
        except ValueError:  # outside the cornering model's range
            search[i] = True
            continue
        if r.ok:
            beyond[i] = abs(ay[i]) > r.ay_max_mps2
        else:
            beyond[i] = str(r.status) == str(Status.INFEASIBLE)
            search[i] = not beyond[i]
    if search.any():
        _, m = best_grip_margin_mps2(cfg, dt, v[search], ax[search], ay[search], grade[search])
        beyond[search] = m < 0.0
    return beyond


def choose_split(
    policy: str, cfg, dt, conditions, omega_wl, omega_wr, wheel_torque_nm, states=None
) -> PolicySplit:
    """The split of a policy at every sample (batched over the samples).

    Parameters
    ----------
    policy : str
        One of :data:`POLICIES`.
    cfg : Config
        Design case.
    dt : Drivetrain
        Its drivetrain (``from_config(cfg)``).
    conditions : Conditions
        The samples (1-D): speed, a_x, a_y, grade.
    omega_wl, omega_wr : ndarray
        Front wheel speeds per sample [rad/s].
    wheel_torque_nm : ndarray
        Total delivered wheel torque F_trac R_w per sample [N m].
    states : SplitStates, optional
        The wheel speeds, wheel torque and grip margin as functions of the split (the
        equilibrium's, :class:`~mltd_opt.analysis.cycle_equilibrium.SplitStates`); by default
        they stay ``omega_wl``, ``omega_wr`` and ``wheel_torque_nm`` at every split and the
        margin is :func:`grip_margin_mps2`.

    Returns
    -------
    PolicySplit
        zeta per sample [-] and the actuator-limited flags.
    """
    check_policy(policy)
    n = np.size(omega_wl)
    lo, hi = (float(b) for b in dt.zeta_bounds)
    if policy == "zero" or n == 0 or lo == hi:
        return PolicySplit(np.zeros(n), np.zeros(n, bool))
    c = conditions
    col = lambda a: np.asarray(a, float).reshape(-1, 1)  # noqa: E731
    samples = tuple(
        col(a) for a in (omega_wl, omega_wr, wheel_torque_nm, c.speed_mps, c.ax_mps2, c.ay_mps2)
    ) + (col(c.grade_rad),)
    grid = np.unique(np.concatenate([np.linspace(lo, hi, GRID_POINTS), [0.0]]))
    cost, ok = _objective(policy, cfg, dt, samples, grid[None, :], states)
    k, best_cost = _grid_best(cost, ok)
    zeta = grid[k]
    # polish in the bracket of the neighbouring grid points
    a = grid[np.maximum(k - 1, 0)]
    b = grid[np.minimum(k + 1, grid.size - 1)]
    flat = tuple(s[:, 0] for s in samples)
    z_pol, c_pol = _golden_polish(policy, cfg, dt, flat, a, b, states)
    better = c_pol < best_cost
    zeta = np.where(better, z_pol, zeta)
    best_cost = np.where(better, c_pol, best_cost)
    # actuator-limited: the unrestricted range [-1, 1] holds a clearly better split
    free = np.unique(np.concatenate([np.linspace(-1.0, 1.0, GRID_POINTS), grid]))
    if np.array_equal(free, grid):
        free_best = np.min(cost, axis=1)
    else:
        free_cost, _ = _objective(policy, cfg, dt, samples, free[None, :], states)
        free_best = np.min(free_cost, axis=1)
    tol = _ENERGY_TOL_W if policy == "min_energy" else _GRIP_TOL_MPS2
    limited = np.isfinite(free_best) & (free_best < best_cost - tol)
    limited |= ~np.isfinite(best_cost)
    zeta = np.where(np.isfinite(best_cost), zeta, 0.0)
    return PolicySplit(zeta, limited)
