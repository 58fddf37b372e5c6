"""Sized gear checks of the MLTD's planetary sets (issue 16, item 2), against hand calculations."""

from __future__ import annotations

import json
import math

import pytest

from mltd_opt.drivetrain import gear_geometry as gg
from mltd_opt.drivetrain import mltd, planetary
from mltd_opt.schema import SchemaError

GEO = gg.GearGeometry()  # module 2 mm, face 20 mm, 20 deg, housing 300 mm
S2 = math.sin(math.radians(20.0)) ** 2  # 0.116978


# ---------------------------------------------------------------- config


def test_defaults_and_schema_errors():
    """Defaults as documented; a bad value names the field and its range."""
    assert gg.GearGeometry.from_table(None) == GEO
    assert (GEO.module_mm, GEO.face_width_mm, GEO.pressure_angle_deg) == (2.0, 20.0, 20.0)
    assert (GEO.sigma_f_lim_mpa, GEO.sigma_h_lim_mpa) == (430.0, 1500.0)
    assert gg.GearGeometry.from_table({"module_mm": 2.5}).module_mm == 2.5
    with pytest.raises(SchemaError, match=r"gear_geometry\.module_mm .*valid range \[0\.3, 20\]"):
        gg.GearGeometry.from_table({"module_mm": 0.0})
    with pytest.raises(SchemaError, match="face_width_mm"):
        gg.GearGeometry.from_table({"face_width": 20})


def test_allowables_by_hand():
    """sigma_FP = 430 x Y_ST 2 = 860 MPa, x Y_M 0.7 = 602 MPa for a planet; sigma_HP 1500 MPa.

    K = K_A K_v K_beta K_gamma = 1.0 x 1.1 x 1.15 x 1.15 = 1.45475.
    """
    assert GEO.bending_allowable_mpa(idler=False) == pytest.approx(860.0)
    assert GEO.bending_allowable_mpa(idler=True) == pytest.approx(602.0)
    assert GEO.contact_allowable_mpa == pytest.approx(1500.0)
    assert GEO.load_factor == pytest.approx(1.45475)


# ---------------------------------------------------------------- undercut and shifts


def test_undercut_limit_and_15_tooth_pinion():
    """z_min = 2/sin^2 20deg = 17.097; a 15-tooth pinion needs x >= 1 - 15 x 0.116978/2 = 0.1227."""
    assert 2.0 / S2 == pytest.approx(17.097, abs=1e-3)
    assert planetary.undercut_shift(15) == pytest.approx(0.12266, abs=1e-5)
    assert planetary.undercut_shift(17) == pytest.approx(
        0.00569, abs=1e-5
    )  # 17 teeth: just undercut
    assert planetary.undercut_shift(18) < 0 and planetary.undercut_shift(round(2 / S2 + 0.5)) < 0


def test_v_zero_shift_schemes_by_hand():
    """V-zero: sun -x, P1 +x, P2 -x, ring = P2's shift; PR: sun -x, planet +x, ring +x.

    Sun 36, pinions 15/31: x = 0.1227 rounded up to 0.123; the sun (x_min(36) = -1.106) and P2
    (x_min(31) = -0.813) take -0.123. Sun 18 tolerates only -0.053 (x_min(18) = 1 - 9 x 0.116978):
    no V-zero shift. Two 17-tooth gears: x_min 0.0057 each, sum > 0 (a V-zero pair needs
    z1 + z2 >= 2 z_min = 34.2): none. PR 17/25: the sun needs +0.0057, rounded to 0.006.
    """
    assert planetary.v_zero_shifts(36, (15, 31)) == (-0.123, 0.123, -0.123, -0.123)
    assert planetary.v_zero_shifts(18, (15, 31)) is None
    assert planetary.v_zero_shifts(17, (17,)) is None
    assert planetary.v_zero_shifts(17, (25,)) == (0.006, -0.006, -0.006)
    assert planetary.v_zero_shifts(36, (24, 25)) == (0.0, 0.0, 0.0, 0.0)


def test_shift_grows_the_tip_circles():
    """Table 2's PR gap 96 sin 60deg - 26 shrinks by 2 x_p: 57.138 - 0.2 at x_p = 0.1."""
    gap0 = planetary.single_pinion_clearance(72, 24, 3)
    assert planetary.single_pinion_clearance(72, 24, 3, 0.1) == pytest.approx(gap0 - 0.2)
    g0 = planetary.double_pinion_clearance(132, 36, 24, 30, 3)
    assert planetary.double_pinion_clearance(132, 36, 24, 30, 3, (0.1, 0.1, 0.1, 0.1)) < g0


# ---------------------------------------------------------------- layout


def test_ring_outer_diameter_by_hand():
    """m (Z_r + 2 x 1.25) + 2 x 3 m: 2 (132 + 2.5) + 12 = 281 mm; 2 (120 + 2.5) + 12 = 257 mm."""
    assert gg.ring_outer_diameter_mm(132, GEO) == pytest.approx(281.0)
    assert gg.ring_outer_diameter_mm(120, GEO) == pytest.approx(257.0)


