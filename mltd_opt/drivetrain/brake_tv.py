"""Brake-based torque vectoring: an open differential plus braking of the inner front wheel.

Relations generated from ``derivations/drivetrains/brake_tv.py``. M drives the differential
case through r_m; to shift torque to the outer wheel the inner wheel's friction brake applies
T_b and M makes up the drive torque: T_wl = eta_t r_m T_m/2 - T_bl, T_wr = eta_t r_m T_m/2 -
T_br, T_m = (T_w + T_bl + T_br)/(eta_t r_m), and T_bl - T_br = zeta T_w (only the wheel on the
side the torque leaves is braked). The brake power T_bl omega_wl + T_br omega_wr is dissipated.

Reachable split: braking shifts torque only away from the braked wheel, up to the brake's
limit and M's: |zeta| <= min(T_b,max/|T_w|, (eta_t r_m T_m,max(omega_m) - T_w)/T_w); the
static ``zeta_bounds`` are (-1, 1) (at |zeta| = 1 the inner wheel carries no net torque) and
the point-dependent part is :meth:`BrakeTV.limit_rows` (``m_torque``,
``brake_torque_left/right``).

Config (``[drivetrain]`` with ``kind = "brake_tv"``): ``motor_ratio`` and ``efficiency`` (the
open differential's, default the paper's 7.94 and 0.97) and ``brake_torque_max_nm``, the brake
torque the vectoring function may apply per front wheel. Default 1800 N m: the torque a front
brake of the paper's car applies in a 1 g stop with 70 % of the braking on the front axle,
1600 kg x 9.81 m/s^2 x 0.7 / 2 x 0.33 m = 1813 N m (the brake's thermal capacity in sustained
vectoring is not modelled).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import mltd_opt.numeric as mnp
from mltd_opt import schema
from mltd_opt.drivetrain import vectoring_common as vc
from mltd_opt.generated import brake_tv as _g

__all__ = ["KIND", "BrakeTVSection", "BrakeTV"]

KIND = "brake_tv"


@dataclass(frozen=True)
class BrakeTVSection(vc.ReductionSection):
    """Brake vectoring's fields: ``[drivetrain]`` with ``kind = "brake_tv"``."""

    brake_torque_max_nm: float = schema.number(
        "N m", 0.0, 20000.0, "brake torque the vectoring may apply per front wheel", default=1800.0
    )
    kind: str = KIND


@dataclass(frozen=True)
class BrakeTV(vc.SectionDrivetrain):
    """Open differential plus inner-wheel braking (:class:`mltd_opt.drivetrain.Drivetrain`).

    Built as every :class:`~mltd_opt.drivetrain.vectoring_common.SectionDrivetrain` (``params``,
    ``traction``); its section adds the brake torque limit to r_m and eta_t.
    """

    kind: ClassVar[str] = KIND
    SECTION: ClassVar[type] = BrakeTVSection

    @staticmethod
    def brake_torques(wheel_torque_total_nm, zeta):
        """Brake torques (T_bl, T_br) >= 0 of a split: T_bl - T_br = zeta T_w [N m].

        Parameters
        ----------
        wheel_torque_total_nm : float or array or casadi.SX or casadi.MX
            Total delivered wheel torque T_w [N m].
        zeta : float or array or casadi.SX or casadi.MX
            Torque vectoring ratio [-].

        Returns
        -------
        tuple
            (T_bl, T_br) [N m]; only one is non-zero.
        """
        q = zeta * wheel_torque_total_nm
        return mnp.fmax(q, 0.0 * q), mnp.fmax(-q, 0.0 * q)

    def _operating_point(self, omega_wl, omega_wr, t_m0, zeta) -> vc.LossyOperatingPoint:
        t_w = t_m0 * self.r_m * self.eta_t
        t_bl, t_br = self.brake_torques(t_w, zeta)
        t_m = _g.motor_torque(t_w, t_bl, t_br, self.r_m, self.eta_t)
        return vc.LossyOperatingPoint(
            omega_wl=omega_wl,
            omega_wr=omega_wr,
            t_wl=_g.wheel_torque_left(t_m, t_bl, self.r_m, self.eta_t),
            t_wr=_g.wheel_torque_right(t_m, t_br, self.r_m, self.eta_t),
            zeta=zeta,
            torque={"m": t_m},
            speed={"m": _g.motor_speed(omega_wl, omega_wr, self.r_m)},
            losses={"brake": _g.brake_power(t_bl, t_br, omega_wl, omega_wr)},
        )

    def limit_rows(self, point) -> list[vc.LimitRow]:
        """M's torque envelope and the brake torque limit at one point.

        Parameters
        ----------
        point : LimitPoint
            Wheel speeds, total wheel torque and zeta (floats, arrays or CasADi).

        Returns
        -------
        list of LimitRow
            ``m_torque`` (T_m/T_max in [-1, 1]), ``brake_torque_left`` and
            ``brake_torque_right`` (at most T_b,max N m; they are >= 0 by construction).
        """
        op = vc.point_operating_point(self, point)
        t_bl, t_br = self.brake_torques(point.wheel_torque_total_nm, point.zeta)
        cap = self.params.brake_torque_max_nm
        scale = max(cap, 1.0)
        return [
            vc.machine_torque_row(
                "m_torque", self.electric_machines["m"], op.torque["m"], op.speed["m"]
            ),
            # T_b >= 0 by construction (fmax): the lower bound -cap never binds, so an idle
            # brake (T_b = 0, no gradient) is not reported as a binding limit
            vc.LimitRow("brake_torque_left", t_bl, -cap, cap, scale),
            vc.LimitRow("brake_torque_right", t_br, -cap, cap, scale),
        ]

    @property
    def design_vector(self) -> dict[str, Any]:
        """The design variables: r_m [-] and the brake torque limit [N m]."""
        return {"r_m": self.r_m, "brake_torque_max_nm": self.params.brake_torque_max_nm}

    @property
    def actuator_rating(self) -> tuple[float, float]:
        """Rated torque [N m] and power [W] of the vectoring actuator, the brake.

        The torque is the brake torque limit; a friction brake has no power rating in this
        model (its thermal capacity is not modelled): NaN.
        """
        return float(self.params.brake_torque_max_nm), float("nan")
