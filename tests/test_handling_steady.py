"""The model in time settles on the steady-turn equilibrium (issue 25, item 1).

Both checks are against the equilibrium's own solve (``EquilibriumProblem.solve_state`` and
``solve``, Ipopt on the balances of ``derivations/steady_turn.py``), never against the model
in time's own output:

* at a held steer the model in time settles (:func:`settled_state`: simulated, then Newton on
  dx/dt = 0); the equilibrium solved at that state's speed, a_y = |V| r and torque split
  zeta returns the same steer, sideslip, tractive force and tyre loads to 1e-6 (the two share
  the physics: Ackermann steer, drag against the velocity, rolling resistance inside the slip
  force, one load transfer, one tyre law per model);
* a slow ramp steer reaches the equilibrium's a_y* within 1 %.

Found on the way (Magic Formula tyre, 60 km/h, mu 1): held steers of 7-8 deg settle, stable
(every eigenvalue of the linearised model's real part below -0.39 1/s), at a_y 8.30-8.32
m/s^2 with the open differential, with the light inner front wheel past its own peak (its
slope at constant drive force -1350 to -2810 N/rad). The equilibrium's former per-wheel
``lateral_peak_*`` rows forbade those states (a_y* 8.25, 1 % short of a 120 s ramp's 8.34);
its per-axle rows (``lateral_peak_front``/``_rear``: the axle's force still rising in its
slip angle) keep them and still keep Ipopt off the falling branch: a_y* 8.33.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

from derivations import steady_turn as st
from derivations import vehicle_statics as vs
from mltd_opt.analysis.cornering.equilibrium import equilibrium_problem
from mltd_opt.analysis.handling.manoeuvres import common
from mltd_opt.analysis.handling.model import car_of
from mltd_opt.analysis.handling.steady import settled_state
from mltd_opt.case import resolve
from mltd_opt.config import paper_case
from mltd_opt.vehicle.steady_turn import tyre_loads_of_forces

MU = 1.0
V_KMH = 60.0


def test_load_transfer_of_forces_is_eq_25():
    """The one load transfer both models use, from the wheels' ground-force sum F_X, is the
    paper's eq 25 with F_trac = F_X + F_roll (the drive forces carry the ground forces and the
    rolling resistance), the drag at h_g and the rolling resistance at R_w."""
    f_air = vs.road_loads()["air_drag_force"]
    ours = st.load_transfer_of_forces().subs(
        {st.F_X: vs.F_trac - vs.F_roll, st.F_roll_x: -vs.F_roll, st.F_air_x: -f_air,
         st.h_a: st.h_g}
    )  # fmt: skip
    ours = ours.subs({st.h_g: vs.h_g, st.R_w: vs.R_w, st.l_f: vs.l_f, st.l_r: vs.l_r})
    assert sp.simplify(ours - vs.longitudinal_load_transfer()) == 0


def _cfg(kind, tyre):
    return paper_case().replace(
        drivetrain__kind=kind, tyre__model=tyre, vehicle__turn_model="equilibrium"
    )


def _split(t_wl, t_wr):
    """zeta of the equilibrium's drive split F_l = (1 - zeta)/2 F, F_r = (1 + zeta)/2 F."""
    return (t_wr - t_wl) / (t_wr + t_wl)


COMBOS = [
    ("open_differential", "friction_circle"),
    ("mltd", "friction_circle"),
    pytest.param("open_differential", "magic_formula", marks=pytest.mark.slow),
    pytest.param("mltd", "magic_formula", marks=pytest.mark.slow),
    pytest.param("mltd", "load_sensitive", marks=pytest.mark.slow),
]


@pytest.mark.parametrize(("kind", "tyre"), COMBOS)
def test_held_steer_settles_on_the_equilibrium(kind, tyre):
    """Steer, sideslip, tractive force, loads (and the Magic Formula's wheel spins) to 1e-6."""
    cfg = _cfg(kind, tyre)
    steer = math.radians(2.0)
    r = settled_state(cfg, V_KMH, math.degrees(steer), mu=MU)
    assert r["residual"] < 1e-8
    s = r["state"]
    speed, beta = math.hypot(s["u"], s["v"]), math.atan2(s["v"], s["u"])
    zeta = _split(r["t_wl_nm"], r["t_wr_nm"])
    prob = equilibrium_problem(cfg)
    ok, x, out = prob.solve_state(speed, 0.0, MU, speed * s["r"], zeta)
    assert ok
    xv = dict(zip(prob.variable_names, x, strict=True))
    veh = prob.vehicle
    weight = veh.mass_kg * veh.gravity_mps2
    assert xv["steer"] == pytest.approx(steer, rel=1e-6)
    assert xv["sideslip"] == pytest.approx(beta, rel=1e-6, abs=1e-9)
    f_trac = (r["t_wl_nm"] + r["t_wr_nm"]) / veh.wheel_radius_m
    assert xv["tractive_force"] * weight == pytest.approx(f_trac, rel=1e-6)
    car = car_of(resolve(cfg))
    lags = (s["fxt_lag"], s["fyf_lag"], s["fyr_lag"], s["frx_lag"])
    loads = tyre_loads_of_forces(car.load_geometry(), *lags).tyre_loads
    np.testing.assert_allclose(loads, out["tyre_loads"], rtol=1e-6)
    if tyre == "magic_formula":  # its wheels slip: the spins are the equilibrium's too
        spins = [s[f"w_{w}"] for w in ("fl", "fr", "rl", "rr")]
        np.testing.assert_allclose(spins, out["spin"], rtol=1e-6)


