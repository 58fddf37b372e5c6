"""Drive cycles (issue 14, data layer): the type, its validation, the loaders and the catalogue.

Independent facts: the EPA's published UDDS and HWFET durations and distances, the data README's
drive count and distances, the GPS positions and headings in the real-drive file (a sensor
independent of the speed and the gyroscope), hand calculations on synthetic signals.
"""

from __future__ import annotations

import json
import math
import pickle

import numpy as np
import pytest

from mltd_opt import cycles
from mltd_opt.cycles import CycleError, DriveCycle, loaders, signals
from mltd_opt.schema import SchemaError

MILE_M = 1609.344
EARTH_RADIUS_M = 6371008.8


def _cycle(**over):
    """A small valid cycle: 0..4 s at 10 m/s, straight, flat, with overrides."""
    kw = dict(
        time_s=np.arange(5.0),
        speed_mps=np.full(5, 10.0),
        kappa_1pm=np.zeros(5),
        grade_rad=np.zeros(5),
    )
    kw.update(over)
    return DriveCycle(**kw)


def _write(tmp_path, text, name="my_cycle.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _haversine_m(lat1, lon1, lat2, lon2):
    """Great-circle distance between points given in degrees [m]."""
    la1, lo1, la2, lo2 = map(np.radians, (lat1, lon1, lat2, lon2))
    a = np.sin((la2 - la1) / 2) ** 2 + np.cos(la1) * np.cos(la2) * np.sin((lo2 - lo1) / 2) ** 2
    return 2 * EARTH_RADIUS_M * np.arcsin(np.sqrt(a))


def _raw(drive_id, column):
    """A raw column of one drive from the vendored file (no processing)."""
    table = loaders._real_drives_table()
    return table.column(column, table.drive == drive_id)


# ---------------------------------------------------------------- EPA schedules


def test_udds_duration_and_distance_match_epa():
    """EPA UDDS: 1369 s, 7.45 mi (11.99 km); the published mileage is rounded to 0.005 mi."""
    c = cycles.load("udds")
    assert c.duration_s == 1369.0
    assert c.distance_m / MILE_M == pytest.approx(7.45, abs=0.005)
    assert c.distance_m / 1e3 == pytest.approx(11.99, abs=0.01)
    assert not c.has_curvature and not c.grade_rad.any()
    assert "FASTSim 3.1.0" in c.source


def test_hwfet_duration_and_distance_match_epa():
    """EPA HWFET: 765 s, 10.26 mi = 16.51 km (the often-quoted "16.45 km" is a mis-conversion
    of 10.26 mi; the mileage is the published figure), rounded to 0.005 mi."""
    c = cycles.from_speed_schedule("hwfet")
    assert c.duration_s == 765.0
    assert c.distance_m / MILE_M == pytest.approx(10.26, abs=0.005)
    assert c.distance_m / 1e3 == pytest.approx(16.5, abs=0.05)
    assert not c.has_curvature


# ---------------------------------------------------------------- real drives


def test_real_drives_count_and_distances_match_the_data_readme():
    """28 drives, 23,187 measured samples, about 380 km in all, one 233 km and one 51 km drive."""
    ids = cycles.real_drive_ids()
    assert len(ids) == 28 and min(ids) == 1 and max(ids) == 34
    drives = [cycles.real_drive(i) for i in ids]
    assert sum(int((~d.bridged).sum()) for d in drives) == 23187
    total_km = sum(d.distance_m for d in drives) / 1e3
    assert total_km == pytest.approx(380, abs=5)
    assert cycles.real_drive(30).distance_m / 1e3 == pytest.approx(233, abs=1)
    assert cycles.real_drive(31).distance_m / 1e3 == pytest.approx(51, abs=1)


@pytest.mark.parametrize("drive_id", [30, 31, 15])
def test_speed_distance_agrees_with_gps_track(drive_id):
    """Trapezoidal distance from the speed vs the GPS track length (haversine over 1 s steps,
    an independent sensor), on the steps both cover: within 2 %."""
    t = _raw(drive_id, "time_s")
    v = _raw(drive_id, "speed_mps")
    lat, lon = _raw(drive_id, "lat_deg"), _raw(drive_id, "lon_deg")
    one_s = np.diff(t) == 1.0
    gps = _haversine_m(lat[:-1], lon[:-1], lat[1:], lon[1:])[one_s].sum()
    speed = (0.5 * (v[1:] + v[:-1]))[one_s].sum()
    assert speed == pytest.approx(gps, rel=0.02)


def test_gap_bridging_distance_agrees_with_gps_chord():
    """The 16 gaps longer than 2 s (the longest 76 s): the bridged distance (speed linear in
    time) against the GPS straight-line distance across each gap (a lower bound of the path):
    within 2 % in total."""
    bridged_m, chord_m, lengths = 0.0, 0.0, []
    for i in cycles.real_drive_ids():
        c = cycles.real_drive(i)
        t = _raw(i, "time_s")
        lat, lon = _raw(i, "lat_deg"), _raw(i, "lon_deg")
        s_measured = c.distance_along_m[~c.bridged]
        for k in np.flatnonzero(np.diff(t) > loaders.GAP_THRESHOLD_S):
            lengths.append(t[k + 1] - t[k])
            bridged_m += s_measured[k + 1] - s_measured[k]
            chord_m += _haversine_m(lat[k], lon[k], lat[k + 1], lon[k + 1])
    assert len(lengths) == 16 and max(lengths) == 76.0
    assert bridged_m == pytest.approx(chord_m, rel=0.02)


def test_bridge_inserts_samples_with_linear_speed_and_heading_curvature():
    """A 40 s gap at 10 m/s with a 90 deg left turn (heading decreasing, clockwise convention):
    39 samples at 1 s, speed linear, distance the trapezoid (400 m), kappa = (pi/2) / 400 m."""
    t = np.array([0.0, 1.0, 41.0, 42.0])
    v = np.array([10.0, 10.0, 10.0, 10.0])
    z = np.array([100.0, 100.0, 104.0, 104.0])
    heading = np.array([90.0, 90.0, 0.0, 0.0])
    kappa = np.zeros(4)
    tb, vb, zb, kb, bridged, clipped = loaders._bridge(t, v, z, heading, kappa)
    assert len(tb) == 4 + 39 and bridged.sum() == 39 and clipped == 0
    np.testing.assert_allclose(np.diff(tb), 1.0)
    np.testing.assert_allclose(vb, 10.0)
    np.testing.assert_allclose(kb[bridged], (math.pi / 2) / 400.0)
    np.testing.assert_allclose(np.diff(zb[1:-1]), 0.1)  # 4 m over 400 m, linear in distance
    assert signals.cumulative_distance(tb, vb)[-1] == pytest.approx(420.0)


def test_bridge_at_standstill_sets_zero_curvature():
    """A gap crossed at a mean speed below 1 m/s: the heading is noise, kappa stays 0."""
    t = np.array([0.0, 30.0])
    _, _, _, kb, bridged, _ = loaders._bridge(
        t, np.array([0.5, 0.1]), np.zeros(2), np.array([0.0, 90.0]), np.zeros(2)
    )
    assert bridged.sum() == 29 and not kb.any()


def test_pitch_column_is_not_the_road_grade():
    """Why grade comes from elevation: drive 30's pitch averages -16.6 deg (16.6 deg nose-up),
    which over its 234 km would mean a climb of about 70 km, while the GPS elevation stays within
    240-480 m."""
    pitch = _raw(30, "pitch_deg")
    assert np.nanmean(pitch) == pytest.approx(-16.6, abs=0.1)
    c = cycles.real_drive(30)
    s = c.distance_along_m[~c.bridged]
    implied_climb = np.nansum(np.tan(np.radians(-pitch[1:])) * np.diff(s))
    z = _raw(30, "elevation_m")
    assert implied_climb > 100 * (z.max() - z.min())


def test_real_drive_grade_reproduces_the_elevation_change():
    """Integrating the smoothed grade over distance gives back the GPS elevation change across
    the 234 km drive 30 to within 10 m (its elevation spans 236 m)."""
    c = cycles.real_drive(30)
    s = c.distance_along_m
    climb = np.sum(0.5 * (np.tan(c.grade_rad[1:]) + np.tan(c.grade_rad[:-1])) * np.diff(s))
    z = _raw(30, "elevation_m")
    assert climb == pytest.approx(z[-1] - z[0], abs=10.0)


def test_curvature_sign_left_turn_positive_against_gps_heading():
    """kappa from the gyroscope against the GPS heading (clockwise from north, so a left turn
    decreases it): on drive 15 they correlate positively; the accelerometer's a_y (positive to
    the right, per the file's header) anti-correlates with v^2 kappa (positive to the left)."""
    c = cycles.real_drive(15)
    m = ~c.bridged
    s = c.distance_along_m[m]
    heading = np.radians(_raw(15, "heading_deg"))
    moving = (np.diff(s) > 5.0) & (np.diff(c.time_s[m]) == 1.0)
    kappa_gps = -np.diff(heading)[moving] / np.diff(s)[moving]
    kappa_mid = (0.5 * (c.kappa_1pm[m][1:] + c.kappa_1pm[m][:-1]))[moving]
    assert np.corrcoef(kappa_mid, kappa_gps)[0, 1] > 0.5
    ay_acc = _raw(15, "ay_mps2")
    fast = c.speed_mps[m] > 5.0
    assert np.corrcoef(c.ay[m][fast], ay_acc[fast])[0, 1] < -0.5


def test_real_drives_within_bounds_and_filled():
    """Every real drive passes validation, has no blank left and |kappa| within the bound."""
    for i in cycles.real_drive_ids():
        c = cycles.real_drive(i)
        assert np.all(np.abs(c.kappa_1pm) <= signals.KAPPA_MAX_1PM)
        assert np.all(np.abs(c.grade_rad) <= signals.GRADE_CLIP_RAD)
        assert np.all(np.diff(c.time_s) <= loaders.GAP_THRESHOLD_S)
        assert c.has_curvature and c.time_s[0] == 0.0


def test_unknown_real_drive_id():
    """A drive id not in the file names the valid ids."""
    with pytest.raises(CycleError, match=r"real drive 20 is not in .*ids: 1, 2"):
        cycles.real_drive(20)


# ---------------------------------------------------------------- signals


def test_curvature_from_yaw_rate_standstill_and_clip():
    """kappa = r / v at and above 1 m/s, 0 below; beyond 1/3 1/m clipped and counted."""
    yaw = np.array([0.2, 0.2, 0.2, 1.0, -1.0])
    v = np.array([0.0, 0.99, 1.0, 2.0, 2.0])
    kappa, clipped = signals.curvature_from_yaw_rate(yaw, v)
    np.testing.assert_allclose(kappa, [0.0, 0.0, 0.2, 1 / 3, -1 / 3])
    assert clipped == 2


def test_fill_blanks_interpolates_short_runs_and_refuses_long_ones():
    """Up to 3 consecutive blanks: linear in time (ends: nearest value); 4: refused."""
    t = np.array([0.0, 1.0, 2.0, 4.0, 5.0, 6.0])
    filled, n = signals.fill_blanks(t, np.array([np.nan, 1.0, np.nan, np.nan, 5.0, 6.0]))
    np.testing.assert_allclose(filled, [1.0, 1.0, 2.0, 4.0, 5.0, 6.0])
    assert n == 3
    with pytest.raises(signals.BlankRunError) as err:
        signals.fill_blanks(np.arange(6.0), np.array([0.0, np.nan, np.nan, np.nan, np.nan, 5]))
    assert err.value.first == 1 and err.value.length == 4


def test_grade_recovers_a_constant_grade_exactly():
    """Noise-free elevation on a 5 % grade, with a standstill in the middle: slope exact."""
    v = np.concatenate([np.full(100, 10.0), np.zeros(30), np.full(100, 10.0)])
    s = signals.cumulative_distance(np.arange(len(v), dtype=float), v)
    grade, clipped = signals.grade_from_elevation(s, 300.0 + 0.05 * s)
    np.testing.assert_allclose(grade, math.atan(0.05), atol=1e-9)
    assert clipped == 0


def test_grade_smoothing_reduces_gps_noise():
    """5 % grade at 10 m/s, 1 Hz, 3 km, elevation with 0.5 m white noise: differencing over 1 s
    gives a grade noise of 0.5 sqrt(2) / 10 m = 7.1 % (the 6-7 % of the urban drives); the
    200 m least-squares slope over 20 independent samples has sigma_z sqrt(12 / (n W^2)) = 0.19 %
    (x 1.6 allowed for the shifted end windows and the sample estimate) and no bias."""
    rng = np.random.default_rng(14)
    n = 301
    s = 10.0 * np.arange(n)
    z = 0.05 * s + rng.normal(0.0, 0.5, n)
    raw = np.diff(z) / np.diff(s)
    assert np.std(raw) == pytest.approx(0.5 * math.sqrt(2) / 10, rel=0.1)
    grade, _ = signals.grade_from_elevation(s, z)
    slope = np.tan(grade)
    theory = 0.5 * math.sqrt(12 / (20 * 200.0**2))
    assert np.std(slope) < 1.6 * theory
    assert np.mean(slope) == pytest.approx(0.05, abs=3 * theory / math.sqrt(n * 10 / 200))


def test_grade_from_elevation_clips_artefacts():
    """A 40 m step in the elevation (a GPS artefact) is clipped to the 0.20 rad bound."""
    s = 5.0 * np.arange(200)
    z = np.where(s > 500, 40.0, 0.0)
    grade, clipped = signals.grade_from_elevation(s, z)
    assert np.max(np.abs(grade)) == pytest.approx(signals.GRADE_CLIP_RAD)
    assert clipped > 0


# ---------------------------------------------------------------- the type


def test_derived_kinematics():
    """ax: exact for a quadratic speed on a non-uniform grid inside (central differences);
    ay = v^2 kappa; distance trapezoidal."""
    t = np.array([0.0, 0.5, 1.5, 2.0, 3.5, 4.0])
    c = _cycle(time_s=t, speed_mps=t**2, kappa_1pm=np.full(6, 0.01), grade_rad=np.zeros(6))
    np.testing.assert_allclose(c.ax[1:-1], 2 * t[1:-1])
    np.testing.assert_allclose(c.ay, t**4 * 0.01)
    assert c.distance_m == pytest.approx(np.sum(0.5 * (t[1:] ** 2 + t[:-1] ** 2) * np.diff(t)))
    assert c.duration_s == 4.0 and len(c) == 6


def test_xy_closes_a_circle():
    """Constant kappa 0.01 1/m at 10 m/s for one lap (2 pi 100 m): back at the origin, turning
    left (y > 0), at most 200 m across."""
    t = np.linspace(0.0, 2 * math.pi * 100 / 10, 2001)
    n = len(t)
    c = _cycle(time_s=t, speed_mps=np.full(n, 10.0), kappa_1pm=np.full(n, 0.01), grade_rad=t * 0)
    xy = c.xy_m
    np.testing.assert_allclose(xy[-1], [0.0, 0.0], atol=1e-2)
    assert xy[:, 1].max() == pytest.approx(200.0, rel=1e-4) and xy[:, 1].min() >= -1e-9


def test_pickle_round_trip():
    """A cycle pickles (for worker processes) and comes back equal and still frozen."""
    c = cycles.real_drive(4)
    back = pickle.loads(pickle.dumps(c))
    np.testing.assert_array_equal(back.kappa_1pm, c.kappa_1pm)
    np.testing.assert_array_equal(back.bridged, c.bridged)
    assert back.name == c.name and dict(back.notes) == dict(c.notes)
    assert not back.speed_mps.flags.writeable


def test_arrays_are_read_only_copies():
    """The cycle copies the caller's arrays and freezes its own."""
    v = np.full(5, 10.0)
    c = _cycle(speed_mps=v)
    v[0] = 99.0
    assert c.speed_mps[0] == 10.0
    with pytest.raises(ValueError):
        c.speed_mps[0] = 1.0


@pytest.mark.parametrize(
    ("over", "pattern"),
    [
        (
            {"time_s": np.array([0.0, 1.0, 2.0, 2.0, 3.0])},
            r"^sample 3, column time_s: 2 s does not",
        ),
        ({"speed_mps": np.array([1.0, 1, -0.5, 1, 1])}, r"^sample 2, column speed_mps: -0.5 .*"),
        ({"speed_mps": np.array([1.0, 1, 1, 1, 101])}, r"\[0, 100\] m/s"),
        ({"kappa_1pm": np.array([0, 0, 0, 0.5, 0])}, r"^sample 3, column kappa_1pm.*1/m"),
        ({"grade_rad": np.array([0, 0.4, 0, 0, 0])}, r"^sample 1, column grade_rad.*0.35\] rad"),
        ({"speed_mps": np.array([1.0, np.nan, 1, 1, 1])}, r"^sample 1, column speed_mps: nan"),
        ({"grade_rad": np.zeros(4)}, r"equal lengths.*grade_rad 4"),
    ],
)
def test_validation_names_row_column_and_range(over, pattern):
    """One line, row and column named, plain numbers, a SchemaError."""
    with pytest.raises(SchemaError, match=pattern) as err:
        _cycle(**over)
    msg = str(err.value)
    assert "\n" not in msg and "np." not in msg and "array(" not in msg


def test_flat_zeroes_the_grade_only():
    """flat(): grade 0, everything else the same, the original untouched."""
    c = cycles.real_drive(31)
    f = c.flat()
    assert not f.grade_rad.any() and c.grade_rad.any()
    np.testing.assert_array_equal(f.speed_mps, c.speed_mps)
    np.testing.assert_array_equal(f.kappa_1pm, c.kappa_1pm)
    assert f.name == c.name and f.notes["flat"] is True


def test_resample_preserves_distance():
    """Finer grid containing every 1 Hz sample: distance exact (1e-9); 2 s grid: within 0.5 %."""
    for name in ("udds", "nds-30"):
        c = cycles.load(name)
        fine = c.resample(0.5)
        np.testing.assert_allclose(np.diff(fine.time_s), 0.5)
        assert fine.distance_m == pytest.approx(c.distance_m, rel=1e-9)
        coarse = c.resample(2.0)
        assert coarse.distance_m == pytest.approx(c.distance_m, rel=5e-3)
    nds = cycles.real_drive(30).resample(0.5)
    assert nds.bridged.sum() >= 2 * cycles.real_drive(30).bridged.sum()
    with pytest.raises(CycleError, match=r"resample dt_s = 0 is out of range"):
        c.resample(0.0)


# ---------------------------------------------------------------- user CSV


def test_csv_with_every_optional_column_kind(tmp_path):
    """speed_kmh converted with units.KMH_TO_MPS, yaw rate -> curvature, grade_pct -> arctan;
    comment lines kept as the source; other columns ignored."""
    p = _write(
        tmp_path,
        "# my test drive\ntime_s,speed_kmh,yaw_rate_radps,grade_pct,note\n"
        "0,36,0.1,5,a\n1,36,0.1,5,b\n2,72,-0.2,-3,c\n",
    )
    c = cycles.load(p)
    np.testing.assert_allclose(c.speed_mps, [10.0, 10.0, 20.0])
    np.testing.assert_allclose(c.kappa_1pm, [0.01, 0.01, -0.01])
    np.testing.assert_allclose(c.grade_rad, np.arctan([0.05, 0.05, -0.03]))
    assert c.source == "my test drive" and c.name == "my_cycle"


def test_csv_elevation_gives_grade(tmp_path):
    """elevation_m on a 4 % ramp: the grade is atan(0.04)."""
    rows = "\n".join(f"{i},10,{100 + 0.4 * i}" for i in range(60))
    c = cycles.from_csv(_write(tmp_path, "time_s,speed_mps,elevation_m\n" + rows + "\n"))
    np.testing.assert_allclose(c.grade_rad, math.atan(0.04), atol=1e-9)


def test_csv_missing_column_lists_accepted(tmp_path):
    """No speed column: one line naming it and listing every accepted column."""
    p = _write(tmp_path, "time_s,v\n0,1\n1,2\n")
    with pytest.raises(CycleError) as err:
        cycles.load(str(p))
    msg = str(err.value)
    assert "missing column speed_mps or speed_kmh" in msg and "curvature_1pm" in msg
    assert "\n" not in msg


def test_csv_misspelt_column_did_you_mean(tmp_path):
    """speed_kph is refused with a did-you-mean rather than silently ignored."""
    p = _write(tmp_path, "time_s,speed_kph\n0,1\n1,2\n")
    with pytest.raises(CycleError, match=r"unknown column 'speed_kph' \(did you mean 'speed_kmh'"):
        cycles.from_csv(p)


def test_csv_blank_cells(tmp_path):
    """A short blank run is interpolated; four blanks in a row name the first line and column."""
    ok = _write(tmp_path, "time_s,speed_mps\n0,0\n1,\n2,4\n3,6\n")
    c = cycles.from_csv(ok)
    np.testing.assert_allclose(c.speed_mps, [0, 2, 4, 6])
    assert c.notes["blanks_filled"] == 1
    bad = _write(tmp_path, "time_s,speed_mps\n0,1\n1,\n2,\n3,nan\n4,\n5,3\n", "bad.csv")
    with pytest.raises(CycleError, match=r"bad.csv, line 3, column speed_mps: 4 consecutive"):
        cycles.from_csv(bad)
    no_time = _write(tmp_path, "time_s,speed_mps\n0,1\n,1\n2,1\n", "nt.csv")
    with pytest.raises(CycleError, match=r"line 3, column time_s: blank"):
        cycles.from_csv(no_time)


@pytest.mark.parametrize(
    ("text", "pattern"),
    [
        ("time_s,speed_mps\n0,1\n1,1\n1,1\n", r"line 5, column time_s: 1 s does not increase"),
        ("time_s,speed_mps\n0,1\n1,-2\n", r"line 4, column speed_mps: -2 is out of range; valid"),
        ("time_s,speed_mps\n0,1\n1,fast\n", r"line 4, column speed_mps: 'fast' is not a number"),
        ("time_s,speed_mps\n0,1\n1,1,3\n", r"line 4: 3 cells, expected 2"),
        ("time_s,speed_mps,curvature_1pm\n0,5,0\n1,5,0.5\n", r"line 4, column curvature_1pm"),
        ("time_s,speed_mps,speed_kmh\n0,1,3.6\n1,1,3.6\n", r"only one of .*speed_mps \| speed_kmh"),
    ],
)
def test_csv_errors_name_the_line(tmp_path, text, pattern):
    """Non-monotonic time, negative speed, a non-number, a ragged row, a given curvature beyond
    the bound (validated, not clipped: clipping is for yaw-rate-derived kappa), two speed
    columns: file line (1-based, counting the comment and the header) and column."""
    p = _write(tmp_path, "# comment\n" + text)
    with pytest.raises(CycleError, match=pattern):
        cycles.from_csv(p)


# ---------------------------------------------------------------- catalogue and load


def test_catalogue_contract():
    """--list --json: udds, hwfet and nds-<id> for the 28 ids, the five keys, JSON-ready."""
    cat = cycles.catalogue()
    names = [e["name"] for e in cat]
    assert names[:2] == ["udds", "hwfet"]
    assert names[2:] == [f"nds-{i}" for i in cycles.real_drive_ids()]
    assert "nds-30" in names and "nds-34" in names and "nds-20" not in names
    for e in cat:
        assert set(e) == {"name", "source", "duration_s", "distance_km", "has_curvature"}
        assert type(e["duration_s"]) is float and type(e["distance_km"]) is float
        assert type(e["has_curvature"]) is bool and e["source"]
    assert json.loads(json.dumps(cat)) == cat
    by_name = {e["name"]: e for e in cat}
    assert by_name["udds"]["distance_km"] == pytest.approx(11.99, abs=0.01)
    assert by_name["nds-30"]["has_curvature"] and not by_name["hwfet"]["has_curvature"]


def test_load_unknown_name_did_you_mean():
    """An unknown name: one line with a did-you-mean and the --list hint."""
    with pytest.raises(CycleError, match=r"unknown cycle 'udss' \(did you mean 'udds'\?\).*--list"):
        cycles.load("udss")
    with pytest.raises(CycleError, match=r"--list"):
        cycles.load("nds-20")
    with pytest.raises(CycleError, match=r"cycle file nowhere/x.csv not found"):
        cycles.load("nowhere/x.csv")
    assert cycles.load("UDDS").name == "udds"


def test_head_keeps_the_first_samples():
    """head(n): the first n samples of every column, the distance of those samples alone."""
    c = cycles.load("nds-15")
    h = c.head(100)
    assert len(h) == 100 and h.name == "nds-15[:100]"
    np.testing.assert_array_equal(h.speed_mps, c.speed_mps[:100])
    np.testing.assert_array_equal(h.kappa_1pm, c.kappa_1pm[:100])
    by_hand = np.sum(0.5 * (c.speed_mps[1:100] + c.speed_mps[:99]) * np.diff(c.time_s[:100]))
    assert h.distance_m == pytest.approx(by_hand, rel=1e-12)
    with pytest.raises(cycles.CycleError, match="at least 2 samples"):
        c.head(1)
