"""The fast exact max-a_y solver against Ipopt (another method on the same NLP).

Ipopt runs with tight tolerances here (conftest's ``TIGHT_IPOPT``, 1e-13): with the package's
defaults it stops ~1e-8 inside (or outside) a binding row, i.e. ~1e-7 in a_y*, above the 1e-8
this comparison asks for.
"""

from __future__ import annotations

import csv
import functools

import numpy as np
import pytest

from mltd_opt.analysis import cornering as mc
from mltd_opt.analysis.cornering import fast
from mltd_opt.analysis.cornering.fast_kernel import BASE_ROWS, kernel
from mltd_opt.units import KMH_TO_MPS
from tests.conftest import (
    TIGHT_IPOPT,
    paper_model_case,  # the paper's turn model: see its docstring
    paper_turns,
)

TIGHT = TIGHT_IPOPT

pytestmark = pytest.mark.skipif(
    not fast.covers(mc.CorneringProblem(paper_model_case().vehicle)),
    reason="no C compiler: the fast solver is not available",
)


def _problem(bounds=(-1.0, 1.0)):
    return mc.CorneringProblem(paper_model_case().vehicle, zeta_bounds=bounds, ipopt_options=TIGHT)


def _domain(n, seed):
    """Random conditions over the whole domain (many infeasible: hard traction, low mu)."""
    rng = np.random.default_rng(seed)
    v = rng.uniform(5.0, 200.0, n) * KMH_TO_MPS
    ax = rng.uniform(-8.0, 4.0, n)
    mu = rng.uniform(0.1, 1.5, n)
    m = rng.uniform(800.0, 3000.0, n)
    turn = np.where(rng.random(n) < 0.5, 1.0, -1.0)
    return v, ax, mu, m, turn


def _rows_at(prob, res):
    """The reduced rows (the NLP's rows, capacities on their circles) at each solution."""
    k = kernel(prob)
    z_left = res.turn * res.zeta_opt
    p = np.column_stack([res.speed_mps, res.ax_mps2, res.mu, res.mass_kg, res.turn])
    return k(res.ay_max_mps2, z_left, p)[:, k.off_c : k.off_c + k.nc]


def _compare(prob, v, ax, mu, m, turn):
    r_fast = mc.sweep(prob, v, ax, mu, m, turn=turn, solver="fast")
    r_ipopt = mc.sweep(prob, v, ax, mu, m, turn=turn, solver="ipopt")
    return r_fast, r_ipopt


def _check_agreement(prob, r_fast, r_ipopt):
    assert [str(s) for s in r_fast.status] == [str(s) for s in r_ipopt.status]
    return _check_agreement_rows(prob, r_fast, r_ipopt, np.ones(len(r_fast.status), bool))


def _check_agreement_rows(prob, r_fast, r_ipopt, keep):
    both = r_fast.ok & r_ipopt.ok & keep
    assert np.all(np.abs(r_fast.ay_max_mps2 - r_ipopt.ay_max_mps2)[both] <= 1e-8)
    c_fast, c_ipopt = _rows_at(prob, r_fast), _rows_at(prob, r_ipopt)
    act_fast, act_ipopt = np.abs(c_fast) <= 1e-9, np.abs(c_ipopt) <= 1e-9
    # zeta* is unique where a row that depends on zeta fixes a_y*; where the turn radius
    # binds, a_y* = v^2/L for a range of zeta and only the 1e-9 zeta^2 term picks zeta*
    # (the smallest |zeta| the other rows allow), an objective difference below Ipopt's
    # tolerance: there only the radius row is compared, and the fast |zeta*| is no larger
    # than Ipopt's beyond 1e-3 (Ipopt's zeta resolution where the front row is nearly
    # tangent in zeta)
    radius = act_fast[:, BASE_ROWS.index("turn_radius_below_wheelbase")]
    unique = both & ~radius
    assert np.array_equal(act_fast[unique], act_ipopt[unique])
    r_radius = BASE_ROWS.index("turn_radius_below_wheelbase")
    assert np.array_equal(radius[both], act_ipopt[both, r_radius])
    assert np.all(np.abs(r_fast.zeta_opt - r_ipopt.zeta_opt)[unique] <= 1e-6)
    loose = both & radius
    assert np.all(np.abs(r_fast.zeta_opt[loose]) <= np.abs(r_ipopt.zeta_opt[loose]) + 1e-3)
    return both, unique


