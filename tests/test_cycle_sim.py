"""Tests of the drive-cycle simulation, the torque-vectoring policies and ``mltd-opt cycle``.

Facts checked: energy conservation per step (cell power = road power + every loss, regeneration
included), kinetic energy and distance of the step rule, straight constant-speed cruise against
the independent discharge integration of :mod:`mltd_opt.analysis.energy`, min_energy <= zero per
step and against a dense brute-force search, the regeneration limits (M's envelope, the
battery's charge limit by the terminal-voltage rule by hand, the front grip), the CLI contract
and its bad-input exits.
"""

from __future__ import annotations

import json

import numpy as np
import pytest
from cli_runner import run_cli

from mltd_opt import cycles
from mltd_opt.analysis import cycle_sim, tv_policy
from mltd_opt.analysis.conditions import Conditions
from mltd_opt.analysis.energy import cruise_energy
from mltd_opt.analysis.energy_cruise import battery_pack
from mltd_opt.analysis.powertrain import condition_operating_points
from mltd_opt.config import paper_case
from mltd_opt.cycles import DriveCycle
from mltd_opt.drivetrain import KINDS, from_config
from tests.conftest import PAPER_TURNS


@pytest.fixture(scope="module")
def cfg():
    return paper_case()


@pytest.fixture(scope="module")
def urban(cfg):
    """nds-8 (urban, with curvature and grade) under zero and min_energy."""
    c = cycles.load("nds-8")
    return c, {p: cycle_sim.simulate(cfg, c, p) for p in tv_policy.POLICIES}


def _losses(tr, cfg):
    machines = sum(tr[f"loss_{k}_w"] for k in from_config(cfg).electric_machines)
    return (
        machines
        + tr["p_gear_loss_w"]
        + tr["p_turn_w"]
        + tr["p_friction_brake_w"]
        + tr["p_aux_w"]
        + tr["p_battery_loss_w"]
    )


@pytest.mark.parametrize("policy", tv_policy.POLICIES)
def test_energy_conservation_per_step(cfg, urban, policy):
    """V_oc I = F_trac v + machine, gear, turn, friction-brake, auxiliary and battery losses."""
    tr = urban[1][policy].trace
    ok = ~tr["battery_limited"]
    lhs = tr["p_cells_w"]
    rhs = tr["p_road_w"] + _losses(tr, cfg)
    np.testing.assert_allclose(lhs[ok], rhs[ok], rtol=1e-9, atol=1e-6)
    # every loss is a loss
    for key in ("p_gear_loss_w", "p_friction_brake_w", "p_battery_loss_w"):
        assert np.all(tr[key] >= -1e-9), key


def test_road_power_by_hand(cfg):
    """On a straight cycle F_trac v is m a v + drag + rolling + grade power (hand formulas)."""
    c = cycles.load("udds")
    tr = cycle_sim.simulate(cfg, c, "zero").trace
    veh = cfg.vehicle
    v, a, th = tr["speed_mps"], tr["ax_mps2"], tr["grade_rad"]
    m, g = veh.mass_kg, veh.gravity_mps2
    drag = 0.5 * veh.air_density_kg_m3 * veh.drag_coefficient * veh.frontal_area_m2 * v**2
    f = m * a + drag + m * g * veh.rolling_resistance_coefficient * np.cos(th) + m * g * np.sin(th)
    moving = v >= cycle_sim.V_STOP_MPS
    np.testing.assert_allclose(tr["p_road_w"][moving], (f * v)[moving], rtol=1e-9, atol=1e-6)


def test_steps_keep_kinetic_energy_and_distance(cfg):
    """Sum of m a v dt over the steps is the kinetic-energy change; distance is the cycle's."""
    c = cycles.load("nds-15")
    r = cycle_sim.simulate(cfg, c, "zero")
    tr = r.trace
    m = cfg.vehicle.mass_kg
    work = np.sum(m * tr["ax_mps2"] * tr["speed_mps"] * tr["dt_s"])
    ke = 0.5 * m * (c.speed_mps[-1] ** 2 - c.speed_mps[0] ** 2)
    assert work == pytest.approx(ke, abs=1e-6 * m)
    assert r.distance_km == pytest.approx(c.distance_m / 1e3, rel=1e-12)


