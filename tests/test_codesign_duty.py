"""Co-design duty from driving (issue 16, item 3): bins by distance, weights, the optimum."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from mltd_opt import codesign as cd
from mltd_opt import cycles
from mltd_opt.codesign import duty
from mltd_opt.cycles import DriveCycle
from mltd_opt.schema import SchemaError
from mltd_opt.status import Status
from tests.conftest import paper_turns


@pytest.fixture(scope="module")
def paper_cfg():
    """The default case, on the equilibrium (not the shared paper-model fixture): the stored
    duty is the default case's, made from its cycles on its turn model."""
    from mltd_opt.config import paper_case

    cfg = paper_case()
    assert cfg.vehicle.turn_model == "equilibrium"
    return cfg


pytestmark = pytest.mark.xdist_group("test_codesign_duty")  # its module fixture runs once


@pytest.fixture(scope="module")
def drive_set(paper_cfg):
    return cd.drive_scenarios(paper_cfg)


@pytest.fixture(scope="module")
def drive_problem(paper_cfg, drive_set):
    return cd.CodesignProblem(paper_cfg, drive_set)


@pytest.fixture(scope="module")
def drive_optimum(drive_problem):
    return drive_problem.solve()


def test_drive_weights_sum_to_one(drive_set, drive_problem):
    bins = drive_set.duty
    assert bins.weights.sum() == pytest.approx(1.0, abs=1e-12)
    assert drive_problem.points.weights.sum() == pytest.approx(1.0, abs=1e-12)
    for axis in ("speed", "ay", "ax"):
        assert sum(bins.share(axis).values()) == pytest.approx(1.0, abs=1e-12)
    assert np.all(bins.weights >= 0)


def test_bins_carry_the_cycles_distance(drive_set):
    """The bins' distance is the packaged cycles' own (trapezoidal) distance, all 30 of them."""
    names = cycles.cycle_names()
    assert len(names) == 30 and {"udds", "hwfet"} <= set(names)
    total = sum(cycles.load(n).distance_m for n in names)
    assert drive_set.duty.total_distance_m == pytest.approx(total, rel=1e-12)
    assert [c[0] for c in drive_set.duty.cycles] == names


def _hand_cycle():
    # step 1: 100 s at 10 m/s, a_x 0, a_y = 10^2 x 0.004 = 0.4 m/s^2 left -> 1000 m
    # step 2: 10 s from 10 to 20 m/s, a_x 1, midpoint 15 m/s, a_y 0.9 m/s^2 left -> 150 m
    return DriveCycle(
        time_s=np.array([0.0, 100.0, 110.0]),
        speed_mps=np.array([10.0, 10.0, 20.0]),
        kappa_1pm=np.full(3, 0.004),
        grade_rad=np.zeros(3),
        name="two-segment",
    )


