"""Quasi-static simulation of a car along a drive cycle: energy at the battery, regeneration, SOC.

Vectorised over the cycle's steps (no Python loop per step). The model, step by step:

* **Steps.** The cycle's speed is linear in time between samples (the rule of
  :class:`~mltd_opt.cycles.DriveCycle`), so each step [t_k, t_k+1] has a constant a_x =
  (v_k+1 - v_k)/dt and is evaluated at its midpoint: v = (v_k + v_k+1)/2, curvature and grade
  the mean of the two samples, a_y = v^2 kappa. With this the kinetic energy of the cycle is
  integrated exactly and the distance is the cycle's trapezoidal distance. Steps with
  v < :data:`V_STOP_MPS` are standstill: the machines are idle, only the auxiliary load draws.
* **Road loads and machines.** :func:`mltd_opt.analysis.powertrain.condition_operating_points`
  gives the tractive force at (v, a_x, grade) and the steady-turn wheel speeds at (v, a_y)
  (the derived turn geometry), so whatever the configured road loads and drivetrain include
  (e.g. cornering resistance, mesh losses) flows in. Traction steps take the policy's split
  (:mod:`mltd_opt.analysis.tv_policy`); every machine's electrical power is T omega + loss, the
  spinning DM's no-load loss included. On the equilibrium (``vehicle.turn_model``, the
  default) each step is instead one steady state at its applied split
  (:mod:`mltd_opt.analysis.cycle_equilibrium`): its wheel speeds and drive force (which
  carries the tyres' drag) feed the machines, T_dm, the regeneration limits and the energy.
* **Drivetrain kinds.** Every kind of :data:`mltd_opt.drivetrain.KINDS`: the machines are the
  drivetrain's own (``electric_machines``, ``operating_point``), so the twin motors are two
  machines, each at its wheel's speed and torque, within its own envelope, with its own loss
  and inverter (fixed) loss; for them the policy's zeta is the motors' torque split.
* **Braking and battery** (:mod:`mltd_opt.analysis.cycle_regen`): regeneration through the
  front axle's traction motors only (M, or both twin motors at zeta = 0), series blending with
  regeneration first, within every traction motor's envelope, the front tyres' longitudinal
  grip sqrt(G_f^2 - F_yf^2) (G_f the front tyres' grip with the config tyre model and
  ``cycle.road_adhesion``, F_yf the front lateral force of the steady turn) and the battery's
  charge limit (:func:`charge_power_limit_w`); friction brakes for the rest. Bus power =
  machines + ``cycle.auxiliary_power_w``, SOC from ``cycle.soc_start`` (default 0.9, so
  regeneration is possible from the first step) by a vectorised fixed point of explicit Euler.

Energy accounting per step (tested): V_oc I = m a_x v + air + rolling + grade power + friction
brakes + turn (tyre path) power + gear loss + machine losses + auxiliary + battery loss
((R_b + R_mg) I^2).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from mltd_opt import drivetrain as drivetrains
from mltd_opt.analysis import tv_policy
from mltd_opt.analysis.conditions import Conditions
from mltd_opt.analysis.cycle_equilibrium import at_split, equilibrium_steps, split_states
from mltd_opt.analysis.cycle_regen import (
    SOC_ITERATIONS,
    RegenSteps,
    battery_fixed_point,
    charge_power_limit_w,
    pack_empty_at,
    regen_envelope_limit_nm,
    regen_operating_point,
)
from mltd_opt.analysis.energy_cruise import battery_pack
from mltd_opt.analysis.powertrain import condition_operating_points
from mltd_opt.case import resolve
from mltd_opt.drivetrain import traction_machine_names
from mltd_opt.status import Status
from mltd_opt.vehicle import cornering_state

__all__ = [
    "V_STOP_MPS",
    "CycleResult",
    "simulate",
    "charge_power_limit_w",
    "regen_operating_point",
    "energy_table",
]

V_STOP_MPS = 1e-3
"""Midpoint speed below which a step is standstill [m/s]."""

_ACTIVE_FRACTION = 1e-3  # |T| above this share of the actuator's rated torque: active


@dataclass(frozen=True)
class CycleResult:
    """Outcome of :func:`simulate`: totals and the per-step trace.

    Attributes
    ----------
    cycle, policy, kind : str
        Cycle name, torque-vectoring policy, drivetrain kind.
    status, reason : str
        ``ok``, ``limited`` (the car could not follow the trace everywhere: M beyond its
        envelope, the battery beyond its power, the tyres beyond their grip, with the counts;
        the energy is still that of following the trace), ``infeasible`` (the pack empties
        before the cycle ends: the reason says where, and no per-km energy is given) or
        ``failed`` (the SOC fixed point did not converge).
    distance_km, duration_s : float
        Distance [km] and duration [s] of the cycle.
    energy_wh_per_km : float
        Energy drawn from the cells, int V_oc I dt, net of regeneration, per km [W h/km]; NaN
        (``null``) when the pack empties before the end (the cycle was not driven).
    regen_wh_per_km : float
        Energy into the cells on charging steps, per km [W h/km].
    friction_brake_wh_per_km : float
        Energy the friction brakes dissipate, per km [W h/km].
    soc_start, soc_end : float
        SOC at the start and the end [-] (``soc_end`` NaN when the pack empties).
    empty_at_km, empty_at_s : float
        Where the pack empties (SOC reaches 0), distance [km] and time [s] from the start,
        interpolated within the step; NaN when it does not. The totals over the cycle
        (``*_wh_per_km``, ``soc_end``, ``actuator_energy_wh``, ``split_energy_wh``) are NaN
        then: the car stopped there.
    max_abs_ay_mps2 : float
        Largest |a_y| of the steps [m/s^2].
    actuator_energy_wh : float
        Net electrical energy of the vectoring actuator [W h], positive = drawn. For a kind
        with a vectoring machine of its own (:func:`~mltd_opt.analysis.tv_policy.actuator_names`:
        the MLTD's DM) that machine's energy, its no-load loss included. For a kind that
        vectors without one (brake_tv, clutch_tvd and twin_motor: brakes and clutches draw no
        electrical power, and the twin motors are the traction motors themselves) the split's
        cost, ``split_energy_wh``: no machine's energy there is the vectoring's alone.
    actuator_active_s : float
        Time with the actuator applying torque (|T| above 1e-3 of its rating), or, for a kind
        without a vectoring machine, with a split commanded (|zeta| > 1e-3) [s].
    split_energy_wh : float
        The machines' bus energy at the applied split minus at zeta = 0 on the same traction
        steps [W h] (0 for ``zero``; < 0 where the split saves energy).
    grip_limited_share, actuator_limited_share : float
        Share of the moving steps whose (a_x, a_y) is beyond the tyres' grip at the applied
        split (:func:`~mltd_opt.analysis.tv_policy.grip_margin_mps2` < 0: on the equilibrium
        the applied split's own state, -inf where no steady state exists within the tyres; on
        the paper's model with the drive and brake force on the front axle, so braking steps
        are judged conservatively), and whose
        policy was held back by the actuator's limits [-].
    beyond_grip_share : float
        Share of the moving steps beyond the grip at every split within the drivetrain's zeta
        bounds (:func:`~mltd_opt.analysis.tv_policy.beyond_grip`; a subset of the grip-limited
        steps) [-].
    turn_model : str
        ``equilibrium`` (each step one state of the steady-turn equilibrium) or ``paper``
        (the road loads and the turn geometry), ``vehicle.turn_model``.
    steer_deg, sideslip_deg : float or None
        Largest |delta| and |beta| of the moving steps [deg] (None on the paper's model).
    cornering_resistance_n : float or None
        The tyres' slip energy over the distance [N] (None on the paper's model).
    trace : dict
        Per step: name -> ndarray (see :func:`simulate`).
    """

    cycle: str
    policy: str
    kind: str
    status: str
    reason: str
    distance_km: float
    duration_s: float
    energy_wh_per_km: float
    regen_wh_per_km: float
    friction_brake_wh_per_km: float
    soc_start: float
    soc_end: float
    max_abs_ay_mps2: float
    actuator_energy_wh: float
    actuator_active_s: float
    split_energy_wh: float
    grip_limited_share: float
    actuator_limited_share: float
    beyond_grip_share: float
    empty_at_km: float = float("nan")
    empty_at_s: float = float("nan")
    turn_model: str = "paper"
    steer_deg: float | None = None
    sideslip_deg: float | None = None
    cornering_resistance_n: float | None = None
    trace: dict = field(repr=False, default_factory=dict)

    def summary(self) -> dict:
        """The CLI contract's fields (plain Python types, JSON-ready).

        Returns
        -------
        dict
            ``status``, ``reason``, ``cycle``, ``policy``, ``kind``, ``distance_km``,
            ``duration_s``, ``energy_wh_per_km``, ``regen_wh_per_km``,
            ``friction_brake_wh_per_km``, ``soc_start``, ``soc_end``, ``max_abs_ay_mps2``,
            ``actuator_energy_wh``, ``actuator_active_s``, ``split_energy_wh``,
            ``grip_limited_share``, ``actuator_limited_share``, ``beyond_grip_share``,
            ``empty_at_km``, ``empty_at_s``, ``turn_model``, ``steer_deg``, ``sideslip_deg``,
            ``cornering_resistance_n``.
        """
        keys = (
            "status",
            "reason",
            "cycle",
            "policy",
            "kind",
            "distance_km",
            "duration_s",
            "energy_wh_per_km",
            "regen_wh_per_km",
            "friction_brake_wh_per_km",
            "soc_start",
            "soc_end",
            "max_abs_ay_mps2",
            "actuator_energy_wh",
            "actuator_active_s",
            "split_energy_wh",
            "grip_limited_share",
            "actuator_limited_share",
            "beyond_grip_share",
            "empty_at_km",
            "empty_at_s",
            "turn_model",
            "steer_deg",
            "sideslip_deg",
            "cornering_resistance_n",
        )
        return {k: getattr(self, k) for k in keys}


def _steps(cycle):
    t, v = cycle.time_s, cycle.speed_mps
    mid = lambda a: 0.5 * (a[1:] + a[:-1])  # noqa: E731
    dt = np.diff(t)
    return t[:-1], dt, mid(v), np.diff(v) / dt, mid(cycle.kappa_1pm), mid(cycle.grade_rad)


def _front_grip_limit_n(cfg, cond) -> np.ndarray:
    """Longitudinal force the front tyres can still carry beside the turn's lateral force [N]."""
    with np.errstate(invalid="ignore"):  # the state's own front lateral limit is not used
        st = _state(cfg, cond)
    grip = np.asarray(st.tyre_limits[0]) + np.asarray(st.tyre_limits[1])
    f_y = np.asarray(st.front_lateral_force)
    return np.sqrt(np.maximum(grip * grip - f_y * f_y, 0.0))


def _state(cfg, cond):
    return cornering_state(
        cfg.vehicle,
        cond.speed_mps,
        cond.ax_mps2,
        np.abs(cond.ay_mps2),
        0.0,
        cfg.cycle.road_adhesion,
        tyre=resolve(cfg).tyre,
    )


def _machine_powers(dt, op, moving) -> dict:
    """Electrical power [W] and loss [W] of each machine; zero at standstill."""
    out = {}
    for k, m in dt.electric_machines.items():
        t, w = np.broadcast_arrays(np.asarray(op.torque[k], float), np.asarray(op.speed[k], float))
        out[k] = (
            np.where(moving, m.electrical_power_w(t, w), 0.0),
            np.where(moving, m.loss_w(t, w), 0.0),
            np.where(moving, t, 0.0),
            np.where(moving, w, 0.0),
        )
    return out


def simulates(drivetrain) -> bool:
    """Whether :func:`simulate` covers a drivetrain: it has traction motors (M or its copies).

    Parameters
    ----------
    drivetrain : Drivetrain
        The drivetrain model.

    Returns
    -------
    bool
        True if it carries M or per-wheel copies of it (the regeneration path); every kind of
        :data:`mltd_opt.drivetrain.KINDS` does.
    """
    return bool(traction_machine_names(drivetrain.machines))


def simulate(cfg, cycle, policy: str = "zero") -> CycleResult:
    """Simulate the configured car along a drive cycle (quasi-static, vectorised).

    Parameters
    ----------
    cfg : Config
        Design case (vehicle, drivetrain, machines, battery, tyre, ``[cycle]`` settings).
    cycle : DriveCycle
        The cycle (use ``cycle.flat()`` for ``--flat``).
    policy : str
        Torque-vectoring policy, one of :data:`mltd_opt.analysis.tv_policy.POLICIES`.

    Returns
    -------
    CycleResult
        Totals and the per-step trace: ``t_start_s``, ``dt_s``, ``speed_mps``, ``ax_mps2``,
        ``ay_mps2``, ``grade_rad``, ``zeta``, ``tractive_force_n``, ``regen_force_n``,
        ``friction_force_n``, per machine ``t_<name>_nm``, ``omega_<name>_radps``,
        ``p_<name>_w`` (electrical), ``loss_<name>_w``; ``p_wheels_w``, ``p_road_w`` (F_trac v),
        ``p_friction_brake_w``, ``p_turn_w`` (wheel power beyond F v), ``p_gear_loss_w``,
        ``p_aux_w``, ``p_bus_w``, ``p_cells_w`` (V_oc I), ``p_battery_loss_w``,
        ``p_charge_limit_w``, ``current_a``, ``soc`` (at the step's start), ``p_split_w``
        (the machines' bus power at the applied split minus at zeta = 0), ``grip_margin_mps2``,
        ``grip_limited``, ``beyond_grip`` (no split in the bounds keeps the step within grip),
        ``actuator_limited``, ``m_limited`` (a traction motor beyond its envelope),
        ``battery_limited``; on the equilibrium also ``steer_deg``, ``sideslip_deg``,
        ``cornering_resistance_n``, ``steady_state`` and ``beyond_steer_lock`` (a turn
        tighter than the lock allows: no steady state, though the tyres would hold it).

    Raises
    ------
    ValueError
        An unknown policy, or a drivetrain without traction motors.
    """
    tv_policy.check_policy(policy)
    dtr = resolve(cfg).drivetrain
    if not simulates(dtr):
        raise ValueError(
            f"drivetrain.kind = {dtr.kind!r}: the cycle simulation needs traction motors "
            f"('m' or 'm_<side>'; regeneration runs through them), not {', '.join(dtr.machines)}"
        )
    veh = cfg.vehicle
    t0, dt_s, v, ax, kappa, grade = _steps(cycle)
    moving = v >= V_STOP_MPS
    cond = Conditions.create(np.maximum(v, V_STOP_MPS), ax, kappa, grade)
    eq = equilibrium_steps(cfg, cond, 0.0)  # None on the paper's model
    op0, f_trac = (eq["op"], eq["tractive_force_n"]) if eq else (
        condition_operating_points(cfg, cond, 0.0)
    )  # fmt: skip
    wl0, wr0 = np.asarray(op0.omega_wl, float), np.asarray(op0.omega_wr, float)
    f_trac0 = np.where(moving, np.asarray(f_trac, float), 0.0)
    rw = veh.wheel_radius_m
    traction = moving & (f_trac0 >= 0.0)

    # traction: the policy's split (decided on the traction steps only; on the equilibrium on
    # the states the split itself makes, SplitStates)
    zeta = np.zeros(v.size)
    act_limited = np.zeros(v.size, bool)
    if traction.any():
        sub = cond.take(traction)
        states = split_states(cfg, dtr, policy, sub, eq, traction) if eq else None
        split = tv_policy.choose_split(
            policy, cfg, dtr, sub, wl0[traction], wr0[traction], f_trac0[traction] * rw, states
        )
        zeta[traction] = split.zeta
        act_limited[traction] = split.actuator_limited
    wl, wr = wl0, wr0
    if eq:  # the equilibrium's state at the applied split feeds everything below
        eq, zeta, _ = at_split(cfg, dtr, policy, cond, eq, zeta)
        wl, wr = eq["omega_wl"], eq["omega_wr"]
        f_trac = np.where(moving, eq["tractive_force_n"], 0.0)
        traction = moving & (f_trac >= 0.0)
    else:
        f_trac = f_trac0
    braking = moving & (f_trac < 0.0)
    t_w_traction = np.where(traction, f_trac, 0.0) * rw
    op_t = dtr.operating_point(wl, wr, t_w_traction, zeta)
    p_split = np.zeros(v.size)
    if np.any(zeta != 0.0):  # the split's cost against no vectoring, same steps
        op_zero = dtr.operating_point(wl0, wr0, np.where(traction, f_trac0, 0.0) * rw, 0.0)
        diff = tv_policy.machine_input_w(dtr, op_t) - tv_policy.machine_input_w(dtr, op_zero)
        p_split = np.where(traction, diff, 0.0)

    # braking: regeneration within the traction motors' envelopes and the front grip, then
    # the battery's limit
    t_req = np.where(braking, f_trac * rw, -1.0)
    t_w_envelope = regen_envelope_limit_nm(dtr, wl, wr, t_req)
    t_w_grip = (eq["front_grip_n"] if eq else _front_grip_limit_n(cfg, cond)) * rw
    t_req = np.where(braking, t_req, 0.0)
    t_max = -np.minimum(np.minimum(-t_req, t_w_envelope), t_w_grip)
    aux = float(cfg.cycle.auxiliary_power_w)
    regen = RegenSteps(dtr, braking, wl, wr, np.where(braking, t_max, 0.0), aux)

    # machines on traction (and coasting/standstill) steps
    powers_t = _machine_powers(dtr, op_t, moving)
    p_bus_fixed = sum(p[0] for p in powers_t.values()) + aux
    pack = battery_pack(cfg)
    bat = battery_fixed_point(pack, dt_s, p_bus_fixed, regen, float(cfg.cycle.soc_start))

    t_regen = np.where(braking, bat["scale"] * regen.t_max, 0.0)
    _, op_r = RegenSteps(dtr, braking, wl, wr, t_regen, aux).machines(np.ones(v.size))
    powers_r = _machine_powers(dtr, op_r, braking)
    trace = {
        "t_start_s": t0,
        "dt_s": dt_s,
        "speed_mps": v,
        "ax_mps2": ax,
        "ay_mps2": v * v * kappa,
        "grade_rad": grade,
        "zeta": zeta,
        "tractive_force_n": f_trac,
    }
    f_regen = t_regen / rw
    trace["regen_force_n"] = f_regen
    trace["friction_force_n"] = np.where(braking, np.minimum(f_trac - f_regen, 0.0), 0.0)
    p_mech = np.zeros(v.size)
    for k in dtr.electric_machines:
        sel = [np.where(braking, pr, pt) for pt, pr in zip(powers_t[k], powers_r[k], strict=True)]
        trace[f"t_{k}_nm"], trace[f"omega_{k}_radps"] = sel[2], sel[3]
        trace[f"p_{k}_w"], trace[f"loss_{k}_w"] = sel[0], sel[1]
        p_mech = p_mech + sel[2] * sel[3]
    p_wheels_t = np.asarray(op_t.t_wl) * wl + np.asarray(op_t.t_wr) * wr
    p_wheels_r = 0.5 * t_regen * (wl + wr)
    p_wheels = np.where(traction, p_wheels_t, np.where(braking, p_wheels_r, 0.0))
    p_road = f_trac * v
    trace["p_wheels_w"] = p_wheels
    trace["p_road_w"] = p_road
    trace["p_friction_brake_w"] = -trace["friction_force_n"] * v
    trace["p_turn_w"] = p_wheels - f_regen * v - np.where(traction, p_road, 0.0)
    trace["p_gear_loss_w"] = p_mech - p_wheels
    trace["p_aux_w"] = np.full(v.size, aux)
    trace["p_bus_w"] = bat["p_bus"]
    trace["p_cells_w"] = bat["v_oc"] * bat["current"]
    trace["p_battery_loss_w"] = bat["r_total"] * bat["current"] ** 2
    trace["p_charge_limit_w"] = bat["p_min"]
    trace["current_a"] = bat["current"]
    trace["soc"] = bat["soc"][:-1]
    trace["p_split_w"] = p_split
    margin = np.full(v.size, np.inf)
    if eq:  # the applied split's own state (tv_policy.grip_margin_mps2 on the equilibrium)
        both = np.minimum(eq["grip_margin_front_mps2"], eq["grip_margin_rear_mps2"])
        margin[moving] = both[moving]
    else:
        margin[moving] = tv_policy.grip_margin_mps2(
            cfg, v[moving], ax[moving], trace["ay_mps2"][moving], grade[moving], zeta[moving]
        )
    trace["grip_margin_mps2"] = margin
    trace["grip_limited"] = moving & (margin < 0.0)
    trace["beyond_grip"] = tv_policy.beyond_grip(
        cfg, dtr, v, ax, trace["ay_mps2"], grade, trace["grip_limited"]
    )
    trace["actuator_limited"] = act_limited
    m_limited = np.zeros(v.size, bool)
    for k in traction_machine_names(dtr.machines):
        inside = dtr.electric_machines[k].in_envelope(
            trace[f"t_{k}_nm"], trace[f"omega_{k}_radps"], -1e-9
        )
        m_limited |= traction & ~inside
    trace["m_limited"] = m_limited
    trace["battery_limited"] = bat["over_power"]
    if eq:
        for k in ("steer_deg", "sideslip_deg", "cornering_resistance_n"):
            trace[k] = np.where(moving, eq[k], 0.0)
        trace["steady_state"] = ~moving | eq["steady_state"]
        trace["beyond_steer_lock"] = moving & eq["beyond_steer_lock"]
    return _result(cfg, cycle, policy, dtr, trace, bat["converged"])


def _actuator_use(dtr, trace):
    """The actuator's net energy [W h] and its active steps (see :class:`CycleResult`)."""
    dt_s = trace["dt_s"]
    actuators = tv_policy.actuator_names(dtr)
    if not actuators:  # brakes, clutches, twin motors: the split's cost, active when commanded
        energy = float(np.sum(trace["p_split_w"] * dt_s)) / 3600.0
        return energy, np.abs(trace["zeta"]) > _ACTIVE_FRACTION
    energy = sum(float(np.sum(trace[f"p_{k}_w"] * dt_s)) / 3600.0 for k in actuators)
    rated = max(float(dtr.actuator_rating[0]), 1e-9)
    active = np.zeros(dt_s.size, bool)
    for k in actuators:
        active |= np.abs(trace[f"t_{k}_nm"]) > _ACTIVE_FRACTION * rated
    return energy, active


def _result(cfg, cycle, policy, dtr, trace, soc_converged: bool) -> CycleResult:
    dt_s = trace["dt_s"]
    dist_m = float(np.sum(trace["speed_mps"] * dt_s))
    km = dist_m / 1e3
    wh = lambda p: float(np.sum(p * dt_s)) / 3600.0  # noqa: E731
    per_km = lambda e: e / km if km > 0 else float("nan")  # noqa: E731
    act_energy, active = _actuator_use(dtr, trace)
    moving = trace["speed_mps"] >= V_STOP_MPS
    n_moving = max(int(moving.sum()), 1)
    soc = trace["soc"]
    soc_end = float(soc[-1] - trace["current_a"][-1] * dt_s[-1] / battery_pack(cfg).capacity_c)
    empty = pack_empty_at(trace, soc_end) if soc_converged else None
    # past the empty pack the trace is not driven: the flags count the steps before it
    driven = np.arange(dt_s.size) <= (empty[0] if empty else dt_s.size)
    flags = {
        "traction motor beyond its envelope": trace["m_limited"],
        "battery beyond its power": trace["battery_limited"],
        "tyres beyond their grip": trace["grip_limited"],
        "turn tighter than the steering lock allows": trace.get("beyond_steer_lock", np.False_),
        "no steady state of the equilibrium": ~trace.get("steady_state", np.True_)
        & ~trace.get("beyond_steer_lock", np.False_),
    }
    reasons = [
        f"{name} at {int((f & driven).sum())} of {dt_s.size} steps"
        for name, f in flags.items()
        if (f & driven).any()
    ]
    status = Status.LIMITED if reasons else Status.OK
    nan = float("nan")
    if empty is not None:
        status = Status.INFEASIBLE
        reasons.insert(
            0,
            f"the battery is empty (SOC 0, from {float(cfg.cycle.soc_start):g}) at "
            f"{empty[1]:.2f} km, {empty[2]:.0f} s into the cycle of {km:.2f} km, "
            f"{float(np.sum(dt_s)):.0f} s; no energy per km is given for an unfinished cycle",
        )
    if not soc_converged:  # the SOC trace (and so the battery's numbers) is not trustworthy
        status = Status.FAILED
        reasons.insert(0, f"the SOC fixed point did not converge in {SOC_ITERATIONS} iterations")
    p_cells = trace["p_cells_w"]
    done = empty is None
    eq = {}
    if "steer_deg" in trace:  # the equilibrium's turn: its steer, sideslip and tyre drag
        fin = moving & np.asarray(trace["steady_state"])
        eq = {
            "turn_model": "equilibrium",
            "steer_deg": float(np.max(np.abs(trace["steer_deg"][fin]), initial=0.0)),
            "sideslip_deg": float(np.max(np.abs(trace["sideslip_deg"][fin]), initial=0.0)),
            "cornering_resistance_n": float(
                np.sum((trace["cornering_resistance_n"] * trace["speed_mps"] * dt_s)[fin]) / dist_m
            )
            if dist_m > 0
            else nan,
        }
    return CycleResult(
        cycle=cycle.name,
        policy=policy,
        kind=dtr.kind,
        status=str(status),
        reason="; ".join(reasons),
        distance_km=km,
        duration_s=float(np.sum(dt_s)),
        energy_wh_per_km=per_km(wh(p_cells)) if done else nan,
        regen_wh_per_km=per_km(wh(np.maximum(-p_cells, 0.0))) if done else nan,
        friction_brake_wh_per_km=per_km(wh(trace["p_friction_brake_w"])) if done else nan,
        soc_start=float(cfg.cycle.soc_start),
        soc_end=soc_end if done else nan,
        max_abs_ay_mps2=float(np.max(np.abs(trace["ay_mps2"]))),
        actuator_energy_wh=float(act_energy) if done else nan,
        actuator_active_s=float(np.sum(dt_s[active])),
        split_energy_wh=wh(trace["p_split_w"]) if done else nan,
        grip_limited_share=float(trace["grip_limited"].sum()) / n_moving,
        beyond_grip_share=float(trace["beyond_grip"].sum()) / n_moving,
        actuator_limited_share=float(trace["actuator_limited"].sum()) / n_moving,
        empty_at_km=empty[1] if empty else nan,
        empty_at_s=empty[2] if empty else nan,
        **eq,
        trace=trace,
    )


def energy_table(cfg, cycle_names, policies=None, kinds=None, *, flat: bool = False) -> list:
    """Simulate cycles under every policy and drivetrain kind; one summary row per run.

    Parameters
    ----------
    cfg : Config
        Design case; ``drivetrain.kind`` is replaced by each kind.
    cycle_names : sequence of str
        Cycle names or CSV paths (:func:`mltd_opt.cycles.load`).
    policies : sequence of str, optional
        Default every policy of :data:`mltd_opt.analysis.tv_policy.POLICIES`.
    kinds : sequence of str, optional
        Default every kind of :data:`mltd_opt.drivetrain.KINDS` that :func:`simulates` covers.
    flat : bool
        Set the grade to zero (``--flat``).

    Returns
    -------
    list of dict
        :meth:`CycleResult.summary` of each run, in (cycle, kind, policy) order.
    """
    from mltd_opt import cycles

    policies = tv_policy.POLICIES if policies is None else tuple(policies)
    if kinds is None:
        every = {k: cfg.replace(drivetrain__kind=k) for k in drivetrains.KINDS}
        configs = {k: c for k, c in every.items() if simulates(resolve(c).drivetrain)}
        kinds = tuple(configs)
    else:
        kinds = tuple(kinds)
        configs = {k: cfg.replace(drivetrain__kind=k) for k in kinds}
    rows = []
    for name in cycle_names:
        c = cycles.load(name)
        c = c.flat() if flat else c
        for kind in kinds:
            for policy in policies:
                rows.append(simulate(configs[kind], c, policy).summary())
    return rows