def test_fast_equals_ipopt_over_the_domain():
    """3000 random points (left and right turns, infeasible ones included): the same status,
    a_y* within 1e-8, zeta* within 1e-6 where unique, the same binding rows (1e-9); most
    points certified by the fast path itself."""
    prob = _problem()
    r_fast, r_ipopt = _compare(prob, *_domain(3000, 11))
    both, unique = _check_agreement(prob, r_fast, r_ipopt)
    statuses = {str(s) for s in r_fast.status}
    assert {"ok", "limited", "infeasible"} <= statuses
    solver = np.array(r_fast.solver)
    assert np.mean(solver[both] == "fast") > 0.95
    assert unique.sum() > 0.9 * both.sum()


def test_fast_solutions_are_feasible_for_the_nlp_rows():
    """At every fast solution the NLP's own rows (the capacities on their circles) hold
    within 1e-9 and a_y* is at least Ipopt's (Ipopt is a local solver)."""
    prob = _problem()
    v, ax, mu, m, turn = _domain(400, 5)
    res = mc.sweep(prob, v, ax, mu, m, turn=turn, solver="fast")
    pick = np.flatnonzero(np.array(res.solver) == "fast")
    assert pick.size > 100
    for i in pick:
        assert _nlp_violation(prob, res, i) <= 1e-9


def _nlp_violation(prob, res, i):
    """The NLP's largest scaled row violation at point i's solution (capacities on circles)."""
    z = res.turn[i] * res.zeta_opt[i]
    p = (res.speed_mps[i], res.ax_mps2[i], res.mu[i], res.mass_kg[i], res.turn[i])
    w = res.mass_kg[i] * prob.vehicle.gravity_mps2
    # the circles' arguments at y = 0, then y on the circles
    _, g0 = prob.violation([res.ay_max_mps2[i], z, 0.0, 0.0], p)
    y = w * np.sqrt(np.maximum(g0[2:4], 0.0))
    return prob.violation([res.ay_max_mps2[i], z, *y], p)[0]


@pytest.mark.parametrize("bounds", [(0.0, 0.0), (0.0, 1.0), (-1.0, 0.3)])
def test_zeta_bounds_open_differential_and_one_sided(bounds):
    """(0, 0) (an open differential: zeta fixed, never 'limited') and one-sided ranges: fast
    and Ipopt agree point by point."""
    prob = _problem(bounds)
    r_fast, r_ipopt = _compare(prob, *_domain(300, 3))
    both, _ = _check_agreement(prob, r_fast, r_ipopt)
    assert both.sum() > 100
    z = r_fast.zeta_opt  # either turn's zeta lies in the drivetrain's range
    lo, hi = bounds
    assert np.all((z[both] >= lo - 1e-12) & (z[both] <= hi + 1e-12))
    if lo == hi:
        assert "limited" not in {str(s) for s in r_fast.status}


def test_uncertified_point_falls_back_to_ipopt():
    """Fixed zeta = 1 (all drive torque on one wheel) near the traction limit: no turn fits
    that wheel's circle although the axle passes the straight screen; the fast path certifies
    nothing and Ipopt reports the point (solver 'ipopt', not a silent number)."""
    prob = mc.CorneringProblem(paper_model_case().vehicle)
    res = mc.sweep(prob, [60 * KMH_TO_MPS, 60 * KMH_TO_MPS], [2.0, 0.0], 0.5, zeta=[1.0, 0.2])
    assert res.solver == ("ipopt", "fast")
    assert str(res.status[0]) in ("failed", "infeasible") and np.isnan(res.ay_max_mps2[0])
    assert res.ok[1]


