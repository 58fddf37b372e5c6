"""The drive cycle's split enters the equilibrium's state: one state feeds the energy (issue 24).

Bug (before): ``cycle_sim`` solved every step's equilibrium at zeta = 0 and then shared the
wheel torque out by the policy's split on those wheel speeds and that drive force, so the state
whose tyre forces, slip power and loads fed the energy was not the state at the applied split
(on nds-8 the chosen split's machine input was up to 13 W above the best split's, and the
policy chose zeta = 0 where a split saves the tyres' drag).

Facts checked, each against an independent computation:
- at turning steps with a split, the cycle's machine torques and electrical powers are those of
  a direct Ipopt ``solve_state`` at the step's (v, a_x, mu, a_y, zeta) and the drivetrain's
  operating point at that split (and not those of the zeta = 0 state);
- the power theorem of the steady turn closes on that state: the wheels' power = m a_x v +
  drag + rolling + tyre slip power, and the cell power = wheels + every loss;
- ``min_energy``'s split is the best of a dense search over exact equilibrium states (401
  splits), and never worse than zero's split on the one model.
"""

from __future__ import annotations

import numpy as np
import pytest

from mltd_opt import cycles
from mltd_opt.analysis import cycle_sim, tv_policy
from mltd_opt.analysis.conditions import Conditions
from mltd_opt.analysis.cornering.equilibrium import equilibrium_problem
from mltd_opt.analysis.cruise_equilibrium import equilibrium_condition_points
from mltd_opt.config import paper_case
from mltd_opt.drivetrain import from_config


@pytest.fixture(scope="module")
def cfg():
    c = paper_case()
    assert c.vehicle.turn_model == "equilibrium" and c.drivetrain.kind == "mltd"
    return c


@pytest.fixture(scope="module")
def runs(cfg):
    c = cycles.load("nds-8")
    return {p: cycle_sim.simulate(cfg, c, p) for p in ("zero", "min_energy", "max_grip")}


