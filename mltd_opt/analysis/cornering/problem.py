"""The max-a_y NLP of one vehicle (:class:`CorneringProblem`), built once, solved many times.

Decision variables x = (a_y, zeta, tyre variables...), parameters p = (v, a_x, mu, m, turn)
(turn: +1 left, -1 right; only the machine limits depend on it). The
rows are the tyre model's (:meth:`mltd_opt.tyre.TyreModel.nlp_contribution`; for the friction
circle the front friction circles with the driven wheels' F_xl, F_xr via one auxiliary lateral
capacity per front wheel (eq 45) and the rear pure lateral limit (eq 46)), then the vehicle's:
F_z >= 0 on every tyre and a turning radius no smaller than the wheelbase (below it the
steady-state geometry of eqs 36-44 is not meaningful). zeta lies in the drivetrain's
``zeta_bounds`` (the commandable split), or is fixed (fixed-zeta mode, Fig 14's curve). Exact
derivatives come from CasADi; force rows are scaled by the vehicle weight.

Machine limits (with a drivetrain and ``machine_limits=True``): the drivetrain's limit rows
(:mod:`~.limits`) follow the vehicle's; without them the problem is the paper's one.

The NLP is written for a left turn; a right turn is solved as the mirror of the left turn with
the zeta bounds mirrored, (lo, hi) -> (-hi, -lo), and its result mirrored back.
"""

from __future__ import annotations

import dataclasses
import math

import casadi as ca
import numpy as np

from mltd_opt.analysis.cornering.conditions import (
    infeasibility_reason,
    turn_sign,
    validate_condition,
)
from mltd_opt.analysis.cornering.limits import (
    _ACTIVE,
    _AT_BOUND,
    binding_rows,
    limit_rows_at,
    limited_status,
)
from mltd_opt.analysis.cornering.multi_start import solve_multi_start
from mltd_opt.analysis.cornering.result import CorneringResult, mirror, state_fields, unsolved
from mltd_opt.analysis.cornering.sensitivity import kkt_function, kkt_sensitivities
from mltd_opt.config import GearTrain, Vehicle
from mltd_opt.drivetrain import Drivetrain
from mltd_opt.drivetrain import mltd as mgt
from mltd_opt.drivetrain.base import neutral_motor_torque
from mltd_opt.status import Status, ipopt_succeeded
from mltd_opt.tyre import FrictionCircle, NLPPoint, TyreModel
from mltd_opt.tyre.friction_circle import ROW_NAMES as _FRICTION_CIRCLE_ROWS
from mltd_opt.vehicle import cornering_state, road_loads

__all__ = [
    "CorneringError",
    "CorneringProblem",
    "CONSTRAINT_NAMES",
    "VEHICLE_ROW_NAMES",
    "IPOPT_OPTIONS",
    "ZETA_REGULARISATION",
]

#: The vehicle's own rows, after the tyre model's.
VEHICLE_ROW_NAMES = (
    "wheel_lift_front_left",
    "wheel_lift_front_right",
    "wheel_lift_rear_left",
    "wheel_lift_rear_right",
    "turn_radius_below_wheelbase",
)
#: The rows of the problem with the default (friction circle) tyre.
CONSTRAINT_NAMES = _FRICTION_CIRCLE_ROWS + VEHICLE_ROW_NAMES
_NP = 5  # p = (v, a_x, mu, m, turn)
_ZETA = 1  # index of zeta in x
_FEASIBLE = 1e-6  # largest scaled violation of an accepted solution

ZETA_REGULARISATION = 1e-9

IPOPT_OPTIONS = {
    "ipopt.print_level": 0,
    "ipopt.tol": 1e-10,
    "ipopt.constr_viol_tol": 1e-9,
    "ipopt.max_iter": 200,
    "ipopt.mu_strategy": "adaptive",
    "print_time": False,
    "ipopt.sb": "yes",
}


class CorneringError(RuntimeError):
    """The cornering optimum could not be found; the message says why."""


