"""Cruise operating points on the steady-turn equilibrium (``vehicle.turn_model``, issue 24).

:func:`equilibrium_operating_points` is :func:`mltd_opt.analysis.powertrain.operating_points`
on the equilibrium: the limit turns are the equilibrium's optima (each turn by itself, with the
drivetrain's machine rows when ``machine_limits``), and every row (left, straight, right) is
one steady state of :meth:`~mltd_opt.analysis.cornering.equilibrium.EquilibriumProblem.
solve_state` at its a_y and zeta. That state's wheel spins (with the tyres' longitudinal
slip) and its drive force F_trac (which carries the tyres' cornering drag) feed the
drivetrain's operating point, so the machine rows, T_dm and the energy balance come from the
same state: the wheels' power is the road power plus the tyres' slip power, and the
machines' input adds the drivetrain's and the machines' losses.

A right turn is the mirror of the left turn at -zeta (the balances are mirror-symmetric); its
wheel spins are swapped and the drivetrain's point is taken in the physical frame, where the
MLTD's DM is not symmetric. A turn with no steady state (beyond the tyres, e.g. another kind's
limit turn) is ``infeasible`` with NaN powers.
"""

from __future__ import annotations

import math

import numpy as np

from mltd_opt.analysis.conditions import Conditions, wheel_speeds
from mltd_opt.analysis.cruise_points import OperatingPoints, operating_point_fields
from mltd_opt.analysis.machine_limits import binding_limits
from mltd_opt.analysis.powertrain import wheel_radii_m
from mltd_opt.case import resolve
from mltd_opt.status import Status, worst
from mltd_opt.units import MPS_TO_KMH
from mltd_opt.vehicle import road_loads

__all__ = ["equilibrium_operating_points", "equilibrium_condition_points"]


