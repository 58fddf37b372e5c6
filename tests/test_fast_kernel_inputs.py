"""One compiled fast kernel for every vehicle, its cache key and the cache's size bound."""

from __future__ import annotations

import dataclasses
import os
import subprocess
import uuid

import numpy as np
import pytest

import mltd_opt.analysis.cornering as mc
from mltd_opt import cache
from mltd_opt.analysis.cornering import fast, fast_kernel
from mltd_opt.units import KMH_TO_MPS
from tests.conftest import (  # the paper's turn model: see its docstring
    TIGHT_IPOPT,
    paper_model_case,
)

TIGHT = TIGHT_IPOPT
# a_y* of the two solvers agree to Ipopt's tolerance on the objective -a_y/g (1e-13 here),
# with room for the KKT residual's scaling: 1e-8 m/s^2, as tests/test_cornering_fast.py
AY_TOL = 1e-8

needs_cc = pytest.mark.skipif(fast_kernel.c_compiler() is None, reason="no C compiler")

OTHER = {  # every field the issue names, moved well away from the paper's car
    "cg_height_m": 0.62,
    "track_m": 1.62,
    "cg_to_front_axle_m": 1.05,
    "cg_to_rear_axle_m": 1.75,
    "roll_stiffness_front_nm_per_rad": 9.0e4,
    "roll_stiffness_rear_nm_per_rad": 3.0e4,
}


def _points(n, seed):
    rng = np.random.default_rng(seed)
    v = rng.uniform(20.0, 150.0, n) * KMH_TO_MPS
    ax = rng.uniform(-2.0, 1.5, n)
    mu = rng.uniform(0.4, 1.2, n)
    m = rng.uniform(1200.0, 2000.0, n)
    turn = np.where(rng.random(n) < 0.5, 1.0, -1.0)
    return v, ax, mu, m, turn


@needs_cc
def test_two_vehicles_share_one_library_and_agree_with_ipopt():
    """Two cars differing in CG height, track, axle distances and roll stiffnesses use the
    same compiled library (one cache file), and each one's fast a_y* and status agree with
    Ipopt's on that car's own problem (guards the per-config kernel of issue 26: every field
    but the mass was baked into the C)."""
    veh = paper_model_case().vehicle
    other = dataclasses.replace(veh, **OTHER)
    p1 = mc.CorneringProblem(veh, ipopt_options=TIGHT)
    p2 = mc.CorneringProblem(other, ipopt_options=TIGHT)
    k1, k2 = fast_kernel.kernel(p1), fast_kernel.kernel(p2)
    assert k1.library == k2.library and k1.compiled is k2.compiled
    assert not np.array_equal(k1.vehicle, k2.vehicle)
    pts = _points(40, 5)
    for prob in (p1, p2):
        r_fast = mc.sweep(prob, *pts[:4], turn=pts[4], solver="fast")
        r_ipopt = mc.sweep(prob, *pts[:4], turn=pts[4], solver="ipopt")
        assert [str(s) for s in r_fast.status] == [str(s) for s in r_ipopt.status]
        both = r_fast.ok & r_ipopt.ok
        assert both.sum() >= 30 and np.sum(np.array(r_fast.solver) == "fast") >= 30
        diff = np.abs(r_fast.ay_max_mps2 - r_ipopt.ay_max_mps2)[both]
        assert np.all(diff <= AY_TOL)
    # the two cars' optima differ (the inputs reach the rows)
    a1 = mc.sweep(p1, *pts[:4], turn=pts[4]).ay_max_mps2
    a2 = mc.sweep(p2, *pts[:4], turn=pts[4]).ay_max_mps2
    assert np.nanmax(np.abs(a1 - a2)) > 1e-2


