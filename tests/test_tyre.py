"""Tests of the tyre protocol (:mod:`mltd_opt.tyre`) and its friction circle.

Hand values: a wheel with mu F_z = 5000 N carrying F_x = 3000 N has sqrt(5000^2 - 3000^2) =
4000 N of lateral capacity left (a 3-4-5 triangle).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from scipy.optimize import brentq

from mltd_opt import config, tyre
from mltd_opt.analysis import cornering as mc
from mltd_opt.tyre.friction_circle import ROW_NAMES
from mltd_opt.units import KMH_TO_MPS
from mltd_opt.vehicle import cornering_state, road_loads

FC = tyre.get("friction_circle")
V60 = 60.0 * KMH_TO_MPS


# ------------------------------------------------------------------ registry
def test_registry_matches_config_choices():
    """Every model the config accepts is registered, under its own name, and nothing else."""
    assert set(tyre.MODELS) == set(config.TYRE_MODELS)
    for name, model in tyre.MODELS.items():
        assert model.name == name
        assert isinstance(model, tyre.TyreModel)


def test_unknown_model_is_one_line_listing_valid_ones():
    """An unknown name: one-line SchemaError (a ValueError) naming tyre.model and the models."""
    with pytest.raises(ValueError, match="tyre.model") as exc:
        tyre.get("magic_formula_v9")
    msg = str(exc.value)
    assert "\n" not in msg
    assert "'magic_formula_v9'" in msg and "friction_circle" in msg


# ------------------------------------------------------------------ capacities
def test_friction_circle_capacity_by_hand():
    """mu F_z = 5000 N (mu 1.25, F_z 4000 N), F_x = 3000 N -> 4000 N; F_x = 0 -> 5000 N;
    F_x = mu F_z -> 0; the sign of F_x (braking) does not matter."""
    assert FC.grip(4000.0, 1.25) == pytest.approx(5000.0, rel=1e-15)
    assert FC.lateral_capacity(4000.0, 3000.0, 1.25) == pytest.approx(4000.0, rel=1e-15)
    assert FC.lateral_capacity(4000.0, -3000.0, 1.25) == pytest.approx(4000.0, rel=1e-15)
    assert FC.lateral_capacity(4000.0, 0.0, 1.25) == pytest.approx(5000.0, rel=1e-15)
    assert FC.lateral_capacity(4000.0, 5000.0, 1.25) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.filterwarnings("ignore:invalid value encountered in sqrt")
def test_capacity_on_numpy_and_casadi():
    """The same function on arrays (NaN beyond the circle) and on CasADi SX (same values)."""
    fz = np.array([4000.0, 2000.0, 1000.0])
    fx = np.array([3000.0, 1500.0, 2000.0])
    got = FC.lateral_capacity(fz, fx, 1.25)
    np.testing.assert_allclose(got[:2], [4000.0, 2000.0], rtol=1e-15)
    assert math.isnan(got[2])  # |F_x| = 2000 N > mu F_z = 1250 N
    a, b, m = ca.SX.sym("fz"), ca.SX.sym("fx"), ca.SX.sym("mu")
    f = ca.Function("cap", [a, b, m], [FC.lateral_capacity(a, b, m)])
    assert float(f(4000.0, 3000.0, 1.25)) == pytest.approx(4000.0, rel=1e-15)


def test_vehicle_limits_are_the_tyres(paper_cfg):
    """cornering_state's wheel limits and axle limits are the tyre's: front = sum of the
    driven wheels' lateral capacities with their F_x (eq 45), rear = sum of grips (eq 46)."""
    s = cornering_state(paper_cfg.vehicle, V60, 0.5, 8.0, 0.4, 1.05)
    fz = [float(f) for f in s.tyre_loads]
    assert s.tyre_limits == pytest.approx([1.05 * f for f in fz], rel=1e-15)
    fxl, fxr = float(s.drive_force_left), float(s.drive_force_right)
    front = math.sqrt((1.05 * fz[0]) ** 2 - fxl**2) + math.sqrt((1.05 * fz[1]) ** 2 - fxr**2)
    assert float(s.front_lateral_limit) == pytest.approx(front, rel=1e-12)
    assert float(s.rear_lateral_limit) == pytest.approx(1.05 * (fz[2] + fz[3]), rel=1e-12)


