"""Independent facts of the twin-track model in time (issue 25, item 7).

* With linear tyres and a small steer step, the yaw-rate response is the linear bicycle's:
  steady gain G = u/(L + K u^2), natural frequency and damping from the closed forms
  (Wong, *Theory of Ground Vehicles*, or any text: the 2x2 (v, r) system's characteristic
  polynomial), to 1 %.
* Work-energy theorem: with drag and rolling resistance removed, the kinetic energy of body
  and wheels changes only by the tyres' slip power and the drive power (to 1e-6 of itself
  over 10 s); a straight coast keeps it.
* A fixed steer settles on a steady state: the state's derivative vanishes there.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy import optimize, signal

from mltd_opt.analysis.handling.manoeuvres import common
from mltd_opt.analysis.handling.model import STATES
from mltd_opt.config import paper_case

V_KMH = 60.0


def _linear_setup(step_s=2e-4, sigma=0.003):
    """Open differential, friction-circle tyres far from saturation, drag and C_r removed,
    near-instant relaxation (the textbook bicycle has none)."""
    cfg = paper_case().replace(drivetrain__kind="open_differential")
    base = common.setup(cfg, V_KMH, 2.0)
    car = dataclasses.replace(base.car, drag=0.0, c_roll=0.0, sigma_y=sigma, sigma_x=sigma)
    return common.setup(cfg, V_KMH, 2.0, car=car, step_s=step_s)


def _bicycle(car, u):
    """Closed forms of the linear bicycle's yaw-rate response to the road-wheel steer."""
    m, iz, a, b, cf, cr = car.m, car.i_z, car.l_f, car.l_r, car.c_f, car.c_r
    L = a + b
    k = m / L * (b / cf - a / cr)
    gain = u / (L + k * u * u)
    wn2 = (cf * cr * L * L + m * u * u * (b * cr - a * cf)) / (m * iz * u * u)
    two_zeta_wn = (m * (a * a * cf + b * b * cr) + iz * (cf + cr)) / (m * iz * u)
    wn = math.sqrt(wn2)
    return gain, wn, two_zeta_wn / (2 * wn), m * u * a / (cr * L)


def test_linear_step_response_is_the_bicycle():
    s = _linear_setup()
    t = s.times(2.5)
    t0 = 0.2
    amp = math.radians(0.1)
    steer = np.where(t >= t0, amp, 0.0)
    tr = s.sim.run(s.x0(), common.inputs(steer, s.speed_mps, 0.0, s.mu))
    u = s.speed_mps
    gain, wn, zeta, tz = _bicycle(s.car, u)
    on = t >= t0
    tt, r = t[on] - t0, tr.state("r")[on] / amp

    def model(tt, g, w, z, T):
        sys = signal.lti([g * T, g], [1 / w**2, 2 * z / w, 1.0])
        return signal.step(sys, T=tt)[1]

    (g_f, w_f, z_f, t_f), _ = optimize.curve_fit(model, tt, r, p0=(gain, wn, zeta, tz))
    assert r[-1] == pytest.approx(gain, rel=0.01)
    assert g_f == pytest.approx(gain, rel=0.01)
    assert w_f == pytest.approx(wn, rel=0.01)
    assert z_f == pytest.approx(zeta, rel=0.01)


def test_energy_balance_of_a_coasting_car():
    """KE(t) - KE(0) = int (drive power + slip power) dt with drag and C_r removed."""
    s = _linear_setup(step_s=0.002, sigma=0.35)
    t = s.times(10.0)
    steer = math.radians(2.0) * np.clip((t - 1.0) / 0.5, 0.0, 1.0)
    w = common.inputs(steer, s.speed_mps, 0.0, s.mu)
    tr = s.sim.run(s.x0(), w)
    ke = tr.output("kinetic_energy")
    power = tr.output("drive_power") + tr.output("slip_power")
    work = np.concatenate([[0.0], np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(t))])
    assert ke[-1] < 0.99 * ke[0]  # the turning tyres dissipate: the test is not vacuous
    assert np.max(np.abs(ke - ke[0] - work)) / ke[0] < 1e-6


def test_straight_coast_keeps_its_kinetic_energy():
    s = _linear_setup(step_s=0.002, sigma=0.35)
    t = s.times(10.0)
    tr = s.sim.run(s.x0(), common.inputs(0.0 * t, s.speed_mps, 0.0, s.mu))
    ke = tr.output("kinetic_energy")
    assert np.max(np.abs(ke - ke[0])) / ke[0] < 1e-6