@needs_cc
def test_vehicles_per_point_in_one_call_are_each_cars_answer():
    """solve_fast with a different vehicle at each point (one call, one kernel) gives at
    each point Ipopt's a_y* of that point's own car."""
    veh = paper_model_case().vehicle
    rng = np.random.default_rng(11)
    n = 24
    cars = [
        dataclasses.replace(
            veh,
            cg_height_m=rng.uniform(0.4, 0.7),
            track_m=rng.uniform(1.4, 1.7),
            roll_stiffness_front_nm_per_rad=rng.uniform(3e4, 1e5),
        )
        for _ in range(n)
    ]
    v, ax, mu, m, _ = _points(n, 2)
    base = mc.CorneringProblem(veh)
    table = np.array([fast_kernel.vehicle_inputs(c) for c in cars])
    sol = fast.solve_fast(base, v, ax, mu, m, -np.ones(n), np.ones(n), vehicles=table)
    assert sol.certified.sum() >= n - 2
    for i in np.flatnonzero(sol.certified):
        r = mc.CorneringProblem(cars[i], ipopt_options=TIGHT).solve(
            v[i], ax[i], mu[i], m[i], sensitivities=False
        )
        assert abs(r.ay_max_mps2 - sol.ay_mps2[i]) <= AY_TOL


def test_library_key_is_the_source_and_the_compiler_only():
    """The library's key is a function of the generated source and the compiler: the same
    text gives the same key, one changed character another (a docstring of the package is
    not an input, so editing one cannot change it)."""
    src = "double f(double x) { return x; }\n"
    k = fast_kernel.library_key(src, "/usr/bin/cc")
    assert k == fast_kernel.library_key(src, "/usr/bin/cc")
    assert k != fast_kernel.library_key(src.replace("x;", "x ;"), "/usr/bin/cc")
    assert k != fast_kernel.library_key(src, "/usr/bin/clang")


@needs_cc
def test_changed_package_text_regenerates_but_does_not_recompile(monkeypatch):
    """Where the package's text changes (its digest; a docstring edit does that) but the
    generated source does not, the kernel is found in the cache without compiling: the
    regression of issue 26 (the key hashed every package file, so a docstring recompiled)."""
    structure = fast_kernel.Structure(True, None, False)
    lib = fast_kernel.compiled(structure).library
    fast_kernel.compiled.cache_clear()
    # a digest no process has seen (a fixed text's index note is shared by every checkout
    # using this cache, and may name another version's library)
    edited = f"a docstring was edited {uuid.uuid4().hex}"
    monkeypatch.setattr(fast_kernel, "package_digest", lambda *v: edited)

    def no_compile(*args, **kwargs):
        raise AssertionError(f"compiled again: {args}")

    monkeypatch.setattr(subprocess, "run", no_compile)
    try:
        assert fast_kernel.compiled(structure).library == lib
    finally:
        fast_kernel.compiled.cache_clear()


def test_prune_evicts_the_least_recently_used_first(tmp_path):
    """With a bound of 250 bytes, of four 100-byte files the two used longest ago go, oldest
    first; a file marked used (touch) is young again and stays."""
    files = []
    for i in range(4):
        f = tmp_path / "k" / f"f{i}.so"
        f.parent.mkdir(exist_ok=True)
        f.write_bytes(b"x" * 100)
        os.utime(f, ns=(10**18 + i * 10**9, 10**18 + i * 10**9))
        files.append(f)
    cache.touch(files[0])  # used now: the youngest
    removed = cache.prune(max_bytes=250, root=tmp_path)
    assert removed == [files[1], files[2]]
    assert [f.exists() for f in files] == [True, False, False, True]