# ------------------------------------------------------------------ NLP rows
def _contribution():
    loads = tuple(ca.SX.sym(n) for n in ("fz_fl", "fz_fr", "fz_rl", "fz_rr"))
    fxl, fxr, fyf, fyr, mu, w = (ca.SX.sym(n) for n in ("fxl", "fxr", "fyf", "fyr", "mu", "w"))
    point = tyre.NLPPoint(loads, (fxl, fxr, 0.0, 0.0), fyf, fyr, mu, w)
    return FC.nlp_contribution(point), [*loads, fxl, fxr, fyf, fyr, mu, w]


def test_nlp_contribution_names_bounds_and_rows_by_hand():
    """Two capacities y_l, y_r >= 0 and four rows >= 0, evaluated at hand values.

    F_z = (5000, 4000, 3000, 2000) N, mu = 1, F_x = (3000, 0) N, F_yf = 7000 N, F_yr = 4000 N,
    w = 10000 N, y = (4000, 3500) N: front (4000 + 3500 - 7000)/w = 0.05; rear
    (5000 - 4000)/w = 0.1; circles (5000^2 - 3000^2 - 4000^2)/w^2 = 0 and
    (4000^2 - 3500^2)/w^2 = 0.0375.
    """
    tc, syms = _contribution()
    assert (
        tc.row_names
        == ROW_NAMES
        == (
            "front_lateral_adhesion",
            "rear_lateral_adhesion",
            "friction_circle_front_left",
            "friction_circle_front_right",
        )
    )
    assert tc.variable_names == ("lateral_capacity_front_left", "lateral_capacity_front_right")
    assert tc.lower == (0.0, 0.0) and tc.upper == (math.inf, math.inf)
    assert tc.row_lower == (0.0,) * 4 and tc.row_upper == (math.inf,) * 4
    f = ca.Function("rows", [*tc.variables, *syms], [ca.vertcat(*tc.rows)])
    vals = np.array(
        f(4000.0, 3500.0, 5000.0, 4000.0, 3000.0, 2000.0, 3000.0, 0.0, 7000.0, 4000.0, 1.0, 1e4)
    ).ravel()
    np.testing.assert_allclose(vals, [0.05, 0.1, 0.0, 0.0375], atol=1e-15)
    guess = tc.initial_guess(np.array([1.0, 0.5]), np.array([1600.0, 1600.0]), 10.0)
    np.testing.assert_allclose(guess, [[4000.0, 4000.0], [2000.0, 2000.0]])


def test_problem_rows_are_tyre_then_vehicle(paper_cfg):
    """The NLP's rows: the tyre's, then wheel lift and turn radius; x = (a_y, zeta, y_l, y_r);
    with machine limits (the default) the drivetrain's limit rows follow."""
    limited = mc.problem_for(paper_cfg)
    assert limited.constraint_names == mc.CONSTRAINT_NAMES + limited.limit_names
    p = mc.problem_for(paper_cfg, machine_limits=False)
    assert p.constraint_names == ROW_NAMES + mc.VEHICLE_ROW_NAMES == mc.CONSTRAINT_NAMES
    assert p.variable_names[:2] == ("a_y", "zeta") and p.nx == 4 and p.ng == 9
    assert p.tyre is tyre.get(paper_cfg.tyre.model)


class _HalfGrip(type(FC)):
    """A test model: the friction circle of half the road's mu (the NLP must use the tyre)."""

    name = "half_grip"

    def grip(self, tyre_load_n, mu):
        return 0.5 * mu * tyre_load_n


