"""The max-a_y NLP of one vehicle: its symbols, rows, Ipopt solvers and KKT function.

Decision variables x = (a_y, zeta, tyre variables...), parameters p = (v, a_x, mu, m, turn)
(turn: +1 left, -1 right; only the machine limits depend on it). The
rows are the tyre model's (:meth:`mltd_opt.tyre.TyreModel.nlp_contribution`; for the friction
circle the front friction circles with the driven wheels' F_xl, F_xr via one auxiliary lateral
capacity per front wheel (eq 45) and the rear pure lateral limit (eq 46)), then the vehicle's:
F_z >= 0 on every tyre and a turning radius no smaller than the wheelbase (below it the
steady-state geometry of eqs 36-44 is not meaningful). Exact derivatives come from CasADi;
force rows are scaled by the vehicle weight.

Machine limits (with a drivetrain): the drivetrain's limit rows (:mod:`~.limits`) follow the
vehicle's; without them the problem is the paper's one.

:class:`CorneringNLP` is what the expressions depend on (vehicle, steer option, tyre model,
the drivetrain of the limit rows, Ipopt's options), built once per key and thread
(:func:`nlp_for`); the zeta bounds and the gear train are the
:class:`~.problem.CorneringProblem`'s.
"""

from __future__ import annotations

import dataclasses
import threading
from collections import OrderedDict
from functools import cached_property

import casadi as ca
import numpy as np

from mltd_opt.analysis.cornering.limits import limit_rows_at
from mltd_opt.analysis.cornering.reading import NP as _NP
from mltd_opt.analysis.cornering.reading import ZETA as _ZETA
from mltd_opt.analysis.cornering.sensitivity import kkt_function
from mltd_opt.config import Vehicle
from mltd_opt.drivetrain import Drivetrain
from mltd_opt.tyre import NLPPoint, TyreModel
from mltd_opt.tyre.friction_circle import ROW_NAMES as _FRICTION_CIRCLE_ROWS
from mltd_opt.vehicle import cornering_state, road_loads

