"""The MLTD's gear losses where they arise (issue 12): pinion stage, planetary sets, balance shaft.

The relations are derived in ``derivations/drivetrains/mltd.py`` (the lossy member torques,
rolling powers and direction factors) and generated into :mod:`mltd_opt.generated.gear_train`.
The pinion stage loses 1 - eta_p of the power it carries in its flow direction; each planetary
set loses 1 - eta_0 of its sun's rolling power T_s (omega_s - omega_c) (eta_0 when the sun drives
in the carrier frame, 1/eta_0 when the ring drives); the balance shaft a drag torque. eta_0 from
the per-mesh efficiencies of Müller (Epicyclic Drive Trains, 1982): external 0.99, internal
0.995, so 0.985 for the single-pinion PR (one of each) and 0.975 for the double-pinion PL (two
external, one internal). In straight driving the sets turn as a block (no rolling power), so
eta_p = eta_t = 0.97 calibrates the straight efficiency to the paper's; a single external
stage's own mesh loss is ~1 %, the rest of the 3 % being bearings, seals and churning.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from mltd_opt import numeric as mnp
from mltd_opt.drivetrain.base import DrivetrainOperatingPoint
from mltd_opt.generated import gear_train as _g

__all__ = [
    "ROLLING_POWER_EPS_W",
    "DRAG_SPEED_EPS_RADPS",
    "LossyRatios",
    "mesh_operating_point",
    "mesh_wheel_point",
    "lossless_machine_torques",
    "machine_point",
]

ROLLING_POWER_EPS_W = 10.0
"""Width P_eps of the smooth direction factors e = eta^tanh(P/P_eps) [W]: a stage whose power is
within ~10 W of zero has e between eta and 1/eta, where its loss is below 0.3 W."""

DRAG_SPEED_EPS_RADPS = 1.0
"""Width of the smooth sign of omega_dm in the balance shaft's drag torque [rad/s]."""


@dataclass(frozen=True)
class LossyRatios:
    """Ratios (floats or CasADi symbols) with a gear train's mesh-model efficiencies.

    Parameters
    ----------
    k_r, k_l, r_m : float or casadi.SX or casadi.MX
        Basic ratios of PR and PL and the motor reduction [-].
    efficiency : float
        Pinion-stage efficiency eta_p [-].
    basic_efficiency_right, basic_efficiency_left : float
        eta_0 of PR and PL [-].
    balance_shaft_drag_nm : float
        Drag torque on the sun shaft [N m].
    """

    k_r: Any
    k_l: Any
    r_m: Any
    efficiency: float
    basic_efficiency_right: float
    basic_efficiency_left: float
    balance_shaft_drag_nm: float


def mesh_operating_point(gear, omega_wl, omega_wr, wheel_torque_total_nm, zeta):
    """Machine torques that deliver the wheel torques with the losses where they arise.

    The delivered wheel torques are T_w (1 -/+ zeta)/2. The direction factors (derived in
    ``derivations/drivetrains/mltd.py``) are e = eta^tanh(P/P_eps) (:data:`ROLLING_POWER_EPS_W`)
    with P the *lossless* power of the stage: T_m omega_m for the pinion stage (its efficiency
    eta_p is the gear train's ``efficiency``: in straight driving the planetary sets turn as a
    block, so their rolling power is zero and eta_p alone gives the straight eta_t) and the sun's
    rolling power T_s (omega_s - omega_c) for each set (``basic_efficiency_right``/``left``).
    With the factors set the relations are linear, so (T_m, T_dm) follow exactly. The balance
    shaft's drag ``balance_shaft_drag_nm`` opposes omega_dm (smooth sign) and is supplied by
    the DM.

    Parameters
    ----------
    gear : GearTrain
        Ratios, ``efficiency`` (eta_p), ``basic_efficiency_right``/``left`` (eta_0 of PR and PL)
        and ``balance_shaft_drag_nm``.
    omega_wl, omega_wr : float or array or casadi.SX or casadi.MX
        Wheel speeds [rad/s].
    wheel_torque_total_nm : float or array or casadi.SX or casadi.MX
        Delivered total wheel torque T_w = F_trac R_w [N m].
    zeta : float or array or casadi.SX or casadi.MX
        Torque vectoring ratio of the delivered wheel torques [-].

    Returns
    -------
    DrivetrainOperatingPoint
        With ``losses`` = ``pinion``, ``planetary_right``, ``planetary_left``,
        ``balance_shaft`` [W] (each >= 0; their sum is the shaft power in minus the wheel power).
    """
    t_wl = 0.5 * wheel_torque_total_nm * (1.0 - zeta)
    t_wr = 0.5 * wheel_torque_total_nm * (1.0 + zeta)
    return mesh_wheel_point(gear, omega_wl, omega_wr, t_wl, t_wr, zeta)