def _point_expressions(
    veh: Vehicle, steer_in_yaw_moment: bool, tyre: TyreModel, drivetrain: Drivetrain | None
):
    """One-point model: x = (a_y, zeta, tyre variables), p = (v, a_x, mu, m, turn) -> (f, g)."""
    a_y, zeta = ca.SX.sym("a_y"), ca.SX.sym("zeta")
    p = ca.SX.sym("p", _NP)
    v, a_x, mu, m = p[0], p[1], p[2], p[3]
    vm = dataclasses.replace(veh, mass_kg=m)
    s = cornering_state(
        vm, v, a_x, a_y, zeta, mu, steer_in_yaw_moment=steer_in_yaw_moment, tyre=tyre
    )
    w = m * veh.gravity_mps2
    # NLPPoint(tyre loads, drive forces (rear undriven), axle lateral forces, mu, weight, ...)
    point = NLPPoint(
        s.tyre_loads,
        (s.drive_force_left, s.drive_force_right, 0.0, 0.0),
        s.front_lateral_force,
        s.rear_lateral_force,
        mu,
        w,
        speed=v,
        lateral_accel=a_y,
        steer_angle=s.steer_angle,
        vehicle=vm,
        longitudinal_accel=a_x,
    )
    tc = tyre.nlp_contribution(point)
    x = ca.vertcat(a_y, zeta, *tc.variables)
    limits = []
    if drivetrain is not None:
        limits = limit_rows_at(vm, drivetrain, v, a_x, a_y, zeta, p[4], s.tractive_force)
    scaled = [row.scaled() for row in limits]
    g = ca.vertcat(
        *tc.rows,
        *[fz / w for fz in s.tyre_loads],
        (v * v - a_y * veh.wheelbase_m) / (v * v),
        *[e for e, _, _ in scaled],
    )
    # A tiny penalty on zeta^2 picks the smallest |zeta| where a_y* does not depend on zeta
    # (only the turn-radius limit binds at very low speed); it cannot move a kinked optimum.
    f = -a_y / veh.gravity_mps2 + ZETA_REGULARISATION * zeta**2
    n_vehicle = len(VEHICLE_ROW_NAMES)
    lbg = np.r_[tc.row_lower, np.zeros(n_vehicle), [lo for _, lo, _ in scaled]]
    ubg = np.r_[tc.row_upper, np.full(n_vehicle, np.inf), [hi for _, _, hi in scaled]]
    return x, p, f, g, tc, (lbg, ubg), tuple(row.name for row in limits)


def zeta_bound_status(lam_zeta: float, zeta: float, bounds) -> tuple[Status, str]:
    """``limited`` if the drivetrain's zeta bound binds at a solved point, else ``ok``.

    The bound binds where zeta* is at it (within 1e-6) and its multiplier is non-zero (above
    1e-8); the multiplier alone is not enough: an interior-point solver leaves a small one on
    a bound that zeta* merely approaches.

    Parameters
    ----------
    lam_zeta : float
        Ipopt's multiplier of zeta's bound at the point.
    zeta : float
        zeta* of the turn [-].
    bounds : tuple of float
        The commandable (lo, hi) [-]; a drivetrain with lo == hi cannot vector, so its fixed
        zeta is no binding actuator limit (``ok``).

    Returns
    -------
    tuple
        (Status, reason).
    """
    lo, hi = bounds
    at_bound = min(abs(zeta - lo), abs(zeta - hi)) <= _AT_BOUND
    if lo < hi and at_bound and abs(lam_zeta) > _ACTIVE:
        return Status.LIMITED, f"zeta* at a bound of the drivetrain's range [{lo:g}, {hi:g}]"
    return Status.OK, ""


def _with_turn(p):
    """The condition p with its turn (+1 appended when p has only (v, a_x, mu, m))."""
    p = np.asarray(p, float).ravel()
    return p if p.size == _NP else np.r_[p, 1.0]