def test_fixed_steer_settles_on_a_steady_state():
    """At a held steer the derivative of every state but the pose vanishes (to 1e-6 of its
    scale); a root solve of dx/dt = 0 from there stays there."""
    cfg = paper_case()
    s = common.setup(cfg, 80.0, 1.0)
    t = s.times(25.0)
    steer = math.radians(1.5) * np.clip((t - 1.0) / 0.1, 0.0, 1.0)
    w = common.inputs(steer, s.speed_mps, 1.0, s.mu)
    tr = s.sim.run(s.x0(), w)
    x_end = tr.x[:, -1]
    dx = np.array(s.sim.f(x_end, w[:, -1])).ravel()
    moving = [i for i, n in enumerate(STATES) if n not in ("psi", "X", "Y")]
    scale = np.maximum(np.abs(x_end), 1.0)
    assert np.max(np.abs(dx[moving]) / scale[moving]) < 1e-6
    assert tr.state("u")[-1] == pytest.approx(s.speed_mps, rel=1e-6)  # speed hold exact


def test_settled_state_is_the_models_steady_state():
    """The simulation's end state at a held steer is Newton's root of dx/dt = 0 to 1e-6."""
    from mltd_opt.analysis.handling.steady import settled_state

    r = settled_state(paper_case(), 60.0, 2.0)
    assert r["residual"] < 1e-8
    for name, value in r["state"].items():
        assert r["simulated"][name] == pytest.approx(value, rel=1e-6, abs=1e-6), name


def test_vectoring_kinds_share_a_steady_state_inside_their_limits():
    """The same yaw controller and unclipped actuators give the same wheel torques, hence the
    same steady turn, whatever delivers them (MLTD, inner brake, twin motors)."""
    from mltd_opt.analysis.handling.steady import settled_state

    ref = settled_state(paper_case(), 60.0, 2.0)
    for kind in ("brake_tv", "twin_motor"):
        r = settled_state(paper_case().replace(drivetrain__kind=kind), 60.0, 2.0)
        for key in ("ay_mps2", "sideslip_deg", "yaw_rate_radps", "t_wl_nm", "t_wr_nm"):
            assert r[key] == pytest.approx(ref[key], rel=1e-6), (kind, key)


def _mltd_inverse(case):
    """The actuators' wheel torques of (T_m, T_dm, omega_wl, omega_wr, T_w cmd, dT cmd)."""
    import casadi as ca

    from mltd_opt.analysis.handling.actuators import actuators_for

    act = actuators_for(case)
    x = ca.SX.sym("x", 6)
    _, _, start = act._targets(x[4], x[5], x[2], x[3])
    t_wl, t_wr = act._mltd_wheel_torques(x[0], x[1], x[2], x[3], start)
    return ca.Function("inverse", [x], [ca.vertcat(t_wl, t_wr)])


@pytest.mark.parametrize("loss_model", ["mesh", "constant_eta_t"])
def test_mltd_wheel_torques_invert_its_operating_point(loss_model):
    """The MLTD's actuators deliver the wheel torques whose machine torques (the drivetrain's
    ``operating_point``, the equilibrium's) are the actuators' torques: exactly (1e-9) when
    they equal the command's (a steady state), within 1 % of the command's gap otherwise
    (plus 0.1 N m: where the pinion's lossless power crosses zero the smoothed mesh relation
    has roots that far apart); zero total torque (a coast with a yaw moment) included."""
    from mltd_opt.case import resolve

    case = resolve(paper_case().replace(gear_train__loss_model=loss_model))
    dt, inverse = case.drivetrain, _mltd_inverse(case)
    rng = np.random.default_rng(7)
    for _ in range(300):
        w = rng.uniform(20.0, 110.0)
        wl, wr = w + rng.uniform(-3.0, 3.0, 2)
        t_w, zeta = rng.uniform(-600.0, 600.0), rng.uniform(-1.0, 1.0)
        if rng.uniform() < 0.2:
            t_w, zeta = 0.0, 0.0
        t_l, t_r = 0.5 * t_w * (1 - zeta), 0.5 * t_w * (1 + zeta)
        if t_w == 0.0:
            t_l, t_r = -(d := rng.uniform(10.0, 300.0)), d
            op = dt.wheel_operating_point(wl, wr, t_l, t_r, zeta=np.nan)
        else:
            op = dt.operating_point(wl, wr, t_w, zeta)
        a = (float(op.torque["m"]), float(op.torque["dm"]))
        exact = np.array(inverse([*a, wl, wr, t_l + t_r, t_r - t_l])).ravel()
        np.testing.assert_allclose(exact, [t_l, t_r], rtol=1e-9, atol=1e-9)
        c_l, c_r = np.array([t_l, t_r]) + rng.uniform(-300.0, 300.0, 2)
        got = np.array(inverse([*a, wl, wr, c_l + c_r, c_r - c_l])).ravel()
        gap = max(abs(c_l - t_l), abs(c_r - t_r))
        assert np.max(np.abs(got - [t_l, t_r])) <= 0.01 * gap + 0.1