def test_nlp_goes_through_the_tyre_model(paper_cfg):
    """A tyre with grip 0.5 mu F_z on a road of mu 1.1 is the friction circle at mu 0.55: the
    same optimum (a_y* within 1e-9 m/s^2, zeta* within 1e-7), and the screen follows it."""
    veh = paper_cfg.vehicle
    half = mc.CorneringProblem(veh, tyre=_HalfGrip()).solve(V60, 0.0, 1.1)
    ref = mc.CorneringProblem(veh).solve(V60, 0.0, 0.55)
    assert half.ok and ref.ok
    assert half.ay_max_mps2 == pytest.approx(ref.ay_max_mps2, abs=1e-9)
    assert half.zeta_opt == pytest.approx(ref.zeta_opt, abs=1e-7)
    assert half.tyre_limits_n == pytest.approx(ref.tyre_limits_n, rel=1e-12)
    args = (veh, V60, 3.0, 1.1, veh.mass_kg)
    assert mc.straight_feasible(*args)
    assert not mc.straight_feasible(*args, tyre=_HalfGrip())


# ------------------------------------------------------------------ the screen
def _grip_limit_ax(veh, mu):
    """a_x [m/s^2] at which the straight-driving F_trac equals the front axle's mu F_zf."""

    def margin(ax):
        with np.errstate(invalid="ignore"):  # eq 45 is NaN beyond the grip; loads are not
            s = cornering_state(veh, V60, ax, 0.0, 0.0, mu)
        return float(road_loads(veh, V60, ax).tractive) - mu * float(
            s.tyre_loads[0] + s.tyre_loads[1]
        )

    return brentq(margin, 0.0, 9.0, xtol=1e-12)


def test_screen_agrees_with_the_nlp(paper_cfg):
    """The screen flips where F_trac = mu F_zf (found by root finding on the straight state):
    just below it the NLP solves; just above it the screen says infeasible and so does the NLP,
    with the tyre's reason; at a_x = 9 both say infeasible."""
    veh, mu = paper_cfg.vehicle, 1.0
    ax_lim = _grip_limit_ax(veh, mu)
    assert 3.0 < ax_lim < 9.0
    # the tyre's screen against the tyre's NLP: no machine limits (M's 80 kW binds first here)
    prob = mc.problem_for(paper_cfg, machine_limits=False)
    below, above = ax_lim - 0.02, ax_lim + 0.02
    assert mc.straight_feasible(veh, V60, below, mu, veh.mass_kg)
    assert not mc.straight_feasible(veh, V60, above, mu, veh.mass_kg)
    r_below = prob.solve(V60, below, mu, sensitivities=False)
    assert r_below.ok and r_below.ay_max_mps2 > 0
    for ax in (above, 9.0):
        r = prob.solve(V60, ax, mu, sensitivities=False)
        assert r.status == "infeasible" and math.isnan(r.ay_max_mps2)
        assert r.reason.startswith("drive force above grip")
    masks = mc.straight_feasible(veh, np.full(3, V60), np.array([below, above, 9.0]), mu, 1600.0)
    np.testing.assert_array_equal(masks, [True, False, False])
    # a margin below 1 also flags the nearly infeasible (0.02 m/s^2 of 1600 kg is 32 N, under
    # 1 % of the ~6 kN front grip); straight cruising stays well inside it
    assert not mc.straight_feasible(veh, V60, below, mu, veh.mass_kg, margin=0.99)
    assert mc.straight_feasible(veh, V60, 0.0, mu, veh.mass_kg, margin=0.99)


def test_screen_in_chunks_is_the_screen_point_by_point(paper_cfg):
    """Above 65,536 points the screen runs in chunks (a million points' fresh temporaries cost
    0.6 s of page faults): a 120,000-point grid (broadcast against a mu row and a scalar or
    row of masses, with a margin) gives the mask of its rows screened one by one (each
    below the chunk size: the unchunked path)."""
    veh = paper_cfg.vehicle
    v, ax = np.meshgrid(np.linspace(1.0, 55.0, 400), np.linspace(-9.0, 5.0, 300))
    mu = np.linspace(0.1, 1.5, 400)
    for m, margin in ((1600.0, 1.0), (np.linspace(800.0, 3000.0, 400), 0.9)):
        got = mc.straight_feasible(veh, v, ax, mu, m, margin=margin)
        assert got.shape == v.shape and 0.1 < got.mean() < 0.9
        want = np.array(
            [
                mc.straight_feasible(veh, v[i], ax[i], mu, m, margin=margin)
                for i in range(v.shape[0])
            ]
        )
        np.testing.assert_array_equal(got, want)