def equilibrium_operating_points(
    cfg, speeds_kmh, mu=1.1, zeta_opt=None, ay_mps2=None, *, machine_limits=True
) -> OperatingPoints:
    """Cruise operating points (a_x = 0) whose every row is one equilibrium state.

    Parameters
    ----------
    cfg : Config or Case
        Design case (``vehicle.turn_model`` = "equilibrium").
    speeds_kmh : array
        Speeds [km/h].
    mu : float
        Peak adhesion [-].
    zeta_opt : array, optional
        zeta of the left turn per speed [-] (the right turn uses -zeta); default the
        equilibrium's optimum of each turn.
    ay_mps2 : array, optional
        a_y of the turns per speed [m/s^2] (> 0); default each turn's a_y*.
    machine_limits : bool
        Solve the limit turns with the drivetrain's machine rows.

    Returns
    -------
    OperatingPoints
        As :func:`~mltd_opt.analysis.powertrain.operating_points`; ``cornering_resistance_n``
        is each state's tyre slip power over v [N], ``tractive_force_n`` the straight state's
        drive force [N].
    """
    from mltd_opt.analysis.cornering.equilibrium import _BETA, _DELTA, equilibrium_problem

    case = resolve(cfg)
    veh, dt = case.vehicle, case.drivetrain
    speeds_kmh = np.asarray(speeds_kmh, float)
    v = speeds_kmh / MPS_TO_KMH
    n = v.size
    lo, hi = dt.zeta_bounds
    z = np.zeros((3, n))  # vehicle-frame zeta per (turn, speed)
    ay = np.zeros((3, n))  # |a_y| per (turn, speed)
    status = [[Status.OK, Status.OK] for _ in range(n)]
    reasons: list[list[str]] = [[] for _ in range(n)]
    changed = False
    states: dict = {}  # (row, speed) -> (x, outputs) of the optimum itself
    if zeta_opt is None or ay_mps2 is None:
        prob = equilibrium_problem(case, machine_limits=machine_limits)
        for j in range(n):
            for k, (row, sign) in enumerate(((0, 1.0), (2, -1.0))):
                r, x, out = prob.solve_with_state(v[j], 0.0, mu, turn=sign)
                status[j][k] = Status(r.status)
                if r.ok:
                    ay[row, j], z[row, j] = r.ay_max_mps2, r.zeta_opt
                    changed |= "machine limit binds" in r.reason
                    states[row, j] = (x, out)
                else:
                    ay[row, j], z[row, j] = math.nan, math.nan
                    reasons[j].append(r.reason)
    if zeta_opt is not None:
        zl = np.clip(np.broadcast_to(np.asarray(zeta_opt, float), (n,)), lo, hi)
        z[0], z[2] = zl, -zl
    if ay_mps2 is not None:
        a = np.broadcast_to(np.asarray(ay_mps2, float), (n,))
        ay[0], ay[2] = a, a
    if zeta_opt is not None or ay_mps2 is not None:
        states = {}  # a given turn or split: its own state
    state = equilibrium_problem(case, machine_limits=False)
    shape = (3, n)
    w_l, w_r, f_trac, slip, steer, beta = (np.full(shape, np.nan) for _ in range(6))
    for j in range(n):
        for i, sign in ((0, 1.0), (1, 0.0), (2, -1.0)):
            if not (np.isfinite(ay[i, j]) and np.isfinite(z[i, j])):
                continue
            mirror = -1.0 if sign < 0 else 1.0  # signed as the physical turn (> 0 left)
            if (i, j) in states:  # the optimum's own state, its physical wheel spins
                x, out = states[i, j]
                w_l[i, j], w_r[i, j] = out["omega_physical"]
            else:
                x, out = _state(state, v[j], mu, ay[i, j], mirror * z[i, j])
                if x is None:
                    status[j][i // 2 if i != 1 else 0] = Status.INFEASIBLE
                    reasons[j].append(
                        f"no steady state at a_y = {ay[i, j]:.4g} m/s^2 (equilibrium)"
                    )
                    continue
                spin = out["spin"]
                w_l[i, j], w_r[i, j] = (spin[0], spin[1]) if sign >= 0 else (spin[1], spin[0])
            f_trac[i, j] = out["tractive_force"][0]
            slip[i, j] = out["power"][3] / v[j]
            steer[i, j], beta[i, j] = (mirror * math.degrees(x[k]) for k in (_DELTA, _BETA))
    op = dt.operating_point(w_l, w_r, f_trac * veh.wheel_radius_m, z)
    signed = ay * np.array([1.0, 0.0, -1.0])[:, None]
    cond = Conditions.create(v[None, :], 0.0, ay_mps2=np.nan_to_num(signed, nan=1.0))
    _, _, geo = wheel_speeds(veh, Conditions.create(v, ay_mps2=np.nan_to_num(ay[0], nan=1.0)))
    f_straight = f_trac[1]
    return OperatingPoints(
        speed_kmh=speeds_kmh,
        mu=mu,
        zeta_opt=z[0].copy(),
        ay_opt_mps2=ay[0].copy(),
        status=tuple(worst(s).value for s in status),
        radius_m=np.asarray(geo.radius),
        wheel_radii_m=wheel_radii_m(geo),
        geometry_physical=np.asarray(geo.is_physical),
        t_m0=dt.neutral_motor_torque(f_straight * veh.wheel_radius_m),
        **operating_point_fields(op, dt.machines, shape),
        tractive_force_n=f_straight,
        eta_t=dt.eta_t,
        extras={
            "wheelbase_m": veh.wheelbase_m,
            "turn_model": "equilibrium",
            "tractive_force_rows_n": f_trac,
            "steer_deg": steer,
            "sideslip_deg": beta,
            "reasons": tuple("; ".join(r) for r in reasons),
        },
        conditions=cond,
        kind=dt.kind,
        machines=dt.machines,
        zeta_turns=z,
        active_limits=tuple(map(tuple, binding_limits(case, op))),
        machine_limits=bool(changed),
        cornering_resistance_n=slip,
    )


def _state(problem, v, mu, a_y, zeta):
    """The left-turn state at (a_y, zeta), else continued from the state at 0.9 a_y (a turn
    near the limit is a corner of the rows, where the linear bicycle's start can fail), else
    Newton on the balance rows (a kind's own limit turn puts a row exactly on its bound,
    where the interior point does not converge); (None, None) where none finds a state within
    the rows."""
    from mltd_opt.analysis.cornering.equilibrium_states import equilibrium_states

    ok, x, out = problem.solve_state(v, 0.0, mu, a_y, zeta)
    if not ok and a_y > 0:
        near, x1, _ = problem.solve_state(v, 0.0, mu, 0.9 * a_y, zeta)
        if near:
            ok, x, out = problem.solve_state(v, 0.0, mu, a_y, zeta, x0=x1)
    if not ok:
        st = equilibrium_states(problem, v, 0.0, mu, a_y, zeta)
        if st.ok[0]:
            x = st.x[0]
            return x, problem.evaluate(x, [v, 0.0, mu, problem.vehicle.mass_kg, 1.0])
    return (x, out) if ok else (None, None)


def equilibrium_condition_points(cfg, conditions: Conditions, zeta=0.0, mu=None, x0=None) -> dict:
    """Every machine's operating point at given conditions, each one equilibrium state.

    :func:`~mltd_opt.analysis.powertrain.condition_operating_points` on the equilibrium (a
    drive cycle's steps): the states at (v, a_x, a_y = v^2 |kappa|, zeta) come batched from
    :func:`~mltd_opt.analysis.cornering.equilibrium_states.equilibrium_states`, a right turn
    (kappa < 0) as the mirror of the left one at -zeta. The grade enters the longitudinal
    balance as a_x + g sin(theta) + C_r g (cos(theta) - 1), so F_trac carries the grade and
    the rolling resistance on the slope exactly (the loads stay those of m g, not m g
    cos(theta): 0.2 % at a 6 % grade). A step with no steady state within the tyres keeps the
    paper's road load and turn geometry and is marked in ``steady_state``.

    Parameters
    ----------
    cfg : Config or Case
        Design case (``vehicle.turn_model`` = "equilibrium").
    conditions : Conditions
        Speeds, a_x, signed curvatures and grades (any shape).
    zeta : float or array
        The split per condition [-] (vehicle frame, broadcast to ``conditions.shape``).
    mu : float, optional
        Peak adhesion of the road [-]; default ``cycle.road_adhesion``.
    x0 : array, optional
        Starting points of the states, (``conditions.size``, nx), e.g. the ``x`` of these
        conditions at another split (Newton then takes fewer steps); default the linear
        bicycle's.

    Returns
    -------
    dict
        ``op`` (DrivetrainOperatingPoint), ``tractive_force_n`` [N], ``steer_deg``,
        ``sideslip_deg`` [deg] (signed as the turn, > 0 left), ``cornering_resistance_n``
        (the tyres' slip power over v [N]), ``front_grip_n`` (the front tyres' grip left
        beside their lateral forces [N]), ``grip_margin_front_mps2`` and
        ``grip_margin_rear_mps2`` (each axle's lateral capacity, the wheels' friction circles
        beside their drive forces, minus its tyres' lateral force, over m [m/s^2]; -inf
        without a steady state within the tyres), ``steady_state`` (bool) and
        ``beyond_steer_lock`` (bool: no steady state only because the turn is tighter than
        the steering lock allows), each of ``conditions.shape``, and ``x`` (the states'
        variables in the left-turn frame, (``conditions.size``, nx)).
    """
    from mltd_opt.analysis.cornering.equilibrium import _BETA, _DELTA

    case = resolve(cfg)
    veh, dt = case.vehicle, case.drivetrain
    c = conditions
    shape = c.shape
    v, ax, kappa, grade = (
        np.broadcast_to(np.asarray(a, float), shape).ravel()
        for a in (c.speed_mps, c.ax_mps2, c.curvature_per_m, c.grade_rad)
    )
    zeta = np.broadcast_to(np.asarray(zeta, float), shape).ravel()
    mirror = np.where(kappa < 0, -1.0, 1.0)
    g, c_r = veh.gravity_mps2, veh.rolling_resistance_coefficient
    ax_eff = ax + g * np.sin(grade) + c_r * g * (np.cos(grade) - 1.0)
    mu = case.config.cycle.road_adhesion if mu is None else float(mu)
    st = _states(case, v, ax_eff, mu, v * v * np.abs(kappa), mirror * zeta, x0)
    ok = st.ok
    spin = st.outputs["spin"]
    w_l = np.where(mirror > 0, spin[:, 0], spin[:, 1])
    w_r = np.where(mirror > 0, spin[:, 1], spin[:, 0])
    f_trac = st.outputs["tractive_force"][:, 0]
    if not ok.all():  # no steady state: the paper's road load and geometry, marked
        w_pl, w_pr, _ = wheel_speeds(veh, c)
        paper = np.asarray(road_loads(veh, c.speed_mps, c.ax_mps2, c.grade_rad).tractive)
        w_l = np.where(ok, w_l, np.broadcast_to(w_pl, shape).ravel())
        w_r = np.where(ok, w_r, np.broadcast_to(w_pr, shape).ravel())
        f_trac = np.where(ok, f_trac, np.broadcast_to(paper, shape).ravel())
    grip, f_y = st.outputs["grip"], st.outputs["axle_lateral"]
    front = np.sqrt(np.maximum((grip[:, 0] + grip[:, 1]) ** 2 - f_y[:, 0] ** 2, 0.0))
    nan = np.where(ok, 1.0, np.nan)
    cap, f_w = st.outputs["capacity"], st.outputs["lateral_forces"]
    lock = st.beyond_lock  # within the tyres, beyond the steering lock: the tyres' margin holds
    margins = [  # each axle's lateral capacity minus its tyres' lateral force, over m [m/s^2]
        np.where(ok | lock, cap[:, i] + cap[:, i + 1] - np.abs(f_w[:, i] + f_w[:, i + 1]), -np.inf)
        / veh.mass_kg
        for i in (0, 2)
    ]

    def back(a):
        return np.asarray(a, float).reshape(shape)

    op = dt.operating_point(back(w_l), back(w_r), back(f_trac * veh.wheel_radius_m), back(zeta))
    return {
        "op": op,
        "tractive_force_n": back(f_trac),
        "steer_deg": back(mirror * np.degrees(st.x[:, _DELTA]) * nan),
        "sideslip_deg": back(mirror * np.degrees(st.x[:, _BETA]) * nan),
        "cornering_resistance_n": back(st.outputs["power"][:, 3] / v * nan),
        "front_grip_n": back(front),
        "grip_margin_front_mps2": back(np.where(np.isnan(margins[0]), -np.inf, margins[0])),
        "grip_margin_rear_mps2": back(np.where(np.isnan(margins[1]), -np.inf, margins[1])),
        "steady_state": back(ok).astype(bool),
        "beyond_steer_lock": back(lock).astype(bool),
        "x": st.x,
    }


_STATES_CACHE: dict = {}
_STATES_CACHE_SIZE = 8


def _states(case, v, a_x, mu, a_y, zeta, x0=None):
    """:func:`~.cornering.equilibrium_states.equilibrium_states` of the case's equilibrium.

    The states of zeta = 0 do not depend on the drivetrain (every kind drives its front
    wheels equally there, and the problem has no machine rows), so they are kept per vehicle,
    tyre, mu and conditions: the kinds and policies of one drive share them.
    """
    from mltd_opt.analysis.cornering.equilibrium import equilibrium_problem
    from mltd_opt.analysis.cornering.equilibrium_states import equilibrium_states

    key = None
    if not np.any(zeta) and x0 is None:
        key = (case.vehicle, case.tyre, float(mu), *(a.tobytes() for a in (v, a_x, a_y)))
        if key in _STATES_CACHE:
            return _STATES_CACHE[key]
    prob = equilibrium_problem(case, machine_limits=False)
    st = equilibrium_states(prob, v, a_x, mu, a_y, zeta, x0=x0)
    if key is not None:
        if len(_STATES_CACHE) >= _STATES_CACHE_SIZE:
            _STATES_CACHE.pop(next(iter(_STATES_CACHE)))
        _STATES_CACHE[key] = st
    return st