@pytest.mark.parametrize("speed_kmh", [40.0, 90.0])
def test_straight_cruise_matches_energy_module(cfg, speed_kmh):
    """Zero policy on a straight, flat constant-speed cycle = E_c of cruise_energy (eqs 50-53)."""
    n = 601
    v = np.full(n, speed_kmh / 3.6)
    c = DriveCycle(np.arange(n, dtype=float), v, np.zeros(n), np.zeros(n), name="const")
    r = cycle_sim.simulate(cfg, c, "zero")
    ref = cruise_energy(
        cfg,
        speed_kmh,
        "straight",
        soc_start=r.soc_start,
        soc_end=r.soc_end,
        zeta_opt=0.0,
        ay_mps2=1.0,
    )
    assert r.energy_wh_per_km == pytest.approx(ref.energy_wh_per_km, rel=2e-4)
    assert r.trace["p_bus_w"][0] == pytest.approx(ref.p_mg_w, rel=1e-9)


def test_min_energy_never_worse_than_zero(urban):
    """Per step the machines' input under min_energy is <= the zero policy's."""
    _, res = urban
    z, e = res["zero"].trace, res["min_energy"].trace
    keys = [k for k in z if k.startswith("p_") and k[2:-2] in ("m", "dm")]
    pz = sum(z[k] for k in keys)
    pe = sum(e[k] for k in keys)
    assert np.all(pe <= pz + 1e-9)
    assert res["min_energy"].energy_wh_per_km <= res["zero"].energy_wh_per_km + 1e-9


def test_min_energy_against_brute_force(cfg, urban):
    """The batched search finds the dense grid's minimum (2001 splits) to within 0.5 W.

    On the paper's model, where a step's wheel speeds and drive force do not move with the
    split (on the equilibrium they do: tests/test_cycle_equilibrium_split.py)."""
    c, _ = urban
    cfg = cfg.replace(vehicle__turn_model="paper")
    tr = cycle_sim.simulate(cfg, c, "min_energy").trace
    dt = from_config(cfg)
    trac = np.flatnonzero((tr["tractive_force_n"] > 0) & (np.abs(tr["ay_mps2"]) > 0.5))[:25]
    assert trac.size > 5
    z = np.linspace(-1, 1, 2001)
    for i in trac:
        # the step's midpoint state, rebuilt from the cycle's samples i and i + 1
        v = 0.5 * (c.speed_mps[i] + c.speed_mps[i + 1])
        ax = (c.speed_mps[i + 1] - c.speed_mps[i]) / (c.time_s[i + 1] - c.time_s[i])
        kappa = 0.5 * (c.kappa_1pm[i] + c.kappa_1pm[i + 1])
        grade = 0.5 * (c.grade_rad[i] + c.grade_rad[i + 1])
        cond = Conditions.create(v, ax, kappa, grade)
        op0, f = condition_operating_points(cfg, cond, 0.0)
        op = dt.operating_point(op0.omega_wl, op0.omega_wr, f * cfg.vehicle.wheel_radius_m, z)
        p = tv_policy.machine_input_w(dt, op)
        ok = dt.electric_machines["dm"].in_envelope(op.torque["dm"], op.speed["dm"])
        best = np.min(np.where(ok, p, np.inf))
        chosen = tr["p_m_w"][i] + tr["p_dm_w"][i]
        assert chosen <= best + 0.5


def test_max_grip_margin_at_least_zero_policy(urban):
    """max_grip's grip margin is >= the zero policy's at every moving step."""
    _, res = urban
    g, z = res["max_grip"].trace, res["zero"].trace
    moving = z["speed_mps"] >= cycle_sim.V_STOP_MPS
    assert np.all(g["grip_margin_mps2"][moving] >= z["grip_margin_mps2"][moving] - 1e-9)
    gain = g["grip_margin_mps2"][moving] - z["grip_margin_mps2"][moving]
    assert np.max(gain) > 0.05  # in the drive's turns vectoring buys grip


