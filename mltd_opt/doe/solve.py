"""Solving one chunk of DOE points: the function every executor (dask worker or this process) runs.

Points are grouped only by what changes the model's form: the config fields outside
``[vehicle]`` that are not the drivetrain's numbers or the battery's (the tyre's, tooth counts,
...). Within a group the numeric vehicle fields vary per point: each point's values are
checked against the schema's ranges (one reason naming the field where not), and the fast
solver takes them as inputs of its one compiled kernel
(:data:`~mltd_opt.analysis.cornering.fast_kernel.VEHICLE_INPUTS`), so a DOE over the CG
height runs at the speed of one over the mass. The drivetrain's numbers (gear ratios,
efficiencies, machine ratings: :func:`~mltd_opt.doe.pointwise.pointwise_fields`) vary per
point too: the max-a_y problem has no machine limits, so they enter only the domain and T_dm,
both computed for all the group's points at once over one drivetrain whose numbers are arrays
(:func:`~mltd_opt.doe.pointwise.points_drivetrain`); so do the battery's, which enter only
the domain (the pack's power limit, :func:`~mltd_opt.doe.pointwise.battery_fields`), and
the tyre's numbers its model does not read (:func:`~mltd_opt.doe.pointwise.unread_tyre_fields`:
the load-sensitive model's ``c`` under the friction circle), which only the hashes carry. Points
the fast solver cannot certify, and every point where it does not apply (another tyre
model, ``solver="ipopt"``, no C compiler), are solved by Ipopt per vehicle: points with the
same vehicle share one
:class:`~mltd_opt.analysis.cornering.CorneringProblem`, built once per worker thread and
cached; the mass is an NLP parameter, so it varies freely inside a batch. Points whose
straight-ahead state already has no equilibrium (drive force above the front axle's grip, or
a wheel lifted) are ``infeasible`` and not solved; points close to that limit are solved
alone, so none makes a whole batch fail. On the equilibrium turn model (Ipopt on a problem
that holds the drivetrain) the drivetrain's numbers form groups.

Each group's config is resolved once (:func:`mltd_opt.case.resolve`): its tyre model with the
config's parameters and its drivetrain. A point outside its own domain (above the top speed
of its own car at its mass, vehicle and drivetrain, outside the speed range:
:func:`~mltd_opt.doe.domain.domain_reasons`) is ``infeasible`` with the domain's reason, as
``corner`` refuses it, and is not solved.
"""

from __future__ import annotations

import copy
import dataclasses
import threading
import time
from collections import OrderedDict

import numpy as np

from mltd_opt import schema
from mltd_opt.analysis.cornering import CorneringProblem, fast, straight_feasible, sweep
from mltd_opt.analysis.cornering.conditions import infeasibility_reasons
from mltd_opt.analysis.cornering.fast_kernel import VEHICLE_INPUTS, vehicle_inputs
from mltd_opt.analysis.cornering.sweep import _fast_status
from mltd_opt.case import resolve
from mltd_opt.config import ConfigError, config_to_dict, field_docs, load_config_dict
from mltd_opt.doe.domain import domain_reasons
from mltd_opt.doe.pointwise import (
    battery_fields,
    points_drivetrain,
    points_gear_train,
    pointwise_fields,
    unread_tyre_fields,
)
from mltd_opt.doe.sampling import point_hashes
from mltd_opt.doe.spec import INPUTS, MASS
from mltd_opt.drivetrain import mltd as mgt
from mltd_opt.status import STATUSES, Status
from mltd_opt.units import MPS_TO_KMH, RPM_TO_RADPS

__all__ = ["solve_chunk", "solve_points"]

# Points whose straight-ahead drive force needs more than 99 % of the front grip are solved
# alone: they are feasible, but so close to the limit that they could make a batch fail.
_SCREEN_MARGIN = 0.99
_PAD_GRANULE = 32  # NLP batches are padded to a multiple of this (bounded solver cache)
_PROBLEM_CACHE_SIZE = 16
_SCREEN_SLICE = 32_768  # points per straight-driving screen with per-point vehicle fields
_KEY_MASS = 1000.0  # mass of the cache-key vehicle (the NLP takes the mass as a parameter)
_LOCAL = threading.local()