def test_prune_keeps_the_new_entry_and_the_bound_is_configurable(tmp_path, monkeypatch):
    """The entry just written is never evicted, even over the bound; the bound is
    MLTD_OPT_CACHE_MAX_MB megabytes (default 200), and a bad value is one error naming it."""
    f = tmp_path / "big.so"
    f.write_bytes(b"x" * 1000)
    assert cache.prune(keep=(f,), max_bytes=10, root=tmp_path) == [] and f.exists()
    monkeypatch.delenv("MLTD_OPT_CACHE_MAX_MB", raising=False)
    assert cache.cache_max_bytes() == 200_000_000
    monkeypatch.setenv("MLTD_OPT_CACHE_MAX_MB", "0.0005")
    assert cache.cache_max_bytes() == 500
    assert cache.prune(root=tmp_path) == [f]
    monkeypatch.setenv("MLTD_OPT_CACHE_MAX_MB", "lots")
    with pytest.raises(ValueError, match="MLTD_OPT_CACHE_MAX_MB"):
        cache.cache_max_bytes()


def test_without_a_compiler_ipopt_solves_and_says_so_once(monkeypatch, capsys):
    """No C compiler: the sweep solves by Ipopt (solver 'ipopt' at every point, a_y* as
    Ipopt's) and stderr carries one line saying so, however often the kernel is asked."""
    monkeypatch.setattr(fast_kernel, "c_compiler", lambda: None)
    monkeypatch.setattr(fast_kernel, "_WARNED", [])
    prob = mc.CorneringProblem(paper_model_case().vehicle)
    v, ax, mu, m = np.array([20.0, 30.0]), np.zeros(2), np.ones(2), np.full(2, 1500.0)
    res = mc.sweep(prob, v, ax, mu, m)
    mc.sweep(prob, v, ax, mu, m)
    assert set(res.solver) == {"ipopt"} and all(res.ok)
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no C compiler" in err[0] and "Ipopt" in err[0]


@needs_cc
def test_machine_limit_kernel_is_shared_by_vehicles_and_agrees_with_ipopt():
    """With the MLTD's machine limits (one kernel per drivetrain form), two cars differing in the
    fields above and the wheel radius (which scales the machines' speeds and torques) share
    one library, and each car's fast a_y* and status agree with Ipopt's."""
    from mltd_opt.case import resolve

    cfg = paper_model_case()
    dt = resolve(cfg).drivetrain
    other = dataclasses.replace(cfg.vehicle, **OTHER, wheel_radius_m=0.33)
    probs = [
        mc.CorneringProblem(
            veh, cfg.gear_train, drivetrain=dt, zeta_bounds=dt.zeta_bounds, ipopt_options=TIGHT
        )
        for veh in (cfg.vehicle, other)
    ]
    k1, k2 = (fast_kernel.kernel(p) for p in probs)
    assert k1.library == k2.library and any(k1.limit_of)
    v, ax, mu, m, turn = _points(30, 8)
    v = np.minimum(1.4 * v, 150.0 * KMH_TO_MPS)  # faster: the machines' power rows bind
    for prob in probs:
        r_fast = mc.sweep(prob, v, ax, mu, m, turn=turn, solver="fast")
        r_ipopt = mc.sweep(prob, v, ax, mu, m, turn=turn, solver="ipopt")
        assert [str(s) for s in r_fast.status] == [str(s) for s in r_ipopt.status]
        both = r_fast.ok & r_ipopt.ok
        assert both.sum() >= 20
        assert np.all(np.abs(r_fast.ay_max_mps2 - r_ipopt.ay_max_mps2)[both] <= AY_TOL)


# configs of the paper's MLTD that differ in gear and machine numbers only (issue 26: the
# machine-limit kernel was compiled per drivetrain config)
DRIVETRAIN_SETS = (
    (
        "gear_train.motor_ratio=9.5",
        "gear_train.efficiency=0.93",
        "traction_motor.rated_power_kw=55",
        "traction_motor.max_torque_nm=230",
        "distributing_motor.torque_scale=0.35",
    ),
    (
        "distributing_motor.speed_scale=0.6",
        "gear_train.ring_teeth_right=84",
        "gear_train.sun_teeth_right=42",
        "gear_train.ring_teeth_left=168",
        "gear_train.sun_teeth_left=42",
    ),
)


