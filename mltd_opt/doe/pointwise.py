"""Drivetrain fields that vary per DOE point: which they are, and the drivetrain of many points.

The DOE solves the max-a_y problem without machine limits, so a number of the drivetrain (a
ratio, an efficiency, a machine rating) does not change the compiled kernel: it enters only
the domain (the top speed) and the outputs read from the drivetrain afterwards (T_dm of eq 20,
the machines' speeds). Such a field varies per point inside one group, as a vehicle field
does (:mod:`mltd_opt.doe.solve`), and the drivetrain of a group's points is one drivetrain
whose numbers are arrays (:func:`points_drivetrain`), so the DOE pays no config build, no
case and no root solve per point.

A field is per point where it is a kernel input of the drivetrain's form
(:func:`~mltd_opt.analysis.cornering.fast_drivetrain.drivetrain_form`: a number the rows do
not branch on) and not an integer (tooth counts: they decide the neutral-split check of the
whole config, so they stay a group's).
"""

from __future__ import annotations

import dataclasses
from collections import OrderedDict
from functools import lru_cache

import casadi as ca
import numpy as np

import mltd_opt.numeric as mnp
from mltd_opt.analysis.cornering.fast_drivetrain import (
    MACHINE_INPUTS,
    _replaced,
    drivetrain_form,
)
from mltd_opt.machines import MachineEnvelope
from mltd_opt.schema import SchemaError

__all__ = [
    "unread_tyre_fields",
    "PACK_FIELDS",
    "battery_fields",
    "machine_envelopes",
    "pointwise_fields",
    "points_drivetrain",
    "points_gear_train",
]


def _section_fields(cfg, dt) -> dict[str, str]:
    """Config section name -> the drivetrain's field holding that section (the same object)."""
    out = {}
    for f in dataclasses.fields(dt):
        value = getattr(dt, f.name)
        if not dataclasses.is_dataclass(value):
            continue
        for sec in ("gear_train", "traction_motor", "distributing_motor", "drivetrain"):
            if getattr(cfg, sec, None) is value:
                out[sec] = f.name
    return out


def pointwise_fields(cfg, dt, names, docs) -> dict[str, str]:
    """The varied config fields that vary per point: DOE column -> drivetrain leaf name.

    Parameters
    ----------
    cfg : Config
        The DOE's base config, as its case holds it (``resolve(cfg).config``: the sections
        are found by identity).
    dt : Drivetrain
        Its drivetrain (``resolve(cfg).drivetrain``).
    names : iterable of str
        Varied config fields outside ``[vehicle]`` (``section.field``).
    docs : dict
        :func:`mltd_opt.config.field_docs` (``integer`` fields are a group's).

    Returns
    -------
    dict
        ``{"gear_train.motor_ratio": "gear.motor_ratio", ...}``; the rest stay group fields.
    """
    sections = _section_fields(cfg, dt)
    inputs = set(drivetrain_form(dt).numbers)
    out = {}
    for c in names:
        sec, _, fld = c.partition(".")
        leaf = f"{sections.get(sec, '?')}.{fld}"
        meta = docs.get(c, {})
        if sec in sections and leaf in inputs and meta.get("range") and not meta.get("integer"):
            out[c] = leaf
    return out


#: ``[battery]`` fields -> the pack's (:attr:`mltd_opt.case.Case.battery`'s arguments).
PACK_FIELDS = {
    "battery.cells_in_series": "n_series",
    "battery.cells_in_parallel": "n_parallel",
    "battery.cell_capacity_ah": "cell_capacity_ah",
    "battery.motor_resistance_ohm": "r_mg_ohm",
}


def battery_fields(names) -> dict[str, str]:
    """The varied ``[battery]`` fields, all per point: DOE column -> the pack's field.

    The DOE reads the pack only in its domain, through the discharge power limit at SOC 0.2,
    a closed form of the fields (:func:`~mltd_opt.doe.domain.pack_power_limits_w`; the cell
    capacity does not enter it), so none changes a group's model. The cell counts are
    integers: rounded, as a group's are.

    Parameters
    ----------
    names : iterable of str
        Varied config fields (``section.field``).

    Returns
    -------
    dict
        ``{"battery.motor_resistance_ohm": "r_mg_ohm", ...}``.
    """
    return {c: PACK_FIELDS[c] for c in names if c in PACK_FIELDS}


@lru_cache(maxsize=32)
def _envelope_function(dt, names: tuple):
    """A CasADi function of the leaves ``names`` giving every machine's envelope, or None
    where a machine's model does not take them as symbols (it checks them as numbers)."""
    x = ca.SX.sym("x", len(names))
    try:
        machines = _replaced(dt, {n: x[i] for i, n in enumerate(names)}).electric_machines
        rows = [ca.SX(getattr(machines[m], q)) for m in machines for q in MACHINE_INPUTS]
    except (SchemaError, ValueError, TypeError, RuntimeError, NotImplementedError):
        return None
    return ca.Function("envelopes", [x], [ca.vertcat(*rows)])


_ROWS: OrderedDict = OrderedDict()  # (dt, names, row) -> envelopes, LRU (this process)
_ROWS_SIZE = 65_536