def _problem(veh_key, tyre, zeta_bounds=(-1.0, 1.0)):
    """The cached CorneringProblem of a vehicle, tyre model and split range (per thread, LRU).

    ``tyre`` is the case's model with the config's parameters (``resolve(cfg).tyre``; models
    with equal parameters compare and hash equal).

    The DOE solves the paper's max-a_y problem: the vehicle's cornering capability over the
    split its drivetrain can command, without the machines' torque/power/speed limits (those
    depend on every gear and machine field; ``mltd-opt sweep`` and ``corner`` impose them by
    default). Its ``t_dm_nm`` and ``dm_requirement`` outputs are the DM duty that capability
    asks for, the quantity a DM is sized from.
    """
    key = (veh_key, tyre, tuple(zeta_bounds))
    cache = getattr(_LOCAL, "problems", None)
    if cache is None:
        cache = _LOCAL.problems = OrderedDict()
    prob = cache.get(key)
    if prob is None:
        prob = cache[key] = CorneringProblem(veh_key, tyre=tyre, zeta_bounds=zeta_bounds)
        while len(cache) > _PROBLEM_CACHE_SIZE:
            cache.popitem(last=False)
    else:
        cache.move_to_end(key)
    return prob


def _outcome(status, reason: str | None = None) -> tuple[str, str]:
    """(status, reason) of a cornering status.

    Cornering reports ``"ok"`` or ``"failed: <reason>"``; a status that already is one of
    :data:`mltd_opt.status.STATUSES` (with its own ``reason``) passes through.
    """
    text = str(status)
    head, _, rest = text.partition(": ")
    if text in STATUSES:
        return text, reason or ""
    if head in STATUSES:
        return head, rest if reason is None else reason
    return Status.FAILED.value, text


