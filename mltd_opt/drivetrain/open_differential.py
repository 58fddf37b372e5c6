"""The open differential: one motor M on the differential case, equal wheel torques.

Relations generated from ``derivations/drivetrains/open_differential.py``: the bevel set's
Willis equation gives omega_m = r_m (omega_wl + omega_wr)/2, virtual work gives
T_wl = T_wr = r_m T_m / 2. It cannot vector torque (``zeta_bounds = (0, 0)``) and carries no
second machine. Its config fields (in ``[drivetrain]``) are its own motor ratio and
transmission efficiency; they default to the MLTD's (the paper's r_m = 7.94, eta_t = 0.97),
and a ``motor_ratio`` / ``efficiency`` given for the MLTD (``[gear_train]``) is this kind's too.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

from mltd_opt import schema
from mltd_opt.drivetrain.base import Drivetrain, DrivetrainOperatingPoint
from mltd_opt.drivetrain.vectoring_common import ReductionSection, SectionDrivetrain
from mltd_opt.generated import open_differential as _g

__all__ = ["KIND", "OpenDifferentialSection", "OpenDifferential"]

KIND = "open_differential"


@dataclass(frozen=True)
class OpenDifferentialSection(ReductionSection):
    """The open differential's fields: ``[drivetrain]`` with ``kind = "open_differential"``."""

    motor_ratio: float = schema.number(
        "-", 1.0, 30.0, "reduction M to the differential case, r_m", default=7.94
    )
    kind: str = KIND


@dataclass(frozen=True)
class OpenDifferential(SectionDrivetrain):
    """The open differential as a drivetrain (:class:`mltd_opt.drivetrain.Drivetrain`).

    M's torque is the neutral one, T_m = T_w/(r_m eta_t), at omega_m = r_m (omega_wl +
    omega_wr)/2; each wheel gets eta_t r_m T_m / 2. Any commanded zeta is ignored: the point
    carries zeta = 0.

    Built as every :class:`~mltd_opt.drivetrain.vectoring_common.SectionDrivetrain` (``params``,
    ``traction``); its section has r_m and eta_t only.
    """

    kind: ClassVar[str] = KIND
    zeta_bounds: ClassVar[tuple] = (0.0, 0.0)
    SECTION: ClassVar[type] = OpenDifferentialSection

    def _operating_point(self, omega_wl, omega_wr, t_m0, zeta) -> DrivetrainOperatingPoint:
        t_w = self.eta_t * _g.wheel_torque_left(t_m0, self.r_m)
        return DrivetrainOperatingPoint(
            omega_wl=omega_wl,
            omega_wr=omega_wr,
            t_wl=t_w,
            t_wr=self.eta_t * _g.wheel_torque_right(t_m0, self.r_m),
            zeta=0.0 * zeta,
            torque={"m": t_m0},
            speed={"m": _g.motor_speed(omega_wl, omega_wr, self.r_m)},
        )

    #: Its limit rows (:meth:`Drivetrain.limit_rows`): M's envelope, ``m_torque``, ``m_power``,
    #: ``m_speed``, at T_m0 and omega_m.
    limit_rows = Drivetrain.machine_limit_rows

    @property
    def design_vector(self) -> dict[str, Any]:
        """The design variables: the motor ratio r_m [-]."""
        return {"r_m": self.r_m}

    @property
    def actuator_rating(self) -> tuple[float, float]:
        """Rated torque [N m] and power [W] of the vectoring actuator: none, (0, 0)."""
        return 0.0, 0.0