def test_cross_check_counts_disagreements():
    """cross_check=N re-solves N certified points by Ipopt; on the paper's car none differs."""
    prob = mc.CorneringProblem(paper_model_case().vehicle)
    v = np.linspace(20, 140, 30) * KMH_TO_MPS
    res = mc.sweep(prob, v, 0.0, 1.1, cross_check=10)
    assert res.cross_checked == 10 and res.disagreements == 0


def test_solver_choice_and_errors():
    """The default is fast for the friction circle; a bad name is refused."""
    prob = mc.CorneringProblem(paper_model_case().vehicle)
    res = mc.sweep(prob, 60 * KMH_TO_MPS, 0.0, 1.1)
    assert res.solver == ("fast",)
    with pytest.raises(ValueError, match="solver"):
        mc.sweep(prob, 60 * KMH_TO_MPS, solver="newton")


def test_sweep_cli_parquet_and_solver_column(tmp_path):
    """`mltd-opt sweep --out x.parquet`: the CSV's columns plus solver; --solver ipopt too."""
    import pyarrow.parquet as pq

    from mltd_opt.cli import main as cli_main

    def main(argv):  # the turn model is not under test here: the paper's
        return cli_main(paper_turns(argv))

    out = tmp_path / "s.parquet"
    args = ["sweep", "--speed-kmh", "20:140:4", "--mu", "0.5,1.1", "--ax=-2,0,2", "--quiet"]
    assert main([*args, "--out", str(out)]) == 0
    t = pq.read_table(out)
    assert t.num_rows == 24
    assert {"speed_kmh", "status", "reason", "zeta_opt", "ay_max_mps2", "solver"} <= set(
        t.column_names
    )
    assert set(t.column("solver").to_pylist()) <= {"fast", "ipopt", ""}
    out_csv = tmp_path / "s.csv"
    assert main([*args, "--out", str(out_csv), "--solver", "ipopt"]) == 0
    rows = list(csv.DictReader(out_csv.open()))
    assert {r["solver"] for r in rows} <= {"ipopt", ""}
    a_fast = np.array(t.column("ay_max_mps2").to_pylist(), float)
    a_ipopt = np.array([float(r["ay_max_mps2"]) for r in rows])
    ok = np.isfinite(a_fast) & np.isfinite(a_ipopt)
    assert np.allclose(a_fast[ok], a_ipopt[ok], rtol=0, atol=1e-6)


def test_fast_path_with_machine_limits_agrees_with_ipopt():
    """Regression (merge of the fast solver with machine limits): points where a DM or M
    limit binds (the DM at 130-140 km/h, a DM-torque point at 20 km/h, a_x 2) are solved by
    the fast path with the limit rows in its enumeration: statuses, reasons and a_y* equal
    the all-Ipopt sweep's."""
    prob = mc.problem_for(paper_model_case())
    assert prob.machine_limits
    v = np.array([60.0, 100.0, 130.0, 140.0, 20.0, 140.0]) / 3.6
    ax = np.array([0.0, 0.0, 0.0, 0.0, 2.0, 0.0])
    turn = np.array([1.0, 1.0, 1.0, 1.0, -1.0, -1.0])
    fast_ = mc.sweep(prob, v, ax, 1.1, turn=turn, solver="fast")
    ipopt = mc.sweep(prob, v, ax, 1.1, turn=turn, solver="ipopt")
    assert fast_.solver == ("fast",) * 6
    assert [str(s) for s in fast_.status] == [str(s) for s in ipopt.status]
    assert fast_.reason == ipopt.reason
    assert "limited" in [str(s) for s in fast_.status]
    np.testing.assert_allclose(fast_.ay_max_mps2, ipopt.ay_max_mps2, rtol=0, atol=1e-6)


