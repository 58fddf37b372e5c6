"""The tyre forces of the steady-turn equilibrium: each tyre model's combined-slip forces.

One function per family, both giving the four wheels' slip forces (F_x, F_y) in their own
frames as CasADi expressions of the equilibrium's state, the variables they add and their rows
(see :mod:`~mltd_opt.analysis.cornering.equilibrium`):

Each wheel's longitudinal slip force (the ground's force) is its drive force less its rolling
resistance, T_w/R_w - C_r F_z (an undriven wheel -C_r F_z): the rolling resistance is a moment
on the wheel that the ground's force balances, as in the model in time
(``derivations/twin_track.py``). The returned ``f_x`` stays the drive force T_w/R_w (the
balances add -C_r F_z themselves, :func:`~mltd_opt.vehicle.steady_turn.body_balance`).

* the friction circle and the load-sensitive circle (:class:`~mltd_opt.tyre.FrictionCircle`):
  the driven front wheels carry their drive forces (no longitudinal slip is modelled; the rows
  ``friction_circle_front_*`` keep the slip force inside the circle); the lateral force
  is linear in the slip angle, with the axle's cornering stiffness C_alpha (paper Table 1, the
  stiffness of eqs 36-37) split between its wheels in proportion to their loads
  (:func:`~mltd_opt.vehicle.steady_turn.load_split_stiffness`), saturated by the wheel's
  friction circle: F_y = min(C alpha, cap), cap = sqrt(grip^2 - F_x^2) with the model's grip
  (mu F_z, or mu(F_z) F_z), its corner rounded over +-5 % of cap
  (:func:`~mltd_opt.vehicle.steady_turn.circle_lateral_force`). So a wheel saturates at the
  paper's own slip angle (grip/C, about 6 deg at mu 1.1) and keeps its capacity while the
  other wheels build up theirs, as eqs 45-46 add both wheels' capacities. Two other laws were
  tried and rejected: requiring every wheel to stay inside its circle with F_y = C alpha stops
  the turn when the first wheel saturates (the open differential's inner front wheel, with half
  the drive force on a third of the outer wheel's load: 9.34 against 10.2 m/s^2 at 60 km/h);
  a brush-model law with the same initial slope (1 - (1 - w)^3) saturates at 3 grip/C (about
  17 deg), so the tyre drag at the limit triples (2.8 kN at 60 km/h) for a tyre the paper's
  data do not describe.
* the Magic Formula (:class:`~mltd_opt.tyre.MagicFormula`): its own combined slip. The driven
  wheels' slip ratios are variables with a row F_x(alpha, kappa) = drive force - C_r F_z; the
  rear wheels' too, with F_x = -C_r F_z (their rolling resistance); one row per axle keeps
  it on the rising side of its lateral curve (``lateral_peak_front``, ``lateral_peak_rear``:
  the sum of its wheels' -dF_y/dalpha, each the model's own at constant drive force for a
  driven wheel, at constant slip ratio for a rear one, >= 0). Per axle, not per wheel: a
  light inner front wheel past its own peak while the axle still gains is a steady state the
  model in time settles on and holds, stable (held 7-8 deg steers of the open differential at
  60 km/h, mu 1, a_y 8.30-8.32 m/s^2, ``tests/test_handling_steady.py``); per-wheel rows
  forbade it (a_y* 8.25 against 8.33 per axle, and 8.34 at the peak of a 120 s ramp). The
  rows still keep Ipopt off the balance's drift solutions (an axle past its peak, the rear's
  an unstable spin).

Forces are scaled by the weight w = m g in the rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

import mltd_opt.numeric as mnp
from mltd_opt.tyre import MagicFormula, TyreModel
from mltd_opt.vehicle.steady_turn import WHEELS, circle_lateral_force, load_split_stiffness

__all__ = ["TyreForces", "tyre_forces"]

#: Bound on |C alpha/cap| of every wheel (three times the slip of the circle) [-].
_SLIP_BOUND = 3.0


@dataclass(frozen=True)
class TyreForces:
    """The tyre part of the equilibrium at one point.

    Attributes
    ----------
    f_x, f_y : tuple
        Slip forces of FL, FR, RL, RR in the wheel frames [N].
    capacity : tuple
        Each wheel's lateral capacity at its F_x [N] (reported as the axle limits).
    variables, names, lower, upper, guess : tuple
        The model's own variables (scaled), their names, bounds and starting values.
    rows, row_names, row_lower, row_upper : tuple
        Its rows (scaled) with bounds.
    spin_factor : tuple
        1 + kappa per wheel (wheel spin = V_cx (1 + kappa)/R_w); 1 without longitudinal slip.
    utilisation : tuple
        How far each wheel is along its lateral curve (1: at its capacity; the circle
        models' |C alpha|/cap, the Magic Formula's phase), for the limiting axle.
    """

    f_x: tuple
    f_y: tuple
    capacity: tuple
    variables: tuple
    names: tuple
    lower: tuple
    upper: tuple
    guess: tuple
    rows: tuple
    row_names: tuple
    row_lower: tuple
    row_upper: tuple
    spin_factor: tuple
    utilisation: tuple


def tyre_forces(tyre: TyreModel, veh, kin, drive, loads, mu, weight) -> TyreForces:
    """The slip forces and rows of a tyre model at one equilibrium point.

    Parameters
    ----------
    tyre : TyreModel
        Friction circle, load sensitive or Magic Formula.
    veh : Vehicle
        The car (axle cornering stiffnesses).
    kin : WheelKinematics
        The wheels' velocities and slip angles.
    drive : tuple
        Drive forces T_w/R_w of FL, FR (the rear wheels are undriven) [N].
    loads : tuple
        F_z of the four wheels [N] (the equilibrium's load variables).
    mu : casadi.SX
        Peak adhesion [-].
    weight : casadi.SX
        m g [N].

    Returns
    -------
    TyreForces
    """
    if isinstance(tyre, MagicFormula):
        return _magic_formula(tyre, veh, kin, drive, loads, mu, weight)
    return _circle(tyre, veh, kin, drive, loads, mu, weight)


def _slip_forces(veh, drive, loads):
    """The wheels' longitudinal slip forces T_w/R_w - C_r F_z (module docstring) [N]."""
    c_r = veh.rolling_resistance_coefficient
    return tuple(d - c_r * fz for d, fz in zip((*drive, 0.0, 0.0), loads, strict=True))


def _circle(tyre, veh, kin, drive, loads, mu, w):
    slip_x = _slip_forces(veh, drive, loads)
    stiff = load_split_stiffness(veh, loads)
    grip2 = [tyre.grip(fz, mu) ** 2 for fz in loads]
    # the rows keep grip^2 - F_x^2 >= 0 on the driven wheels (the rear's C_r F_z is far inside)
    fy_cap = [
        circle_lateral_force(a, k, tyre.grip(fz, mu), fx)
        for a, k, fz, fx in zip(kin.slip_angle, stiff, loads, slip_x, strict=True)
    ]
    f_y = tuple(f for f, _ in fy_cap)
    caps = tuple(c for _, c in fy_cap)
    use = tuple(mnp.fabs(k * a) / c for a, k, c in zip(kin.slip_angle, stiff, caps, strict=True))
    return TyreForces(
        f_x=(drive[0], drive[1], 0.0, 0.0),
        f_y=f_y,
        capacity=caps,
        variables=(),
        names=(),
        lower=(),
        upper=(),
        guess=(),
        rows=(*((grip2[i] - slip_x[i] * slip_x[i]) / (w * w) for i in (0, 1)), *use),
        row_names=(
            "friction_circle_front_left",
            "friction_circle_front_right",
            *(f"slip_bound_{n}" for n in WHEELS),
        ),
        row_lower=(0.0,) * 6,
        row_upper=(np.inf, np.inf, *(_SLIP_BOUND,) * 4),
        spin_factor=(1.0,) * 4,
        utilisation=use,
    )


def _magic_formula(tyre, veh, kin, drive, loads, mu, w):
    kappas = tuple(ca.SX.sym(f"kappa_{n}") for n in ("fl", "fr", "rl", "rr"))
    slip_x = _slip_forces(veh, drive, loads)
    sides = (1.0, -1.0, 1.0, -1.0)
    f_x, f_y, rising, caps, phase = [], [], [], [], []
    for i, (kap, fz, side) in enumerate(zip(kappas, loads, sides, strict=True)):
        a_star = kin.speed_lateral[i] / kin.speed_longitudinal[i]  # tan(alpha), ISO
        fx, fy, rise = tyre._wheel(a_star, kap, fz, mu, side, driven=i < 2)
        f_x.append(fx)
        f_y.append(fy)
        rising.append(rise)
        caps.append(tyre.lateral_capacity(fz, fx, mu))
        phase.append(tyre.lateral_phase(a_star, fz, mu, side))
    # a driven wheel's rising is its slope at constant F_x times (dF_x/dkappa)/F_z (> 0 on
    # the longitudinal curve's rising side): the axle's slope, the sum of its wheels', times
    # both wheels' factors
    d_fl, d_fr = (ca.jacobian(f_x[i], kappas[i]) / loads[i] for i in (0, 1))
    rows = [(rising[0] * d_fr + rising[1] * d_fl) / w, (rising[2] + rising[3]) / w]
    names = ["lateral_peak_front", "lateral_peak_rear"]
    drive_rows = [(f_x[i] - slip_x[i]) / w for i in range(4)]
    return TyreForces(
        f_x=(drive[0], drive[1], 0.0, 0.0),
        f_y=tuple(f_y),
        capacity=tuple(caps),
        variables=kappas,
        names=tuple(f"slip_ratio_{n}" for n in WHEELS),
        lower=(-0.1,) * 4,
        upper=(0.1,) * 4,
        guess=(0.0,) * 4,
        rows=(*drive_rows, *rows),
        row_names=(*(f"drive_force_{n}" for n in WHEELS), *names),
        row_lower=(0.0,) * 6,
        row_upper=(0.0,) * 4 + (np.inf,) * 2,
        spin_factor=tuple(1.0 + k for k in kappas),
        utilisation=tuple(mnp.fabs(p) for p in phase),
    )