def test_flat_triangle_of_108_18_is_flagged():
    """108/18 with pinions 15/31: a1 = (18 + 15)/2 = 16.5, a2 = (108 - 31)/2 = 38.5,
    a12 = (15 + 31)/2 = 23; a12 - (a2 - a1) = 23 - 22 = 1 module: nearly flat (< 2.25).
    The 15-tooth P1 also needs x >= 0.123 that the 18-tooth sun cannot give back (V-zero)."""
    assert planetary.triangle_margin(108, 18, 15, 31) == pytest.approx(1.0)
    chk = gg.check_gear_geometry(72, 18, 108, 18, 3, (27,), (15, 31), GEO, 280 * 4.75, 119.0)
    assert not chk.ok
    assert chk.margins["triangle PL [module]"] == pytest.approx(1.0)
    assert any("nearly flat" in r for r in chk.reasons)
    assert any("PL: undercut" in r for r in chk.reasons)
    # the same rings with a better pinion pair pass
    pair, best = gg.choose_planet_pair(72, 18, 108, 18, 3, GEO, 280 * 4.75, 119.0)
    assert best.ok, best.reasons
    assert planetary.triangle_margin(108, 18, *pair) >= GEO.min_triangle_margin_modules
    assert planetary.double_pinion_clearance(108, 18, *pair, 3) >= GEO.min_clearance_modules


def test_phasing_from_tooth_positions_matches_the_assembly_rule():
    """The tooth-position chain closes on the ring for every pair iff (Z_r -+ Z_s)/N is whole.

    Two independent derivations: the chain of meshes (ring_phase_mismatch) and the carrier
    rotation argument (planetary.assembles). Hand values: 133/36 double, N = 3: 97/3 leaves
    1/3 and 2/3 = -1/3 of a ring pitch; 118/72 single, N = 4: 190/4 leaves 1/2 at pairs 1, 3.
    """
    for z_s in range(30, 41):
        for z_r in range(100, 111):
            for n in (2, 3, 4, 5):
                miss = planetary.ring_phase_mismatch(z_r, z_s, (24, 30), n)
                closes = all(abs(v) < 1e-9 for v in miss)
                assert closes == planetary.assembles(z_r, z_s, n, double_pinion=True)
                if (z_r - z_s) % 2 == 0:
                    z_p = (z_r - z_s) // 2
                    closes = all(
                        abs(v) < 1e-9 for v in planetary.ring_phase_mismatch(z_r, z_s, (z_p,), n)
                    )
                    assert closes == planetary.assembles(z_r, z_s, n)
    miss = planetary.ring_phase_mismatch(133, 36, (24, 25), 3)
    assert sorted(abs(v) for v in miss) == pytest.approx([0.0, 1 / 3, 1 / 3])
    assert planetary.ring_phase_mismatch(118, 72, (23,), 4) == pytest.approx((0.0, 0.5, 0.0, 0.5))


# ---------------------------------------------------------------- loads and stresses


def test_sun_torques_by_hand_and_against_the_wheel_torques():
    """Table 2 (k_r 5/3, k_l -11/3, k_r - k_l = 16/3):
    M rated: T_sr = 280 x 7.94 x 3/16 = 416.85 N m, T_sl = -416.85 (the DM shaft sees nothing);
    DM rated: T_sr = 11/3 x 244 x 3/16 = 167.75 N m, T_sl = 5/3 x 244 x 3/16 = 76.25 N m.
    The wheel torques (1 + k) T_s are eqs 15-16 of the drivetrain model."""
    k_r, k_l = 5 / 3, -11 / 3
    assert gg.sun_torques(280 * 7.94, 0.0, k_r, k_l) == pytest.approx((416.85, -416.85))
    assert gg.sun_torques(0.0, 244.0, k_r, k_l) == pytest.approx((167.75, 76.25))
    gear = mltd.Ratios(k_r, k_l, 7.94)
    for t_m, t_dm in ((280.0, 0.0), (0.0, 244.0), (150.0, -60.0)):
        t_sr, t_sl = gg.sun_torques(t_m * 7.94, t_dm, k_r, k_l)
        t_wl, t_wr = mltd.wheel_torques(gear, t_m, t_dm)
        assert (1 + k_r) * t_sr == pytest.approx(t_wr)
        assert (1 + k_l) * t_sl == pytest.approx(t_wl)