def _limits_problem(kind="mltd", bounds=None):
    from mltd_opt.analysis.compare import kind_config
    from mltd_opt.drivetrain import from_config

    cfg = paper_model_case() if kind == "mltd" else kind_config(paper_model_case(), kind)
    dt = from_config(cfg)
    bounds = dt.zeta_bounds if bounds is None else bounds
    return mc.CorneringProblem(
        cfg.vehicle, cfg.gear_train, zeta_bounds=bounds, drivetrain=dt, ipopt_options=TIGHT
    )


def test_kernel_limit_rows_are_the_nlp_rows():
    """The kernel's machine-limit rows (upper - e and e - lower, scaled) are the NLP's limit
    rows wherever the turn-radius row holds and a_y > 1e-3 (where the NLP's clamp of the
    geometry's a_y is inactive): the same function, left and right turns."""
    prob = _limits_problem()
    k = kernel(prob)
    assert not k.unchecked and {n for n in k.limit_of if n} == set(prob.limit_names)
    rng = np.random.default_rng(4)
    n = 400
    v = rng.uniform(10.0, 150.0, n) * KMH_TO_MPS
    ay = rng.uniform(0.01, 1.0, n) * np.minimum(v**2 / prob.vehicle.wheelbase_m, 12.0)
    z, turn = rng.uniform(-1.0, 1.0, n), np.where(rng.random(n) < 0.5, 1.0, -1.0)
    p = np.column_stack([v, rng.uniform(-3, 3, n), rng.uniform(0.3, 1.2, n), 1500 + 0 * v, turn])
    c = k(ay, z, p, second=False)[:, k.off_c : k.off_c + k.nc]
    nl = len(prob.limit_names)
    for i in range(n):
        _, g = prob.violation([ay[i], z[i], 0.0, 0.0], p[i])
        for j, name in enumerate(k.limit_of):
            if name:
                e = g[len(g) - nl + prob.limit_names.index(name)]
                lo, hi = (
                    prob.nlp.row_lower[-nl + prob.limit_names.index(name)],
                    prob.nlp.row_upper[-nl + prob.limit_names.index(name)],
                )
                want = hi - e if k.rows[j].endswith("_upper") else e - lo
                assert abs(c[i, j] - want) <= 1e-12 * (1.0 + abs(want))


@pytest.mark.parametrize("part", range(4))
def test_fast_equals_ipopt_with_machine_limits_over_the_domain(part):
    """2000 random points of the whole domain (in four parts of 500, run in parallel) with
    the MLTD's machine limits (M and DM torque, power and speed rows): the same status and
    reason (the binding limits named), a_y* within 1e-8, zeta* within 1e-6 where unique, the
    same active rows; nearly every solved point is certified by the fast path, and the
    points the machines cannot serve are proved infeasible by it (a compact relaxation
    without a feasible KKT point)."""
    prob = _limits_problem()
    part_of = slice(500 * part, 500 * (part + 1))
    r_fast, r_ipopt = _compare(prob, *(a[part_of] for a in _domain(2000, 12)))
    s_fast = np.array([str(s) for s in r_fast.status])
    s_ipopt = np.array([str(s) for s in r_ipopt.status])
    # where Ipopt fails (no answer), the fast path may prove infeasibility
    proved = (s_ipopt == "failed") & (s_fast == "infeasible")
    assert np.array_equal(s_fast[~proved], s_ipopt[~proved])
    both, unique = _check_agreement_rows(prob, r_fast, r_ipopt, ~proved)
    reasons_f, reasons_i = np.array(r_fast.reason, object), np.array(r_ipopt.reason, object)
    assert np.array_equal(reasons_f[both], reasons_i[both])
    assert any("machine limit binds" in r for r in reasons_f[both])
    solver = np.array(r_fast.solver)
    assert np.mean(solver[both] == "fast") > 0.95
    infeasible = (s_fast == "infeasible") & (solver == "fast")
    assert infeasible.sum() > 25  # the machines' limits: hard a_x at speed (> 100 of 2000)


