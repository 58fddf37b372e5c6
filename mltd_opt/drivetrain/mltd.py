"""The MLTD drivetrain: its config sections, its kinematics (paper eqs 5-20) and its protocol class.

The config sections :class:`GearTrain` and :class:`DistributingMotor` (the ``[gear_train]`` and
``[distributing_motor]`` tables, or the same fields in ``[drivetrain]``, see
:mod:`mltd_opt.config`), the kinematics over the generated relations, and
:class:`MLTDDrivetrain`, the implementation of the drivetrain protocol
(:mod:`mltd_opt.drivetrain`). Its gear losses are ``gear_train.loss_model``: ``"mesh"`` (where they
arise, :mod:`mltd_opt.drivetrain.mltd_losses`) or ``"constant_eta_t"`` (eta_t on the net power).

Every function takes a gear train (anything with ``k_r``, ``k_l`` and ``r_m`` attributes: a
:class:`mltd_opt.config.GearTrain`, or :class:`Ratios` whose fields may be CasADi symbols for
co-design) and works on floats, numpy arrays and CasADi SX/MX.

Sign conventions: speeds [rad/s] and torques [N m] are positive in the forward driving sense;
a left turn has the left wheel inside (omega_wl < omega_wr) and zeta > 0 sends torque to the
right (outer) wheel. A right turn is the mirror image: swap the wheels and negate zeta.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from functools import cached_property
from typing import Any, ClassVar

from mltd_opt import schema
from mltd_opt.drivetrain.base import Drivetrain, DrivetrainOperatingPoint, traction_motor
from mltd_opt.drivetrain.mltd_losses import (
    ROLLING_POWER_EPS_W,
    LossyRatios,
    lossless_machine_torques,
    machine_point,
    mesh_operating_point,
    mesh_wheel_point,
)
from mltd_opt.generated import gear_train as _g
from mltd_opt.machines import ElectricMachine, prius_distributing_motor

__all__ = [
    "GearTrain",
    "DistributingMotor",
    "MLTDSection",
    "MLTDDrivetrain",
    "Ratios",
    "MLTDOperatingPoint",
    "neutral_k_l",
    "motor_speed",
    "dm_speed",
    "wheel_torques",
    "compensated_motor_torque",
    "torque_vectoring_ratio",
    "dm_torque_for_zeta",
    "operating_point",
    "mesh_operating_point",
    "configured_operating_point",
    "LOSS_MODELS",
    "ROLLING_POWER_EPS_W",
]


KIND = "mltd"

LOSS_MODELS = ("mesh", "constant_eta_t")
"""Gear-loss models of ``gear_train.loss_model`` (see :class:`MLTDDrivetrain`)."""


@dataclass(frozen=True)
class GearTrain:
    """The MLTD gear train (paper Table 2).

    The right set PR is a single-pinion planetary (basic ratio k_r = Z_rr/Z_sr > 0), the left
    set PL a double-pinion planetary (k_l = -Z_rl/Z_sl < 0). Both ring gears are driven by the
    traction motor M through the ratio r_m; the distributing motor DM sits on the shaft joining
    the two suns; the carriers drive the wheels.
    """

    ring_teeth_right: int = schema.number("teeth", 12, 400, "ring teeth of PR, Z_rr", integer=True)
    sun_teeth_right: int = schema.number("teeth", 8, 300, "sun teeth of PR, Z_sr", integer=True)
    ring_teeth_left: int = schema.number("teeth", 12, 400, "ring teeth of PL, Z_rl", integer=True)
    sun_teeth_left: int = schema.number("teeth", 8, 300, "sun teeth of PL, Z_sl", integer=True)
    motor_ratio: float = schema.number("-", 1.0, 30.0, "reduction M to ring gears, r_m")
    efficiency: float = schema.number("-", 0.5, 1.0, "transmission efficiency eta_t")
    allow_non_neutral: bool = schema.flag(
        "accept tooth counts that break the neutral-split condition k_l = -(k_r + 2)"
    )
    loss_model: str = schema.choice(
        LOSS_MODELS,
        "gear losses: 'mesh' (pinion stage, planetary rolling power, balance shaft; where they "
        "arise) or 'constant_eta_t' (eta_t on the net power, the paper's reading)",
        "mesh",
    )
    basic_efficiency_right: float = schema.number(
        "-", 0.8, 1.0, "basic (carrier-fixed) efficiency eta_0 of PR (mesh model)", default=0.985
    )
    basic_efficiency_left: float = schema.number(
        "-", 0.8, 1.0, "basic (carrier-fixed) efficiency eta_0 of PL (mesh model)", default=0.975
    )
    balance_shaft_drag_nm: float = schema.number(
        "N m", 0.0, 20.0, "bearing drag torque on the sun (balance) shaft (mesh model)", default=0.0
    )

    k_r = property(
        lambda self: self.ring_teeth_right / self.sun_teeth_right,
        doc="Basic ratio of the single-pinion set PR, k_r = Z_rr/Z_sr [-].",
    )
    k_l = property(
        lambda self: -self.ring_teeth_left / self.sun_teeth_left,
        doc="Basic ratio of the double-pinion set PL, k_l = -Z_rl/Z_sl [-] (negative).",
    )
    r_m = property(lambda self: self.motor_ratio, doc="Reduction motor to ring gears r_m [-].")
    eta_t = property(lambda self: self.efficiency, doc="Transmission efficiency eta_t [-].")

    @property
    def is_neutral(self) -> bool:
        """Exact integer check of k_l = -(k_r + 2), i.e. Z_rl*Z_sr == Z_sl*(Z_rr + 2*Z_sr)."""
        return self.ring_teeth_left * self.sun_teeth_right == self.sun_teeth_left * (
            self.ring_teeth_right + 2 * self.sun_teeth_right
        )

    def check(self, error: type = schema.SchemaError) -> None:
        """Refuse tooth counts that break the neutral split (unless allowed) or a ring <= sun.

        Parameters
        ----------
        error : type
            Exception class raised (a :class:`mltd_opt.schema.SchemaError` subclass).

        Raises
        ------
        SchemaError
            One line naming the fields and the condition.
        """
        if not self.is_neutral and not self.allow_non_neutral:
            need = Fraction(
                self.sun_teeth_left * (self.ring_teeth_right + 2 * self.sun_teeth_right),
                self.sun_teeth_right,
            )
            raise error(
                "gear_train: tooth counts break the neutral-split condition k_l = -(k_r + 2) "
                f"(Z_rl*Z_sr = Z_sl*(Z_rr + 2*Z_sr)): k_r = {self.k_r:.4f} needs k_l = "
                f"{-(self.k_r + 2.0):.4f}, got k_l = {self.k_l:.4f} (ring_teeth_left would have "
                f"to be {float(need):g} for sun_teeth_left = {self.sun_teeth_left}). Without it "
                "the DM must work in straight driving; set gear_train.allow_non_neutral = true "
                "to study that."
            )
        for side in ("right", "left"):
            ring, sun = getattr(self, f"ring_teeth_{side}"), getattr(self, f"sun_teeth_{side}")
            if ring <= sun:
                raise error(
                    f"gear_train.ring_teeth_{side} ({ring}) must exceed gear_train.sun_teeth_"
                    f"{side} ({sun}): a ring is larger than its sun"
                )


@dataclass(frozen=True)
class DistributingMotor:
    """Distributing motor DM: the Prius map scaled ADVISOR-style (paper: 0.8, 0.25)."""

    torque_scale: float = schema.number("-", 0.01, 10.0, "torque scale of the base Prius map")
    speed_scale: float = schema.number("-", 0.01, 10.0, "speed scale of the base Prius map")
    inverter_efficiency: float = schema.number("-", 0.5, 1.0, "constant inverter efficiency")


@dataclass(frozen=True)
class MLTDSection:
    """The MLTD's config: its gear train and its distributing motor.

    Parameters
    ----------
    gear_train : GearTrain
        ``[gear_train]`` (or the same fields in ``[drivetrain]``).
    distributing_motor : DistributingMotor
        ``[distributing_motor]`` (or its fields with a ``dm_`` prefix in ``[drivetrain]``).
    """

    gear_train: GearTrain
    distributing_motor: DistributingMotor
    kind: str = KIND

    #: Config tables of the old layout that hold this kind's fields: table -> (schema, prefix of
    #: the field's name in ``[drivetrain]``).
    LEGACY_TABLES: ClassVar[dict] = {
        "gear_train": (GearTrain, ""),
        "distributing_motor": (DistributingMotor, "dm_"),
    }

    motor_ratio = property(lambda self: self.gear_train.motor_ratio, doc="r_m [-].")
    efficiency = property(lambda self: self.gear_train.efficiency, doc="eta_t [-].")

    @classmethod
    def build(cls, tables: dict, labels: dict, error: type) -> MLTDSection:
        """Validate this kind's tables (one per ``LEGACY_TABLES`` entry) and build the section.

        Parameters
        ----------
        tables : dict
            ``{"gear_train": {...}, "distributing_motor": {...}}`` with unprefixed field names.
        labels : dict
            Dotted path of each table for messages (``"gear_train"`` or ``"drivetrain"``).
        error : type
            Exception class raised.

        Returns
        -------
        MLTDSection
            The validated section.
        """
        parts = {}
        for name, (sch, prefix) in cls.LEGACY_TABLES.items():
            where = labels[name]
            if where != name and prefix:  # in [drivetrain] as "dm_x": schema names "...dm_.x"
                where = f"{where}.{prefix}"
            try:
                parts[name] = schema.build(sch, tables[name], where, error=error)
            except error as exc:
                raise error(str(exc).replace(f"{prefix}.", prefix) if prefix else exc) from None
        parts["gear_train"].check(error)
        return cls(**parts)


@dataclass(frozen=True)
class Ratios:
    """Basic ratios of the two planetary sets and the motor reduction.

    Parameters
    ----------
    k_r : float or casadi.SX or casadi.MX
        Basic ratio of the single-pinion set PR, Z_rr/Z_sr [-] (> 0).
    k_l : float or casadi.SX or casadi.MX
        Basic ratio of the double-pinion set PL, -Z_rl/Z_sl [-] (< 0). Neutral split needs
        k_l = -(k_r + 2).
    r_m : float or casadi.SX or casadi.MX
        Reduction ratio from the motor M to the ring gears [-].
    """

    k_r: Any
    k_l: Any
    r_m: Any

    @classmethod
    def neutral(cls, k_r, r_m) -> Ratios:
        """Ratios satisfying the neutral-split condition, k_l = -(k_r + 2).

        Parameters
        ----------
        k_r : float or casadi.SX or casadi.MX
            Basic ratio of the single-pinion set PR [-] (> 0).
        r_m : float or casadi.SX or casadi.MX
            Reduction ratio from the motor M to the ring gears [-].

        Returns
        -------
        Ratios
            With ``k_l = -(k_r + 2)``.
        """
        return cls(k_r=k_r, k_l=neutral_k_l(k_r), r_m=r_m)


def neutral_k_l(k_r):
    """k_l that gives an even torque split with the DM idle (eq 11, signed) [-].

    Parameters
    ----------
    k_r : float or array or casadi.SX or casadi.MX
        Basic ratio of the single-pinion set [-].
    """
    return _g.neutral_k_l(k_r)


def motor_speed(gear, omega_wl, omega_wr):
    """Speed of the traction motor M (eq 13) [rad/s].

    Parameters
    ----------
    gear : GearTrain or Ratios
        Provides ``k_r``, ``k_l``, ``r_m``.
    omega_wl, omega_wr : float or array or casadi.SX or casadi.MX
        Left and right wheel speeds [rad/s].
    """
    return _g.motor_speed(omega_wl, omega_wr, gear.r_m, gear.k_r, gear.k_l)


def dm_speed(gear, omega_wl, omega_wr):
    """Speed of the distributing motor DM on the sun shaft (eq 14) [rad/s].

    In straight driving (omega_wl = omega_wr) the DM turns with the wheels.

    Parameters
    ----------
    omega_wl, omega_wr : float or array or casadi.SX or casadi.MX
        Left and right wheel speeds [rad/s].
    gear : GearTrain or Ratios
        Provides ``k_r`` and ``k_l`` (the sun shaft's speed does not depend on r_m).
    """
    return _g.dm_speed(omega_wl, omega_wr, gear.k_r, gear.k_l)


def wheel_torques(gear, t_m, t_dm):
    """Left and right wheel torques from the motor torques, by virtual work (eqs 15, 16) [N m].

    Parameters
    ----------
    gear : GearTrain or Ratios
        Provides ``k_r``, ``k_l``, ``r_m``.
    t_m, t_dm : float or array or casadi.SX or casadi.MX
        Torques of M and of the DM [N m] (lossless train).

    Returns
    -------
    tuple
        (T_wl, T_wr) [N m].
    """
    args = (t_m, t_dm, gear.r_m, gear.k_r, gear.k_l)
    return _g.wheel_torque_left(*args), _g.wheel_torque_right(*args)


def compensated_motor_torque(gear, t_m0, t_dm):
    """Motor torque T_m' = T_m0 - T_dm/r_m that keeps the total wheel torque (eq 18) [N m].

    Parameters
    ----------
    t_m0 : float or array or casadi.SX or casadi.MX
        Motor torque of the neutral split [N m].
    t_dm : float or array or casadi.SX or casadi.MX
        DM torque [N m].
    gear : GearTrain or Ratios
        Provides ``r_m`` only.
    """
    return _g.compensated_motor_torque(t_m0, t_dm, gear.r_m)


def torque_vectoring_ratio(gear, t_m0, t_dm):
    """zeta = (T_wr - T_wl)/(T_wr + T_wl) with the compensated motor torque (eq 20) [-].

    Parameters
    ----------
    gear : GearTrain or Ratios
        Provides ``k_r``, ``k_l``, ``r_m``.
    t_m0, t_dm : float or array or casadi.SX or casadi.MX
        Neutral motor torque (non-zero) and DM torque [N m].

    Returns
    -------
    float or array or casadi.SX or casadi.MX
        zeta [-]; > 0 puts more torque on the right wheel.
    """
    return _g.torque_vectoring_ratio(t_m0, t_dm, gear.r_m, gear.k_r, gear.k_l)


def dm_torque_for_zeta(gear, zeta, t_m0):
    """DM torque that produces a wanted torque-vectoring ratio (inverse of eq 20) [N m].

    Parameters
    ----------
    zeta : float or array or casadi.SX or casadi.MX
        Wanted torque vectoring ratio [-], in [-1, 1].
    t_m0 : float or array or casadi.SX or casadi.MX
        Neutral motor torque [N m]; T_dm is proportional to zeta T_m0.
    gear : GearTrain or Ratios
        Provides ``k_r``, ``k_l``, ``r_m``.
    """
    return _g.dm_torque_for_zeta(zeta, t_m0, gear.r_m, gear.k_r, gear.k_l)


@dataclass(frozen=True)
class MLTDOperatingPoint:
    """Speeds [rad/s], torques [N m] and mechanical powers [W] of the MLTD at one point."""

    omega_wl: Any
    omega_wr: Any
    omega_m: Any
    omega_dm: Any
    t_m: Any
    t_dm: Any
    t_wl: Any
    t_wr: Any
    zeta: Any

    @property
    def power_m(self):
        """Mechanical power of M, T_m omega_m [W]."""
        return self.t_m * self.omega_m

    @property
    def power_dm(self):
        """Mechanical power of the DM, T_dm omega_dm [W] (negative: DM generates)."""
        return self.t_dm * self.omega_dm

    @property
    def power_wheels(self):
        """Wheel power, T_wl omega_wl + T_wr omega_wr [W]."""
        return self.t_wl * self.omega_wl + self.t_wr * self.omega_wr


def operating_point(gear, omega_wl, omega_wr, t_m0, zeta=0.0) -> MLTDOperatingPoint:
    """The whole lossless MLTD state for wheel speeds, a neutral motor torque and a zeta.

    Steps of the paper's sec. 4.2: T_dm from eq 20 inverted, T_m' from eq 18, wheel torques
    from eqs 15-16, speeds from eqs 13-14.

    Parameters
    ----------
    gear : GearTrain or Ratios
        Provides ``k_r``, ``k_l``, ``r_m``.
    omega_wl, omega_wr : float or array or casadi.SX or casadi.MX
        Wheel speeds [rad/s].
    t_m0 : float or array or casadi.SX or casadi.MX
        Motor torque of the neutral split (total wheel torque / r_m) [N m].
    zeta : float or array or casadi.SX or casadi.MX
        Torque vectoring ratio [-]; positive shifts torque to the right wheel.
    """
    t_dm = dm_torque_for_zeta(gear, zeta, t_m0)
    t_m = compensated_motor_torque(gear, t_m0, t_dm)
    t_wl, t_wr = wheel_torques(gear, t_m, t_dm)
    return MLTDOperatingPoint(
        omega_wl=omega_wl,
        omega_wr=omega_wr,
        omega_m=motor_speed(gear, omega_wl, omega_wr),
        omega_dm=dm_speed(gear, omega_wl, omega_wr),
        t_m=t_m,
        t_dm=t_dm,
        t_wl=t_wl,
        t_wr=t_wr,
        zeta=zeta,
    )


def configured_operating_point(gear_train, ratios, omega_wl, omega_wr, t_m0, zeta):
    """:func:`operating_point` with the gear train's loss model, for co-design over ratios.

    For ``loss_model = "constant_eta_t"`` (or a section without one) this is
    :func:`operating_point`; for ``"mesh"`` the machine torques are those of
    :func:`mesh_operating_point` for the delivered total wheel torque
    ``T_w = T_m0 r_m eta_t`` (so both models deliver the same wheel torques).

    Parameters
    ----------
    gear_train : GearTrain
        The config section: ``loss_model`` and the mesh model's efficiencies.
    ratios : GearTrain or Ratios
        ``k_r``, ``k_l``, ``r_m`` (floats or CasADi symbols).
    omega_wl, omega_wr : float or array or casadi.SX or casadi.MX
        Wheel speeds [rad/s].
    t_m0 : float or array or casadi.SX or casadi.MX
        Neutral motor torque T_w/(r_m eta_t) [N m].
    zeta : float or array or casadi.SX or casadi.MX
        Torque vectoring ratio [-].

    Returns
    -------
    MLTDOperatingPoint
        Machine torques and speeds; ``t_wl``, ``t_wr`` are the train's output torques
        (lossless for the constant model, whose eta_t applies on the wheel side; delivered for
        the mesh model).
    """
    if getattr(gear_train, "loss_model", "constant_eta_t") != "mesh":
        return operating_point(ratios, omega_wl, omega_wr, t_m0, zeta)
    g = gear_train
    lossy = LossyRatios(
        ratios.k_r,
        ratios.k_l,
        ratios.r_m,
        g.efficiency,
        g.basic_efficiency_right,
        g.basic_efficiency_left,
        g.balance_shaft_drag_nm,
    )
    p = mesh_operating_point(lossy, omega_wl, omega_wr, t_m0 * ratios.r_m * g.efficiency, zeta)
    return MLTDOperatingPoint(
        omega_wl,
        omega_wr,
        p.speed["m"],
        p.speed["dm"],
        p.torque["m"],
        p.torque["dm"],
        p.t_wl,
        p.t_wr,
        zeta,
    )


@dataclass(frozen=True)
class MLTDDrivetrain(Drivetrain):
    """The MLTD: traction motor M on both ring gears, distributing motor DM on the sun shaft.

    The drivetrain protocol (:class:`mltd_opt.drivetrain.Drivetrain`) over the kinematics
    above (T_dm from eq 20 inverted, T_m' from eq 18, speeds from eqs 13-14); the gear train
    delivers ``eta_t`` of the machines' shaft power to the wheels (both wheel torques scaled by
    ``eta_t``, so zeta is that of the lossless train).

    Parameters
    ----------
    gear : GearTrain or Ratios
        The gear train (``k_r``, ``k_l``, ``r_m``; ``eta_t`` for a GearTrain).
    traction : TractionMotor, optional
        ``[traction_motor]`` section, for :attr:`electric_machines`.
    dm : DistributingMotor, optional
        ``[distributing_motor]`` section, for :attr:`electric_machines` and the rating.
    """

    gear: Any
    traction: Any = None
    dm: Any = None

    kind: ClassVar[str] = KIND
    machines: ClassVar[tuple] = ("m", "dm")
    zeta_bounds: ClassVar[tuple] = (-1.0, 1.0)
    SECTION: ClassVar[type] = MLTDSection

    @classmethod
    def _from_config(cls, cfg) -> MLTDDrivetrain:
        sec = cfg.drivetrain
        return cls(sec.gear_train, cfg.traction_motor, sec.distributing_motor)

    r_m = property(lambda self: self.gear.r_m, doc="Reduction M to the ring gears r_m [-].")
    eta_t = property(lambda self: self.gear.eta_t, doc="Transmission efficiency eta_t [-].")

    @cached_property
    def electric_machines(self) -> dict[str, ElectricMachine]:
        """The machine models ``{"m": M, "dm": DM}`` built from the config sections."""
        d = self.dm
        return {
            "m": traction_motor(self.traction),
            "dm": prius_distributing_motor(
                d.torque_scale, d.speed_scale, inverter_efficiency=d.inverter_efficiency
            ),
        }

    @property
    def loss_model(self) -> str:
        """``"mesh"`` or ``"constant_eta_t"`` (``gear_train.loss_model``; Ratios: constant)."""
        return getattr(self.gear, "loss_model", "constant_eta_t")

    def _operating_point(self, omega_wl, omega_wr, t_m0, zeta) -> DrivetrainOperatingPoint:
        if self.loss_model == "mesh":
            return mesh_operating_point(
                self.gear, omega_wl, omega_wr, t_m0 * self.r_m * self.eta_t, zeta
            )
        op = operating_point(self.gear, omega_wl, omega_wr, t_m0, zeta)
        t_wl, t_wr = self.eta_t * op.t_wl, self.eta_t * op.t_wr
        return self._constant_eta_point(omega_wl, omega_wr, t_wl, t_wr, zeta, (op.t_m, op.t_dm))

    def _constant_eta_point(self, omega_wl, omega_wr, t_wl, t_wr, zeta, torques):
        """The constant-eta_t model's point: eta_t of the machines' power reaches the wheels."""
        loss = (1.0 / self.eta_t - 1.0) * (t_wl * omega_wl + t_wr * omega_wr)
        g = self.gear
        speeds = (motor_speed(g, omega_wl, omega_wr), dm_speed(g, omega_wl, omega_wr))
        return machine_point(
            omega_wl, omega_wr, t_wl, t_wr, zeta, torques, speeds, {"transmission": loss}
        )

    def wheel_operating_point(self, omega_wl, omega_wr, t_wl, t_wr, zeta=None):
        """The operating point of the delivered wheel torques (T_wl, T_wr) themselves.

        The model in time's form (its wheel torques may sum to zero, where the zeta of
        :meth:`operating_point` is undefined). The mesh model's two forms are one computation
        (:func:`~mltd_opt.drivetrain.mltd_losses.mesh_wheel_point`); with the constant eta_t
        this is eqs 15-16 inverted, the other's eqs 18-20 to rounding.

        Parameters
        ----------
        omega_wl, omega_wr, t_wl, t_wr : float or array or casadi.SX or casadi.MX
            Wheel speeds [rad/s] and the delivered wheel torques [N m].
        zeta : float or array or casadi.SX or casadi.MX, optional
            Their torque vectoring ratio, recorded only [-]; by default (T_wr - T_wl)/(T_wr +
            T_wl), undefined at zero total torque.

        Returns
        -------
        DrivetrainOperatingPoint
            Machine torques and speeds (``m``, ``dm``), the wheel torques, the gear losses.
        """
        if zeta is None:
            zeta = (t_wr - t_wl) / (t_wr + t_wl)
        if self.loss_model == "mesh":
            return mesh_wheel_point(self.gear, omega_wl, omega_wr, t_wl, t_wr, zeta)
        eta = self.eta_t
        torques = lossless_machine_torques(self.gear, t_wl / eta, t_wr / eta)
        return self._constant_eta_point(omega_wl, omega_wr, t_wl, t_wr, zeta, torques)

    #: Its limit rows (:meth:`Drivetrain.limit_rows`): M's and the DM's envelopes, ``m_torque``
    #: ... ``dm_speed``, at T_m', T_dm (eqs 18, 20) and omega_m, omega_dm (eqs 13-14).
    limit_rows = Drivetrain.machine_limit_rows

    @property
    def design_vector(self) -> dict[str, Any]:
        """The design variables: k_r, k_l, r_m [-] and the DM's torque and speed scales [-]."""
        out = {"k_r": self.gear.k_r, "k_l": self.gear.k_l, "r_m": self.r_m}
        if self.dm is not None:
            out |= {"dm_torque_scale": self.dm.torque_scale, "dm_speed_scale": self.dm.speed_scale}
        return out

    @property
    def actuator_rating(self) -> tuple[float, float]:
        """Rated torque [N m] and power [W] of the vectoring actuator, the DM."""
        dm = self.electric_machines["dm"]
        return float(dm.peak_torque_nm), float(dm.rated_power_w)