def test_regeneration_within_m_envelope_and_grip(cfg, urban):
    """On braking steps M's torque stays in its envelope; friction takes only the remainder."""
    tr = urban[1]["zero"].trace
    m = from_config(cfg).electric_machines["m"]
    braking = tr["tractive_force_n"] < 0
    assert braking.sum() > 50
    t, w = tr["t_m_nm"][braking], tr["omega_m_radps"][braking]
    assert np.all(np.abs(t) <= m.max_torque_nm(w) * (1 + 1e-9))
    assert np.all(tr["regen_force_n"][braking] <= 0)
    assert np.all(tr["regen_force_n"][braking] >= tr["tractive_force_n"][braking] - 1e-9)
    f_sum = tr["regen_force_n"] + tr["friction_force_n"]
    np.testing.assert_allclose(f_sum[braking], tr["tractive_force_n"][braking], atol=1e-6)


def test_charge_limit_by_hand(cfg):
    """At the charge limit the pack's terminal voltage is n_s x the cell's maximum voltage."""
    pack = battery_pack(cfg)
    soc = np.array([0.5, 0.9, 0.95])
    p_min = cycle_sim.charge_power_limit_w(pack, soc)
    v_oc = pack.open_circuit_voltage_v(soc)
    r = pack.charge_resistance_ohm(soc) + pack.r_mg_ohm
    # eq 50 for the current at P_mg = p_min (charging, I < 0)
    i = (v_oc - np.sqrt(v_oc**2 - 4 * r * p_min)) / (2 * r)
    v_terminal = v_oc - pack.charge_resistance_ohm(soc) * i
    np.testing.assert_allclose(v_terminal, pack.n_series * pack.cell_max_voltage_v, rtol=1e-12)


def test_regeneration_within_battery_charge_limit(cfg):
    """Near full charge the charge limit binds and is never exceeded; regeneration drops."""
    c = cycles.load("udds")
    full = cycle_sim.simulate(cfg.replace(cycle__soc_start=0.999), c, "zero")
    base = cycle_sim.simulate(cfg, c, "zero")
    tr = full.trace
    assert np.all(tr["p_bus_w"] >= tr["p_charge_limit_w"] - 1e-6 * np.abs(tr["p_charge_limit_w"]))
    binding = np.isclose(tr["p_bus_w"], tr["p_charge_limit_w"], rtol=1e-6)
    assert binding.sum() > 10
    assert full.regen_wh_per_km < base.regen_wh_per_km
    assert full.friction_brake_wh_per_km > base.friction_brake_wh_per_km


def test_auxiliary_load_adds_its_energy(cfg):
    """A 500 W auxiliary load adds about 500 W x duration at the battery (plus battery loss)."""
    c = cycles.load("hwfet")
    a = cycle_sim.simulate(cfg, c, "zero")
    b = cycle_sim.simulate(cfg.replace(cycle__auxiliary_power_w=500.0), c, "zero")
    extra_wh = (b.energy_wh_per_km - a.energy_wh_per_km) * a.distance_km
    assert extra_wh == pytest.approx(500.0 * a.duration_s / 3600.0, rel=0.03)
    assert extra_wh > 500.0 * a.duration_s / 3600.0


@pytest.mark.parametrize("kind", list(KINDS))
def test_every_kind_and_policy_runs(cfg, kind):
    """Every drivetrain kind (twin motors included) simulates every policy; one that cannot
    vector stays at zeta = 0 and has no actuator energy; the zero policy's split costs 0."""
    c = cycles.load("nds-7")
    k_cfg = cfg.replace(drivetrain__kind=kind)
    dt = from_config(k_cfg)
    assert cycle_sim.simulates(dt)
    for p in tv_policy.POLICIES:
        r = cycle_sim.simulate(k_cfg, c, p)
        assert np.isfinite(r.energy_wh_per_km) and r.kind == kind
        assert set(r.summary()) >= {"split_energy_wh", "beyond_grip_share"}
        if p == "zero":
            assert r.split_energy_wh == 0.0
        if dt.zeta_bounds[0] == dt.zeta_bounds[1]:
            assert np.all(r.trace["zeta"] == 0.0)
            assert r.actuator_energy_wh == 0.0 and r.actuator_active_s == 0.0