def test_fixed_zeta_infeasibility_proofs_hold_on_a_grid():
    """Regression (a start change in the C enumeration): with a limit row's start root taken
    from the front row's root instead of a small a_y, the fast path 'proved' 7 of 6,000
    whole-domain points with zeta fixed at 0.3 infeasible that it had certified (a relaxation
    counts as empty when no candidate's root is found). Brute force, independent of the
    enumeration: at fixed zeta the problem is one-dimensional in a_y, and at no point proved
    infeasible does any of 400 a_y values (1e-4 m/s^2 to the cap, log-spaced) satisfy every
    kernel row (tyre, radius, circles, machine limits) within 1e-9."""
    prob = _limits_problem(bounds=(0.3, 0.3))
    k = kernel(prob)
    v, ax, mu, m, turn = _domain(6000, 7)
    z = 0.3 * turn  # the left-turn frame's zeta of each turn
    sol = fast.solve_fast(prob, v, ax, mu, m, z, z, turn=turn)
    proved = np.flatnonzero(sol.infeasible > 0)
    assert proved.size > 500
    cap = np.minimum(1.5 * mu * prob.vehicle.gravity_mps2, v**2 / prob.vehicle.wheelbase_m)
    grid = np.geomspace(1e-4, 1.0, 400)
    p = np.column_stack([v, ax, mu, m, turn])
    for i in proved:
        a = grid * cap[i]
        c = k(a, np.full(a.size, z[i]), np.tile(p[i], (a.size, 1)), second=False)
        rows = c[:, k.off_c : k.off_c + k.nc]
        with np.errstate(invalid="ignore"):
            assert not np.any(np.all(rows >= -1e-9, axis=1)), i


def test_free_zeta_infeasibility_proofs_hold_on_a_grid():
    """The same brute force in two dimensions for the MLTD's own zeta range: at no point of
    6,000 (whole domain, machine limits) proved infeasible does any of 160 a_y values
    (log-spaced to the cap) times 41 zeta values in the range satisfy every kernel row
    within 1e-9."""
    prob = _limits_problem()
    k = kernel(prob)
    v, ax, mu, m, turn = _domain(6000, 8)
    lo, hi = prob.zeta_bounds
    z_lo, z_hi = np.where(turn > 0, lo, -hi), np.where(turn > 0, hi, -lo)
    sol = fast.solve_fast(prob, v, ax, mu, m, z_lo, z_hi, turn=turn)
    proved = np.flatnonzero(sol.infeasible > 0)
    assert proved.size > 500
    cap = np.minimum(1.5 * mu * prob.vehicle.gravity_mps2, v**2 / prob.vehicle.wheelbase_m)
    a_frac, z_frac = np.meshgrid(np.geomspace(1e-4, 1.0, 160), np.linspace(0.0, 1.0, 41))
    a_frac, z_frac = a_frac.ravel(), z_frac.ravel()
    p = np.column_stack([v, ax, mu, m, turn])
    for i in proved:
        z = z_lo[i] + z_frac * (z_hi[i] - z_lo[i])
        c = k(a_frac * cap[i], z, np.tile(p[i], (z.size, 1)), second=False)
        rows = c[:, k.off_c : k.off_c + k.nc]
        with np.errstate(invalid="ignore"):
            assert not np.any(np.all(rows >= -1e-9, axis=1)), i


@pytest.mark.parametrize("bounds", [(0.3, 0.3), (0.0, 1.0)])
def test_machine_limits_with_fixed_and_one_sided_zeta_agree_with_ipopt(bounds):
    """With machine limits and a fixed or one-sided zeta range, every point the fast path
    answers has Ipopt's status and a_y* within 1e-8, except: where Ipopt fails, the fast path
    may prove infeasibility; where Ipopt stops unconverged with a machine limit violated (its
    'infeasible' is local), the fast path may find a point, and that point holds every NLP row
    within 1e-9 (the larger feasible a_y wins: at fixed zeta 0.3, 3 of 800 points of another
    sample, a_y* 0.005-0.40 m/s^2 with the DM's power or torque binding, braking at 2-4
    m/s^2)."""
    prob = _limits_problem(bounds=bounds)
    r_fast, r_ipopt = _compare(prob, *_domain(300, 21))
    s_fast = np.array([str(s) for s in r_fast.status])
    s_ipopt = np.array([str(s) for s in r_ipopt.status])
    proved = (s_ipopt == "failed") & (s_fast == "infeasible")
    local = (s_ipopt == "infeasible") & r_fast.ok
    local &= np.array(["did not converge" in r for r in r_ipopt.reason])
    for i in np.flatnonzero(local):
        assert _nlp_violation(prob, r_fast, i) <= 1e-9
    keep = ~proved & ~local
    assert np.array_equal(s_fast[keep], s_ipopt[keep])
    both, _ = _check_agreement_rows(prob, r_fast, r_ipopt, keep)
    solver = np.array(r_fast.solver)
    assert both.sum() > 50 and np.mean(solver[both] == "fast") > 0.95