def _row_envelopes(dt, names: tuple, row: tuple) -> list[float]:
    """Every machine's envelope of ``dt`` with the leaves ``names`` at ``row``, built by the
    machines' own models (cached: a DOE's outputs read the points its domain read)."""
    key = (dt, names, row)
    got = _ROWS.get(key)
    if got is None:
        own = _replaced(dt, dict(zip(names, row, strict=True))).electric_machines
        got = _ROWS[key] = [float(getattr(own[m], q)) for m in own for q in MACHINE_INPUTS]
        while len(_ROWS) > _ROWS_SIZE:
            _ROWS.popitem(last=False)
    else:
        _ROWS.move_to_end(key)
    return got


def machine_envelopes(dt, values: dict) -> dict[str, MachineEnvelope]:
    """Each machine's envelope at every point, its drivetrain leaves ``values`` per point.

    The machine's own model builds it: once over symbols where it takes them (a DM's scale
    factors, M's ratings), evaluated at every point at once; else once per distinct value of
    the leaves (a machine's inverter efficiency, which its model checks as a number: it is
    M's or the DM's loss only, not their envelope, so it changes no a_y*, domain or T_dm).

    Parameters
    ----------
    dt : Drivetrain
        The group's drivetrain.
    values : dict of str to ndarray
        Leaf name -> (n,) values.

    Returns
    -------
    dict
        Machine name -> :class:`MachineEnvelope` of (n,) arrays.
    """
    names = tuple(values)
    machines = tuple(dt.electric_machines)
    n = len(next(iter(values.values()))) if values else 1
    fn = _envelope_function(dt, names) if names else None
    if not names:
        own = [float(getattr(dt.electric_machines[m], q)) for m in machines for q in MACHINE_INPUTS]
        rows = np.repeat(np.array(own)[:, None], n, axis=1)
    elif fn is not None:
        x = np.array([np.asarray(values[k], float) for k in names]).reshape(len(names), n)
        rows = np.asarray(mnp.mapped(fn, n)(x))
    else:
        table = np.column_stack([np.asarray(values[k], float) for k in names])
        uniq, inverse = np.unique(table, axis=0, return_inverse=True)
        per_row = np.array([_row_envelopes(dt, names, tuple(map(float, r))) for r in uniq]).T
        rows = per_row[:, inverse.reshape(-1)]
    k = len(MACHINE_INPUTS)
    return {m: MachineEnvelope(*rows[i * k : (i + 1) * k], name=m) for i, m in enumerate(machines)}


def points_drivetrain(dt, values: dict):
    """The drivetrain of many points: ``dt`` with its leaves ``values`` arrays (one per point).

    Its kinematics and operating points work elementwise; its machines are
    :class:`MachineEnvelope` (:func:`machine_envelopes`).

    Parameters
    ----------
    dt : Drivetrain
        The group's drivetrain.
    values : dict of str to ndarray
        Leaf name (``gear.motor_ratio``) -> (n,) values.

    Returns
    -------
    Drivetrain
        A copy of ``dt`` (``dt`` itself where nothing varies).
    """
    if not values:
        return dt
    own = _replaced(dt, {k: np.asarray(v, float) for k, v in values.items()})
    own.__dict__["electric_machines"] = machine_envelopes(dt, values)
    return own


def points_gear_train(cfg, dt, points):
    """The gear train of :func:`points_drivetrain`'s ``points`` (its per-point numbers), or
    ``cfg.gear_train`` where the drivetrain holds none of its own (None without a DM).

    Parameters
    ----------
    cfg : Config
        The group's config, as its case holds it (``resolve(cfg).config``).
    dt : Drivetrain
        Its drivetrain.
    points : Drivetrain
        ``points_drivetrain(dt, ...)``.

    Returns
    -------
    GearTrain or None
    """
    field = _section_fields(cfg, dt).get("gear_train")
    if cfg.gear_train is None or field is None:
        return cfg.gear_train
    return getattr(points, field)


def unread_tyre_fields(cfg, names) -> list[str]:
    """The varied ``[tyre]`` numbers the config's tyre model does not read.

    A field is unread where the model built with it changed equals the config's own
    (:func:`mltd_opt.tyre.from_config`: equal models compare equal): the friction circle and the
    Magic Formula do not read ``c`` or ``fz0_n`` (the load-sensitive model's). Such a field
    changes no answer; its points share a group, and only their configs' hashes carry it.

    Parameters
    ----------
    cfg : Config
        The DOE's base config.
    names : iterable of str
        Varied config fields (``section.field``).

    Returns
    -------
    list of str
        The unread ``tyre.*`` fields among ``names``.
    """
    from mltd_opt.tyre import from_config

    base = from_config(cfg.tyre)
    out = []
    for c in names:
        sec, _, fld = c.partition(".")
        value = getattr(cfg.tyre, fld, None) if sec == "tyre" else None
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            continue
        moved = dataclasses.replace(cfg.tyre, **{fld: value + 0.5 * (abs(value) + 1.0)})
        if from_config(moved) == base:
            out.append(c)
    return out
