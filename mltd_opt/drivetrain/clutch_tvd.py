"""Clutch torque vectoring (GKN Twinster type): one motor, overdriven drums, two wet clutches.

Relations generated from ``derivations/drivetrains/clutch_tvd.py``. M drives a drum shaft
through r_m; the drums turn at omega_d = (1 + s) omega_mean, s the overdrive ratio (M at
omega_m = r_m omega_d); each front wheel is driven by its own wet clutch. A slipping clutch
passes its torque only from its faster side to its slower side, so T_ci (omega_d - omega_wi)
>= 0: it can drive a wheel only while that wheel turns slower than the drums. In a turn with
omega_outer/omega_mean > 1 + s the outer clutch cannot drive and all drive torque goes through
the inner clutch (zeta at the inner bound, -1 in a left turn). Wheel torques are the clutch
torques (T_wr = (1 + zeta) T_w/2, T_wl = (1 - zeta) T_w/2), M's torque is the neutral one,
and the slip loss T_cl (omega_d - omega_wl) + T_cr (omega_d - omega_wr) is dissipated in the
clutches; in straight driving it is s times the wheel power.

Static ``zeta_bounds`` (-1, 1); the point-dependent limits are :meth:`ClutchTVD.limit_rows`
(``m_torque``, ``clutch_capacity_left/right``, ``clutch_slip_left/right``).

Config (``[drivetrain]`` with ``kind = "clutch_tvd"``): ``motor_ratio``, ``efficiency`` (default
the paper's 7.94 and 0.97), ``drum_overdrive`` s (default 0.018: a Twinster-type unit
overdrives its drums by under 2 %, issue 13) and ``clutch_torque_capacity_nm`` per clutch
(default 2250 N m: enough to send 100 % of the axle torque to one wheel, as a Twinster can,
i.e. M's 280 N m x 7.94 x 0.97 = 2157 N m, rounded up).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from mltd_opt import schema
from mltd_opt.drivetrain import vectoring_common as vc
from mltd_opt.generated import clutch_tvd as _g
from mltd_opt.machines import ElectricMachine

__all__ = ["KIND", "ClutchTVDSection", "ClutchTVD"]

KIND = "clutch_tvd"


@dataclass(frozen=True)
class ClutchTVDSection(vc.ReductionSection):
    """Clutch vectoring's fields: ``[drivetrain]`` with ``kind = "clutch_tvd"``."""

    drum_overdrive: float = schema.number(
        "-", 0.0, 0.2, "overdrive s of the clutch drums over the mean wheel speed", default=0.018
    )
    clutch_torque_capacity_nm: float = schema.number(
        "N m", 1.0, 20000.0, "torque capacity of each clutch", default=2250.0
    )
    kind: str = KIND