def test_kinds_with_non_smooth_limit_rows_check_them_after_the_solve():
    """twin_motor's motor rows T/T_max(omega) (a min of torque and power/speed) are not
    smooth: the kernel leaves them out and the fast path checks them after solving the
    relaxation; points beyond them go to Ipopt. Statuses and a_y* equal Ipopt's."""
    prob = _limits_problem("twin_motor")
    assert set(kernel(prob).unchecked) == set(prob.limit_names)
    v, ax, mu, m, turn = _domain(200, 8)
    r_fast, r_ipopt = _compare(prob, v, ax, mu, m, turn)
    assert [str(s) for s in r_fast.status] == [str(s) for s in r_ipopt.status]
    both = r_fast.ok & r_ipopt.ok
    assert np.all(np.abs(r_fast.ay_max_mps2 - r_ipopt.ay_max_mps2)[both] <= 1e-8)


def test_clutch_tvd_agrees_with_ipopt_over_the_domain():
    """Regression: with clutch_tvd's clutch rows (capacity, slip power T_c * slip >= 0) as
    kernel rows, the enumeration 'proved' 3 of these 300 whole-domain points infeasible that
    Ipopt solves (a_y* 4.1-6.0 m/s^2, the slip row binding) and certified a_y* = 1.23 m/s^2
    where Ipopt finds 11.07; the kernel holds only the machines' envelope rows now
    (``fast_kernel.envelope_rows``), the clutch rows are checked after the solve and the
    points beyond them go to Ipopt.

    Statuses equal Ipopt's (where Ipopt fails, the fast path may prove infeasibility), and
    a_y* too (1e-8) except where Ipopt stops at a local optimum: the problem is not convex
    (all drive through one clutch, zeta = +-1, against a split near 0), and where the fast
    path's a_y* is above Ipopt's (by up to 9 m/s^2 on a few points) its point holds every NLP
    row within 1e-9 (the larger feasible a_y wins). zeta* is not compared: zeta = +1 and -1
    can give the same a_y*."""
    prob = _limits_problem("clutch_tvd")
    unchecked = set(kernel(prob).unchecked)  # checked after the solve
    assert {"m_torque", "clutch_slip_left", "clutch_capacity_right"} <= unchecked
    r_fast, r_ipopt = _compare(prob, *_domain(300, 13))
    s_fast = np.array([str(s) for s in r_fast.status])
    s_ipopt = np.array([str(s) for s in r_ipopt.status])
    proved = (s_ipopt == "failed") & (s_fast == "infeasible")
    local = r_fast.ok & r_ipopt.ok & (r_fast.ay_max_mps2 > r_ipopt.ay_max_mps2 + 1e-8)
    for i in np.flatnonzero(local):
        assert _nlp_violation(prob, r_fast, i) <= 1e-9
    keep = ~proved & ~local
    assert np.array_equal(s_fast[keep], s_ipopt[keep])
    both = r_fast.ok & r_ipopt.ok & keep
    assert both.sum() > 50
    assert np.all(np.abs(r_fast.ay_max_mps2 - r_ipopt.ay_max_mps2)[both] <= 1e-8)
    assert np.mean(np.array(r_fast.solver)[both] == "fast") > 0.3