def _turning_split_steps(tr, n=6):
    """Traction steps in turns (both directions) with a clear split."""
    sel = (tr["tractive_force_n"] > 0) & (np.abs(tr["ay_mps2"]) > 0.5) & (np.abs(tr["zeta"]) > 0.05)
    idx = np.flatnonzero(sel)
    left, right = idx[tr["ay_mps2"][idx] > 0], idx[tr["ay_mps2"][idx] < 0]
    assert left.size >= n // 2 and right.size >= n // 2
    return np.r_[left[:: max(left.size // (n // 2), 1)][: n // 2],
                 right[:: max(right.size // (n // 2), 1)][: n // 2]]  # fmt: skip


def _direct(cfg, tr, i, zeta):
    """Ipopt's state at step i and split zeta; (outputs, physical wheel speeds, a_x_eff)."""
    veh = cfg.vehicle
    v, ay, th = tr["speed_mps"][i], tr["ay_mps2"][i], tr["grade_rad"][i]
    g, c_r = veh.gravity_mps2, veh.rolling_resistance_coefficient
    # the level-equivalent a_x: the grade's force and the rolling on the slope (the cycle's rule)
    ax = tr["ax_mps2"][i] + g * np.sin(th) + c_r * g * (np.cos(th) - 1.0)
    side = 1.0 if ay >= 0 else -1.0
    prob = equilibrium_problem(cfg, machine_limits=False)
    ok, _, out = prob.solve_state(v, ax, cfg.cycle.road_adhesion, abs(ay), side * zeta)
    assert ok
    wl, wr = out["spin"][:2] if side > 0 else out["spin"][1::-1]
    return out, (wl, wr), ax


@pytest.mark.parametrize("policy", ["min_energy", "max_grip"])
def test_machines_are_the_direct_state_at_the_split(cfg, runs, policy):
    """Per turning step: T and P of M and the DM = the drivetrain's operating point on Ipopt's
    state at the applied zeta (rows to 1e-9, so 1e-6 relative); the zeta = 0 state differs."""
    tr = runs[policy].trace
    dt = from_config(cfg)
    rw = cfg.vehicle.wheel_radius_m
    differs = 0
    for i in _turning_split_steps(tr):
        z = tr["zeta"][i]
        out, (wl, wr), _ = _direct(cfg, tr, i, z)
        op = dt.operating_point(wl, wr, out["tractive_force"][0] * rw, z)
        assert tr["tractive_force_n"][i] == pytest.approx(out["tractive_force"][0], rel=1e-6)
        for k, m in dt.electric_machines.items():
            t, w = float(op.torque[k]), float(op.speed[k])
            assert tr[f"t_{k}_nm"][i] == pytest.approx(t, rel=1e-6, abs=1e-6), (i, k)
            p = float(m.electrical_power_w(t, w))
            assert tr[f"p_{k}_w"][i] == pytest.approx(p, rel=1e-6, abs=1e-4), (i, k)
        out0, (wl0, wr0), _ = _direct(cfg, tr, i, 0.0)
        op0 = dt.operating_point(wl0, wr0, out0["tractive_force"][0] * rw, z)
        differs += abs(float(op0.torque["m"]) - tr["t_m_nm"][i]) > 1e-4 * abs(tr["t_m_nm"][i])
    assert differs >= 3  # the old computation (the zero-split state) is told apart


def test_power_theorem_closes_at_the_split(cfg, runs):
    """Wheels' power = m a_x v + drag + rolling + slip power of the same state (the steady
    turn's power theorem, from Ipopt's state), and cells = wheels + every loss."""
    tr = runs["min_energy"].trace
    veh = cfg.vehicle
    dt = from_config(cfg)
    for i in _turning_split_steps(tr):
        out, _, ax = _direct(cfg, tr, i, tr["zeta"][i])
        torque, drag, rolling, slip = out["power"]
        v = tr["speed_mps"][i]
        drag_hand = 0.5 * veh.air_density_kg_m3 * veh.drag_coefficient * veh.frontal_area_m2 * v**3
        assert drag == pytest.approx(drag_hand, rel=1e-9)
        assert slip > 0.0
        assert torque == pytest.approx(veh.mass_kg * ax * v + drag + rolling + slip, rel=1e-6)
        assert tr["p_wheels_w"][i] == pytest.approx(torque, rel=1e-6)
        assert tr["cornering_resistance_n"][i] * v == pytest.approx(slip, rel=1e-5, abs=1e-3)
        losses = sum(tr[f"loss_{k}_w"][i] for k in dt.electric_machines)
        losses += tr["p_gear_loss_w"][i] + tr["p_aux_w"][i] + tr["p_battery_loss_w"][i]
        assert tr["p_cells_w"][i] == pytest.approx(torque + losses, rel=1e-9)


def test_min_energy_is_the_dense_search_on_exact_states(cfg, runs):
    """At turning traction steps the chosen split's machine input is within 0.5 W of the best
    of 401 splits, each its own batched equilibrium state (the zero-split search missed up
    to 13 W here), and never above zero's split's state."""
    c = runs["min_energy"]
    tr = c.trace
    dt = from_config(cfg)
    idx = np.flatnonzero((tr["tractive_force_n"] > 0) & (np.abs(tr["ay_mps2"]) > 0.5))
    idx = idx[:: max(idx.size // 12, 1)][:12]
    z = np.linspace(-1.0, 1.0, 401)
    for i in idx:
        v = tr["speed_mps"][i]
        cond = Conditions.create(
            np.full(z.size, v), tr["ax_mps2"][i], tr["ay_mps2"][i] / v**2, tr["grade_rad"][i]
        )
        pts = equilibrium_condition_points(cfg, cond, z)
        p = tv_policy.machine_input_w(dt, pts["op"])
        ok = pts["steady_state"] & dt.electric_machines["dm"].in_envelope(
            pts["op"].torque["dm"], pts["op"].speed["dm"]
        )
        chosen = tr["p_m_w"][i] + tr["p_dm_w"][i]
        assert chosen <= np.min(np.where(ok, p, np.inf)) + 0.5, i
        assert chosen <= p[z.size // 2] + 1e-9  # zeta = 0's state


def test_split_energy_is_against_the_zero_split_state(runs):
    """p_split = machine input at the split's state - at zeta = 0's state: on the steps with a
    split it is the zero policy's run's machine input minus min_energy's (the zero policy's
    steps are zeta = 0's own states), and it is 0 on the other steps."""
    z, e = runs["zero"].trace, runs["min_energy"].trace
    split = e["zeta"] != 0.0
    assert split.sum() > 50
    assert np.all(e["p_split_w"][~split] == 0.0)
    p_zero = z["p_m_w"] + z["p_dm_w"]
    p_split = e["p_m_w"] + e["p_dm_w"]
    np.testing.assert_allclose(
        e["p_split_w"][split], (p_split - p_zero)[split], rtol=1e-9, atol=1e-6
    )
    assert runs["min_energy"].split_energy_wh < 0.0