def _padded_sweep(prob, v, ax, mu, m, batch_size, solver=None):
    """cornering.sweep with the point count padded (copies of the last point).

    The last batch of a sweep has an arbitrary size and CasADi builds a solver per size
    (~1 ms per point). Padding to a power of two below ``_PAD_GRANULE`` and to a multiple of
    it above bounds the sizes a worker ever builds to about batch_size/_PAD_GRANULE + 6.
    """
    n = v.size
    batch_size = max(_PAD_GRANULE, (batch_size // _PAD_GRANULE) * _PAD_GRANULE)
    if n < _PAD_GRANULE:
        n_pad = 1 << (n - 1).bit_length()
    else:
        n_pad = -(-n // _PAD_GRANULE) * _PAD_GRANULE
    idx = np.minimum(np.arange(n_pad), n - 1)
    res = sweep(prob, v[idx], ax[idx], mu[idx], m[idx], batch_size=batch_size, solver=solver)
    reasons = getattr(res, "reason", None)
    st = [_outcome(s, None if reasons is None else reasons[i]) for i, s in enumerate(res.status)]
    return res.ay_max_mps2[:n], res.zeta_opt[:n], st[:n]


def _vehicle_outputs(cfg, v, ax, m, ay, zeta, outputs, vehicle=None, dt_values=None) -> dict:
    """T_dm and the optional per-point outputs of solved points (vectorised).

    ``vehicle`` is the points' vehicle (default the config's; its fields may be arrays, one
    value per point); ``dt_values`` the drivetrain's numbers that vary per point (leaf name
    -> array, :func:`~mltd_opt.doe.pointwise.points_drivetrain`).
    """
    from mltd_opt.vehicle import road_loads, turn_geometry

    base = cfg.vehicle if vehicle is None else vehicle
    veh = dataclasses.replace(base, mass_kg=m)
    case = resolve(cfg)
    drivetrain = points_drivetrain(case.drivetrain, dt_values or {})
    # None for a drivetrain without planetary sets and DM
    gt = points_gear_train(case.config, case.drivetrain, drivetrain)
    with np.errstate(all="ignore"):
        f_trac = np.asarray(road_loads(veh, v, ax).tractive, float)
        t_m0 = drivetrain.neutral_motor_torque(f_trac * base.wheel_radius_m)
        nan = np.full(np.shape(t_m0), np.nan)
        if gt is None:
            out = {"t_dm_nm": nan}
        else:
            out = {"t_dm_nm": np.asarray(mgt.dm_torque_for_zeta(gt, zeta, t_m0), float)}
        if "turn_radius_m" in outputs:
            out["turn_radius_m"] = v * v / ay
        if {"omega_dm_rpm", "p_dm_w", "t_m_nm", "omega_m_rpm"} & set(outputs):
            geo = turn_geometry(veh, v, ay)
            if gt is None:  # no DM: M's point through the drivetrain protocol
                op = drivetrain.operating_point(
                    geo.omega_wl, geo.omega_wr, f_trac * base.wheel_radius_m, zeta
                )
                t_m, omega_m, omega_dm, p_dm = op.torque["m"], op.speed["m"], nan, nan
            else:
                op = mgt.operating_point(gt, geo.omega_wl, geo.omega_wr, t_m0, zeta)
                t_m, omega_m, omega_dm, p_dm = (
                    op.t_m,
                    op.omega_m,
                    op.omega_dm,
                    op.t_dm * op.omega_dm,
                )
            # rad/s -> rpm as a division by RPM_TO_RADPS: bit-identical to earlier stores
            extra = {
                "omega_dm_rpm": np.asarray(omega_dm, float) / RPM_TO_RADPS,
                "p_dm_w": np.asarray(p_dm, float),
                "t_m_nm": np.asarray(t_m, float),
                "omega_m_rpm": np.asarray(omega_m, float) / RPM_TO_RADPS,
            }
            out.update({k: val for k, val in extra.items() if k in outputs})
    return {k: np.broadcast_to(val, v.shape) for k, val in out.items()}


def _solve_vehicle(prob, veh, v, ax, mu, m, batch_size, solver=None):
    """(a_y*, zeta*, [(status, reason)]) of points sharing one vehicle."""
    n = v.size
    ay, zeta = np.full(n, np.nan), np.full(n, np.nan)
    outcome = [("", "")] * n
    with np.errstate(all="ignore"):
        near = ~straight_feasible(veh, v, ax, _SCREEN_MARGIN * mu, m, prob.tyre)
        infeasible = ~straight_feasible(veh, v, ax, mu, m, prob.tyre)
    batch = np.flatnonzero(~near)
    if batch.size:
        a, z, s = _padded_sweep(prob, v[batch], ax[batch], mu[batch], m[batch], batch_size, solver)
        ay[batch], zeta[batch] = a, z
        for j, o in zip(batch, s, strict=True):
            outcome[j] = o
    bad = np.flatnonzero(infeasible)
    if bad.size:  # cornering diagnoses screened points without solving them
        res = sweep(prob, v[bad], ax[bad], mu[bad], m[bad], batch_size=bad.size)
        for j, s, why in zip(bad, res.status, res.reason, strict=True):
            reason = _outcome(s, why)[1].removesuffix(" (screened, not solved)")
            outcome[j] = (Status.INFEASIBLE.value, reason)
    for j in np.flatnonzero(near & ~infeasible):
        r = prob.solve(v[j], ax[j], mu[j], m[j], sensitivities=False)
        ay[j], zeta[j] = r.ay_max_mps2, r.zeta_opt
        outcome[j] = _outcome(r.status, getattr(r, "reason", None))
    return ay, zeta, outcome


def _vehicle_columns(columns: dict) -> list[str]:
    """The varied config fields that are kernel inputs (numeric ``vehicle.`` fields)."""
    return [
        c
        for c in columns
        if c not in INPUTS and c.startswith("vehicle.") and c.split(".", 1)[1] in VEHICLE_INPUTS
    ]


def _out_of_range(columns: dict, names: list, idx: np.ndarray, docs: dict) -> dict:
    """Per point (index into ``idx``) the schema's message for its first out-of-range field."""
    bad = {}
    for c in names:
        lo, hi = docs[c]["range"]
        vals = np.asarray(columns[c], float)[idx]
        for j in np.flatnonzero(~((vals >= lo) & (vals <= hi))):
            if j not in bad:
                try:
                    schema.check_number(
                        c, float(vals[j]), lo, hi, docs[c]["unit"], error=ConfigError
                    )
                except ConfigError as exc:
                    bad[int(j)] = f"invalid config: {exc}"
    return bad


def _solve_vehicles_fast(prob, veh_points, v, ax, mu, m, batch_size):
    """(a_y*, zeta*, [(status, reason)]) of points each with its own vehicle (fast kernel).

    ``veh_points`` is the points' vehicle with array fields (one value per point). The
    straight-driving screen runs vectorised over the vehicles; the fast solver takes each
    point's vehicle as kernel inputs; the points it cannot certify are solved by Ipopt on
    their own vehicle's problem.
    """
    n = v.size
    ay, zeta = np.full(n, np.nan), np.full(n, np.nan)
    outcome = [("", "")] * n
    names = [f for f in VEHICLE_INPUTS if np.ndim(getattr(veh_points, f))]
    table = np.tile(vehicle_inputs(prob.vehicle), (n, 1))
    for f in names:
        table[:, VEHICLE_INPUTS.index(f)] = getattr(veh_points, f)
    feasible = np.empty(n, bool)
    for s in range(0, n, _SCREEN_SLICE):  # the screen chunks conditions, not vehicle fields
        part = slice(s, s + _SCREEN_SLICE)
        veh_s = dataclasses.replace(
            veh_points, **{f: np.asarray(getattr(veh_points, f))[part] for f in names}
        )
        with np.errstate(all="ignore"):
            feasible[part] = straight_feasible(veh_s, v[part], ax[part], mu[part], m[part])
    bad = np.flatnonzero(~feasible)
    if bad.size:
        sub = dataclasses.replace(
            veh_points, **{f: np.asarray(getattr(veh_points, f))[bad] for f in names}
        )
        why = infeasibility_reasons(sub, v[bad], ax[bad], mu[bad], m[bad])
        for j, reason in zip(bad, why, strict=True):
            outcome[j] = (Status.INFEASIBLE.value, str(reason))
    todo = np.flatnonzero(feasible)
    lo, hi = prob.zeta_bounds
    sol = fast.solve_fast(
        prob,
        v[todo],
        ax[todo],
        mu[todo],
        m[todo],
        np.full(todo.size, lo),
        np.full(todo.size, hi),
        vehicles=table[todo],
    )
    done = todo[sol.certified]
    ay[done], zeta[done] = sol.ay_mps2[sol.certified], sol.zeta[sol.certified]
    status, reason = _fast_status(prob, sol)
    for j, s_, r_ in zip(done, status, reason, strict=True):
        outcome[j] = _outcome(s_, r_)
    for k, veh, p_k in _vehicle_groups(prob, table, names, todo[~sol.certified]):
        a, z, o = _solve_vehicle(p_k, veh, v[k], ax[k], mu[k], m[k], batch_size, "ipopt")
        ay[k], zeta[k] = a, z
        for j, out in zip(k, o, strict=True):
            outcome[j] = out
    return ay, zeta, outcome


def _vehicle_groups(prob, table, names, points):
    """The points grouped by their vehicle: (indices, vehicle, its problem) per distinct row
    of the kernel-input ``table`` (``prob`` itself where no vehicle field varies)."""
    by_vehicle: dict[tuple, list[int]] = {}
    for j in points:
        by_vehicle.setdefault(tuple(table[j]), []).append(int(j))
    for row, members in by_vehicle.items():
        veh = dataclasses.replace(
            prob.vehicle, **{f: float(row[VEHICLE_INPUTS.index(f)]) for f in names}
        )
        p_k = _problem(veh, prob.tyre, prob.zeta_bounds) if names else prob
        yield np.asarray(members), veh, p_k


_ZETA0 = ("ay_zeta0_mps2", "tv_gain_mps2")


def _ay_at_zeta0(prob, vehicle, names, v, ax, mu, m, batch_size, solver) -> np.ndarray:
    """a_y* with the split fixed at zeta = 0 of solved points (NaN where it has none).

    ``vehicle`` is the points' vehicle (array fields ``names``, one value per point): the
    fast kernel takes them per point; the points it does not certify, and all of them with
    ``solver="ipopt"`` or where the fast path does not apply, are swept per vehicle.
    """
    n = v.size
    ay0 = np.full(n, np.nan)
    table = np.tile(vehicle_inputs(prob.vehicle), (n, 1))
    for f in names:
        table[:, VEHICLE_INPUTS.index(f)] = getattr(vehicle, f)
    rest = np.arange(n)
    if names and solver != "ipopt" and fast.covers(prob):
        zero = np.zeros(n)
        sol = fast.solve_fast(prob, v, ax, mu, m, zero, zero, vehicles=table)
        ay0[sol.certified] = sol.ay_mps2[sol.certified]
        rest = np.flatnonzero(~sol.certified)
    for k, _, p_k in _vehicle_groups(prob, table, names, rest):
        r = sweep(p_k, v[k], ax[k], mu[k], m[k], zeta=0.0, batch_size=batch_size, solver=solver)
        good = np.array([Status(_outcome(s_)[0]).is_result for s_ in r.status])
        ay0[k[good]] = np.asarray(r.ay_max_mps2, float)[good]
    return ay0


def _equilibrium(cfg):
    """The equilibrium problem of a config without machine limits (per thread, LRU): a CasADi
    solver is not shared between the threads that solve chunks."""
    from mltd_opt.analysis.cornering.equilibrium import EquilibriumProblem

    case = resolve(cfg)
    key = ("equilibrium", case.vehicle, case.tyre, case.drivetrain)
    cache = getattr(_LOCAL, "problems", None)
    if cache is None:
        cache = _LOCAL.problems = OrderedDict()
    prob = cache.get(key)
    if prob is None:
        prob = cache[key] = EquilibriumProblem(
            case.vehicle, case.tyre, case.drivetrain, machine_limits=False
        )
        while len(cache) > _PROBLEM_CACHE_SIZE:
            cache.popitem(last=False)
    else:
        cache.move_to_end(key)
    return prob


def _solve_equilibrium(out, idx, cfg, cond, outputs) -> None:
    """Fill ``out[idx]`` from the steady-turn equilibrium (``vehicle.turn_model``).

    Each point is one Ipopt solve of :class:`~mltd_opt.analysis.cornering.equilibrium.
    EquilibriumProblem` without the machine limits (as the paper's DOE problem), the same
    solve as ``corner``; T_dm is the equilibrium state's own (its drive force and wheel
    speeds). The other outputs are those of :func:`_vehicle_outputs` at the state's a_y*.
    """
    v, ax, mu, m = cond
    res = sweep(_equilibrium(cfg), v, ax, mu, m)
    out["status"][idx] = [_outcome(s)[0] for s in res.status]
    out["reason"][idx] = list(res.reason)
    out["ay_max_mps2"][idx] = res.ay_max_mps2
    out["zeta_opt"][idx] = res.zeta_opt
    ok = np.flatnonzero(res.ok)
    if ok.size:
        vals = _vehicle_outputs(cfg, v[ok], ax[ok], m[ok], res.ay_max_mps2[ok],
                                res.zeta_opt[ok], outputs)  # fmt: skip
        vals["t_dm_nm"] = res.tdm_nm[ok]
        for k, arr in vals.items():
            out[k][idx[ok]] = arr


def solve_points(
    columns: dict, base: dict, batch_size: int, outputs: tuple, solver: str | None = None
) -> dict:
    """Solve DOE points: a_y*, zeta*, T_dm and the requested outputs, with status and reason.

    Parameters
    ----------
    columns : dict of str to array
        Input columns of the points (``speed_kmh`` [km/h], ``mu`` [-], ``ax_mps2`` [m/s^2],
        ``vehicle.mass_kg`` [kg], then dotted config fields in their own units).
    base : dict
        Base config document the config fields are set in.
    batch_size : int
        Points per vectorised NLP.
    outputs : tuple of str
        Extra output columns (names of :data:`mltd_opt.doe.OUTPUTS`).
    solver : {"fast", "ipopt"}, optional
        The cornering sweep's solver (default: fast where it covers the tyre model).

    Returns
    -------
    dict
        ``status`` and ``reason`` (object arrays; status one of :class:`~mltd_opt.status.Status`),
        ``zeta_opt`` [-], ``ay_max_mps2`` [m/s^2], ``t_dm_nm`` [N m], the outputs and
        ``config_hash`` of each point's vehicle. A point config that fails validation is
        ``infeasible`` with the validation message as its reason.
    """
    n = len(columns["speed_kmh"])
    # km/h -> m/s as a division by MPS_TO_KMH: bit-identical to earlier stores
    v_all = np.asarray(columns["speed_kmh"], float) / MPS_TO_KMH
    mu_all = np.asarray(columns["mu"], float)
    ax_all = np.asarray(columns["ax_mps2"], float)
    m_all = np.asarray(columns[MASS], float)
    out = {
        "status": np.full(n, "", dtype=object),
        "reason": np.full(n, "", dtype=object),
        **{c: np.full(n, np.nan) for c in ("zeta_opt", "ay_max_mps2", "t_dm_nm", *outputs)},
        "config_hash": np.full(n, "", dtype=object),
    }
    cfg_vars = [c for c in columns if c not in INPUTS]
    veh_vars = _vehicle_columns(columns)
    docs = field_docs()
    # the drivetrain's numbers that do not change the kernel vary per point too (not on the
    # equilibrium, whose Ipopt problem holds the drivetrain: there they form groups)
    base_cfg = load_config_dict(copy.deepcopy(base), source="doe base")
    base_case = resolve(base_cfg)
    rest = [c for c in cfg_vars if c not in veh_vars]
    dt_vars = {} if base_case.on_equilibrium else pointwise_fields(
        base_case.config, base_case.drivetrain, rest, docs
    )  # fmt: skip
    bat_vars = battery_fields(rest)  # the pack's: only the domain reads them
    unread = unread_tyre_fields(base_case.config, rest)  # no answer reads them: hashes only
    other_vars = [c for c in rest if c not in dt_vars and c not in bat_vars and c not in unread]
    point_vars = [*veh_vars, *dt_vars, *bat_vars, *unread]
    ints = {c for c in point_vars if docs[c].get("integer")}  # rounded, as a group's
    columns = {**columns, **{c: np.round(np.asarray(columns[c], float)) for c in ints}}
    # points grouped by what changes the model's form (the fields outside the vehicle's
    # and the drivetrain's numbers); each group's vehicles and drivetrains vary per point
    groups: dict[tuple, list[int]] = {}
    for i in range(n):
        groups.setdefault(tuple(float(columns[c][i]) for c in other_vars), []).append(i)
    for key, members in groups.items():
        idx = np.asarray(members)
        doc = copy.deepcopy(base)
        for c, val in zip(other_vars, key, strict=True):
            sec, fld = c.split(".", 1)
            doc[sec][fld] = int(round(val)) if docs[c].get("integer") else float(val)
        try:
            cfg = load_config_dict(doc, source="doe point")
        except ConfigError as exc:
            out["status"][idx] = Status.INFEASIBLE.value
            out["reason"][idx] = f"invalid config: {exc}"
            continue
        bad = _out_of_range(columns, point_vars, idx, docs)
        if bad:
            j = np.fromiter(bad, int)
            out["status"][idx[j]] = Status.INFEASIBLE.value
            out["reason"][idx[j]] = list(bad.values())
            idx = np.delete(idx, j)
        if not idx.size:
            continue
        cfg_doc = config_to_dict(cfg)
        case = resolve(cfg)
        prob = _problem(
            dataclasses.replace(cfg.vehicle, mass_kg=_KEY_MASS), case.tyre, case.zeta_bounds
        )
        vals = {c.split(".", 1)[1]: np.asarray(columns[c], float)[idx] for c in veh_vars}
        dvals = {leaf: np.asarray(columns[c], float)[idx] for c, leaf in dt_vars.items()}
        bvals = {f: np.asarray(columns[c], float)[idx] for c, f in bat_vars.items()}
        vehicle = dataclasses.replace(cfg.vehicle, **vals)  # one value per point
        dt_points = points_drivetrain(case.drivetrain, dvals)
        gt_points = points_gear_train(case.config, case.drivetrain, dt_points)

        def point_config(j, idx=idx, doc=doc):
            d = copy.deepcopy(doc)
            for c in point_vars:
                sec, fld = c.split(".", 1)
                val = float(columns[c][idx[j]])
                d[sec][fld] = int(val) if c in ints else val
            return load_config_dict(d, source="doe point")

        why = domain_reasons(
            case, vehicle, dt_points, gt_points, v_all[idx], m_all[idx], point_config, bvals
        )
        outside = why != ""
        out["status"][idx[outside]] = Status.INFEASIBLE.value
        out["reason"][idx[outside]] = why[outside]
        keep = ~outside
        idx = idx[keep]
        if idx.size == 0:
            continue
        vals = {f: a[keep] for f, a in vals.items()}
        dvals = {f: a[keep] for f, a in dvals.items()}
        vehicle = dataclasses.replace(cfg.vehicle, **vals)  # one value per point
        v, ax, mu, m = v_all[idx], ax_all[idx], mu_all[idx], m_all[idx]
        out["config_hash"][idx] = point_hashes(
            cfg_doc,
            {c: np.asarray(columns[c], int if c in ints else float)[idx] for c in point_vars},
        )
        if case.on_equilibrium:  # Ipopt on each point's own vehicle
            rows = np.column_stack([vals[f] for f in vals]) if vals else np.zeros((idx.size, 0))
            by_row: dict[tuple, list[int]] = {}
            for j, row in enumerate(map(tuple, rows)):
                by_row.setdefault(row, []).append(j)
            for row, part in by_row.items():
                k = np.asarray(part)
                veh_k = dataclasses.replace(cfg.vehicle, **dict(zip(vals, row, strict=True)))
                cfg_k = dataclasses.replace(cfg, vehicle=veh_k)
                _solve_equilibrium(out, idx[k], cfg_k, (v[k], ax[k], mu[k], m[k]), outputs)
            continue
        if vals and solver != "ipopt" and fast.covers(prob):
            ay, zeta, outcome = _solve_vehicles_fast(prob, vehicle, v, ax, mu, m, batch_size)
        else:
            ay, zeta = np.full(idx.size, np.nan), np.full(idx.size, np.nan)
            outcome = [("", "")] * idx.size
            rows = np.column_stack([vals[f] for f in vals]) if vals else np.zeros((idx.size, 0))
            by_vehicle: dict[tuple, list[int]] = {}
            for j, row in enumerate(map(tuple, rows)):
                by_vehicle.setdefault(row, []).append(j)
            for row, part in by_vehicle.items():
                k = np.asarray(part)
                veh = dataclasses.replace(cfg.vehicle, **dict(zip(vals, row, strict=True)))
                p_k = (
                    prob
                    if not vals
                    else _problem(
                        dataclasses.replace(veh, mass_kg=_KEY_MASS), case.tyre, case.zeta_bounds
                    )
                )
                a, z, o = _solve_vehicle(p_k, veh, v[k], ax[k], mu[k], m[k], batch_size, solver)
                ay[k], zeta[k] = a, z
                for jj, oo in zip(k, o, strict=True):
                    outcome[jj] = oo
        out["status"][idx] = [s for s, _ in outcome]
        out["reason"][idx] = [r for _, r in outcome]
        out["ay_max_mps2"][idx] = ay
        out["zeta_opt"][idx] = zeta
        ok = np.flatnonzero([Status(s).is_result for s, _ in outcome])
        if ok.size:
            veh_ok = dataclasses.replace(cfg.vehicle, **{f: a[ok] for f, a in vals.items()})
            res = _vehicle_outputs(
                cfg, v[ok], ax[ok], m[ok], ay[ok], zeta[ok], outputs, veh_ok,
                {f: a[ok] for f, a in dvals.items()},
            )  # fmt: skip
            for k, arr in res.items():
                out[k][idx[ok]] = arr
            if set(_ZETA0) & set(outputs):
                names = list(vals)
                ay0 = _ay_at_zeta0(
                    prob, veh_ok, names, v[ok], ax[ok], mu[ok], m[ok], batch_size, solver
                )
                if "ay_zeta0_mps2" in outputs:
                    out["ay_zeta0_mps2"][idx[ok]] = ay0
                if "tv_gain_mps2" in outputs:
                    out["tv_gain_mps2"][idx[ok]] = ay[ok] - ay0
    return out


def solve_chunk(task: dict) -> dict:
    """Solve one chunk (the function a worker runs; module-level so it pickles by name).

    Parameters
    ----------
    task : dict
        ``chunk_id``, ``columns`` (input columns of the chunk's points), ``base`` (base config
        document), ``batch_size`` and ``outputs``.

    Returns
    -------
    dict
        ``{"chunk_id", "columns": {status, reason, zeta_opt, ...}, "seconds"}``. A point that
        has no solution is a status, not an exception; an exception (a bug, memory) propagates
        to the executor, which retries the chunk and reports it if it keeps failing.
    """
    t0 = time.perf_counter()
    cols = solve_points(task["columns"], task["base"], task["batch_size"], task["outputs"])
    return {"chunk_id": task["chunk_id"], "columns": cols, "seconds": time.perf_counter() - t0}