@dataclass(frozen=True)
class ClutchTVD(vc.SectionDrivetrain):
    """One motor, overdriven drums and two wet clutches (:class:`mltd_opt.drivetrain.Drivetrain`).

    Built as every :class:`~mltd_opt.drivetrain.vectoring_common.SectionDrivetrain` (``params``,
    ``traction``); its section adds the drum overdrive and the clutch capacity.
    """

    kind: ClassVar[str] = KIND
    SECTION: ClassVar[type] = ClutchTVDSection

    s = property(lambda self: self.params.drum_overdrive, doc="Drum overdrive ratio s [-].")

    def clutch_state(self, omega_wl, omega_wr, wheel_torque_total_nm, zeta) -> dict:
        """Clutch torques [N m] and slip speeds (drum minus wheel) [rad/s] of a split.

        Parameters
        ----------
        omega_wl, omega_wr : float or array or casadi.SX or casadi.MX
            Wheel speeds [rad/s].
        wheel_torque_total_nm : float or array or casadi.SX or casadi.MX
            Total wheel torque T_w [N m].
        zeta : float or array or casadi.SX or casadi.MX
            Torque vectoring ratio [-].

        Returns
        -------
        dict
            ``t_cl``, ``t_cr`` [N m], ``slip_l``, ``slip_r``, ``omega_drum`` [rad/s].
        """
        w_d = _g.drum_speed(omega_wl, omega_wr, self.s)
        return {
            "t_cl": _g.clutch_torque_left(wheel_torque_total_nm, zeta),
            "t_cr": _g.clutch_torque_right(wheel_torque_total_nm, zeta),
            "slip_l": w_d - omega_wl,
            "slip_r": w_d - omega_wr,
            "omega_drum": w_d,
        }

    def _operating_point(self, omega_wl, omega_wr, t_m0, zeta) -> vc.LossyOperatingPoint:
        t_w = t_m0 * self.r_m * self.eta_t
        c = self.clutch_state(omega_wl, omega_wr, t_w, zeta)
        return vc.LossyOperatingPoint(
            omega_wl=omega_wl,
            omega_wr=omega_wr,
            t_wl=c["t_cl"],
            t_wr=c["t_cr"],
            zeta=zeta,
            torque={"m": t_m0},
            speed={"m": _g.motor_speed(omega_wl, omega_wr, self.r_m, self.s)},
            losses={"clutch_slip": _g.slip_loss(c["t_cl"], c["t_cr"], omega_wl, omega_wr, self.s)},
        )

    def limit_rows(self, point) -> list[vc.LimitRow]:
        """M's envelope, each clutch's capacity and the direction of its torque.

        Parameters
        ----------
        point : LimitPoint
            Wheel speeds, total wheel torque and zeta (floats, arrays or CasADi).

        Returns
        -------
        list of LimitRow
            ``m_torque``; ``clutch_capacity_left/right`` (T_c in [-cap, cap] N m);
            ``clutch_slip_left/right`` (T_c x slip >= 0 [W]: torque only from the faster
            side to the slower one).
        """
        op = vc.point_operating_point(self, point)
        c = self.clutch_state(
            point.omega_wl, point.omega_wr, point.wheel_torque_total_nm, point.zeta
        )
        cap = self.params.clutch_torque_capacity_nm
        p_scale = cap * 10.0  # [W]: capacity x a slip of 10 rad/s
        m = self.electric_machines["m"]
        return [
            vc.machine_torque_row("m_torque", m, op.torque["m"], op.speed["m"]),
            vc.LimitRow("clutch_capacity_left", c["t_cl"], -cap, cap, cap),
            vc.LimitRow("clutch_capacity_right", c["t_cr"], -cap, cap, cap),
            vc.LimitRow("clutch_slip_left", c["t_cl"] * c["slip_l"], 0.0, float("inf"), p_scale),
            vc.LimitRow("clutch_slip_right", c["t_cr"] * c["slip_r"], 0.0, float("inf"), p_scale),
        ]

    def straight_drive_motor(self) -> ElectricMachine:
        """M with its speed axis divided by 1 + s: the straight tractive limit through r_m.

        Returns
        -------
        ElectricMachine
            ``M.scaled(1, 1/(1 + s))``: M runs (1 + s) faster than r_m times the wheels.
        """
        return self.electric_machines["m"].scaled(1.0, 1.0 / (1.0 + self.s))

    @property
    def design_vector(self) -> dict[str, Any]:
        """The design variables: r_m, s [-] and the clutch capacity [N m]."""
        return {
            "r_m": self.r_m,
            "drum_overdrive": self.s,
            "clutch_torque_capacity_nm": self.params.clutch_torque_capacity_nm,
        }

    @property
    def actuator_rating(self) -> tuple[float, float]:
        """Rated torque [N m] and power [W] of the vectoring actuator, one clutch.

        The torque is one clutch's capacity; a friction clutch has no power rating in this
        model (its thermal capacity is not modelled): NaN.
        """
        return float(self.params.clutch_torque_capacity_nm), float("nan")