def test_table2_double_pinion_stresses_by_hand():
    """Table 2's PL (132/36, pinions 24/25, N = 3) at M rated, module 2 mm, face 20 mm.

    F_t = 2 x 416.85 N m/(3 x 36 x 0.002 m) = 3859.7 N at every PL mesh.
    Bending P1 (24 teeth, Lewis Y = 0.337): 3859.7/(20 x 2) x 1.6/0.337 x 1.45475 = 666.46 MPa
    against 602 MPa (planet: reversed bending): margin 602/666.46 - 1 = -0.0967.
    Contact P1-P2: Z_H = sqrt(2/(sin 20 cos 20)) = 2.4946; u = 25/24, (u + 1)/u = 1.96;
    sigma_H = 189.8 x 2.4946 x sqrt(3859.7 x 1.45475/(20 x 48) x 1.96) = 1603.1 MPa.
    Contact P2-ring (internal, d1 = 50 mm, u = 132/25): (u - 1)/u = 107/132;
    sigma_H = 473.47 x sqrt(3859.7 x 1.45475/(20 x 50) x 107/132) = 1010.1 MPa.
    """
    assert gg.tangential_force_n(416.85, 36, 3, 2.0) == pytest.approx(3859.72, abs=0.01)
    assert gg.lewis_form_factor(24) == 0.337
    chk = gg.check_gear_geometry(120, 72, 132, 36, 3, (24,), (24, 25), GEO, 280 * 7.94, 244.0)
    by = {s.name: s for s in chk.stresses}
    b = by["bending PL P1 (M rated)"]
    assert b.stress_mpa == pytest.approx(666.5, abs=0.1)
    assert b.allowable_mpa == pytest.approx(602.0)
    assert b.margin == pytest.approx(-0.0968, abs=1e-3)
    assert by["contact PL P1-P2 (M rated)"].stress_mpa == pytest.approx(1603.1, abs=0.2)
    assert by["contact PL P2-ring (M rated)"].stress_mpa == pytest.approx(1010.1, abs=0.2)
    assert not chk.ok and chk.margins["triangle PL [module]"] == pytest.approx(1.0)
    assert chk.margins["housing PL [mm]"] == pytest.approx(300 - 281)


def test_single_pinion_contact_by_hand():
    """PR 120/72, planet 24, M rated: F_t = 2 x 416.85/(3 x 72 x 0.002) = 1929.9 N;
    sun-planet external, d1 = 48 mm (planet), u = 72/24 = 3, (u + 1)/u = 4/3:
    sigma_H = 473.47 x sqrt(1929.9 x 1.45475/(20 x 48) x 4/3) = 934.9 MPa."""
    chk = gg.check_gear_geometry(120, 72, 132, 36, 3, (24,), (30, 30), GEO, 280 * 7.94, 244.0)
    by = {s.name: s for s in chk.stresses}
    assert by["contact PR sun-P (M rated)"].stress_mpa == pytest.approx(934.9, abs=0.2)


def test_table2_teeth_with_their_best_pinions_pass(paper_cfg):
    """Table 2's own rings pass at module 2 / face 20 with a proper PL pinion pair."""
    from mltd_opt.codesign.integer import paper_geometry

    rules, pair, best = paper_geometry(paper_cfg)
    assert not rules.ok  # the rules' pinions 24/25: flat triangle, overstressed pinions
    assert best.ok, best.reasons
    assert best.profile_shift is None
    assert planetary.triangle_margin(132, 36, *pair) >= 2.25
    assert best.worst_stress().margin >= 0.0


def test_combined_load_case_adds_the_dm_to_m():
    """M and DM at rated torque at once on Table 2, the worse sign (M - DM, t_sun = -244 N m):
    T_sr = (2223.2 - 11/3 x 244) x 3/16 = 249.1 N m, T_sl = -244 - 249.1 = -493.1 N m, i.e.
    493.1/416.85 = 1.183 times PL's M-rated sun torque: every PL stress force x 1.183."""
    t_sr, t_sl = gg.sun_torques(280 * 7.94, -244.0, 5 / 3, -11 / 3)
    assert t_sl == pytest.approx(-(244 + 2223.2 * 3 / 16 - 11 / 3 * 244 * 3 / 16))
    geo = gg.GearGeometry(combined_load_case=True)
    chk = gg.check_gear_geometry(120, 72, 132, 36, 3, (24,), (30, 30), geo, 280 * 7.94, 244.0)
    by = {s.name: s.stress_mpa for s in chk.stresses}
    ratio = abs(t_sl) / 416.85
    assert by["bending PL P1 (M - DM)"] == pytest.approx(ratio * by["bending PL P1 (M rated)"])
    assert "bending PL P1 (M + DM)" in by


# ---------------------------------------------------------------- CLI contract


@pytest.mark.xdist_group("codesign")
def test_codesign_json_has_geometry_fields(codesign_run):
    """mltd-opt codesign --json (the session's run, conftest's ``codesign_run``): every
    integer design has geometry_ok and profile_shift."""
    d = json.loads(codesign_run["stdout"])
    assert d["integer_designs"]
    for des in d["integer_designs"]:
        assert isinstance(des["geometry_ok"], bool)
        shift = des["profile_shift"]
        assert shift is None or all(isinstance(v, float) for v in shift.values())
        assert {"planet_teeth_right", "planet_teeth_left"} <= set(des)
        if des["geometry_ok"]:
            assert (
                planetary.triangle_margin(des["z_rl"], des["z_sl"], *des["planet_teeth_left"])
                >= 2.25
            )
    assert isinstance(d["table2_geometry"]["geometry_ok"], bool)