def _limited_problem(overrides=()):
    from mltd_opt.case import resolve
    from mltd_opt.config import load_config

    case = resolve(load_config(None, list(overrides)))
    dt = case.drivetrain
    prob = mc.CorneringProblem(
        case.vehicle, case.config.gear_train, drivetrain=dt, zeta_bounds=dt.zeta_bounds,
        ipopt_options=TIGHT,
    )  # fmt: skip
    return prob, dt


def test_drivetrain_inputs_are_the_configs_numbers():
    """The drivetrain's kernel inputs are its config's numbers (r_m, tooth counts) and its
    machines' envelopes as the machine model gives them (M's rated power 55 kW -> 55,000 W,
    the DM's peak torque 0.35 x the Prius map's 305 N m); a change of numbers keeps the form,
    a change of the loss model (another form of the rows) does not."""
    from mltd_opt.analysis.cornering.fast_drivetrain import drivetrain_form, drivetrain_inputs

    _, base = _limited_problem()
    _, other = _limited_problem(DRIVETRAIN_SETS[0])
    f0, f1 = drivetrain_form(base), drivetrain_form(other)
    assert f0 == f1 and hash(f0) == hash(f1)
    x = dict(zip(f1.input_names, drivetrain_inputs(other), strict=True))
    assert x["gear.motor_ratio"] == 9.5 and x["gear.ring_teeth_right"] == 120
    assert x["m.rated_power_w"] == pytest.approx(55e3)
    assert x["dm.peak_torque_nm"] == pytest.approx(0.35 * 305.0)
    _, const = _limited_problem(("gear_train.loss_model=constant_eta_t",))
    assert drivetrain_form(const) != f0


def test_a_number_the_rows_branch_on_stays_fixed():
    """The brake kind's scale is max(capacity, 1) in Python, which a symbol cannot take: its
    capacity stays fixed in the form (two capacities, two forms) while r_m is an input."""
    from mltd_opt.analysis.cornering.fast_drivetrain import drivetrain_form

    forms = [
        drivetrain_form(
            _limited_problem(("drivetrain.kind=brake_tv", f"drivetrain.brake_torque_max_nm={c}"))[1]
        )
        for c in (1500, 1800)
    ]
    assert forms[0] != forms[1]
    assert "params.motor_ratio" in forms[0].numbers
    assert "params.brake_torque_max_nm" not in forms[0].numbers


@needs_cc
def test_drivetrain_configs_share_one_library_and_agree_with_ipopt(monkeypatch):
    """Three MLTD configs differing in r_m, eta_t, the tooth counts, M's torque and power and
    the DM's scales use one compiled library (no compile after the first: the compiler is
    replaced by a failure), and each one's fast a_y* and status agree with Ipopt's on its
    own problem (the regression of issue 26: a machine-limit kernel per drivetrain config)."""
    probs = [_limited_problem()[0]]
    first = fast_kernel.kernel(probs[0])

    def no_compile(*args, **kwargs):
        raise AssertionError(f"compiled again: {args}")

    monkeypatch.setattr(subprocess, "run", no_compile)
    probs += [_limited_problem(s)[0] for s in DRIVETRAIN_SETS]
    kernels = [fast_kernel.kernel(p) for p in probs[1:]]
    assert all(k.compiled is first.compiled for k in kernels)
    v, ax, mu, m, turn = _points(24, 8)
    v = np.minimum(1.4 * v, 150.0 * KMH_TO_MPS)  # faster: the machines' rows bind
    answers = []
    for prob in probs:
        r_fast = mc.sweep(prob, v, ax, mu, m, turn=turn, solver="fast")
        r_ipopt = mc.sweep(prob, v, ax, mu, m, turn=turn, solver="ipopt")
        assert [str(s) for s in r_fast.status] == [str(s) for s in r_ipopt.status]
        assert np.sum(np.array(r_fast.solver) == "fast") == v.size
        both = r_fast.ok & r_ipopt.ok
        assert both.sum() >= 12
        assert np.all(np.abs(r_fast.ay_max_mps2 - r_ipopt.ay_max_mps2)[both] <= AY_TOL)
        answers.append(r_fast.ay_max_mps2)
    # the configs' optima differ (the drivetrain's inputs reach the rows)
    for a in answers[1:]:
        assert np.nanmax(np.abs(a - answers[0])) > 1e-2