def lossless_machine_torques(gear, t_wl, t_wr):
    """(T_m, T_dm) of the lossless train for wheel torques (eqs 15-16 inverted) [N m].

    T_dm is linear in the wheel torques: each wheel's torque alone is the split zeta = +-1 of
    eq 20, so T_dm = T_dm(zeta = 1, T_wr/r_m) + T_dm(zeta = -1, T_wl/r_m); T_m is eq 18's
    compensated torque of T_m0 = (T_wl + T_wr)/r_m. Unlike the (T_w, zeta) form it holds at
    zero total torque too.

    Parameters
    ----------
    gear : GearTrain or Ratios or LossyRatios
        Provides ``k_r``, ``k_l``, ``r_m``.
    t_wl, t_wr : float or array or casadi.SX or casadi.MX
        Wheel torques of the lossless train [N m].

    Returns
    -------
    tuple
        (T_m, T_dm) [N m].
    """
    g = gear
    t_dm = _g.dm_torque_for_zeta(1.0, t_wr / g.r_m, g.r_m, g.k_r, g.k_l) + _g.dm_torque_for_zeta(
        -1.0, t_wl / g.r_m, g.r_m, g.k_r, g.k_l
    )
    return _g.compensated_motor_torque((t_wl + t_wr) / g.r_m, t_dm, g.r_m), t_dm


def mesh_wheel_point(gear, omega_wl, omega_wr, t_wl, t_wr, zeta):
    """:func:`mesh_operating_point` of the delivered wheel torques themselves.

    The one computation of the mesh model: :func:`mesh_operating_point` (the steady
    analyses, through the drivetrain's ``operating_point``) and the model in time
    (:mod:`mltd_opt.analysis.handling.actuators`, whose wheel torques may sum to zero) both
    call it.

    Parameters
    ----------
    gear : GearTrain or LossyRatios
        As :func:`mesh_operating_point`'s.
    omega_wl, omega_wr : float or array or casadi.SX or casadi.MX
        Wheel speeds [rad/s].
    t_wl, t_wr : float or array or casadi.SX or casadi.MX
        Delivered wheel torques [N m].
    zeta : float or array or casadi.SX or casadi.MX
        Their torque vectoring ratio (recorded only) [-].

    Returns
    -------
    DrivetrainOperatingPoint
        As :func:`mesh_operating_point`'s.
    """
    g = gear
    w_m = _g.motor_speed(omega_wl, omega_wr, g.r_m, g.k_r, g.k_l)
    w_dm = _g.dm_speed(omega_wl, omega_wr, g.k_r, g.k_l)
    t_m_lossless, _ = lossless_machine_torques(g, t_wl, t_wr)
    eps = ROLLING_POWER_EPS_W
    rolling = (t_wl, t_wr, omega_wl, omega_wr, g.k_r, g.k_l)
    e_p = _g.direction_factor(g.efficiency, t_m_lossless * w_m, eps)
    e_r = _g.direction_factor(g.basic_efficiency_right, _g.rolling_power_right(*rolling), eps)
    e_l = _g.direction_factor(g.basic_efficiency_left, _g.rolling_power_left(*rolling), eps)
    t_d = g.balance_shaft_drag_nm * mnp.tanh(w_dm / DRAG_SPEED_EPS_RADPS)
    args = (t_d, g.r_m, g.k_r, g.k_l, e_p, e_r, e_l)
    t_m, t_dm = _g.lossy_motor_torque(t_wl, t_wr, *args), _g.lossy_dm_torque(t_wl, t_wr, *args)
    t_sr, t_sl = _g.sun_torque_right(t_m, t_dm, *args), _g.sun_torque_left(t_m, t_dm, *args)
    losses = {
        "pinion": (1.0 - e_p) * t_m * w_m,
        "planetary_right": (1.0 - e_r) * t_sr * (w_dm - omega_wr),
        "planetary_left": (1.0 - e_l) * t_sl * (w_dm - omega_wl),
        "balance_shaft": t_d * w_dm,
    }
    return machine_point(omega_wl, omega_wr, t_wl, t_wr, zeta, (t_m, t_dm), (w_m, w_dm), losses)


def machine_point(omega_wl, omega_wr, t_wl, t_wr, zeta, torques, speeds, losses):
    """The protocol's operating point of the MLTD's two machines (M, DM).

    Parameters
    ----------
    omega_wl, omega_wr : float or array or casadi.SX or casadi.MX
        Wheel speeds [rad/s].
    t_wl, t_wr : float or array or casadi.SX or casadi.MX
        Delivered wheel torques [N m].
    zeta : float or array or casadi.SX or casadi.MX
        Torque vectoring ratio [-].
    torques, speeds : tuple
        (M, DM) shaft torques [N m] and speeds [rad/s].
    losses : dict
        Gear-train loss name -> power [W].

    Returns
    -------
    DrivetrainOperatingPoint
    """
    m_dm = ("m", "dm")
    return DrivetrainOperatingPoint(
        omega_wl,
        omega_wr,
        t_wl,
        t_wr,
        zeta,
        dict(zip(m_dm, torques, strict=True)),
        dict(zip(m_dm, speeds, strict=True)),
        losses,
    )
