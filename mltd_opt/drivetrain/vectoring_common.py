"""What the vectoring kinds brake_tv, clutch_tvd and twin_motor share: limit rows, loss points.

* :class:`LimitRow`: a named actuator or machine limit ``lower <= expression <= upper`` (scaled
  by ``scale`` in an NLP) of one operating point (:mod:`mltd_opt.drivetrain.base`'s).
* :class:`LimitPoint`: the quantities a kind's ``limit_rows(point)`` reads (wheel speeds, the
  total wheel torque, zeta, and optionally v, a_x, a_y), floats, arrays or CasADi.
* :class:`LossyOperatingPoint`: a :class:`~mltd_opt.drivetrain.base.DrivetrainOperatingPoint`
  that also carries the kind's own dissipations (brake power, clutch slip loss) by name, so the
  energy balance closes: machines' shaft power = wheel power + transmission loss + ``losses``.
* :func:`machine_torque_row`: a machine's torque within its envelope, |T| <= T_max(omega).
* :class:`ReductionSection` and :class:`SectionDrivetrain`: the fields (r_m, eta_t) and the
  protocol steps (``_from_config``, ``r_m``, ``eta_t``, and by default one machine M
  ``{"m": M}`` and ``zeta_bounds`` (-1, 1)) the kinds built from a section share (the open
  differential's too).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, ClassVar

from mltd_opt import schema
from mltd_opt.drivetrain.base import (
    Drivetrain,
    DrivetrainOperatingPoint,
    LimitRow,
    traction_motor,
)
from mltd_opt.machines import ElectricMachine

__all__ = [
    "LimitRow",
    "LimitPoint",
    "LossyOperatingPoint",
    "machine_torque_row",
    "ReductionSection",
    "SectionDrivetrain",
    "point_operating_point",
]


@dataclass(frozen=True)
class LimitPoint:
    """The quantities of one point that limit rows read (floats, arrays or CasADi).

    Parameters
    ----------
    omega_wl, omega_wr : float or array or casadi.SX or casadi.MX
        Front wheel speeds [rad/s].
    wheel_torque_total_nm : float or array or casadi.SX or casadi.MX
        Total delivered wheel torque F_trac R_w [N m].
    zeta : float or array or casadi.SX or casadi.MX
        Torque vectoring ratio [-].
    speed_mps, ax_mps2, ay_mps2 : float or array or casadi.SX or casadi.MX, optional
        v [m/s], a_x and a_y [m/s^2] (not read by the kinds here).
    """

    omega_wl: Any
    omega_wr: Any
    wheel_torque_total_nm: Any
    zeta: Any
    speed_mps: Any = None
    ax_mps2: Any = None
    ay_mps2: Any = None


@dataclass(frozen=True)
class LossyOperatingPoint(DrivetrainOperatingPoint):
    """An operating point with the kind's own dissipations (beyond machines and eta_t).

    Parameters
    ----------
    losses : dict
        Loss name -> power [W] (``brake``, ``clutch_slip``), each >= 0.
    """

    losses: dict = field(default_factory=dict)


def point_operating_point(dt, point) -> DrivetrainOperatingPoint:
    """The drivetrain's operating point at a limit point (its wheel speeds, torque and zeta).

    Parameters
    ----------
    dt : Drivetrain
        The drivetrain.
    point : LimitPoint
        Anything with ``omega_wl``, ``omega_wr``, ``wheel_torque_total_nm`` and ``zeta``.

    Returns
    -------
    DrivetrainOperatingPoint
        ``dt.operating_point(...)`` of the point.
    """
    return dt.operating_point(
        point.omega_wl, point.omega_wr, point.wheel_torque_total_nm, point.zeta
    )


def machine_torque_row(name: str, machine, torque_nm, omega_radps) -> LimitRow:
    """The row ``-1 <= T / T_max(omega) <= 1`` of one machine (its torque envelope).

    Parameters
    ----------
    name : str
        Row name (``m_torque``, ``m_left_torque``, ...).
    machine : ElectricMachine
        The machine.
    torque_nm, omega_radps : float or array or casadi.SX or casadi.MX
        Its shaft torque [N m] and speed [rad/s].

    Returns
    -------
    LimitRow
        Dimensionless row, scale 1; above the top speed T_max = 0 and the row fails.
    """
    t_max = machine.max_torque_nm(omega_radps)
    return LimitRow(name, torque_nm / (t_max + 1e-9), -1.0, 1.0, 1.0)


@dataclass(frozen=True)
class ReductionSection:
    """The fields every kind here has: its reduction r_m and transmission efficiency eta_t.

    A kind's section subclasses it and adds its own fields and ``kind``; defaults are the
    paper's r_m = 7.94 and eta_t = 0.97 (a ``[gear_train]`` motor ratio and efficiency given
    for the MLTD are these kinds' too).
    """

    motor_ratio: float = schema.number(
        "-", 1.0, 30.0, "reduction of M (of each motor) to its output, r_m", default=7.94
    )
    efficiency: float = schema.number("-", 0.5, 1.0, "transmission efficiency eta_t", default=0.97)

    LEGACY_TABLES: ClassVar[dict] = {}

    @classmethod
    def build(cls, table: dict, where: str, error: type):
        """Validate the fields and build the section.

        Parameters
        ----------
        table : dict
            The section's fields (each optional).
        where : str
            Dotted path of the table for messages.
        error : type
            Exception class raised.

        Returns
        -------
        ReductionSection
            The validated section (of the subclass).
        """
        return schema.build(cls, table, where, error=error)


@dataclass(frozen=True)
class SectionDrivetrain(Drivetrain):
    """A drivetrain built from its ``[drivetrain]`` section and ``[traction_motor]``.

    Parameters
    ----------
    params : ReductionSection
        The kind's section.
    traction : TractionMotor, optional
        ``[traction_motor]`` section (M), for ``electric_machines``.
    """

    params: Any
    traction: Any = None

    machines: ClassVar[tuple] = ("m",)
    zeta_bounds: ClassVar[tuple] = (-1.0, 1.0)

    @classmethod
    def _from_config(cls, cfg):
        return cls(cfg.drivetrain, cfg.traction_motor)

    @cached_property
    def electric_machines(self) -> dict[str, ElectricMachine]:
        """The machine models, ``{"m": M}`` (a kind with other machines overrides it)."""
        return {"m": traction_motor(self.traction)}

    r_m = property(lambda self: self.params.motor_ratio, doc="Reduction r_m [-].")
    eta_t = property(lambda self: self.params.efficiency, doc="Transmission efficiency [-].")