@needs_cc
@pytest.mark.parametrize(
    "overrides",
    [
        DRIVETRAIN_SETS[0] + DRIVETRAIN_SETS[1][:1],
        ("drivetrain.kind=open_differential", "drivetrain.motor_ratio=6.3",
         "traction_motor.rated_power_kw=65"),
    ],
    ids=["mltd", "open_differential"],
)  # fmt: skip
def test_symbolic_drivetrain_rows_are_the_nlp_rows_of_that_config(overrides):
    """With another config's numbers as inputs, the kernel's machine-limit rows are that
    config's NLP rows (built with the numbers themselves) at random points where the NLP's
    clamp of the geometry's a_y is inactive: the symbols stand for the right fields."""
    prob, _ = _limited_problem(overrides)
    k = fast_kernel.kernel(prob)
    assert any(k.limit_of) and {n for n in k.limit_of if n} == set(prob.limit_names)
    rng = np.random.default_rng(6)
    n = 120
    v = rng.uniform(10.0, 150.0, n) * KMH_TO_MPS
    ay = rng.uniform(0.01, 1.0, n) * np.minimum(v**2 / prob.vehicle.wheelbase_m, 12.0)
    z, turn = rng.uniform(-1.0, 1.0, n), np.where(rng.random(n) < 0.5, 1.0, -1.0)
    p = np.column_stack([v, rng.uniform(-3, 3, n), rng.uniform(0.3, 1.2, n), 1500 + 0 * v, turn])
    c = k(ay, z, p, second=False)[:, k.off_c : k.off_c + k.nc]
    nl = len(prob.limit_names)
    lo_all, hi_all = prob.nlp.row_lower[-nl:], prob.nlp.row_upper[-nl:]
    for i in range(n):
        g = np.asarray(prob.violation([ay[i], z[i], 0.0, 0.0], p[i])[1], float)[-nl:]
        for j, name in enumerate(k.limit_of):
            if name:
                r = prob.limit_names.index(name)
                want = hi_all[r] - g[r] if k.rows[j].endswith("_upper") else g[r] - lo_all[r]
                assert abs(c[i, j] - want) <= 1e-12 * (1.0 + abs(want)), (i, k.rows[j])


@needs_cc
def test_sweep_cli_with_another_ratio_and_rating_compiles_nothing(tmp_path, monkeypatch):
    """`mltd-opt sweep --set gear_train.motor_ratio=... --set traction_motor.rated_power_kw=...`
    after one sweep of the paper's case: no compiler call (it is replaced by a failure) and
    every point solved by the fast path (issue 26: such a sweep compiled for 13-15 s)."""
    import csv

    from mltd_opt.cli import main

    args = ["sweep", "--speed-kmh", "40:120:3", "--mu", "0.7,1.0", "--quiet"]
    args += ["--set", "vehicle.turn_model=paper"]  # the fast solver's model (the default is not)
    assert main([*args, "--out", str(tmp_path / "a.csv")]) == 0

    def no_compile(*a, **kw):
        raise AssertionError(f"compiled: {a}")

    monkeypatch.setattr(subprocess, "run", no_compile)
    other = ["--set", "gear_train.motor_ratio=9.37", "--set", "traction_motor.rated_power_kw=58.5"]
    assert main([*args, *other, "--out", str(tmp_path / "b.csv")]) == 0
    rows = list(csv.DictReader((tmp_path / "b.csv").open()))
    assert len(rows) == 6 and {r["solver"] for r in rows} == {"fast"}