def test_dm_no_load_loss_counted(cfg):
    """On a straight cycle the MLTD's DM draws its no-load loss (zeta = 0, DM spinning)."""
    r = cycle_sim.simulate(cfg, cycles.load("hwfet"), "zero")
    tr = r.trace
    dm = from_config(cfg).electric_machines["dm"]
    by_hand = np.sum(dm.loss_w(0.0, tr["omega_dm_radps"]) * tr["dt_s"]) / 3600
    assert r.actuator_energy_wh == pytest.approx(by_hand, rel=1e-6, abs=1e-3)
    assert r.actuator_energy_wh > 1.0


def test_unknown_policy_refused():
    """An unknown policy name is one ValueError listing the valid ones."""
    with pytest.raises(ValueError, match="valid: zero, max_grip, min_energy"):
        tv_policy.check_policy("fastest")


# ---- CLI (in-process: cli_runner) -------------------------------------------------------


def test_cli_cycle_json_contract(tmp_path):
    """--cycle NAME --json prints the contract's fields; --out writes the Parquet trace."""
    import pyarrow.parquet as pq

    rc, out, _ = run_cli(
        "cycle", "--cycle", "udds", "--policy", "min_energy", "--json", "--out", str(tmp_path)
    )
    assert rc == 0
    d = json.loads(out)
    keys = set(
        "status reason cycle policy distance_km duration_s energy_wh_per_km regen_wh_per_km "
        "soc_start soc_end max_abs_ay_mps2 actuator_energy_wh turn_model steer_deg sideslip_deg "
        "cornering_resistance_n".split()
    )
    assert keys <= set(d)
    # the default; UDDS is straight, so the steer and the tyres' drag are only those that
    # hold min_energy's split's yaw moment (its DM assists M: 0.1 deg, 0.05 N)
    assert d["turn_model"] == "equilibrium"
    assert 0.0 < d["steer_deg"] < 0.5 and 0.0 < d["cornering_resistance_n"] < 1.0
    assert d["cycle"] == "udds" and d["policy"] == "min_energy" and d["status"] == "ok"
    assert d["soc_start"] == 0.9 and d["soc_end"] < 0.9
    table = pq.read_table(d["trace_file"])
    assert table.num_rows == len(cycles.load("udds")) - 1
    assert {"soc", "p_cells_w", "zeta"} <= set(table.column_names)


def test_cli_flat_and_csv(tmp_path):
    """--flat zeroes the grade; a user's CSV file simulates."""
    f = tmp_path / "mine.csv"
    f.write_text("time_s,speed_kmh,grade_pct\n0,0,0\n1,10,2\n2,20,2\n3,20,2\n4,0,0\n")
    rc, out, _ = run_cli("cycle", "--cycle", str(f), "--json")
    rc_flat, out_flat, _ = run_cli("cycle", "--cycle", str(f), "--flat", "--json")
    assert rc == rc_flat == 0
    assert json.loads(out)["energy_wh_per_km"] > json.loads(out_flat)["energy_wh_per_km"]


@pytest.mark.parametrize(
    ("content", "args", "needle"),
    [
        (None, ["--cycle", "nds-99"], "unknown cycle"),
        ("time_s,grade_pct\n0,0\n1,0\n", [], "speed"),
        ("time_s,speed_mps\n0,1\n2,1\n1,1\n", [], "time"),
        ("time_s,speed_mps\n0,1\n1,-2\n2,1\n", [], "speed"),
        (None, ["--cycle", "udds", "--policy", "fastest"], "policy"),
    ],
)
def test_cli_bad_input_exits_2(tmp_path, content, args, needle):
    """Unknown cycle, missing column, non-monotonic time, negative speed, unknown policy: exit 2
    with one line naming the problem."""
    if content is not None:
        f = tmp_path / "bad.csv"
        f.write_text(content)
        args = ["--cycle", str(f), *args]
    rc, out, err = run_cli("cycle", *args, "--json")
    assert rc == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0]


