"""The DOE's domain check: per point, why it is outside its own case's domain ('' inside).

The one domain of a config is :attr:`mltd_opt.case.Case.domain` (speed range, top speed); the
DOE applies it per point, for the point's own mass, vehicle and drivetrain (their fields arrays,
one value per point), vectorised: the top speed of every point at once
(:meth:`~mltd_opt.analysis.performance.LongitudinalDrive.top_speed_per_point`, the same model
as the case's), so a design study over continuous fields pays no root solve a point.
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np

from mltd_opt.case import Domain
from mltd_opt.units import KMH_TO_MPS

__all__ = ["domain_reasons", "pack_power_limits_w"]

_HOLD_CHECKS_MPS = (1.0, 45 / 3.6)  # driving_performance's: the bracket, the 45 km/h grade


def pack_power_limits_w(pack, values: dict, soc: float):
    """The pack's discharge power limit with its fields ``values`` per point [W].

    :meth:`~mltd_opt.battery.BatteryPack.max_discharge_power_w` itself, ``V_oc^2 / (4 (R_dis
    + R_mg))``, on a copy of the pack whose fields are the points' arrays (the counts are not
    re-validated as integers there: the DOE checked each point's range); the cell capacity
    does not enter it.

    Parameters
    ----------
    pack : BatteryPack
        The group's pack (its cell tables, and the fields not in ``values``).
    values : dict of str to ndarray
        Pack field (``n_series``, ``n_parallel``, ``r_mg_ohm``, ``cell_capacity_ah``) -> (n,)
        values; empty: the pack's own limit.
    soc : float
        State of charge [-].

    Returns
    -------
    float or ndarray
        P_b,max [W] (a float where ``values`` is empty).
    """
    from mltd_opt.analysis.performance import battery_limit_w

    if not values:
        return battery_limit_w(pack, soc)
    points = copy.copy(pack)
    for name, value in values.items():
        object.__setattr__(points, name, np.asarray(value, float))
    return np.asarray(points.max_discharge_power_w(soc), float)


def domain_reasons(
    case, vehicle, drivetrain, gear_train, v, m, point_config=None, battery=None
) -> np.ndarray:
    """Per point the reason it is outside the domain of its own config ('' inside).

    Each point's domain is ``resolve(point's config at its mass).domain``: the speed range
    and the car's top speed on a level road from the one longitudinal model (M's and the
    DM's envelopes and top speeds through the gear, the battery's power at SOC 0.2 (its
    fields per point too: :func:`pack_power_limits_w`), the
    front axle's traction at mu 1.1, the road load), here for every point at once. A point
    whose car cannot hold 1 m/s or 45 km/h on a level road has no top speed (the case
    refuses its config): ``invalid config: `` and the case's message.

    Parameters
    ----------
    case : Case
        The group's resolved case (its battery and the split it can command).
    vehicle : Vehicle
        The points' vehicle (fields scalars or (n,) arrays).
    drivetrain : Drivetrain
        The points' drivetrain (:func:`~mltd_opt.doe.pointwise.points_drivetrain`).
    gear_train : GearTrain or None
        Its gear train (with per-point numbers), None without a DM.
    v, m : ndarray
        Speeds [m/s] and masses [kg], one per point.
    battery : dict of str to ndarray, optional
        The pack's fields that vary per point (:func:`pack_power_limits_w`).
    point_config : callable, optional
        ``i -> Config`` of point i, to word the message of a car that cannot hold speed.

    Returns
    -------
    ndarray of str
        The reason per point ('' inside the domain).
    """
    from mltd_opt.analysis.performance import LOW_SOC, LongitudinalDrive
    from mltd_opt.analysis.powertrain import _TOP_SPEED_LIMITS

    out = np.full(v.size, "", dtype=object)
    if v.size == 0:
        return out
    veh = dataclasses.replace(vehicle, mass_kg=m)
    p_b = pack_power_limits_w(case.battery, battery or {}, LOW_SOC)
    drive = LongitudinalDrive.of_drivetrain(veh, drivetrain, gear_train, p_b, mu=1.1)
    with np.errstate(all="ignore"):
        top_kmh, limit = drive.top_speed_per_point()
        held = np.ones(v.size, bool)
        for speed in _HOLD_CHECKS_MPS:
            held &= np.broadcast_to(drive.net_force_n(np.full(v.size, speed)) >= 0, v.shape)
    top_kmh, limit = np.broadcast_to(top_kmh, v.shape), np.broadcast_to(limit, v.shape)
    label = np.array([_TOP_SPEED_LIMITS.get(x, x) for x in limit], dtype=object)
    dom = Domain(top_kmh * KMH_TO_MPS, label, case.zeta_bounds)  # as Case.domain, per point
    inside = dom.speed_mask(v)
    for i in np.flatnonzero(~held):
        out[i] = _cannot_hold_reason(point_config, i)
    for i in np.flatnonzero(held & ~inside):
        d = Domain(float(dom.top_speed_mps[i]), str(label[i]), case.zeta_bounds)
        out[i] = d.speed_reason(v[i])
    return out


def _cannot_hold_reason(point_config, i) -> str:
    """The case's message for point i's config, whose car cannot hold speed."""
    if point_config is None:
        return "invalid config: the car cannot hold speed on a level road"
    from mltd_opt.case import resolve

    try:
        resolve(point_config(i)).domain  # noqa: B018 (the top speed's root solve raises)
    except ValueError as exc:
        return f"invalid config: {exc}"
    return "invalid config: the car cannot hold speed on a level road"