__all__ = [
    "CorneringNLP",
    "nlp_for",
    "clear_nlp_cache",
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
#: Ipopt's iteration cap on a batch (n > 1 points stacked as one NLP). The stacked NLP converges
#: only when every point does, and the sweep solves the points of a failed batch again one by
#: one; a batch holding one point Ipopt cannot solve (common in a random domain: above a
#: machine's power, beyond the grip) would otherwise run to ``max_iter`` on n points before that.
#: A batch of feasible points converges in about 20 iterations (256 points on a speed grid: 18).
BATCH_MAX_ITER = 60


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


class CorneringNLP:
    """The one-point max-a_y NLP of a vehicle: symbols, rows, Ipopt solvers, KKT function.

    Depends only on what its expressions depend on (no zeta bounds, no gear train); build it
    through :func:`nlp_for`, which shares one per key.

    Parameters
    ----------
    veh : Vehicle
        Vehicle parameters (the mass is a parameter of the NLP).
    steer_in_yaw_moment : bool
        cos(delta) from eq 38 in the yaw moment, or cos = 1.
    tyre : TyreModel
        The tyre model.
    drivetrain : Drivetrain or None
        The drivetrain whose limit rows follow the vehicle's (None: the paper's problem).
    options : dict
        CasADi/Ipopt options of its solvers.

    Attributes
    ----------
    x, p, f, g : casadi.SX
        Variables (a_y, zeta, tyre variables), parameters (v, a_x, mu, m, turn), objective
        and rows of one point.
    row_lower, row_upper : ndarray
        The rows' bounds (ng,).
    tyre_nlp : NLPContribution
        The tyre model's part (its variables' bounds, guesses and outputs).
    variable_names, constraint_names, limit_names : tuple of str
        Names of x, of g, and of g's machine-limit rows (its last rows; empty without).
    nx, ng : int
        Sizes of x and g.
    point_function : casadi.Function
        ``(x, p) -> (f, g)``.
    tyre_outputs : casadi.Function or None
        ``(x, p) ->`` the tyre model's named outputs (None if it has none).
    """

    def __init__(
        self,
        veh: Vehicle,
        steer_in_yaw_moment: bool,
        tyre: TyreModel,
        drivetrain: Drivetrain | None,
        options: dict,
    ):
        self.vehicle = veh
        self.steer_in_yaw_moment = bool(steer_in_yaw_moment)
        self.tyre = tyre
        self.drivetrain = drivetrain
        self.options = dict(options)
        x, p, f, g, tc, (lbg, ubg), limit_names = _point_expressions(
            veh, self.steer_in_yaw_moment, tyre, drivetrain
        )
        self.x, self.p, self.f, self.g = x, p, f, g
        self.tyre_nlp = tc
        self.row_lower, self.row_upper = lbg, ubg
        self.limit_names = limit_names
        self.nx, self.ng = x.numel(), g.numel()
        self.variable_names = ("a_y", "zeta", *tc.variable_names)
        self.constraint_names = (*tc.row_names, *VEHICLE_ROW_NAMES, *limit_names)
        self.point_function = ca.Function("corner_point", [x, p], [f, g], ["x", "p"], ["f", "g"])
        self.tyre_outputs = (
            ca.Function("tyre_outputs", [x, p], [ca.vertcat(*tc.outputs.values())])
            if tc.outputs
            else None
        )
        self._solvers: dict[int, ca.Function] = {}

    def solver(self, n: int) -> ca.Function:
        """The Ipopt solver of an n-point batch (built once per n, then cached).

        Parameters
        ----------
        n : int
            Number of points solved together as one NLP.

        Returns
        -------
        casadi.Function
            The ``nlpsol`` over the stacked variables x (nx n) and parameters p (5 n); for
            n > 1 its iterations are capped at :data:`BATCH_MAX_ITER`.
        """
        if n not in self._solvers:
            fmap = self.point_function.map(n)
            xs = ca.MX.sym("x", self.nx, n)
            ps = ca.MX.sym("p", _NP, n)
            f, g = fmap(xs, ps)
            nlp = {"x": ca.vec(xs), "p": ca.vec(ps), "f": ca.sum2(f), "g": ca.vec(g)}
            opts = {**self.options, "expand": True}
            if n > 1:
                opts["ipopt.max_iter"] = min(opts.get("ipopt.max_iter", 3000), BATCH_MAX_ITER)
            self._solvers[n] = ca.nlpsol(f"corner_{n}", "ipopt", nlp, opts)
        return self._solvers[n]

    @cached_property
    def kkt(self) -> ca.Function:
        """The KKT Jacobians of one point (:func:`~.sensitivity.kkt_function`), built once."""
        return kkt_function(self.x, self.p, self.f, self.g)

    def smooth_limit_rows(self) -> list:
        """The machine-limit rows over (x, p) with the turn geometry at a_y itself (SX).

        The NLP's rows (:func:`~.limits.limit_rows_at`) keep the geometry's a_y in
        [1e-3, v^2/L], a non-smooth clamp; on the turn-radius row's feasible side above
        1e-3 these smooth rows are the same functions (the fast solver's kernel uses them).

        Returns
        -------
        list of LimitRow
            The rows (empty without machine limits).
        """
        if self.drivetrain is None:
            return []
        a_y, zeta = self.x[0], self.x[_ZETA]
        v, a_x, m, turn = self.p[0], self.p[1], self.p[3], self.p[4]
        vm = dataclasses.replace(self.vehicle, mass_kg=m)
        f_trac = road_loads(vm, v, a_x).tractive
        return limit_rows_at(vm, self.drivetrain, v, a_x, a_y, zeta, turn, f_trac, a_geometry=a_y)


_LOCAL = threading.local()  # per thread: CasADi functions are not to be called concurrently
_NLP_CACHE_SIZE = 16  # as many as problem_for kept before


def _thread_nlps() -> OrderedDict:
    """This thread's NLPs by key (least recently used first)."""
    cache = getattr(_LOCAL, "nlps", None)
    if cache is None:
        cache = _LOCAL.nlps = OrderedDict()
    return cache


def clear_nlp_cache() -> None:
    """Forget this thread's shared NLPs (the next problem of each key builds its NLP anew)."""
    _thread_nlps().clear()


def nlp_for(
    veh: Vehicle,
    steer_in_yaw_moment: bool,
    tyre: TyreModel,
    drivetrain: Drivetrain | None,
    options: dict,
) -> CorneringNLP:
    """The :class:`CorneringNLP` of these inputs, one per distinct key and thread (cached).

    Parameters
    ----------
    veh, steer_in_yaw_moment, tyre, drivetrain, options : see CorneringNLP
        As :class:`CorneringNLP`'s (``options`` is part of the cache key).

    Returns
    -------
    CorneringNLP
        Shared between calls with equal inputs in one thread (a thread has its own: its
        Ipopt solvers are not called from two threads at once); a new one where
        ``options`` holds an unhashable value.
    """
    key = (veh, bool(steer_in_yaw_moment), tyre, drivetrain, tuple(sorted(options.items())))
    try:
        hash(key)
    except TypeError:
        return CorneringNLP(veh, steer_in_yaw_moment, tyre, drivetrain, options)
    cache = _thread_nlps()
    nlp = cache.get(key)
    if nlp is None:
        nlp = cache[key] = CorneringNLP(veh, steer_in_yaw_moment, tyre, drivetrain, options)
        while len(cache) > _NLP_CACHE_SIZE:
            cache.popitem(last=False)
    else:
        cache.move_to_end(key)
    return nlp
