"""A DOE over any numeric vehicle field runs on the fast path's one kernel (issue 26, item 2)."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from mltd_opt import doe
from mltd_opt.analysis import cornering
from mltd_opt.analysis.cornering import fast_kernel
from mltd_opt.config import config_to_dict, load_config_dict
from mltd_opt.doe import solve
from tests.conftest import TIGHT_IPOPT

pq = pytest.importorskip("pyarrow.parquet")
needs_cc = pytest.mark.skipif(fast_kernel.c_compiler() is None, reason="no C compiler")

TIGHT = TIGHT_IPOPT
SIX = {
    "vehicle.cg_height_m": [0.45, 0.65],
    "vehicle.track_m": [1.40, 1.70],
    "vehicle.cg_to_front_axle_m": [0.95, 1.25],
    "vehicle.cg_to_rear_axle_m": [1.45, 1.75],
    "vehicle.roll_stiffness_front_nm_per_rad": [3.0e4, 1.2e5],
    "vehicle.roll_stiffness_rear_nm_per_rad": [2.0e4, 9.0e4],
}


def _spec(n=32, **variables):
    return {
        "name": "vehicle fields",
        "sampler": "sobol",
        "n": n,
        "chunk_size": 16,
        "fixed": {"vehicle.turn_model": "paper"},  # mechanics test; the model is not under test
        "outputs": ["turn_radius_m"],
        "variables": {
            "speed_kmh": {"bounds": [30.0, 120.0]},
            "mu": {"bounds": [0.6, 1.1]},
            **{k: {"bounds": b} for k, b in SIX.items()},
            **variables,
        },
    }


def _columns(table):
    return {c: table.column(c).to_numpy(zero_copy_only=False) for c in table.column_names}


def _point_config(base, cols, i, fields):
    doc = copy.deepcopy(base)
    for f in fields:
        sec, fld = f.split(".", 1)
        doc[sec][fld] = float(cols[f][i])
    return load_config_dict(doc)


@needs_cc
def test_a_doe_over_six_vehicle_fields_is_each_points_own_optimum(tmp_path):
    """Each point of a Sobol DOE over the CG height, track, axle distances and roll
    stiffnesses is Ipopt's optimum (tight) on that point's own config, and its
    config_hash is that config's; the run compiles no kernel (guards issue 26: one kernel
    compiled per point, about 1 point/s)."""
    fast_kernel.compiled(fast_kernel.Structure(True, None, False))  # the one kernel
    before = fast_kernel.compiled.cache_info().misses
    spec = doe.load_spec(_spec())
    run = doe.run_doe(spec, tmp_path / "out", scheduler="serial", progress=False)
    assert run.complete and run.status_counts["ok"] + run.status_counts["limited"] == 32
    assert fast_kernel.compiled.cache_info().misses == before
    cols = _columns(doe.load_results(tmp_path / "out"))
    assert len(set(cols["config_hash"])) == 32  # every point its own vehicle
    for i in (0, 5, 17, 30):
        cfg = _point_config(spec.base, cols, i, SIX)
        assert cols["config_hash"][i] == doe.config_hash(config_to_dict(cfg), drop_mass=True)
        r = cornering.CorneringProblem(cfg.vehicle, ipopt_options=TIGHT).solve(
            cols["speed_kmh"][i] / 3.6,
            cols["ax_mps2"][i],
            cols["mu"][i],
            cols["vehicle.mass_kg"][i],
            sensitivities=False,
        )
        assert str(r.status) == cols["status"][i]
        assert cols["ay_max_mps2"][i] == pytest.approx(r.ay_max_mps2, abs=1e-7)
        assert cols["turn_radius_m"][i] == pytest.approx(r.turn_radius_m, rel=1e-7)


@needs_cc
def test_vehicle_fields_and_a_gear_field_group_by_the_gear_field_only(tmp_path):
    """With a vehicle field and a gear-train field varied, the points' T_dm follows each
    point's own gear train and a_y* each point's own vehicle (Ipopt on the point's config)."""
    spec = doe.load_spec(
        _spec(
            n=16,
            **{"gear_train.motor_ratio": {"levels": [6.0, 7.94]}},
        )
    )
    doe.run_doe(spec, tmp_path / "out", scheduler="serial", progress=False)
    cols = _columns(doe.load_results(tmp_path / "out"))
    assert set(cols["gear_train.motor_ratio"]) == {6.0, 7.94}
    for i in (1, 6, 11):
        cfg = _point_config(spec.base, cols, i, [*SIX, "gear_train.motor_ratio"])
        prob = cornering.CorneringProblem(cfg.vehicle, cfg.gear_train, ipopt_options=TIGHT)
        r = prob.solve(cols["speed_kmh"][i] / 3.6, 0.0, cols["mu"][i], cols["vehicle.mass_kg"][i])
        assert cols["ay_max_mps2"][i] == pytest.approx(r.ay_max_mps2, abs=1e-7)
        assert cols["t_dm_nm"][i] == pytest.approx(r.tdm_nm, abs=1e-4)


def test_a_point_outside_a_fields_range_is_infeasible_naming_it():
    """A point whose vehicle field is outside the schema's range (here the CG height 2.5 m,
    range [0.1, 2]) is ``infeasible`` with the schema's message naming the field and its
    range; the other points of its group are solved."""
    spec = doe.load_spec(_spec())
    cols = {
        "speed_kmh": np.array([60.0, 60.0]),
        "mu": np.array([1.0, 1.0]),
        "ax_mps2": np.zeros(2),
        "vehicle.mass_kg": np.full(2, 1500.0),
        "vehicle.cg_height_m": np.array([0.5, 2.5]),
    }
    out = solve.solve_points(cols, spec.base, 64, ())
    assert list(out["status"]) == ["ok", "infeasible"]
    assert "vehicle.cg_height_m" in out["reason"][1] and "2.5" in out["reason"][1]
    assert "[0.1, 2]" in out["reason"][1]


def test_ipopt_solver_solves_each_vehicle_and_agrees_with_the_fast_path():
    """solver='ipopt' (per vehicle, no kernel) and the default (one kernel, per-point
    vehicles) give the same a_y* to Ipopt's tolerance on a few vehicles."""
    spec = doe.load_spec(_spec())
    rng = np.random.default_rng(3)
    n = 6
    cols = {
        "speed_kmh": rng.uniform(40.0, 100.0, n),
        "mu": rng.uniform(0.7, 1.1, n),
        "ax_mps2": np.zeros(n),
        "vehicle.mass_kg": np.full(n, 1500.0),
        "vehicle.cg_height_m": rng.uniform(0.45, 0.65, n),
        "vehicle.track_m": rng.uniform(1.4, 1.7, n),
    }
    a = solve.solve_points(cols, spec.base, 64, ())
    b = solve.solve_points(cols, spec.base, 64, (), solver="ipopt")
    assert list(a["status"]) == list(b["status"])
    assert set(a["status"]) <= {"ok", "limited"}
    assert np.allclose(a["ay_max_mps2"], b["ay_max_mps2"], atol=2e-7, rtol=0)


@pytest.mark.parametrize("solver", [None, "ipopt"])
def test_tv_gain_is_the_optimum_less_the_one_at_zeta_zero(solver):
    """tv_gain_mps2 = a_y* - a_y*(zeta = 0), with a_y*(zeta = 0) Ipopt's fixed-zeta optimum
    of each point's own car (both the fast path's per-point vehicles and solver='ipopt')."""
    spec = doe.load_spec(_spec())
    cols = {
        "speed_kmh": np.array([50.0, 80.0, 110.0]),
        "mu": np.array([1.0, 0.8, 1.1]),
        "ax_mps2": np.zeros(3),
        "vehicle.mass_kg": np.full(3, 1500.0),
        "vehicle.track_m": np.array([1.45, 1.55, 1.65]),
    }
    out = solve.solve_points(cols, spec.base, 64, ("ay_zeta0_mps2", "tv_gain_mps2"), solver)
    # the fast path is exact; Ipopt at its default tol 1e-10 stops ~1e-7 off in a_y*
    tol = 1e-7 if solver is None else 5e-7
    for i in range(3):
        cfg = _point_config(spec.base, cols, i, ["vehicle.track_m"])
        prob = cornering.CorneringProblem(cfg.vehicle, ipopt_options=TIGHT)
        args = (cols["speed_kmh"][i] / 3.6, 0.0, cols["mu"][i], 1500.0)
        free, fixed = prob.solve(*args), prob.solve(*args, zeta=0.0)
        assert out["ay_zeta0_mps2"][i] == pytest.approx(fixed.ay_max_mps2, abs=tol)
        gain = free.ay_max_mps2 - fixed.ay_max_mps2
        assert out["tv_gain_mps2"][i] == pytest.approx(gain, abs=2 * tol) and gain > 0


def test_a_chunk_larger_than_the_screens_slice_is_screened_per_point():
    """A chunk of 70,000 points with per-point vehicles (more than the straight-driving
    screen's slices): each point is screened with its own car (regression: the screen
    chunked the conditions but not the vehicle fields, a shape error past 65,536 points).
    Half the points ask a drive force above the front axle's grip (a_x = 9 m/s^2 > mu g at mu
    = 0.5): those are infeasible with the screen's reason, the rest are solved."""
    spec = doe.load_spec(_spec())
    n = 70_000
    rng = np.random.default_rng(0)
    hard = np.arange(n) % 2 == 0
    cols = {
        "speed_kmh": np.full(n, 60.0),
        "mu": np.where(hard, 0.5, 1.0),
        "ax_mps2": np.where(hard, 9.0, 0.0),
        "vehicle.mass_kg": np.full(n, 1500.0),
        "vehicle.cg_height_m": rng.uniform(0.45, 0.65, n),
    }
    out = solve.solve_points(cols, spec.base, 256, ())
    assert set(out["status"][hard]) == {"infeasible"}
    assert all(r.startswith("drive force above grip") for r in out["reason"][hard][:50])
    assert set(out["status"][~hard]) <= {"ok", "limited"}
