"""Twin motors: one motor per front wheel, each a scaled copy of M with its own reduction.

Relations generated from ``derivations/drivetrains/twin_motor.py``: omega_mi = r_m omega_wi,
T_wi = eta_t r_m T_mi, so any split is commanded directly (``zeta_bounds = (-1, 1)``) and the
point-dependent limits are the two motors' envelopes (:meth:`TwinMotor.limit_rows`:
``m_left_torque``, ``m_right_torque``). With both at full torque no split is left.

Each motor is M scaled ADVISOR-style (:meth:`mltd_opt.machines.ElectricMachine.scaled`) by
``motor_torque_scale`` kT and ``motor_speed_scale`` kw: torque axis x kT, speed axis x kw, the
loss model's losses (copper, iron, mechanical) and the power x kT kw. The default kT = 0.5,
kw = 1 gives two 140 N m / 40 kW motors, half M's rating each (the issue's reference: the
Honda SH-AWD rear axle's two 27 kW motors); together they have M's envelope through the same
r_m, and at the same speed their motors' no-load losses add up to M's. Each carries its own
inverter (M's constant efficiency, or its inverter loss model scaled with it), so each has its
own inverter loss at its own operating point; the DC bus sums both. The inverter's fixed
(load- and speed-independent) loss of the measured Leaf inverter model (27.8 W,
:mod:`mltd_opt.machines.leaf_tables`: gate drives, control, DC link) does not shrink with the
rating, so by default each of the two inverters pays M's full fixed loss
(``inverter_fixed_loss_scale = 1``); 0.5 is the ADVISOR-scaled value (the two add up to
M's). With the constant-efficiency inverter (``traction_motor.model = "leaf_motorcad"``) there
is no fixed term and the field has no effect.

Config (``[drivetrain]`` with ``kind = "twin_motor"``): ``motor_ratio``, ``efficiency``
(default the paper's 7.94 and 0.97), ``motor_torque_scale`` (0.5), ``motor_speed_scale`` (1),
``inverter_fixed_loss_scale`` (1).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from typing import Any, ClassVar

from mltd_opt import schema
from mltd_opt.drivetrain import vectoring_common as vc
from mltd_opt.drivetrain.base import DrivetrainOperatingPoint, traction_motor
from mltd_opt.generated import twin_motor as _g
from mltd_opt.machines import ElectricMachine

__all__ = ["KIND", "TwinMotorSection", "TwinMotor"]

KIND = "twin_motor"


@dataclass(frozen=True)
class TwinMotorSection(vc.ReductionSection):
    """Twin motors' fields: ``[drivetrain]`` with ``kind = "twin_motor"``."""

    motor_torque_scale: float = schema.number(
        "-", 0.05, 2.0, "torque scale kT of each motor relative to M", default=0.5
    )
    motor_speed_scale: float = schema.number(
        "-", 0.1, 3.0, "speed scale kw of each motor relative to M", default=1.0
    )
    inverter_fixed_loss_scale: float = schema.number(
        "-",
        0.0,
        2.0,
        "each motor's inverter fixed loss relative to M's inverter's (0.5: ADVISOR-scaled)",
        default=1.0,
    )
    kind: str = KIND


_FIXED = (0, 0)  # the exponents of a loss model's fixed (load- and speed-independent) term


@dataclass(frozen=True)
class TwinMotor(vc.SectionDrivetrain):
    """One motor per front wheel (:class:`mltd_opt.drivetrain.Drivetrain`).

    Built as every :class:`~mltd_opt.drivetrain.vectoring_common.SectionDrivetrain` (``params``,
    ``traction``); its section adds the motors' scales relative to M, each motor a scaled copy of M.
    """

    kind: ClassVar[str] = KIND
    machines: ClassVar[tuple] = ("m_left", "m_right")
    SECTION: ClassVar[type] = TwinMotorSection

    @cached_property
    def electric_machines(self) -> dict[str, ElectricMachine]:
        """The machine models ``{"m_left": ML, "m_right": MR}``, M scaled by (kT, kw).

        Each inverter's fixed loss is ``inverter_fixed_loss_scale`` times M's inverter's (not
        scaled by kT kw, see the module docstring).
        """
        p = self.params
        one = traction_motor(self.traction).scaled(p.motor_torque_scale, p.motor_speed_scale)
        inv = one.inverter_loss_model
        if inv is not None and _FIXED in inv.exponents:
            k = p.inverter_fixed_loss_scale / (p.motor_torque_scale * p.motor_speed_scale)
            coeffs = [
                c * k if e == _FIXED else c
                for c, e in zip(inv.coefficients_w, inv.exponents, strict=True)
            ]
            one = dataclasses.replace(
                one, inverter_loss_model=dataclasses.replace(inv, coefficients_w=coeffs)
            )
        return {"m_left": one, "m_right": one}

    def _operating_point(self, omega_wl, omega_wr, t_m0, zeta) -> DrivetrainOperatingPoint:
        t_w = t_m0 * self.r_m * self.eta_t
        t_ml = _g.motor_torque_left(t_w, zeta, self.r_m, self.eta_t)
        t_mr = _g.motor_torque_right(t_w, zeta, self.r_m, self.eta_t)
        return DrivetrainOperatingPoint(
            omega_wl=omega_wl,
            omega_wr=omega_wr,
            t_wl=self.eta_t * self.r_m * t_ml,
            t_wr=self.eta_t * self.r_m * t_mr,
            zeta=zeta,
            torque={"m_left": t_ml, "m_right": t_mr},
            speed={
                "m_left": _g.motor_speed_left(omega_wl, self.r_m),
                "m_right": _g.motor_speed_right(omega_wr, self.r_m),
            },
        )

    def limit_rows(self, point) -> list[vc.LimitRow]:
        """Both motors' torque envelopes at one point.

        Parameters
        ----------
        point : LimitPoint
            Wheel speeds, total wheel torque and zeta (floats, arrays or CasADi).

        Returns
        -------
        list of LimitRow
            ``m_left_torque`` and ``m_right_torque`` (T/T_max in [-1, 1]).
        """
        op = vc.point_operating_point(self, point)
        return [
            vc.machine_torque_row(
                f"{n}_torque", self.electric_machines[n], op.torque[n], op.speed[n]
            )
            for n in self.machines
        ]

    def straight_drive_motor(self) -> ElectricMachine:
        """Both motors as one machine at the mean wheel speed (straight driving).

        Returns
        -------
        ElectricMachine
            One motor with its torque scale doubled: twice its torque at every speed.
        """
        return self.electric_machines["m_left"].scaled(2.0, 1.0)

    @property
    def design_vector(self) -> dict[str, Any]:
        """The design variables: r_m and the motors' torque and speed scales [-]."""
        p = self.params
        return {
            "r_m": self.r_m,
            "motor_torque_scale": p.motor_torque_scale,
            "motor_speed_scale": p.motor_speed_scale,
        }

    @property
    def actuator_rating(self) -> tuple[float, float]:
        """Combined rated torque [N m] and power [W] of the two motors (the vectoring actuator)."""
        m = self.electric_machines["m_left"]
        return 2.0 * float(m.peak_torque_nm), 2.0 * float(m.rated_power_w)