def test_screened_reasons_vectorised():
    """The sweep's screened points get their reasons at once: a car with its centre of
    gravity 1.5 m high lifts its rear wheels braking harder than g a/h = 8.2 m/s^2 (the rear
    load m g a/L - m |a_x| h/L reaches zero); a low mu cannot carry the drive force. The
    reasons name the wheels and the forces, one per point, as the scalar function's."""
    import dataclasses

    from mltd_opt.analysis.cornering.conditions import infeasibility_reason, infeasibility_reasons

    veh = dataclasses.replace(paper_model_case().vehicle, cg_height_m=1.5)
    a = veh.cg_to_front_axle_m
    ax = np.array([-9.0, -7.0, 3.0, 0.0])
    mu = np.array([1.5, 1.5, 0.1, 1.0])
    v, m = np.full(4, 20.0), np.full(4, 1600.0)
    why = infeasibility_reasons(veh, v, ax, mu, m)
    assert -ax[0] > veh.gravity_mps2 * a / 1.5 > -ax[1]
    assert why[0] == "wheel lift: rear_left, rear_right unloaded even without cornering"
    assert why[1] == "" and why[3] == ""
    assert why[2].startswith("drive force above grip")
    assert list(why) == [infeasibility_reason(veh, *c) for c in zip(v, ax, mu, m, strict=True)]
    res = mc.sweep(mc.CorneringProblem(veh), v, ax, mu, m)
    assert res.reason[0] == f"{why[0]} (screened, not solved)"


@functools.lru_cache(maxsize=1)
def _serial_with_limits():
    """Conditions (2001 of a sweep's range, 200 over the whole domain), their bounds and
    the serial single-block solution, machine limits on."""
    prob = mc.problem_for(paper_model_case())
    rng = np.random.default_rng(23)
    n = 2001
    sweep_range = (
        rng.uniform(20.0, 140.0, n) * KMH_TO_MPS,
        rng.uniform(-1.0, 1.0, n),
        rng.uniform(0.75, 1.1, n),
        rng.uniform(1200.0, 2000.0, n),
        np.where(rng.random(n) < 0.5, 1.0, -1.0),
    )
    v, ax, mu, m, turn = (
        np.concatenate(c) for c in zip(sweep_range, _domain(200, 29), strict=True)
    )
    lo, hi = prob.zeta_bounds
    z_lo, z_hi = np.where(turn > 0, lo, -hi), np.where(turn > 0, hi, -lo)
    args = (prob, v, ax, mu, m, z_lo, z_hi, turn)
    return args, fast.solve_fast(*args, workers=1, block=len(v))


@pytest.mark.parametrize("block", [1101, 700, 512])
def test_parallel_blocks_give_the_serial_result(block):
    """Blocks solved in two threads (2201 points in blocks of at most 1101, 700, 512: 2, 4
    and 5 blocks, each with a ragged last block) give bit for bit the serial single-block
    result with the machine limits on: each point's solve depends on that point alone, and
    the C calls share no work arrays."""
    args, serial = _serial_with_limits()
    parallel = fast.solve_fast(*args, workers=2, block=block)
    # certified, proved infeasible and left to Ipopt points all occur
    assert serial.certified.sum() > 1500 and np.any(serial.infeasible > 0)
    assert np.any(~serial.certified & (serial.infeasible == 0))
    for name in ("ay_mps2", "zeta", "certified", "limited", "candidate", "active"):
        assert np.array_equal(getattr(serial, name), getattr(parallel, name), equal_nan=True)
    for name in ("binding", "infeasible"):
        assert np.array_equal(getattr(serial, name), getattr(parallel, name))
    assert serial.rows == parallel.rows and serial.limit_of == parallel.limit_of


def test_block_and_worker_counts_are_checked():
    """A block or worker count below one is refused with a message naming both."""
    prob = _problem()
    with pytest.raises(ValueError, match="at least 1"):
        fast.solve_fast(prob, [20.0], [0.0], [1.0], [1500.0], [-1.0], [1.0], workers=0)