def _ramp_peak(cfg, duration_s=120.0, steer_deg=12.0):
    """Largest path a_y of a slow steer ramp (0 to steer_deg over the run) and the speed and
    torque split there.

    The path's a_y is the acceleration normal to the velocity, a_y cos(beta) - a_x sin(beta) of
    the body-frame accelerations (forces / m): V (r + dbeta/dt), which is the equilibrium's
    v^2/R = V r at a steady state. V r alone overstates it while the sideslip grows: with the
    MLTD and the Magic Formula a 40 s ramp peaks at V r = 8.91 m/s^2 where the path's a_y is
    8.63 (dbeta/dt -1 deg/s with the DM at its power limit), and that ramp is still too fast:
    its peak path a_y is 0.97 % above the equilibrium at the same split, 0.16 % at 80 s, 0.01 %
    at 320 s (the time model tracks the steady states as the ramp slows)."""
    s = common.setup(cfg, V_KMH, MU)
    t = s.times(duration_s)
    steer = math.radians(steer_deg) * np.clip((t - 1.0) / (duration_s - 2.0), 0.0, 1.0)
    tr = s.sim.run(s.x0(), common.inputs(steer, s.speed_mps, 1.0, s.mu))
    speed = np.hypot(tr.state("u"), tr.state("v"))
    beta = tr.output("beta")
    ay = tr.output("ay") * np.cos(beta) - tr.output("ax") * np.sin(beta)
    k = int(np.argmax(ay))
    return float(ay[k]), float(speed[k]), _split(tr.output("t_wl")[k], tr.output("t_wr")[k])


@pytest.mark.slow
@pytest.mark.parametrize(
    ("kind", "tyre", "steer_deg", "at_split"),
    [
        ("open_differential", "friction_circle", 8.0, False),
        # the yaw controller's split is not the optimum's: compare at the split it chose
        ("mltd", "friction_circle", 8.0, True),
        ("open_differential", "magic_formula", 12.0, False),
        ("mltd", "magic_formula", 12.0, True),
    ],
)
def test_slow_ramp_reaches_the_equilibrium_limit(kind, tyre, steer_deg, at_split):
    """max path a_y of a 120 s ramp within 1 % of the equilibrium's a_y* at the ramp's speed.

    Regression: with the Magic Formula the equilibrium's per-wheel peak rows cut a_y* 1.0 %
    (open differential) and 0.7 % (MLTD, at the ramp's split) below the steady states the
    model in time reaches and holds; and the MLTD's 40 s ramp read as V r (+4 %, an xfail)
    was a transient (see _ramp_peak). Measured: -0.01, -0.78, +0.03, +0.14 % in this order."""
    cfg = _cfg(kind, tyre)
    ay, speed, zeta = _ramp_peak(cfg, steer_deg=steer_deg)
    res = equilibrium_problem(cfg).solve(speed, 0.0, MU, zeta=zeta if at_split else None)
    assert res.status in ("ok", "limited")
    assert ay == pytest.approx(res.ay_max_mps2, rel=0.01)


@pytest.mark.slow
@pytest.mark.parametrize("tyre", ["friction_circle", "magic_formula"])
def test_dm_torque_of_the_settled_state(tyre):
    """The MLTD's DM torque at a held steer is the equilibrium's operating point's, to 1e-6.

    Regression: the actuators in time read eqs 15-16 with a constant eta_t while the
    equilibrium's operating point carries the mesh losses' power-flow switching (77.17 against
    75.83 N m with the friction circle, 14.83 against 15.46 with the Magic Formula). Both now
    call the drivetrain's one relation (``MLTDDrivetrain.wheel_operating_point``); here it is
    fed the equilibrium's own solve: its tractive force and split at the settled state's
    speed and a_y.

    The wheel spins it is read at: the Magic Formula's are the equilibrium's own (its slip
    ratios are unknowns of the balance; they equal the settled spins, see
    test_held_steer_settles_on_the_equilibrium). The friction circle of the equilibrium has no
    longitudinal slip law (a rigid tyre fore-aft: spin V_cx/R_w), while the model in time
    needs one to give the spin its dynamics (F_x = C_kappa kappa, handling's
    longitudinal_stiffness_per_load): its wheels spin at (1 + kappa) V_cx/R_w, kappa about
    -0.2 % and +0.4 % here, so the DM's speed differs and the mesh model's direction factors
    (smooth in the stages' powers) move T_dm by 2e-4. That is the two tyre laws' difference,
    not the drivetrain's: the circle is compared at the spins of the model in time, and the
    test checks that those are the equilibrium's times (1 + kappa), the whole difference.
    """
    cfg = _cfg("mltd", tyre)
    r = settled_state(cfg, V_KMH, 2.0, mu=MU)
    s = r["state"]
    speed = math.hypot(s["u"], s["v"])
    prob = equilibrium_problem(cfg)
    zeta = _split(r["t_wl_nm"], r["t_wr_nm"])
    ok, x, out = prob.solve_state(speed, 0.0, MU, speed * s["r"], zeta)
    assert ok
    veh = prob.vehicle
    f_trac = dict(zip(prob.variable_names, x, strict=True))["tractive_force"]
    f_trac *= veh.mass_kg * veh.gravity_mps2
    spins = np.array([s["w_fl"], s["w_fr"]])
    eq_spins = np.array(out["omega_physical"]).ravel()
    if tyre == "magic_formula":
        np.testing.assert_allclose(spins, eq_spins, rtol=1e-6)
        t_dm = prob._dm_torque(x, out, 1.0, f_trac)
    else:
        slip = 1.0 + np.array([s["kappa_fl"], s["kappa_fr"]])
        np.testing.assert_allclose(spins, eq_spins * slip, rtol=1e-6)
        op = prob.drivetrain.operating_point(*spins, f_trac * veh.wheel_radius_m, zeta)
        t_dm = float(op.torque["dm"])
    assert r["dm_torque_nm"] == pytest.approx(t_dm, rel=1e-6)
