"""Drivetrain models behind one protocol: the registry :data:`KINDS` and :func:`from_config`.

A drivetrain kind is one module here plus its derivation: the module holds its config section
schema (``SECTION``, with ``build``; ``LEGACY_TABLES`` if it has tables of its own), its
relations generated from ``derivations/drivetrains/<kind>.py`` and a subclass of
:class:`Drivetrain` (``_from_config``, ``_operating_point``, ``r_m``, ``eta_t``,
``electric_machines``, ``design_vector``, ``actuator_rating``); registering it is one line in
:data:`KINDS` (and the derivation one entry in ``derivations/__main__.py``). The kinds today:
:mod:`~mltd_opt.drivetrain.mltd` (the paper's MLTD, the default),
:mod:`~mltd_opt.drivetrain.open_differential`, :mod:`~mltd_opt.drivetrain.brake_tv` (inner-wheel
braking), :mod:`~mltd_opt.drivetrain.clutch_tvd` (Twinster-type clutches) and
:mod:`~mltd_opt.drivetrain.twin_motor` (one motor per wheel); the vectoring kinds' shared limit
rows and lossy operating point are in :mod:`~mltd_opt.drivetrain.vectoring_common`.

Conventions: speeds [rad/s] and torques [N m] positive in the forward driving sense; a left
turn has the left wheel inside; zeta = (T_wr - T_wl)/(T_wr + T_wl) > 0 sends torque to the
right wheel. Wheel torques are the delivered ones (after the transmission efficiency eta_t);
``wheel_torque_total_nm`` is their sum F_trac R_w.
"""

from __future__ import annotations

from mltd_opt.drivetrain.base import (
    Drivetrain,
    DrivetrainOperatingPoint,
    LimitPoint,
    LimitRow,
    neutral_motor_torque,
    traction_machine_names,
)
from mltd_opt.drivetrain.brake_tv import BrakeTV
from mltd_opt.drivetrain.clutch_tvd import ClutchTVD
from mltd_opt.drivetrain.mltd import MLTDDrivetrain
from mltd_opt.drivetrain.open_differential import OpenDifferential
from mltd_opt.drivetrain.twin_motor import TwinMotor

__all__ = [
    "BrakeTV",
    "ClutchTVD",
    "Drivetrain",
    "DrivetrainOperatingPoint",
    "KINDS",
    "LimitPoint",
    "LimitRow",
    "MLTDDrivetrain",
    "OpenDifferential",
    "from_config",
    "kind_class",
    "neutral_motor_torque",
    "traction_machine_names",
    "TwinMotor",
]


#: Registered drivetrain kinds: name -> class.
KINDS: dict[str, type] = {
    cls.kind: cls for cls in (MLTDDrivetrain, OpenDifferential, BrakeTV, ClutchTVD, TwinMotor)
}


def kind_class(kind: str, error: type = ValueError) -> type:
    """The class of a drivetrain kind, or a one-line error listing the valid kinds.

    Parameters
    ----------
    kind : str
        The kind's name.
    error : type
        Exception class raised for an unknown kind.

    Returns
    -------
    type
        The class in :data:`KINDS`.
    """
    try:
        return KINDS[kind]
    except (KeyError, TypeError):
        raise error(f"drivetrain.kind = {kind!r} is not known; valid: {', '.join(KINDS)}") from None


def from_config(cfg) -> Drivetrain:
    """The drivetrain model a config describes, of the kind its ``[drivetrain]`` names.

    Parameters
    ----------
    cfg : Config
        The design case (validated, so its kind is registered).

    Returns
    -------
    Drivetrain
        ``KINDS[cfg.drivetrain.kind].from_config(cfg)``: :class:`MLTDDrivetrain`,
        :class:`OpenDifferential`, ...
    """
    return kind_class(cfg.drivetrain.kind).from_config(cfg)
