"""Electric machine with inverter: torque envelope and losses in four quadrants.

One class, :class:`ElectricMachine`, serves both machines of the MLTD powertrain (the traction
motor M and the distributing motor DM; the named machines are in
:mod:`mltd_opt.machines.catalogue`). Its physics methods are pure functions of torque and speed
that run unchanged on floats, numpy arrays and CasADi SX/MX (through :mod:`mltd_opt.numeric`).

Sign convention (four quadrants)
--------------------------------
``T`` [N m] is the shaft torque the machine delivers, ``omega`` [rad/s] its shaft speed, so
``T*omega`` [W] is the mechanical output power: positive motoring, negative generating. The
electrical (DC-bus) input power is ``P_el = T*omega + loss`` with ``loss >= 0``; a generator
(``T*omega < 0``) returns ``-P_el`` to the bus. Losses, envelope and efficiency are symmetric
in the sign of the torque *and* of the speed.

Inverter
--------
By default the inverter is a constant efficiency ``eta_inv`` applied ADVISOR-style: in motoring
``P_el = (T*omega + loss_motor)/eta_inv``, and the total loss is made symmetric about zero torque
(ADVISOR's assumption for generating)::

    loss = loss_motor/eta_inv + (1/eta_inv - 1) |T*omega|                [W]

(``|.|`` is :func:`mltd_opt.numeric.smooth_abs` with ``e = 1e-4`` in units of
``T_ref*omega_ref``). Motoring efficiency is then exactly ``eta_inv * eta_motor``. Both machines
include their inverter, so ``P_el`` is the DC-bus power the battery model needs (the paper's
``P_mg``, eqs. 50-51).

Alternatively the inverter has its own loss model (``inverter_loss_model``, a :class:`LossModel`
in the same normalised shaft torque and speed, e.g. a fixed term plus conduction ~ ``t^2`` and
switching ~ ``|t|``; then ``inverter_efficiency`` must stay 1)::

    loss = loss_motor(T, omega) + loss_inverter(T, omega)                 [W]

Generating uses the same loss at the same ``(|T|, |omega|)``. A load-independent (``t^0``) term
applies at every operating point, zero torque included: the inverter of an enabled machine idles
with its fixed loss (the model has no switched-off state; an NLP cannot switch it smoothly).
With the constant efficiency there is no fixed term: at zero torque the inverter costs
``(1/eta_inv - 1) loss_motor``.

ADVISOR-style scaling
---------------------
A machine scaled by torque factor ``kT`` and speed factor ``kw`` (``torque_scale``,
``speed_scale``) has ``T_max'(omega) = kT T_max(omega/kw)``, ``omega_max' = kw omega_max``,
rated power ``kT kw P`` and ``loss'(T, omega) = kT kw loss(T/kT, omega/kw)``. Hence
``eta'(T, omega) = eta(T/kT, omega/kw)``: the efficiency map is stretched along its axes with
unchanged values, which is what ADVISOR's ``mc_trq_scale``/``mc_spd_scale`` do. The scale factors
may be CasADi symbols (the co-design NLP optimises the DM's scale); they are then carried
symbolically through every method.

Efficiency at ``T*omega = 0`` is returned as 0 (no useful output). In generating with losses
larger than the mechanical input (very small torques, or high torque near standstill where the
copper loss exceeds ``|T*omega|``) the efficiency ``P_el/(T*omega)`` is negative: the machine
draws power from the bus although it is braking. It is returned as is, not clipped.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

import mltd_opt.numeric as mnp
from mltd_opt.machines._checks import check_scalar
from mltd_opt.machines.loss_model import LossModel, _efficiency_from_losses
from mltd_opt.units import RPM_TO_RADPS

__all__ = ["ElectricMachine", "MachineEnvelope"]

_POWER_SMOOTHING = 1e-4  # e of the smoothed |t s| in the inverter term (normalised units)


@dataclass(frozen=True, kw_only=True)
class ElectricMachine:
    """A permanent-magnet machine with inverter: torque envelope and losses, four quadrants.

    Fields are keyword-only (build one with keywords, or take a named machine from
    :mod:`mltd_opt.machines.catalogue`).
    The ``base_*`` fields describe the unscaled machine; the properties (``peak_torque_nm``,
    ``rated_power_w``, ``max_speed_radps``) and every method apply the ADVISOR scale factors
    ``torque_scale`` and ``speed_scale``, which may be CasADi symbols.

    Parameters
    ----------
    name : str
        Label used in plots and reports.
    base_peak_torque_nm : float, SX or MX
        Peak torque of the unscaled machine [N m] (constant-torque region).
    base_rated_power_w : float, SX or MX
        Rated (peak) power of the unscaled machine [W] (constant-power region).
    base_max_speed_radps : float, SX or MX
        Top speed of the unscaled machine [rad/s]. The three may be CasADi symbols (the
        DOE's envelope over M's ratings, :mod:`mltd_opt.doe.pointwise`); numbers are checked
        > 0.
    torque_scale, speed_scale : float, SX or MX
        ADVISOR scale factors ``kT``, ``kw`` > 0 [-].
    loss_model : LossModel
        Motor loss of the unscaled machine (without inverter) [W].
    inverter_efficiency : float
        Constant inverter efficiency ``eta_inv`` in (0, 1] [-]; 1 = no constant-efficiency
        inverter (motor only unless ``inverter_loss_model`` is given).
    inverter_loss_model : LossModel or None
        Inverter loss of the unscaled machine as a function of the shaft torque and speed [W]
        (scaled like the motor loss); None (default) = the constant ``inverter_efficiency``.
        Requires ``inverter_efficiency = 1``.
    description : str
        Provenance and modelling notes.
    """

    name: str
    # envelope of the unscaled machine, then the scale factors
    base_peak_torque_nm: float
    base_rated_power_w: float
    base_max_speed_radps: float
    torque_scale: Any = 1.0
    speed_scale: Any = 1.0
    # losses
    loss_model: LossModel
    inverter_efficiency: float = 1.0
    inverter_loss_model: LossModel | None = None
    description: str = ""

    def __post_init__(self):
        if not isinstance(self.name, str):
            raise ValueError(f"name must be a str; got {type(self.name).__name__}")
        if not isinstance(self.loss_model, LossModel):
            raise ValueError("loss_model must be a LossModel")
        for attr in ("base_peak_torque_nm", "base_rated_power_w", "base_max_speed_radps"):
            value = check_scalar(getattr(self, attr), attr, allow_symbolic=True)
            object.__setattr__(self, attr, value)
        object.__setattr__(
            self,
            "inverter_efficiency",
            check_scalar(self.inverter_efficiency, "inverter_efficiency", hi=1.0),
        )
        if self.inverter_loss_model is not None:
            if not isinstance(self.inverter_loss_model, LossModel):
                raise ValueError("inverter_loss_model must be a LossModel or None")
            if self.inverter_efficiency != 1.0:
                raise ValueError(
                    "inverter_efficiency must be 1 when inverter_loss_model is given (the "
                    f"inverter is modelled once); got {self.inverter_efficiency:g}"
                )
        for attr in ("torque_scale", "speed_scale"):
            value = check_scalar(getattr(self, attr), attr, allow_symbolic=True)
            object.__setattr__(self, attr, value)

    # ---- ratings of the scaled machine ---------------------------------------------------

    @property
    def peak_torque_nm(self):
        """Peak torque of the scaled machine, ``kT * T_peak`` [N m]."""
        return self.torque_scale * self.base_peak_torque_nm

    @property
    def rated_power_w(self):
        """Rated power of the scaled machine, ``kT * kw * P`` [W]."""
        return self.torque_scale * self.speed_scale * self.base_rated_power_w

    @property
    def max_speed_radps(self):
        """Top speed of the scaled machine, ``kw * omega_max`` [rad/s]."""
        return self.speed_scale * self.base_max_speed_radps

    @property
    def max_speed_rpm(self):
        """Top speed of the scaled machine [rpm] (for reports and plots)."""
        return self.max_speed_radps / RPM_TO_RADPS

    @property
    def base_speed_radps(self):
        """Corner speed between constant torque and constant power, ``P/T_peak`` [rad/s]."""
        return self.rated_power_w / self.peak_torque_nm

    # ---- envelope ------------------------------------------------------------------------

    def max_torque_nm(self, omega_radps):
        """Torque envelope ``min(T_peak, P/|omega|)``, zero above the top speed [N m].

        Parameters
        ----------
        omega_radps : float, ndarray, SX or MX
            Shaft speed [rad/s], either sign.

        Returns
        -------
        float, ndarray, SX or MX
            Maximum torque magnitude [N m]; motoring ``+T_max``, generating ``-T_max``.
            Non-smooth at the corner and the top speed; use :meth:`max_torque_smooth_nm` or
            :meth:`envelope_constraints` in an NLP.
        """
        speed = mnp.fabs(omega_radps)
        t_max = self.rated_power_w / mnp.fmax(speed, self.base_speed_radps)
        return mnp.if_else(speed <= self.max_speed_radps, t_max, 0.0 * t_max)

    def max_torque_smooth_nm(self, omega_radps, sharpness: int = 16):
        """Smooth torque envelope ``T_peak (1 + (omega/omega_b)^p)^(-1/p)`` [N m].

        A p-norm smooth minimum of ``T_peak`` and ``P/|omega|``: C-infinity in ``omega``,
        never above :meth:`max_torque_nm` below the top speed (``2^(-1/p)`` of it at the corner:
        -4.2 % for p = 16) and approaching it away from the corner. It does not drop to zero at
        the top speed: constrain the speed separately.

        Parameters
        ----------
        omega_radps : float, ndarray, SX or MX
            Shaft speed [rad/s].
        sharpness : int
            Even exponent ``p >= 2`` [-].

        Returns
        -------
        float, ndarray, SX or MX
            Smooth maximum torque magnitude [N m].
        """
        if (
            isinstance(sharpness, bool)
            or not isinstance(sharpness, (int, np.integer))
            or (sharpness < 2 or sharpness % 2)
        ):
            raise ValueError(f"sharpness must be an even integer >= 2; got {sharpness!r}")
        ratio = omega_radps / self.base_speed_radps
        return self.peak_torque_nm * (1.0 + ratio**sharpness) ** (-1.0 / sharpness)

    def envelope_margin(self, torque_nm, omega_radps):
        """Fractional headroom to the envelope, ``>= 0`` inside [-].

        ``min(1 - |T|/T_peak, 1 - |T omega|/P, 1 - |omega|/omega_max)``, which inside the
        envelope equals ``min(1 - |T|/T_max(omega), 1 - |omega|/omega_max)``: the smaller of
        the unused fractions of the available torque and of the top speed. Non-smooth (a
        minimum of three); :meth:`envelope_constraints` is the smooth form.

        Parameters
        ----------
        torque_nm, omega_radps : float, ndarray, SX or MX
            Operating point to test: shaft torque [N m] and speed [rad/s].

        Returns
        -------
        float, ndarray, SX or MX
            Margin [-]; negative outside the envelope.
        """
        m_torque = 1.0 - mnp.fabs(torque_nm) / self.peak_torque_nm
        m_power = 1.0 - mnp.fabs(torque_nm * omega_radps) / self.rated_power_w
        m_speed = 1.0 - mnp.fabs(omega_radps) / self.max_speed_radps
        return mnp.fmin(mnp.fmin(m_torque, m_power), m_speed)

    def envelope_constraints(self, torque_nm, omega_radps):
        """Smooth envelope constraints for an NLP, each ``>= 0`` inside [-].

        Parameters
        ----------
        torque_nm, omega_radps : float, ndarray, SX or MX
            Operating point (e.g. NLP variables): shaft torque [N m] and speed [rad/s].

        Returns
        -------
        tuple
            ``(1 - (T/T_peak)^2, 1 - (T omega/P)^2, 1 - (omega/omega_max)^2)``: torque, power
            and speed limits, polynomial in ``(T, omega)``; all are ``>= 0`` exactly when
            :meth:`envelope_margin` is.
        """
        return (
            1.0 - (torque_nm / self.peak_torque_nm) ** 2,
            1.0 - (torque_nm * omega_radps / self.rated_power_w) ** 2,
            1.0 - (omega_radps / self.max_speed_radps) ** 2,
        )

    def in_envelope(self, torque_nm, omega_radps, margin: float = 0.0):
        """Whether operating points lie inside the envelope with a fractional margin.

        Parameters
        ----------
        torque_nm, omega_radps : float or ndarray
            Shaft torque [N m] and speed [rad/s].
        margin : float
            Required headroom, < 1 [-] (see :meth:`envelope_margin`); a small negative value
            admits points just outside the envelope (e.g. rounding in tabulated data).

        Returns
        -------
        bool or ndarray of bool
            ``envelope_margin(T, omega) >= margin`` (for CasADi inputs a 0/1 expression).
        """
        margin = check_scalar(margin, "margin", lo=-math.inf, hi=1.0, hi_open=True)
        return self.envelope_margin(torque_nm, omega_radps) >= margin

    # ---- losses and power ----------------------------------------------------------------

    def motor_loss_w(self, torque_nm, omega_radps):
        """Motor loss without the inverter, ``kT kw loss(T/kT, omega/kw)`` [W].

        Parameters
        ----------
        torque_nm, omega_radps : float, ndarray, SX or MX
            Shaft torque [N m] and speed [rad/s] of the motor.

        Returns
        -------
        float, ndarray, SX or MX
            Motor loss [W], ``>= 0``.
        """
        return self.loss_model(torque_nm, omega_radps, self.torque_scale, self.speed_scale)

    def inverter_loss_w(self, torque_nm, omega_radps):
        """Inverter loss [W], ``>= 0``: :meth:`loss_w` minus :meth:`motor_loss_w`.

        Parameters
        ----------
        torque_nm, omega_radps : float, ndarray, SX or MX
            Operating point at the shaft: torque [N m], speed [rad/s].

        Returns
        -------
        float, ndarray, SX or MX
            With ``inverter_loss_model`` its value (the fixed loss included, also at zero
            torque); otherwise ``(1/eta_inv - 1)(loss_motor + |T omega|)`` [W].
        """
        if self.inverter_loss_model is not None:
            return self.inverter_loss_model(
                torque_nm, omega_radps, self.torque_scale, self.speed_scale
            )
        return self.loss_w(torque_nm, omega_radps) - self.motor_loss_w(torque_nm, omega_radps)

    def loss_w(self, torque_nm, omega_radps):
        """Total loss of motor and inverter [W], ``>= 0`` everywhere, smooth.

        ``loss_motor/eta_inv + (1/eta_inv - 1)|T omega|`` (ADVISOR's constant inverter
        efficiency, symmetric about zero torque), or ``loss_motor + loss_inverter`` with an
        ``inverter_loss_model``.

        Parameters
        ----------
        torque_nm, omega_radps : float, ndarray, SX or MX
            Shaft torque [N m] and speed [rad/s].

        Returns
        -------
        float, ndarray, SX or MX
            Loss power [W].
        """
        loss = self.motor_loss_w(torque_nm, omega_radps)
        if self.inverter_loss_model is not None:
            return loss + self.inverter_loss_w(torque_nm, omega_radps)
        eta = self.inverter_efficiency
        if eta == 1.0:
            return loss
        power_ref = (self.torque_scale * self.loss_model.torque_ref_nm) * (
            self.speed_scale * self.loss_model.speed_ref_radps
        )
        abs_power = mnp.smooth_abs(torque_nm * omega_radps, _POWER_SMOOTHING * power_ref)
        return loss / eta + (1.0 / eta - 1.0) * abs_power

    def electrical_power_w(self, torque_nm, omega_radps):
        """DC-bus electrical input power ``T omega + loss`` [W].

        Parameters
        ----------
        torque_nm, omega_radps : float, ndarray, SX or MX
            Shaft torque [N m] (positive motoring) and speed [rad/s].

        Returns
        -------
        float, ndarray, SX or MX
            Electrical power [W]: positive motoring (drawn from the bus), negative when
            generating (returned to the bus).
        """
        return torque_nm * omega_radps + self.loss_w(torque_nm, omega_radps)

    def efficiency(self, torque_nm, omega_radps):
        """Efficiency derived from the losses [-].

        Parameters
        ----------
        torque_nm, omega_radps : float, ndarray, SX or MX
            Shaft torque [N m] and speed [rad/s]; ``T omega = 0`` gives 0.

        Returns
        -------
        float, ndarray, SX or MX
            Motoring ``T omega / P_el``, generating ``P_el / (T omega)``, 0 where
            ``T omega = 0``. Negative in generating when the losses exceed the mechanical
            input. Non-smooth across ``T omega = 0``; NLPs should use :meth:`loss_w`.
        """
        return _efficiency_from_losses(torque_nm * omega_radps, self.loss_w(torque_nm, omega_radps))

    # ---- scaling -------------------------------------------------------------------------

    def scaled(self, torque_scale, speed_scale) -> ElectricMachine:
        """This machine scaled ADVISOR-style by further torque and speed factors.

        Parameters
        ----------
        torque_scale, speed_scale : float, SX or MX
            Factors ``kT``, ``kw`` > 0 [-], relative to this machine (they multiply its
            present scales).

        Returns
        -------
        ElectricMachine
            Torque axis ``x kT``, speed axis ``x kw``, losses and power ``x kT kw``.
        """
        kt = check_scalar(torque_scale, "torque_scale", allow_symbolic=True)
        kw = check_scalar(speed_scale, "speed_scale", allow_symbolic=True)
        return dataclasses.replace(
            self, torque_scale=self.torque_scale * kt, speed_scale=self.speed_scale * kw
        )


@dataclass(frozen=True)
class MachineEnvelope:
    """A machine's torque envelope alone, its numbers free: floats, arrays (one value per
    point of a DOE) or CasADi symbols (inputs of a compiled kernel).

    Its corner speed and ``T_max(omega)`` are :class:`ElectricMachine`'s own (the same property
    and method, not a copy). Code that reads anything else of a machine (its losses) fails
    here with AttributeError: it needs the machine itself.

    Parameters
    ----------
    peak_torque_nm, rated_power_w, max_speed_radps : float or ndarray or casadi.SX or casadi.MX
        Peak torque [N m], rated power [W] and top speed [rad/s].
    name : str
        The machine's name in its drivetrain.
    """

    peak_torque_nm: object
    rated_power_w: object
    max_speed_radps: object
    name: str = ""

    base_speed_radps = ElectricMachine.base_speed_radps
    max_torque_nm = ElectricMachine.max_torque_nm

    def scaled(self, torque_scale, speed_scale) -> MachineEnvelope:
        """The envelope scaled as :meth:`ElectricMachine.scaled`: torque by ``kT``, speed by
        ``kw``, power by ``kT kw``.

        Parameters
        ----------
        torque_scale, speed_scale : float or ndarray or casadi.SX or casadi.MX
            Factors [-].

        Returns
        -------
        MachineEnvelope
        """
        return MachineEnvelope(
            self.peak_torque_nm * torque_scale,
            self.rated_power_w * torque_scale * speed_scale,
            self.max_speed_radps * speed_scale,
            self.name,
        )