def test_two_segment_cycle_gives_the_hand_weights(paper_cfg):
    bins = duty.bin_samples(duty.cycle_samples(paper_cfg, [_hand_cycle()]))
    # 36 km/h: speed band 20-40 (1), |a_y| 0-0.5 (0), a_x steady (1);
    # 54 km/h: 40-60 (2), 0.5-1.5 (1), a_x >= 0.5 (2)
    assert bins.bands.tolist() == [[1, 0, 1], [2, 1, 2]]
    left = cd.duty.TURNS.index("left")
    np.testing.assert_allclose(bins.distance_m[left], [1000.0, 150.0], rtol=1e-12)
    np.testing.assert_allclose(bins.weights[left], [1000 / 1150, 150 / 1150], rtol=1e-12)
    assert bins.distance_m.sum() == pytest.approx(1150.0)
    np.testing.assert_allclose(bins.speed_mps, [10.0, 15.0], rtol=1e-12)
    np.testing.assert_allclose(bins.ax_mps2, [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(bins.ay_abs_mps2, [0.4, 0.9], rtol=1e-12)
    assert bins.labels() == (
        "20-40 km/h, |a_y| 0-0.5, a_x -0.5-+0.5",
        "40-60 km/h, |a_y| 0.5-1.5, a_x >= +0.5",
    )


def test_representative_condition_is_the_distance_weighted_mean():
    """Three steps in one bin (left, right, straight): means and splits by hand."""
    s = duty.DriveSamples(
        distance_m=np.array([100.0, 300.0, 600.0]),
        speed_mps=np.array([12.0, 14.0, 16.0]),  # 43-58 km/h: one band
        ax_mps2=np.array([0.1, -0.1, 0.2]),
        ay_mps2=np.array([0.2, -0.4, 0.0]),
        grade_rad=np.array([0.01, 0.0, -0.01]),
        zeta=np.array([0.5, -0.2, 0.0]),
        wheel_torque_nm=np.array([100.0, 200.0, 50.0]),
        cycles=(),
        policy="hand",
    )
    b = duty.bin_samples(s)
    assert b.speed_mps.shape == (1,)
    assert b.speed_mps[0] == pytest.approx((1200 + 4200 + 9600) / 1000)
    assert b.ax_mps2[0] == pytest.approx((10 - 30 + 120) / 1000)
    assert b.ay_abs_mps2[0] == pytest.approx((20 + 120 + 0) / 1000)
    assert b.grade_rad[0] == pytest.approx((1 - 6) / 1000)
    rows = {t: cd.duty.TURNS.index(t) for t in ("left", "straight", "right")}
    np.testing.assert_allclose(
        b.weights[[rows["left"], rows["straight"], rows["right"]], 0], [0.1, 0.6, 0.3]
    )
    # split: mean torque difference over mean wheel torque, per direction
    assert b.zeta[rows["left"], 0] == pytest.approx(0.5)
    assert b.zeta[rows["right"], 0] == pytest.approx(-0.2)
    assert b.zeta[rows["straight"], 0] == 0.0


def test_edge_value_belongs_to_the_band_above():
    assert duty._band_index(np.array([19.999, 20.0, 200.0]), duty.SPEED_EDGES_KMH).tolist() == [
        0,
        1,
        len(duty.SPEED_EDGES_KMH) - 2,
    ]


def test_drive_points_are_the_road_loads_of_the_bins(paper_cfg, drive_set, drive_problem):
    """Each column's straight drive force is eq 24 at its (v, a_x, grade): m a_x enters (the
    equilibrium's straight state is the road load)."""
    from mltd_opt.vehicle import road_loads

    b, pts = drive_set.duty, drive_problem.points
    veh = paper_cfg.vehicle
    j = int(np.argmax(b.ax_mps2))
    f0 = float(road_loads(veh, b.speed_mps[j], 0.0, b.grade_rad[j]).tractive)
    straight = pts.row_force_n(1)
    assert straight[j] - f0 == pytest.approx(veh.mass_kg * b.ax_mps2[j], rel=1e-9)
    # the limit turns of the DM requirement are the file's, not the bins
    np.testing.assert_allclose(drive_problem.limit_points.speed_kmh, drive_set.speeds_kmh)
    assert "accel left 140 km/h: DM power" in drive_problem.constraints


def test_drives_optimum_binds_only_on_stated_requirements(drive_problem, drive_optimum):
    """No box bound binds; every active row is a named requirement; 0-100 km/h is kept."""
    r = drive_optimum
    assert r.status == Status.OK, r.reason
    assert not r.bound_multipliers
    stated = (
        "neutral_split",
        "0-100 km/h time",
        "80-120 km/h time",
        "top speed",
        "gradeability",
        "launch gradeability",
        "accel ",
        "cruise ",
        "housing ",
    )
    for name in r.active:
        assert name.startswith(stated), name
    assert not any(a.endswith((" upper", " lower")) for a in r.active)
    base = drive_problem.evaluate(cd.Design.from_config(drive_problem.cfg))
    assert r.evaluation.accel_0_100_s <= base.accel_0_100_s + 1e-9
    assert r.evaluation.feasible


def test_duty_choice_and_errors(paper_cfg):
    assert duty.DEFAULT_DUTY == "drives" and set(duty.DUTIES) == {"drives", "file"}
    f = cd.codesign_scenarios(paper_cfg, "file")
    assert f.duty is None and f.name == cd.load_scenarios().name
    with pytest.raises(SchemaError, match=r"duty = 'road': valid duties \['drives', 'file'\]"):
        cd.codesign_scenarios(paper_cfg, "road")


def test_statistics_computed_once_per_process(paper_cfg):
    a = duty.drive_samples(paper_cfg)
    assert duty.drive_samples(paper_cfg) is a


def test_cli_duty_option(capsys):
    from mltd_opt.cli import main as cli_main

    def main(argv):  # the turn model is not under test here: the paper's
        return cli_main(paper_turns(argv))

    with pytest.raises(SystemExit) as exc:
        main(["codesign", "--duty", "nope"])
    assert exc.value.code == 2
    assert "--duty" in capsys.readouterr().err


def test_file_duty_payload_keeps_the_file_weights(paper_cfg):
    """``--duty file``: the scenario file's speeds x turns; Table 2 costs more than the optimum."""
    from mltd_opt.codesign.payload import codesign_cli_payload

    # the file's weights are kept (mechanics): on the paper's turn. On the equilibrium no
    # design meets the file's 20-140 km/h limit-turn duty: the turns need more power than M
    # has, and the reason names those rows (tests/test_codesign_infeasible.py)
    out = codesign_cli_payload(paper_cfg.replace(vehicle__turn_model="paper"), duty="file")
    assert out["scenarios"]["duty"] == "file" and "duty_shares" not in out["scenarios"]
    assert out["status"] == "ok"
    assert out["energy_wh_per_km"] < out["baseline"]["energy_wh_per_km"]


def test_stored_duty_fingerprint_is_current(paper_cfg):
    """The stored duty was made from today's inputs: its fingerprint (config, data files, the
    simulation's code: hashes, the same on every machine) matches exactly (regenerate:
    python -m mltd_opt.codesign.duty_data)."""
    import json

    from mltd_opt.codesign import duty_data

    doc = json.loads(duty_data.data_path().read_text())
    assert doc["fingerprint"] == duty_data.input_fingerprint(paper_cfg)
    assert duty_data.stored_bins(paper_cfg) is not None


def test_stored_duty_values_agree_with_a_fresh_simulation(paper_cfg, capsys):
    """Regression (issue 23): the test compared the stored duty's text with a fresh simulation
    exactly, and failed on another 2-core machine where zeta differed by 1.5e-8 (the policy's
    golden-section search ends anywhere in its last bracket). The values now agree within the
    search's own tolerance (ZETA_ATOL, about 1e-6, which that difference passes and a
    difference of 10 ZETA_ATOL fails); the bins and labels exactly."""
    from mltd_opt.codesign import duty_data

    assert 1.5e-8 < duty_data.ZETA_ATOL < 1e-5
    assert duty_data.main(["--check"]) == 0, capsys.readouterr().out
    stored = duty_data.stored_bins(paper_cfg)
    fresh = duty.bin_samples(duty.drive_samples(paper_cfg))
    assert duty_data.compare_bins(stored, fresh) == []
    near = dataclasses.replace(fresh, zeta=fresh.zeta + 1.5e-8)
    far = dataclasses.replace(fresh, zeta=fresh.zeta + 10 * duty_data.ZETA_ATOL)
    assert duty_data.compare_bins(stored, near) == []
    assert duty_data.compare_bins(stored, far)[0].startswith("zeta")


def test_input_fingerprint_follows_the_bytes_not_the_line_endings(tmp_path):
    """A changed input changes the digest; the same text with CRLF line endings does not."""
    from mltd_opt.codesign import duty_data

    (tmp_path / "m.py").write_bytes(b"a = 1\nb = 2\n")
    ref = duty_data._source_digest(tmp_path, ("m.py",))
    (tmp_path / "m.py").write_bytes(b"a = 1\r\nb = 2\r\n")
    assert duty_data._source_digest(tmp_path, ("m.py",)) == ref
    (tmp_path / "m.py").write_bytes(b"a = 1\nb = 3\n")
    assert duty_data._source_digest(tmp_path, ("m.py",)) != ref
    with pytest.raises(FileNotFoundError, match="missing"):
        duty_data._source_digest(tmp_path, ("gone.py",))


def test_stored_duty_only_for_its_config(paper_cfg):
    from mltd_opt.codesign import duty_data

    heavier = paper_cfg.replace(vehicle__mass_kg=1700.0)
    assert duty_data.stored_bins(heavier) is None
    assert duty_data.fingerprint(paper_cfg.replace(name="x")) == duty_data.fingerprint(paper_cfg)
