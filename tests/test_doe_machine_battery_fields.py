"""A DOE over M's ratings and the battery's fields runs in one group (issue 26, item 2): M's
envelope is built once over symbols and evaluated at every point, the pack's power limit is
its closed form per point, and each point answers as its own config does alone."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mltd_opt.analysis import cornering
from mltd_opt.analysis.cornering import fast_kernel
from mltd_opt.analysis.performance import LOW_SOC, battery_limit_w
from mltd_opt.case import resolve
from mltd_opt.config import config_to_dict, load_config, paper_case_path
from mltd_opt.doe import config_hash, solve
from mltd_opt.doe.domain import pack_power_limits_w
from mltd_opt.doe.pointwise import machine_envelopes
from mltd_opt.drivetrain import mltd as mgt
from mltd_opt.units import KMH_TO_MPS
from mltd_opt.vehicle import road_loads
from tests.conftest import solve_points_counting_groups

needs_cc = pytest.mark.skipif(fast_kernel.c_compiler() is None, reason="no C compiler")

P_KW, T_NM = "traction_motor.rated_power_kw", "traction_motor.max_torque_nm"
R_MG, N_P = "battery.motor_resistance_ohm", "battery.cells_in_parallel"


@pytest.fixture(scope="module")
def base():
    """The paper's car on the paper's turn model (the fast path's)."""
    return load_config(paper_case_path()).replace(vehicle__turn_model="paper")


def _columns(n, seed=6):
    """Speeds 60-190 km/h, M's power 40-160 kW and torque 200-400 N m, R_mg 0-1 ohm and
    2-30 cells in parallel: the top speed is M's speed, M's force, or the battery's (a pack
    of few parallel cells or a large R_mg delivers less than M's power), or above every point.
    """
    rng = np.random.default_rng(seed)
    return {
        "speed_kmh": rng.uniform(60.0, 190.0, n),
        "mu": rng.uniform(0.5, 1.1, n),
        "ax_mps2": np.zeros(n),
        "vehicle.mass_kg": rng.uniform(1300.0, 1900.0, n),
        P_KW: rng.uniform(40.0, 160.0, n),
        T_NM: rng.uniform(200.0, 400.0, n),
        R_MG: rng.uniform(0.0, 1.0, n),
        N_P: np.round(rng.uniform(2.0, 30.0, n)),
    }


def _point_config(base, cols, i):
    return base.replace(
        traction_motor__rated_power_kw=float(cols[P_KW][i]),
        traction_motor__max_torque_nm=float(cols[T_NM][i]),
        battery__motor_resistance_ohm=float(cols[R_MG][i]),
        battery__cells_in_parallel=int(cols[N_P][i]),
    )


@pytest.fixture(scope="module")
def run(base):
    """A 24-point DOE over M's power and torque, R_mg, n_p, mass, mu and speed, counting
    the groups (the calls of the domain check, one per group)."""
    cols = _columns(24)
    out, groups = solve_points_counting_groups(cols, base, ())
    return cols, out, groups


@needs_cc
def test_each_point_answers_as_its_own_config_does_alone(base, run):
    """Point by point: status and reason are ``corner``'s on the point's own config
    (``max_lateral_acceleration`` without machine limits: the case's own top speed, its
    pack's limit, brentq); a_y*, zeta* and T_dm are those of the point's config alone
    through the fast kernel (no field varied) to 1e-10; a_y* is Ipopt's to its tolerance;
    T_dm is eq 20 on the point's config at the DOE's zeta*. Some points are above a top
    speed the battery sets (so the pack's fields reach the domain)."""
    cols, out, _ = run
    assert {"ok", "infeasible"} <= set(out["status"])
    limits = set()
    for i in range(len(cols["speed_kmh"])):
        cfg = _point_config(base, cols, i)
        v, mu, m = cols["speed_kmh"][i] * KMH_TO_MPS, cols["mu"][i], cols["vehicle.mass_kg"][i]
        ref = cornering.max_lateral_acceleration(cfg, v, 0.0, mu, mass_kg=m, machine_limits=False)
        assert out["status"][i] == str(ref.status), (i, out["reason"][i], ref.reason)
        limits.add(resolve(cfg.replace(vehicle__mass_kg=m)).domain.top_speed_limited_by)
        if out["status"][i] == "infeasible":
            assert f"{out['reason'][i]} (not solved)" == ref.reason
            continue
        alone = {k: np.asarray(c)[[i]] for k, c in cols.items() if k not in (P_KW, T_NM, R_MG, N_P)}
        one = solve.solve_points(alone, config_to_dict(cfg), 64, ())
        assert one["status"][0] == out["status"][i]
        assert out["ay_max_mps2"][i] == pytest.approx(one["ay_max_mps2"][0], abs=1e-10)
        assert out["zeta_opt"][i] == pytest.approx(one["zeta_opt"][0], abs=1e-10)
        assert out["t_dm_nm"][i] == pytest.approx(one["t_dm_nm"][0], abs=1e-10)
        assert out["ay_max_mps2"][i] == pytest.approx(ref.ay_max_mps2, rel=1e-6)
        veh = dataclasses.replace(cfg.vehicle, mass_kg=m)
        t_m0 = resolve(cfg).drivetrain.neutral_motor_torque(
            float(road_loads(veh, v, 0.0).tractive) * veh.wheel_radius_m
        )
        t_dm = float(mgt.dm_torque_for_zeta(cfg.gear_train, out["zeta_opt"][i], t_m0))
        assert out["t_dm_nm"][i] == pytest.approx(t_dm, rel=1e-10, abs=1e-9)
    assert any("battery" in str(x) for x in limits), limits  # the pack sets some top speeds
    assert any("(battery force (road load))" in r for r in out["reason"])  # and refuses


def test_m_ratings_and_battery_fields_are_one_group(run):
    """24 points with 24 values each of M's power and torque, R_mg and n_p are one group (one
    config, one case, one domain check): regression, each battery value was its own group
    (~10 ms CPU a point over R_mg) and M's envelope was built per distinct rating (~0.55
    ms). Every solved point is its own config (its hash)."""
    _, out, groups = run
    assert groups == [24]
    solved = out["config_hash"][out["config_hash"] != ""]
    assert len(set(solved)) == solved.size


def test_the_hash_of_a_point_is_its_configs_own(base, run):
    """Regression: a point's config_hash is ``config_hash`` of its own config, integer
    fields (the cell count) written as the config writes them (an int, not 12.0)."""
    cols, out, _ = run
    for i in np.flatnonzero(out["config_hash"] != ""):
        cfg = _point_config(base, cols, i)
        assert out["config_hash"][i] == config_hash(config_to_dict(cfg), drop_mass=True)


def test_pack_power_limits_are_each_packs_own(base):
    """The per-point closed form equals each config's own pack (its method through
    ``resolve(cfg).battery``) to 1e-12, for n_s, n_p, R_mg and C varied together."""
    n_s = np.array([96.0, 40.0, 200.0, 12.0])
    n_p = np.array([18.0, 1.0, 30.0, 7.0])
    r_mg = np.array([0.002, 0.0, 0.9, 0.3])
    cap = np.array([6.0, 2.0, 40.0, 0.5])
    got = pack_power_limits_w(
        resolve(base).battery,
        {"n_series": n_s, "n_parallel": n_p, "r_mg_ohm": r_mg, "cell_capacity_ah": cap},
        LOW_SOC,
    )
    for i in range(n_s.size):
        cfg = base.replace(
            battery__cells_in_series=int(n_s[i]),
            battery__cells_in_parallel=int(n_p[i]),
            battery__motor_resistance_ohm=float(r_mg[i]),
            battery__cell_capacity_ah=float(cap[i]),
        )
        want = battery_limit_w(resolve(cfg).battery, LOW_SOC)
        assert got[i] == pytest.approx(want, rel=1e-12)
    assert pack_power_limits_w(resolve(base).battery, {}, LOW_SOC) == battery_limit_w(
        resolve(base).battery, LOW_SOC
    )


def test_m_envelope_over_its_ratings_is_ms_own(base):
    """M's envelope over its three ratings (built once over symbols, evaluated per point)
    equals the machine each point's config builds, to 1e-12, for both loss models of M; a
    loss-only field (M's inverter efficiency under ``leaf_motorcad``) leaves it unchanged."""
    for model in ("leaf_tables", "leaf_motorcad"):
        cfg0 = base.replace(traction_motor__model=model)
        dt = resolve(cfg0).drivetrain
        t = np.array([200.0, 280.0, 410.0])
        p = np.array([35.0, 80.0, 150.0])
        n = np.array([8000.0, 10500.0, 14000.0])
        eta = np.array([0.9, 0.95, 0.99])
        env = machine_envelopes(
            dt,
            {
                "traction.max_torque_nm": t,
                "traction.rated_power_kw": p,
                "traction.max_speed_rpm": n,
                "traction.inverter_efficiency": eta,
            },
        )["m"]
        for i in range(3):
            cfg = cfg0.replace(
                traction_motor__max_torque_nm=t[i],
                traction_motor__rated_power_kw=p[i],
                traction_motor__max_speed_rpm=n[i],
                traction_motor__inverter_efficiency=eta[i],
            )
            own = resolve(cfg).drivetrain.electric_machines["m"]
            for q in ("peak_torque_nm", "rated_power_w", "max_speed_radps"):
                assert getattr(env, q)[i] == pytest.approx(float(getattr(own, q)), rel=1e-12)


def test_battery_fields_per_point_on_the_equilibrium_turn_model():
    """On the equilibrium turn model (Ipopt on a problem holding the drivetrain) the battery's
    fields are per point too (only the domain reads them): each point's status, reason and
    a_y* are ``corner``'s on its own config, the 0.9 ohm R_mg point refused above the top
    speed its battery sets."""
    cfg0 = load_config(paper_case_path())
    assert cfg0.vehicle.turn_model == "equilibrium"
    r_mg = np.array([0.002, 0.002, 0.9])
    cols = {
        "speed_kmh": np.array([60.0, 150.0, 150.0]),
        "mu": np.full(3, 1.0),
        "ax_mps2": np.zeros(3),
        "vehicle.mass_kg": np.full(3, 1600.0),
        R_MG: r_mg,
    }
    out = solve.solve_points(cols, config_to_dict(cfg0), 64, ())
    for i in range(3):
        cfg = cfg0.replace(battery__motor_resistance_ohm=float(r_mg[i]))
        v = cols["speed_kmh"][i] * KMH_TO_MPS
        ref = cornering.max_lateral_acceleration(
            cfg, v, 0.0, 1.0, mass_kg=1600.0, machine_limits=False
        )
        assert out["status"][i] == str(ref.status)
        if out["status"][i] == "infeasible":
            assert f"{out['reason'][i]} (not solved)" == ref.reason
        else:
            assert out["ay_max_mps2"][i] == pytest.approx(ref.ay_max_mps2, rel=1e-8)
    assert out["status"][2] == "infeasible" and "(battery force (road load))" in out["reason"][2]
