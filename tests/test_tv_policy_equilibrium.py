"""The torque-vectoring policies' grip check on the equilibrium: one check, the energy's model.

Bug (before): on the equilibrium (the default turn model) ``tv_policy.grip_margin_mps2`` and
``beyond_grip`` still used the paper's algebraic model (and the fast solver's a_y*), while the
cycle's energy came from the equilibrium's states: two models for one step.

Facts checked, against independent computations:
- the margin at a condition and split is the smaller axle's friction-circle capacity minus its
  tyres' lateral force in Ipopt's own ``solve_state`` at that condition and split;
- it follows the equilibrium's limit turn a_y*(zeta) of Ipopt's ``solve(..., zeta=)``: > 0
  below it, 0 (to 2e-3 m/s^2) at it where an axle saturates, and -inf (no steady state within
  the tyres) 1 % beyond it, whatever row binds there;
- ``beyond_grip`` agrees with the equilibrium's a_y* over the zeta bounds (Ipopt), and a turn
  just within it has a steady state at its optimal split;
- the cycle's trace carries the margin of the applied split's own state.
"""

from __future__ import annotations

import numpy as np
import pytest

from mltd_opt import cycles
from mltd_opt.analysis import cycle_sim, tv_policy
from mltd_opt.analysis.cornering.equilibrium import equilibrium_problem
from mltd_opt.config import paper_case
from mltd_opt.drivetrain import from_config

# (v [m/s], a_x [m/s^2], zeta [-], turn)
POINTS = [(12.0, 0.0, 0.0, "left"), (20.0, 0.5, 0.3, "left"), (25.0, -0.5, -0.4, "right"),
          (15.0, 1.0, 0.6, "right"), (30.0, 0.0, 0.9, "left")]  # fmt: skip


@pytest.fixture(scope="module")
def cfg():
    c = paper_case()
    assert c.vehicle.turn_model == "equilibrium"
    return c


@pytest.fixture(scope="module")
def prob(cfg):
    return equilibrium_problem(cfg, machine_limits=False)


@pytest.mark.parametrize(("v", "ax", "zeta", "turn"), POINTS)
def test_margin_is_the_direct_states_axle_margin(cfg, prob, v, ax, zeta, turn):
    """At 0.8 a_y*(zeta): min over the axles of (capacity - |F_y|)/m of Ipopt's state."""
    mu = cfg.cycle.road_adhesion
    ay_star = prob.solve(v, ax, mu, turn=turn, zeta=zeta).ay_max_mps2
    side = 1.0 if turn == "left" else -1.0
    ay = 0.8 * ay_star
    ok, _, out = prob.solve_state(v, ax, mu, ay, side * zeta)  # the left-turn frame
    assert ok
    cap, f_y = out["capacity"], out["lateral_forces"]
    axles = [cap[i] + cap[i + 1] - abs(f_y[i] + f_y[i + 1]) for i in (0, 2)]
    direct = min(axles) / cfg.vehicle.mass_kg
    ours = tv_policy.grip_margin_mps2(cfg, v, ax, side * ay, 0.0, zeta)
    assert float(ours) == pytest.approx(direct, rel=1e-6, abs=1e-6)
    assert direct > 0.2


@pytest.mark.parametrize(("v", "ax", "zeta", "turn"), POINTS)
def test_margin_follows_the_equilibriums_limit_turn(cfg, prob, v, ax, zeta, turn):
    """Below a_y*(zeta) (Ipopt, fixed zeta) the margin is > 0 and falls with a_y; at a_y* it
    is 0 where both wheels of an axle saturate (the knee's rounding: 2e-3 m/s^2), else the
    binding row is a wheel's slip bound; 1 % past a_y* there is no state: -inf."""
    r = prob.solve(v, ax, cfg.cycle.road_adhesion, turn=turn, zeta=zeta)
    assert r.ok
    side = 1.0 if turn == "left" else -1.0
    frac = np.array([0.5, 0.9, 0.99, 1.0, 1.01])
    m = tv_policy.grip_margin_mps2(cfg, np.full(frac.size, v), ax, side * frac * r.ay_max_mps2,
                                   0.0, zeta)  # fmt: skip
    assert np.all(m[:3] > 0.0) and np.all(np.diff(m[:4]) < 0.0)
    assert m[4] == -np.inf
    if not any(a.startswith("slip_bound") for a in r.active):
        assert m[3] == pytest.approx(0.0, abs=2e-3)


def test_beyond_grip_is_the_equilibriums_limit(cfg, prob):
    """Samples at 0.98 and 1.02 of a_y*(v, a_x) over the zeta bounds (Ipopt): the first are
    within (and have a steady state at the optimum's split), the second beyond."""
    dt = from_config(cfg)
    mu = cfg.cycle.road_adhesion
    pts = [(14.0, 0.3, "left"), (22.0, -0.4, "right"), (28.0, 0.0, "left")]
    v, ax, ay, zeta = [], [], [], []
    for vi, axi, turn in pts:
        r = prob.solve(vi, axi, mu, turn=turn)
        assert r.ok
        side = 1.0 if turn == "left" else -1.0
        for f in (0.98, 1.02):
            v.append(vi), ax.append(axi), ay.append(side * f * r.ay_max_mps2)
            zeta.append(r.zeta_opt)
    v, ax, ay, zeta = (np.array(a) for a in (v, ax, ay, zeta))
    beyond = tv_policy.beyond_grip(cfg, dt, v, ax, ay, 0.0 * v, np.ones(v.size, bool))
    np.testing.assert_array_equal(beyond, np.tile([False, True], len(pts)))
    margin = tv_policy.grip_margin_mps2(cfg, v, ax, ay, 0.0, zeta)
    assert np.all(margin[::2] > 0.0)


def test_cycle_trace_margin_is_the_applied_splits_state(cfg):
    """nds-8 under max_grip: the trace's margin at the moving steps equals grip_margin_mps2 at
    the step's (v, a_x, a_y, grade) and applied zeta, and max_grip's margin is never below the
    zero policy's (both on the equilibrium's states)."""
    c = cycles.load("nds-8")
    g = cycle_sim.simulate(cfg, c, "max_grip").trace
    z = cycle_sim.simulate(cfg, c, "zero").trace
    mv = np.flatnonzero(g["speed_mps"] >= cycle_sim.V_STOP_MPS)
    direct = tv_policy.grip_margin_mps2(
        cfg, g["speed_mps"][mv], g["ax_mps2"][mv], g["ay_mps2"][mv], g["grade_rad"][mv],
        g["zeta"][mv],
    )  # fmt: skip
    np.testing.assert_allclose(g["grip_margin_mps2"][mv], direct, rtol=1e-9, atol=1e-9)
    assert np.all(g["grip_margin_mps2"][mv] >= z["grip_margin_mps2"][mv] - 1e-9)
    assert np.sum(g["zeta"][mv] != 0.0) > 100
