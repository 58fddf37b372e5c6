"""Regeneration and the battery along a drive cycle (the braking and SOC parts of cycle_sim).

* **Traction motors.** The machines that drive the wheels at zeta = 0: M (``"m"``) or its
  per-wheel copies (``"m_left"``, ``"m_right"`` of the twin motors), by the drivetrain
  package's naming (:func:`~mltd_opt.drivetrain.base.traction_machine_names`). Every other
  machine (the MLTD's DM) is a vectoring actuator. Regeneration runs through the traction
  motors only.
* **Braking (F_trac < 0): regeneration through the front axle only**, series blending with
  regeneration first: the front machines brake with as much of the required force as the
  smallest of three limits allows, the friction brakes take the rest. The limits: every
  traction motor's torque envelope at its own speed (:func:`regen_envelope_limit_nm`; the
  twin motors each carry half of the wheel torque at zeta = 0, each at its wheel's speed); the
  front tyres' longitudinal grip (computed by :mod:`mltd_opt.analysis.cycle_sim`); the
  battery's charge limit (:func:`charge_power_limit_w`: the pack's terminal voltage stays at
  or below n_s times the cell's maximum voltage). Braking uses zeta = 0. When the wheels drive
  the machines the gear loss must stay a loss (:func:`regen_operating_point`).
* **Battery.** Bus power P_mg = machines + the auxiliary load; the current from eq 50
  (:func:`mltd_opt.battery.battery_current_a`), cell power V_oc I, SOC by explicit Euler:
  SOC_k+1 = SOC_k - I_k dt_k / Q_t. The recursion is solved as a vectorised fixed point
  (:func:`battery_fixed_point`: cumulative sum of the currents at the previous iterate's SOC;
  the charge limit is re-applied each time), which converges to the sequential solution in a
  few iterations; where the SOC crosses 0 along the cycle (:func:`pack_empty_at`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from mltd_opt.analysis.tv_policy import machine_input_w
from mltd_opt.battery import battery_current_a
from mltd_opt.drivetrain import traction_machine_names

__all__ = [
    "SOC_ITERATIONS",
    "charge_power_limit_w",
    "regen_operating_point",
    "regen_envelope_limit_nm",
    "RegenSteps",
    "battery_fixed_point",
    "pack_empty_at",
]

SOC_ITERATIONS = 60
"""Largest number of iterations of the SOC fixed point."""

_SOC_TOL = 1e-12
_BISECTIONS = 40


def charge_power_limit_w(pack, soc) -> np.ndarray:
    """Most negative bus power the pack accepts at ``soc`` (charge limit) [W], <= 0.

    Charging current I < 0 raises the terminal voltage to V_oc + R_chg |I|; it must stay at or
    below ``n_series * cell_max_voltage_v``, so |I| <= (V_max - V_oc)/R_chg. By eq 50 the bus
    then supplies P_mg = V_oc I - (R_chg + R_mg) I^2 at I = -|I|_max.

    Parameters
    ----------
    pack : BatteryPack
        The pack.
    soc : ndarray
        State of charge [-].

    Returns
    -------
    ndarray
        The limit P_mg,min [W] (0 where V_oc is at or above V_max).
    """
    soc = np.clip(np.asarray(soc, float), 0.0, 1.0)
    v_oc = np.asarray(pack.open_circuit_voltage_v(soc), float)
    r_chg = np.asarray(pack.charge_resistance_ohm(soc), float)
    i_max = np.maximum(pack.n_series * pack.cell_max_voltage_v - v_oc, 0.0) / r_chg
    return -(v_oc * i_max + (r_chg + pack.r_mg_ohm) * i_max * i_max)


def regen_operating_point(dt, omega_wl, omega_wr, wheel_torque_nm):
    """The machines' operating point when the wheels drive them (braking, zeta = 0).

    The drivetrain's own operating point for the delivered wheel torque ``wheel_torque_nm``
    (< 0) where its gear loss (shaft power minus wheel power) is >= 0, i.e. where the kind's
    loss model knows the power's direction. Where it is negative (a loss model that divides by
    eta_t whatever the direction, so the machines would receive more than the wheels give) the
    point for eta_t^2 times the torque is used instead: the motors then receive eta_t of the
    wheel power and the gear loss is (1 - eta_t) of it.

    Parameters
    ----------
    dt : Drivetrain
        The drivetrain model.
    omega_wl, omega_wr : ndarray
        Wheel speeds [rad/s].
    wheel_torque_nm : ndarray
        Total wheel torque (<= 0 when braking) [N m].

    Returns
    -------
    DrivetrainOperatingPoint
        Machine torques and speeds (its wheel torques are not used: the wheels carry
        ``wheel_torque_nm`` split evenly).
    """
    op = dt.operating_point(omega_wl, omega_wr, wheel_torque_nm, 0.0)
    p_wheels = 0.5 * wheel_torque_nm * (omega_wl + omega_wr)
    gear_loss = np.asarray(op.power_machines - p_wheels, float)
    wrong = gear_loss < -1e-9 * (1.0 + np.abs(p_wheels))
    if not np.any(wrong):
        return op
    scaled = dt.operating_point(omega_wl, omega_wr, dt.eta_t**2 * wheel_torque_nm, 0.0)
    pick = lambda a, b: np.where(wrong, np.asarray(b, float), np.asarray(a, float))  # noqa: E731
    return dataclasses.replace(
        op,
        torque={k: pick(op.torque[k], scaled.torque[k]) for k in op.torque},
        speed={k: pick(op.speed[k], scaled.speed[k]) for k in op.speed},
    )


def regen_envelope_limit_nm(dt, omega_wl, omega_wr, wheel_torque_nm) -> np.ndarray:
    """Largest regenerative wheel torque magnitude within every traction motor's envelope [N m].

    Each traction motor's torque is taken as linear in the braking wheel torque (zeta = 0), so
    per motor the limit is T_max(omega_i) / (|T_i| / |T_w|) at the requested torque T_w; the
    smallest over the motors binds (the twin motors: each at its own wheel's speed).

    Parameters
    ----------
    dt : Drivetrain
        The drivetrain model (its traction motors' envelopes).
    omega_wl, omega_wr : ndarray
        Left and right wheel speeds [rad/s].
    wheel_torque_nm : ndarray
        The requested total wheel torque, < 0 (the steps' braking torque) [N m].

    Returns
    -------
    ndarray
        The limit [N m] (>= 0).
    """
    op = regen_operating_point(dt, omega_wl, omega_wr, wheel_torque_nm)
    limit = np.full(np.shape(wheel_torque_nm), np.inf)
    for k in traction_machine_names(dt.machines):
        per_nm = np.abs(np.asarray(op.torque[k], float) / wheel_torque_nm)
        t_max = np.asarray(dt.electric_machines[k].max_torque_nm(op.speed[k]), float)
        with np.errstate(divide="ignore"):
            limit = np.minimum(limit, np.where(per_nm > 0, t_max / per_nm, np.inf))
    return limit


@dataclass
class RegenSteps:
    """Braking steps: the largest regenerative wheel torque and the bus power of a fraction.

    Parameters
    ----------
    dt : Drivetrain
        The drivetrain model.
    mask : ndarray of bool
        The braking steps.
    wl, wr : ndarray
        Wheel speeds [rad/s].
    t_max : ndarray
        (<= 0) regenerative wheel torque at the motors' and the grip's limits [N m].
    p_other : float or ndarray
        Auxiliary load [W].
    """

    dt: object
    mask: np.ndarray
    wl: np.ndarray
    wr: np.ndarray
    t_max: np.ndarray
    p_other: float | np.ndarray

    def machines(self, scale):
        """Bus power of the machines [W] (0 off the braking steps) and their operating point.

        Parameters
        ----------
        scale : ndarray
            Fraction of ``t_max`` regenerated [-].

        Returns
        -------
        tuple
            (bus power [W], DrivetrainOperatingPoint).
        """
        op = regen_operating_point(self.dt, self.wl, self.wr, scale * self.t_max)
        return np.where(self.mask, machine_input_w(self.dt, op), 0.0), op

    def bus_power(self, scale):
        """Bus power of the braking steps with ``scale`` of ``t_max`` regenerated [W].

        Parameters
        ----------
        scale : ndarray
            Fraction of ``t_max`` [-].

        Returns
        -------
        ndarray
            Machines plus auxiliary load [W].
        """
        return self.machines(scale)[0] + self.p_other

    def scale_for(self, p_min):
        """Largest fraction in [0, 1] of t_max whose bus power is >= p_min (bisection).

        Parameters
        ----------
        p_min : ndarray
            Charge limit of each step [W] (<= 0).

        Returns
        -------
        ndarray
            The fraction [-] (1 off the braking steps).
        """
        ok_full = self.bus_power(np.ones_like(self.t_max)) >= p_min
        lo, hi = np.zeros_like(self.t_max), np.ones_like(self.t_max)
        need = self.mask & ~ok_full
        if need.any():
            for _ in range(_BISECTIONS):
                mid = 0.5 * (lo + hi)
                good = self.bus_power(mid) >= p_min
                lo = np.where(need & good, mid, lo)
                hi = np.where(need & ~good, mid, hi)
        return np.where(need, lo, 1.0)


def battery_fixed_point(pack, dt_s, p_bus_fixed, regen: RegenSteps, soc0: float) -> dict:
    """SOC along the steps with the charge limit re-applied (vectorised fixed point).

    Parameters
    ----------
    pack : BatteryPack
        The pack.
    dt_s : ndarray
        Step durations [s].
    p_bus_fixed : ndarray
        Bus power of the non-braking steps [W].
    regen : RegenSteps
        The braking steps.
    soc0 : float
        SOC at the start [-].

    Returns
    -------
    dict
        Per step ``scale`` (regenerated fraction), ``p_bus``, ``p_min`` (charge limit),
        ``over_power`` (beyond the discharge limit), ``v_oc``, ``current``, ``r_total``
        (R_b + R_mg); ``soc`` (n + 1 values) and ``converged``.
    """
    n = dt_s.size
    soc = np.full(n + 1, soc0)
    converged = False
    for _ in range(SOC_ITERATIONS):
        p_min = charge_power_limit_w(pack, soc[:-1])
        scale = regen.scale_for(p_min)
        p_bus = np.where(regen.mask, regen.bus_power(scale), p_bus_fixed)
        s = np.clip(soc[:-1], 0.0, 1.0)
        v_oc = np.asarray(pack.open_circuit_voltage_v(s), float)
        r_b = np.asarray(pack.resistance_ohm(s, p_bus), float)
        p_max = np.asarray(pack.max_discharge_power_w(s), float)
        p_use = np.minimum(p_bus, p_max)
        current = np.asarray(battery_current_a(v_oc, r_b, pack.r_mg_ohm, p_use), float)
        new = soc0 - np.concatenate(([0.0], np.cumsum(current * dt_s))) / pack.capacity_c
        converged = bool(np.max(np.abs(new - soc)) <= _SOC_TOL)
        soc = new
        if converged:
            break
    return {
        "scale": scale,
        "p_bus": p_bus,
        "p_min": p_min,
        "over_power": p_bus > p_max,
        "v_oc": v_oc,
        "current": current,
        "r_total": r_b + pack.r_mg_ohm,
        "soc": soc,
        "converged": converged,
    }


def pack_empty_at(trace: dict, soc_end: float) -> tuple[int, float, float] | None:
    """Where the SOC first falls below 0 along a trace (None if it never does).

    Parameters
    ----------
    trace : dict
        :func:`~mltd_opt.analysis.cycle_sim.simulate`'s trace (``soc`` at each step's start,
        ``dt_s``, ``t_start_s``, ``speed_mps``).
    soc_end : float
        SOC at the end of the last step [-].

    Returns
    -------
    (int, float, float) or None
        The step in which the pack empties, and the distance [km] and time [s] from the start
        where SOC = 0 (linear in the step: the step's current is constant).
    """
    soc = np.append(np.asarray(trace["soc"], float), soc_end)
    below = np.flatnonzero(soc < 0.0)
    if below.size == 0:
        return None
    k = max(int(below[0]) - 1, 0)  # the step from soc[k] >= 0 to soc[k + 1] < 0
    drop = soc[k] - soc[k + 1]
    f = float(np.clip(soc[k] / drop, 0.0, 1.0)) if drop > 0 else 0.0
    dt_s, v = trace["dt_s"], trace["speed_mps"]
    dist_m = float(np.sum(v[:k] * dt_s[:k])) + float(v[k] * f * dt_s[k])
    return k, dist_m / 1e3, float(trace["t_start_s"][k] + f * dt_s[k])
