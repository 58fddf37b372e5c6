"""A DOE over the drivetrain's numbers runs in one group at the fast path's speed (issue 26,
item 2): the gear ratio and a machine rating vary per point, the domain (top speed) and T_dm
are computed for every point at once, and each point answers as its own config does alone."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mltd_opt.analysis import cornering
from mltd_opt.analysis.cornering import fast_kernel
from mltd_opt.analysis.performance import LOW_SOC, LongitudinalDrive, battery_limit_w
from mltd_opt.case import resolve
from mltd_opt.config import config_to_dict, load_config, paper_case_path
from mltd_opt.doe import solve
from mltd_opt.doe.pointwise import points_drivetrain, points_gear_train
from mltd_opt.drivetrain import mltd as mgt
from mltd_opt.units import KMH_TO_MPS, RPM_TO_RADPS
from mltd_opt.vehicle import road_loads, turn_geometry
from tests.conftest import solve_points_counting_groups

needs_cc = pytest.mark.skipif(fast_kernel.c_compiler() is None, reason="no C compiler")

R_M, P_KW = "gear_train.motor_ratio", "traction_motor.rated_power_kw"


@pytest.fixture(scope="module")
def base():
    """The paper's car on the paper's turn model (the fast path's)."""
    return load_config(paper_case_path()).replace(vehicle__turn_model="paper")


def _columns(n, seed=26):
    """Speeds 60-190 km/h with r_m 6-12 and M's power 40-120 kW: the top speed is M's speed
    (high r_m), the road load (low power) or above every point (low r_m, high power)."""
    rng = np.random.default_rng(seed)
    return {
        "speed_kmh": rng.uniform(60.0, 190.0, n),
        "mu": rng.uniform(0.5, 1.1, n),
        "ax_mps2": np.zeros(n),
        "vehicle.mass_kg": rng.uniform(1300.0, 1900.0, n),
        R_M: rng.uniform(6.0, 12.0, n),
        P_KW: rng.uniform(40.0, 120.0, n),
    }


def _point_config(base, cols, i):
    return base.replace(
        gear_train__motor_ratio=float(cols[R_M][i]),
        traction_motor__rated_power_kw=float(cols[P_KW][i]),
    )


@pytest.fixture(scope="module")
def run(base):
    """A 40-point DOE over r_m, M's power, mass, mu and speed, counting the groups."""
    cols = _columns(40)
    out, groups = solve_points_counting_groups(cols, base, ("omega_m_rpm",))
    return cols, out, groups


@needs_cc
def test_each_point_answers_as_its_own_config_does_alone(base, run):
    """Point by point the status, a_y*, zeta*, T_dm and the domain's verdict are those of the
    point's config resolved alone: ``corner``'s path (``max_lateral_acceleration`` without
    machine limits: its domain check from the case's own top speed, a root solve by brentq)
    for the status and the reason, the point's config alone through the DOE (one group, no
    field varied) for a_y* and zeta* to 1e-10, Ipopt to its tolerance, and T_dm by eq 20 on
    the point's own scalar gear train at the DOE's zeta*."""
    cols, out, _ = run
    assert {"ok", "infeasible"} <= set(out["status"])  # the design splits the points
    above = 0
    for i in range(len(cols["speed_kmh"])):
        cfg = _point_config(base, cols, i)
        v, mu, m = cols["speed_kmh"][i] * KMH_TO_MPS, cols["mu"][i], cols["vehicle.mass_kg"][i]
        ref = cornering.max_lateral_acceleration(cfg, v, 0.0, mu, mass_kg=m, machine_limits=False)
        assert out["status"][i] == str(ref.status), (i, out["reason"][i], ref.reason)
        if out["status"][i] == "infeasible":
            assert f"{out['reason'][i]} (not solved)" == ref.reason
            above += "above the car's top speed" in ref.reason
            continue
        alone = {k: np.asarray(c)[[i]] for k, c in cols.items() if k not in (R_M, P_KW)}
        one = solve.solve_points(alone, config_to_dict(cfg), 64, ())
        assert one["status"][0] == out["status"][i]
        assert out["ay_max_mps2"][i] == pytest.approx(one["ay_max_mps2"][0], abs=1e-10)
        assert out["zeta_opt"][i] == pytest.approx(one["zeta_opt"][0], abs=1e-10)
        assert out["ay_max_mps2"][i] == pytest.approx(ref.ay_max_mps2, rel=1e-6)
        # T_dm and M's speed by eq 20 and eqs 13-14 on the point's own (scalar) gear train
        case = resolve(cfg)
        veh = dataclasses.replace(cfg.vehicle, mass_kg=m)
        f_r = float(road_loads(veh, v, 0.0).tractive) * veh.wheel_radius_m
        t_m0 = case.drivetrain.neutral_motor_torque(f_r)
        zeta = out["zeta_opt"][i]
        t_dm = float(mgt.dm_torque_for_zeta(cfg.gear_train, zeta, t_m0))
        assert out["t_dm_nm"][i] == pytest.approx(t_dm, rel=1e-10, abs=1e-9)
        assert out["t_dm_nm"][i] == pytest.approx(ref.tdm_nm, rel=1e-3, abs=0.05)
        geo = turn_geometry(veh, v, out["ay_max_mps2"][i])
        op = mgt.operating_point(cfg.gear_train, geo.omega_wl, geo.omega_wr, t_m0, zeta)
        assert out["omega_m_rpm"][i] == pytest.approx(op.omega_m / RPM_TO_RADPS, rel=1e-12)
    assert above >= 3  # points above their own car's top speed are among them


def test_a_drivetrain_field_doe_is_one_group(run):
    """The 40 points with 40 gear ratios and 40 motor powers are one group (one config built,
    one case, one domain check for all): regression, each value was its own group (~17 ms a
    point: a config, a case and a top-speed root solve per point)."""
    _, out, groups = run
    assert groups == [40]
    assert len(set(out["config_hash"][out["config_hash"] != ""])) == np.sum(
        out["config_hash"] != ""
    )  # every solved point is its own config


@needs_cc
def test_no_kernel_is_compiled_for_drivetrain_values(base):
    """The drivetrain's numbers are no kernel input of the DOE's problem: a DOE over them
    compiles nothing once the kernel exists."""
    cols = _columns(16, seed=3)
    solve.solve_points(cols, config_to_dict(base), 64, ())  # the kernel (compiled once)
    before = fast_kernel.compiled.cache_info().misses
    solve.solve_points(_columns(16, seed=4), config_to_dict(base), 64, ())
    assert fast_kernel.compiled.cache_info().misses == before


@pytest.mark.parametrize("kind", ["mltd", "clutch_tvd", "twin_motor"])
def test_top_speed_per_point_is_each_configs_own(base, kind):
    """LongitudinalDrive.top_speed_per_point over array ratings and ratios equals each
    config's own top speed (``resolve(cfg).domain``: brentq to 1e-10 m/s) to 1e-9, with the
    same limit, for M's speed, the road load and, for the clutch kind, M's scaled envelope."""
    cfg0 = base if kind == "mltd" else base.replace(drivetrain__kind=kind)
    case0 = resolve(cfg0)
    field = "gear" if kind == "mltd" else "params"
    leaf = f"{field}.motor_ratio"
    r_m = np.array([5.0, 7.94, 9.0, 12.0, 7.94, 6.5])
    p_kw = np.array([80.0, 80.0, 30.0, 120.0, 25.0, 200.0])
    m = np.array([1600.0, 1900.0, 1300.0, 1600.0, 1800.0, 1400.0])
    has_m = "m" in case0.drivetrain.electric_machines
    dvals = {leaf: r_m, **({"traction.rated_power_kw": p_kw} if has_m else {})}
    if kind == "twin_motor":  # its machines are scaled Leaf motors: vary their torque scale
        dvals = {leaf: r_m, "params.motor_torque_scale": p_kw / 100.0}
    pts = points_drivetrain(case0.drivetrain, dvals)
    gt = points_gear_train(case0.config, case0.drivetrain, pts)
    veh = dataclasses.replace(cfg0.vehicle, mass_kg=m)
    drive = LongitudinalDrive.of_drivetrain(
        veh, pts, gt, battery_limit_w(case0.battery, LOW_SOC), mu=1.1
    )
    top_kmh, limit = drive.top_speed_per_point()
    limits = set()
    for i in range(r_m.size):
        if kind == "mltd":
            cfg = cfg0.replace(
                gear_train__motor_ratio=r_m[i], traction_motor__rated_power_kw=p_kw[i]
            )
        elif kind == "twin_motor":
            cfg = cfg0.replace(
                drivetrain__motor_ratio=r_m[i], drivetrain__motor_torque_scale=p_kw[i] / 100
            )
        else:
            cfg = cfg0.replace(
                drivetrain__motor_ratio=r_m[i], traction_motor__rated_power_kw=p_kw[i]
            )
        cfg = cfg.replace(vehicle__mass_kg=m[i])
        ref = LongitudinalDrive.of_case(cfg).top_speed()
        assert top_kmh[i] == pytest.approx(ref[0], rel=1e-9)
        assert limit[i] == ref[1]
        limits.add(ref[1].split(" ")[1])
    assert limits == {"speed", "force"}  # both branches of the top speed are exercised


def test_a_car_that_cannot_hold_speed_is_infeasible_with_the_cases_message(base):
    """A point whose M (1.5 kW) cannot hold 45 km/h has no top speed: ``resolve`` of its
    config refuses it (ValueError naming traction_motor.rated_power_kw); the DOE makes it
    ``infeasible`` with that message, and solves the other point of its group."""
    cols = {
        "speed_kmh": np.array([60.0, 60.0]),
        "mu": np.array([1.0, 1.0]),
        "ax_mps2": np.zeros(2),
        "vehicle.mass_kg": np.full(2, 1600.0),
        P_KW: np.array([80.0, 1.5]),
    }
    with pytest.raises(ValueError, match="rated_power_kw") as exc:
        _ = resolve(base.replace(traction_motor__rated_power_kw=1.5)).domain
    out = solve.solve_points(cols, config_to_dict(base), 64, ())
    assert out["status"][1] == "infeasible" and out["reason"][1] == f"invalid config: {exc.value}"
    assert out["status"][0] in ("ok", "limited")


def test_machine_envelopes_are_the_machines_own(base):
    """The per-point envelopes are those of the machines each point's config builds: the
    DM's scale factors and M's ratings (each over symbols, evaluated at every point at
    once), to 1e-12."""
    from mltd_opt.doe.pointwise import machine_envelopes

    dt = resolve(base).drivetrain
    ts, ss = np.array([0.3, 0.8, 1.7]), np.array([0.2, 0.25, 0.9])
    env = machine_envelopes(dt, {"dm.torque_scale": ts, "dm.speed_scale": ss})
    power = np.array([35.0, 80.0, 35.0])
    env_m = machine_envelopes(dt, {"traction.rated_power_kw": power})
    for i in range(3):
        cfg = base.replace(
            distributing_motor__torque_scale=ts[i], distributing_motor__speed_scale=ss[i]
        )
        own = resolve(cfg).drivetrain.electric_machines["dm"]
        m = resolve(base.replace(traction_motor__rated_power_kw=power[i])).drivetrain
        for q in ("peak_torque_nm", "rated_power_w", "max_speed_radps"):
            assert getattr(env["dm"], q)[i] == pytest.approx(float(getattr(own, q)), rel=1e-12)
            got, want = getattr(env_m["m"], q)[i], float(getattr(m.electric_machines["m"], q))
            assert got == pytest.approx(want, rel=1e-12)


def test_the_dms_top_speed_bounds_a_doe_over_vehicle_fields(base):
    """Regression: with vehicle fields varied per point the DOE's domain read M's top speed
    alone (and the group's battery and axle) and answered ``ok`` at 190 km/h where the DM's
    top speed (186.6 km/h at r_m = 5 and 120 kW) makes ``corner`` answer ``infeasible``. Now
    the domain is each point's whole longitudinal model: corner's verdict and reason."""
    cfg = base.replace(gear_train__motor_ratio=5.0, traction_motor__rated_power_kw=120.0)
    cols = {
        "speed_kmh": np.array([180.0, 190.0, 190.0]),
        "mu": np.full(3, 1.0),
        "ax_mps2": np.zeros(3),
        "vehicle.mass_kg": np.full(3, 1600.0),
        "vehicle.cg_height_m": np.array([0.5, 0.5, 0.6]),
    }
    out = solve.solve_points(cols, config_to_dict(cfg), 64, ())
    for i in range(3):
        own = cfg.replace(vehicle__cg_height_m=float(cols["vehicle.cg_height_m"][i]))
        v = cols["speed_kmh"][i] * KMH_TO_MPS
        ref = cornering.max_lateral_acceleration(own, v, 0.0, 1.0, machine_limits=False)
        assert out["status"][i] == str(ref.status)
        if i:
            assert "DM top speed" in ref.reason and f"{out['reason'][i]} (not solved)" == ref.reason