class CorneringProblem:
    """The max-a_y NLP of one vehicle, built once and solved for many conditions.

    Parameters
    ----------
    veh : Vehicle
        Vehicle parameters (the mass is a parameter of the NLP and may be swept).
    gear : GearTrain, optional
        If given, results carry the DM torque T_dm needed for zeta*.
    steer_in_yaw_moment : bool
        cos(delta) from eq 38 in the yaw moment (default, as the issue asks) or cos = 1.
    ipopt_options : dict, optional
        Extra CasADi/Ipopt options merged over ``IPOPT_OPTIONS``.
    tyre : TyreModel, optional
        The tyre model (default the friction circle).
    zeta_bounds : tuple of float
        The torque split the drivetrain can command, (lo, hi) within [-1, 1] [-] (in a left
        turn; a right turn mirrors them).
    drivetrain : Drivetrain, optional
        The drivetrain whose :meth:`~mltd_opt.drivetrain.Drivetrain.limit_rows` bound the
        point (with ``machine_limits``); default none, the paper's unconstrained problem.
    machine_limits : bool
        Add the drivetrain's limit rows (default True; no effect without a drivetrain).
    """

    def __init__(
        self,
        veh: Vehicle,
        gear: GearTrain | None = None,
        *,
        tyre: TyreModel | None = None,
        zeta_bounds: tuple[float, float] = (-1.0, 1.0),
        steer_in_yaw_moment: bool = True,
        ipopt_options: dict | None = None,
        drivetrain: Drivetrain | None = None,
        machine_limits: bool = True,
    ):
        lo, hi = (float(b) for b in zeta_bounds)
        if not -1.0 <= lo <= hi <= 1.0:
            raise ValueError(f"zeta_bounds = {zeta_bounds!r}: need -1 <= lo <= hi <= 1")
        self.vehicle = veh
        self.gear = gear
        self.steer_in_yaw_moment = steer_in_yaw_moment
        self.tyre = FrictionCircle() if tyre is None else tyre
        self.zeta_bounds = (lo, hi)
        self.options = {**IPOPT_OPTIONS, **(ipopt_options or {})}
        self.drivetrain = drivetrain
        self.machine_limits = bool(machine_limits) and drivetrain is not None
        x, p, f, g, tc, (lbg, ubg), limit_names = _point_expressions(
            veh, steer_in_yaw_moment, self.tyre, drivetrain if self.machine_limits else None
        )
        #: Names of the machine-limit rows (the last rows of g), empty without limits.
        self.limit_names = limit_names
        self._x, self._p, self._f, self._g = x, p, f, g
        self._tyre_nlp = tc
        self._lbg, self._ubg = lbg, ubg
        self.nx, self.ng = x.numel(), g.numel()
        self.variable_names = ("a_y", "zeta", *tc.variable_names)
        self.constraint_names = (*tc.row_names, *VEHICLE_ROW_NAMES, *limit_names)
        self.point_function = ca.Function("corner_point", [x, p], [f, g], ["x", "p"], ["f", "g"])
        names = tuple(tc.outputs)
        self._tyre_outputs = (
            ca.Function("tyre_outputs", [x, p], [ca.vertcat(*tc.outputs.values())])
            if names
            else None
        )
        self._solvers: dict[int, ca.Function] = {}
        self._kkt = None

    # ------------------------------------------------------------------ solvers
    def solver(self, n: int) -> ca.Function:
        """The Ipopt solver of an n-point batch (built once per n, then cached).

        Parameters
        ----------
        n : int
            Number of points solved together as one NLP.

        Returns
        -------
        casadi.Function
            The ``nlpsol`` over the stacked variables x (nx n) and parameters p (5 n).
        """
        if n not in self._solvers:
            fmap = self.point_function.map(n)
            xs = ca.MX.sym("x", self.nx, n)
            ps = ca.MX.sym("p", _NP, n)
            f, g = fmap(xs, ps)
            nlp = {"x": ca.vec(xs), "p": ca.vec(ps), "f": ca.sum2(f), "g": ca.vec(g)}
            opts = {**self.options, "expand": True}
            self._solvers[n] = ca.nlpsol(f"corner_{n}", "ipopt", nlp, opts)
        return self._solvers[n]

    def _bounds(self, zeta_fixed, turn, n):
        """lbx, ubx (n, nx) in the left-turn frame: zeta in the (mirrored) drivetrain bounds."""
        g = self.vehicle.gravity_mps2
        tc = self._tyre_nlp
        lbx = np.tile([0.0, 0.0, *tc.lower], (n, 1))
        ubx = np.tile([5.0 * g, 0.0, *tc.upper], (n, 1))
        lo, hi = self.zeta_bounds
        right = np.broadcast_to(turn, (n,)) < 0
        lbx[:, _ZETA] = np.where(right, -hi, lo)
        ubx[:, _ZETA] = np.where(right, -lo, hi)
        if zeta_fixed is not None:
            lbx[:, _ZETA] = ubx[:, _ZETA] = zeta_fixed
        return lbx, ubx

    def _initial_guess(self, mu, m, zeta_fixed, n):
        g = self.vehicle.gravity_mps2
        x0 = np.zeros((n, self.nx))
        x0[:, 0] = 0.8 * mu * g
        # with machine limits start from the idle DM (zeta = 0), inside every envelope
        zeta_guess = 0.0 if self.limit_names else 0.3
        x0[:, _ZETA] = zeta_guess if zeta_fixed is None else zeta_fixed
        x0[:, 2:] = self._tyre_nlp.initial_guess(mu, m, g)
        return x0

    def solve_batch(
        self, speed_mps, ax_mps2, mu, mass_kg=None, *, zeta=None, turn=1.0, x0=None, lam_g0=None
    ):
        """Solve n points as one NLP (in the left-turn frame).

        The condition arrays are broadcast against each other to n points; no range checks
        (see :meth:`solve`).

        Parameters
        ----------
        speed_mps : float or array
            Speed v [m/s].
        ax_mps2 : float or array
            Longitudinal acceleration a_x [m/s^2].
        mu : float or array
            Peak adhesion mu_p [-].
        mass_kg : float or array, optional
            Vehicle mass [kg]; default the vehicle's.
        zeta : float or array, optional
            Fix the torque vectoring ratio [-] of the turn (fixed-zeta mode); default free in
            the drivetrain's bounds.
        turn : float or array
            Turn direction per point, the sign of the curvature (+1 left, -1 right). Right
            turns are solved as their left mirror: zeta = -zeta, the bounds mirrored.
        x0 : ndarray, optional
            Initial guess (n, nx) of x = (a_y [m/s^2], zeta [-], tyre variables), clipped to
            the bounds; default a guess from mu and the mass.
        lam_g0 : ndarray, optional
            Initial constraint multipliers (n, ng), for a warm start.

        Returns
        -------
        tuple
            (x_opt (n, nx), lam_g (n, ng), lam_x (n, nx), stats dict), all in the left-turn
            frame (a right turn's zeta is ``-x_opt[:, 1]``).
        """
        mass_kg = self.vehicle.mass_kg if mass_kg is None else mass_kg
        v, a_x, mu_, m = np.broadcast_arrays(
            *(np.atleast_1d(np.asarray(a, float)) for a in (speed_mps, ax_mps2, mu, mass_kg))
        )
        n = v.size
        sign = np.broadcast_to(np.asarray(turn, float), (n,))
        z_left = None if zeta is None else sign * np.broadcast_to(np.asarray(zeta, float), (n,))
        p = np.column_stack([v, a_x, mu_, m, sign])
        lbx, ubx = self._bounds(z_left, sign, n)
        if x0 is None and self._tyre_nlp.extra_guesses:
            return solve_multi_start(self, p, zeta, sign, lam_g0)
        if x0 is None:
            x0 = self._initial_guess(mu_, m, z_left, n)
        x0 = np.clip(x0, lbx, ubx)
        args = dict(
            x0=x0.ravel(),
            p=p.ravel(),
            lbx=lbx.ravel(),
            ubx=ubx.ravel(),
            lbg=np.tile(self._lbg, n),
            ubg=np.tile(self._ubg, n),
        )
        if lam_g0 is not None:
            args["lam_g0"] = np.asarray(lam_g0).ravel()
        sol = self.solver(n)(**args)
        stats = self.solver(n).stats()
        return (
            np.array(sol["x"]).reshape(n, self.nx),
            np.array(sol["lam_g"]).reshape(n, self.ng),
            np.array(sol["lam_x"]).reshape(n, self.nx),
            stats,
        )

    # ----------------------------------------------------------- single points
    def solve(
        self,
        speed_mps,
        ax_mps2=0.0,
        mu=1.1,
        mass_kg=None,
        *,
        zeta: float | None = None,
        sensitivities: bool = True,
        turn: str | float = "left",
    ) -> CorneringResult:
        """Maximise a_y at one condition (or evaluate a_y_max at a fixed ``zeta``).

        Parameters
        ----------
        speed_mps : float
            Speed v [m/s], in [0.5, 100].
        ax_mps2 : float
            Longitudinal acceleration a_x [m/s^2], in [-10, 10].
        mu : float
            Peak adhesion mu_p [-], in [0.05, 2].
        mass_kg : float, optional
            Vehicle mass [kg]; default the vehicle's.
        zeta : float, optional
            Fix the torque vectoring ratio of the turn (fixed-zeta mode, Fig 14's curve).
        sensitivities : bool
            Compute parametric sensitivities from the KKT system at the optimum.
        turn : {"left", "right"} or float
            Turn direction, or the signed curvature (> 0 left, < 0 right).

        Returns
        -------
        CorneringResult
            Never raises on an infeasible condition: ``status`` and ``reason`` say why.
        """
        mass_kg = self.vehicle.mass_kg if mass_kg is None else float(mass_kg)
        validate_condition(speed_mps, ax_mps2, mu, mass_kg)
        if zeta is not None and not -1.0 <= zeta <= 1.0:
            raise ValueError(f"zeta = {zeta!r} out of range; valid range [-1, 1]")
        sign = float(turn_sign(turn))
        z_left = None if zeta is None else sign * zeta
        xs, lg, lx, stats = self.solve_batch(speed_mps, ax_mps2, mu, mass_kg, zeta=zeta, turn=sign)
        p = (speed_mps, ax_mps2, mu, mass_kg, sign)
        r = self._result(xs[0], lg[0], lx[0], stats, p, z_left, sensitivities, sign)
        return mirror(r) if sign < 0 else r

    def violation(self, x, p):
        """Largest scaled violation of the rows at x (0 when feasible), and the rows.

        Parameters
        ----------
        x : array_like
            One point's variables (nx,).
        p : array_like
            Its condition (v [m/s], a_x [m/s^2], mu [-], m [kg]) and optionally the turn
            (+1 left, the default, or -1 right).

        Returns
        -------
        tuple
            (violation [-], row values (ng,)).
        """
        _, g = self.point_function(x, _with_turn(p))
        g = np.array(g).ravel()
        return float(np.max(np.maximum(self._lbg - g, np.maximum(g - self._ubg, 0.0)))), g

    def accepted(self, x, p, stats) -> bool:
        """Whether a solved point counts as a solution (Ipopt converged, rows feasible).

        Parameters
        ----------
        x, p : array_like
            The point's variables and condition, as for :meth:`violation`.
        stats : mapping
            The solver's ``stats()``.

        Returns
        -------
        bool
            True if Ipopt succeeded and no row is violated by more than 1e-6 (scaled).
        """
        return ipopt_succeeded(stats) and self.violation(x, p)[0] < _FEASIBLE

    def unsolved_result(self, x, p, stats) -> CorneringResult:
        """The ``infeasible`` or ``failed`` result of a point Ipopt did not solve.

        ``infeasible`` where the straight-driving screen proves that no turn exists (the
        reason names the tyre or the axle) or where the worst violated row of the last
        iterate is a machine limit (the machines cannot deliver the condition, e.g. M's
        power at a high a_x); ``failed`` otherwise. The reason carries the
        worst violated row, Ipopt's status and the last iterate.

        Parameters
        ----------
        x, p : array_like
            The last iterate (nx,) and the condition, as for :meth:`violation`.
        stats : mapping
            Ipopt's ``stats()`` (its return status and iteration count).

        Returns
        -------
        CorneringResult
            With a_y* and zeta* NaN.
        """
        v, a_x, mu, m = p[:4]
        solver_status = str(stats.get("return_status", ""))
        physical = infeasibility_reason(self.vehicle, v, a_x, mu, m, self.tyre)
        reason = physical or "the solver did not converge"
        viol, g = self.violation(x, p)
        if viol >= _FEASIBLE:
            excess = np.maximum(self._lbg - g, g - self._ubg)
            worst = self.constraint_names[int(np.argmax(excess))]
            reason += f"; worst constraint {worst} violated by {viol:.3g} (scaled)"
            if worst in self.limit_names and not physical:
                # Ipopt found no point inside the machines' envelopes (not a proof: a
                # failed solve whose worst row is a machine limit is reported infeasible)
                physical = f"no point found within the drivetrain's machine limits ({worst})"
                reason = f"{physical}; {reason}"
        reason += f" [ipopt {solver_status}, iterate a_y={x[0]:.4g}, zeta={x[_ZETA]:.4g}]"
        return unsolved(
            Status.INFEASIBLE if physical else Status.FAILED,
            reason,
            p[:4],
            solver_status=solver_status,
            iterations=int(stats.get("iter_count", 0)),
            method="nlp",
            tyre_model=self.tyre.name,
        )

    def limiting_axle(self, x, p, lam_g) -> str:
        """The axle whose tyres limit a solved point (:meth:`TyreModel.limiting_axle`).

        Parameters
        ----------
        x, p : array_like
            The solution (nx,) and its condition, as for :meth:`violation`.
        lam_g : array_like
            Its constraint multipliers (ng,).

        Returns
        -------
        str
            ``front``, ``rear``, ``both`` or ``none``.
        """
        n_tyre = len(self._tyre_nlp.row_names)
        limits = [i for i in range(n_tyre) if self._lbg[i] < self._ubg[i]]  # no equalities
        active = [self.constraint_names[i] for i in limits if abs(lam_g[i]) > _ACTIVE]
        outputs = {}
        if self._tyre_outputs is not None:
            vals = np.array(self._tyre_outputs(x, p)).ravel()
            outputs = dict(zip(self._tyre_nlp.outputs, vals.tolist(), strict=True))
        return self.tyre.limiting_axle(active, outputs)

    def _result(self, x, lam_g, lam_x, stats, p, zeta_fixed, want_sens, sign) -> CorneringResult:
        """The left-turn result of one solved point (``sign``: the turn it stands for)."""
        if not self.accepted(x, p, stats):
            return self.unsolved_result(x, p, stats)
        v, a_x, mu, m = p[:4]
        veh = dataclasses.replace(self.vehicle, mass_kg=m)
        s = cornering_state(
            veh,
            v,
            a_x,
            x[0],
            x[1],
            mu,
            steer_in_yaw_moment=self.steer_in_yaw_moment,
            tyre=self.tyre,
        )
        binding = self.binding_limits(x, lam_g, p)
        active = [
            name
            for i, name in enumerate(self.constraint_names)
            if abs(lam_g[i]) > _ACTIVE and (name not in self.limit_names or name in binding)
        ]
        status, reason = self.point_status(x, lam_g, lam_x, p, zeta_fixed)
        if zeta_fixed is None and reason.startswith("zeta*"):
            active.append("zeta_bound")
        sens = self.sensitivities(x, lam_g, lam_x, p, zeta_fixed) if want_sens else {}
        return CorneringResult(
            status=status,
            reason=reason,
            speed_mps=float(v),
            ax_mps2=float(a_x),
            mu=float(mu),
            mass_kg=float(m),
            ay_max_mps2=float(x[0]),
            zeta_opt=float(x[_ZETA]),
            tdm_nm=self._dm_torque(
                float(x[_ZETA]), float(s.tractive_force), (veh, v, a_x, float(x[0]), p)
            ),
            **state_fields(s),
            active=tuple(active),
            sensitivities=sens,
            solver_status=str(stats.get("return_status", "")),
            iterations=int(stats.get("iter_count", 0)),
            method="nlp",
            tyre_model=self.tyre.name,
            limiting_axle=self.limiting_axle(x, p, lam_g),
        )

    def binding_limits(self, x, lam_g, p) -> tuple[str, ...]:
        """Names of the machine-limit rows that bind at a solved point (:func:`binding_rows`).

        Parameters
        ----------
        x, lam_g : array_like
            The point's variables (nx,) and constraint multipliers (ng,).
        p : array_like
            Its condition (v, a_x, mu, m[, turn]), as for :meth:`violation`.

        Returns
        -------
        tuple of str
            The binding rows' names (empty without machine limits).
        """
        if not self.limit_names:
            return ()
        g = self.violation(x, p)[1]
        return binding_rows(self.limit_names, g, self._lbg, self._ubg, lam_g)

    def limit_rows_unclamped(self) -> list:
        """The machine-limit rows over (x, p) with the turn geometry at a_y itself (SX).

        The NLP's rows (:func:`~.limits.limit_rows_at`) keep the geometry's a_y in
        [1e-3, v^2/L], a non-smooth clamp; on the turn-radius row's feasible side above
        1e-3 these smooth rows are the same functions (the fast solver's kernel uses them).

        Returns
        -------
        list of LimitRow
            The rows (empty without machine limits).
        """
        if not self.machine_limits:
            return []
        a_y, zeta = self._x[0], self._x[1]
        v, a_x, m, turn = self._p[0], self._p[1], self._p[3], self._p[4]
        vm = dataclasses.replace(self.vehicle, mass_kg=m)
        f_trac = road_loads(vm, v, a_x).tractive
        return limit_rows_at(vm, self.drivetrain, v, a_x, a_y, zeta, turn, f_trac, a_geometry=a_y)

    def point_status(self, x, lam_g, lam_x, p, zeta_fixed=None) -> tuple[Status, str]:
        """``limited`` where the zeta bound or a machine limit binds at a solved point.

        Parameters
        ----------
        x, lam_g, lam_x : array_like
            Variables (left-turn frame), constraint and bound multipliers of the point.
        p : array_like
            Its condition (v, a_x, mu, m, turn).
        zeta_fixed : float, optional
            The fixed zeta (fixed-zeta mode: zeta is commanded, its bound is no limit).

        Returns
        -------
        tuple
            (Status, reason): the reason names the zeta bound (starting ``zeta*``) and the
            binding machine limits.
        """
        status, reason = Status.OK, ""
        if zeta_fixed is None:
            sign = float(_with_turn(p)[4])
            status, reason = zeta_bound_status(lam_x[_ZETA], sign * x[_ZETA], self.zeta_bounds)
        return limited_status(status, reason, self.binding_limits(x, lam_g, p))

    def _dm_torque(self, zeta, f_trac, point=None):
        """T_dm at a solution [N m], left-turn frame: the drivetrain's own operating point
        (its configured gear-loss model, as the NLP's dm_torque row) with machine limits,
        else eq 20's lossless relation."""
        if self.gear is None:
            return math.nan
        if self.machine_limits and point is not None:
            veh, v, a_x, a_y, p = point
            turn = float(_with_turn(p)[4])
            rows = limit_rows_at(veh, self.drivetrain, v, a_x, a_y, zeta, turn, f_trac)
            row = next((r for r in rows if r.name == "dm_torque"), None)
            if row is not None:
                return turn * float(row.expression)
        t_m0 = neutral_motor_torque(
            f_trac * self.vehicle.wheel_radius_m, self.gear.r_m, self.gear.eta_t
        )
        return float(mgt.dm_torque_for_zeta(self.gear, zeta, t_m0))

    # ------------------------------------------------------------ sensitivity
    def sensitivities(self, x, lam_g, lam_x, p, zeta_fixed=None) -> dict:
        """Parametric sensitivities of (a_y*, zeta*) by the implicit function theorem.

        The KKT conditions restricted to the active set (constraints and bounds with non-zero
        multipliers) are differentiated with respect to p = (v, a_x, mu, m). With the
        objective -a_y/g, d a_y*/dp equals -g * lam_g^T dg/dp (the envelope theorem); both
        come out of the same linear solve (:func:`~.sensitivity.kkt_sensitivities`).

        Parameters
        ----------
        x : array_like
            Optimum of one point, x = (a_y [m/s^2], zeta [-], tyre variables) (nx,).
        lam_g : array_like
            Constraint multipliers at the optimum (ng,).
        lam_x : array_like
            Bound multipliers at the optimum (nx,).
        p : array_like
            The condition p = (v [m/s], a_x [m/s^2], mu [-], m [kg], turn [-]).
        zeta_fixed : float, optional
            If given, zeta was fixed (fixed-zeta mode) and its bound is treated as active.

        Returns
        -------
        dict
            ``day_dmu`` [m/s^2], ``day_dmass`` [m/s^2/kg], ``day_dv`` [1/s], ``day_dax`` [-],
            ``dzeta_dmu`` [-], ``dzeta_dmass`` [1/kg], ``dzeta_dv`` [s/m].
        """
        if self._kkt is None:
            self._kkt = kkt_function(self._x, self._p, self._f, self._g)
        parts = (np.array(a) for a in self._kkt(x, lam_g, lam_x, _with_turn(p)))
        return kkt_sensitivities(*parts, lam_g, lam_x, zeta_fixed is not None)