@pytest.mark.parametrize("quick", [True, False])
def test_report_section_runs(cfg, tmp_path, quick):
    """The report section simulates its drives (every policy; the quick run the long drive
    with the zero split only), writes its three figures, quotes FASTSim."""
    from mltd_opt.paper.cycle_section import DRIVES, FASTSIM_REFERENCE, section_cycles

    # mechanics test (figures, counts); the model is not under test: the paper's, cheaper
    sec = section_cycles(cfg.replace(vehicle__turn_model="paper"), tmp_path, quick)
    assert len(sec.figures) == 3 and all((tmp_path / f).is_file() for f in sec.figures)
    covered = list(KINDS)  # every kind, twin motors included
    assert sec.stats["kinds"] == covered
    per_drive = len(covered) * len(tv_policy.POLICIES)
    want = (len(DRIVES) - 1) * per_drive + len(covered) if quick else len(DRIVES) * per_drive
    assert sec.stats["simulations"] == want
    assert FASTSIM_REFERENCE["version"] in sec.text and set(FASTSIM_REFERENCE["wh_per_km"]) == set(
        DRIVES
    )


def test_empty_pack_is_infeasible_where_the_discharge_integration_says(cfg):
    """Regression (issue 23): a cycle whose pack empties was ``limited`` with a Wh/km as if it
    had finished. On a straight, flat 90 km/h cruise longer than the pack lasts, the cycle is
    ``infeasible`` and empties where the independent RK45 discharge of the energy module
    (constant P_bus from SOC 0.9 to 0) runs out, to within one 1 s step; no per-km energy."""
    from mltd_opt.battery import discharge

    n = 12001
    v = np.full(n, 25.0)
    c = DriveCycle(np.arange(n, dtype=float), v, np.zeros(n), np.zeros(n), name="long")
    r = cycle_sim.simulate(cfg, c, "zero")
    ref = discharge(battery_pack(cfg), float(r.trace["p_bus_w"][0]), 0.9, 0.0, 25.0)
    assert r.status == "infeasible"
    assert r.empty_at_s == pytest.approx(ref.duration_s, abs=1.0)
    assert r.empty_at_km == pytest.approx(ref.range_km, abs=25.0e-3)
    assert f"{r.empty_at_km:.2f} km" in r.reason and f"{r.empty_at_s:.0f} s" in r.reason
    for key in ("energy_wh_per_km", "regen_wh_per_km", "friction_brake_wh_per_km", "soc_end"):
        assert np.isnan(getattr(r, key)), key


def test_pack_lasting_the_cycle_has_no_empty_point(cfg):
    """The same cruise shorter than the pack lasts finishes: a Wh/km, no empty point."""
    n = 601
    c = DriveCycle(np.arange(n, dtype=float), np.full(n, 25.0), np.zeros(n), np.zeros(n))
    r = cycle_sim.simulate(cfg, c, "zero")
    assert r.status == "ok" and np.isfinite(r.energy_wh_per_km)
    assert np.isnan(r.empty_at_km) and np.isnan(r.empty_at_s)


def test_cli_nds30_flat_pack_empties():
    """Regression (issue 23): ``cycle --cycle nds-30 --flat`` reported 189.5 Wh/km, ``limited``,
    with SOC ending at -0.35. Now: exit 1, ``infeasible``, the reason says where (km, s) and
    energy_wh_per_km is null; the empty point lies inside the cycle."""
    # the pack's regression; the turn model is not under test: the paper's
    rc, out, err = run_cli("cycle", "--cycle", "nds-30", "--flat", "--json", *PAPER_TURNS)
    d = json.loads(out)
    assert rc == 1 and d["status"] == "infeasible"
    assert d["energy_wh_per_km"] is None and d["soc_end"] is None
    assert 0 < d["empty_at_km"] < d["distance_km"] and 0 < d["empty_at_s"] < d["duration_s"]
    assert "empty" in d["reason"] and " km, " in d["reason"]
    assert len(err.strip().splitlines()) == 1
