"""ISO 4138 constant-speed ramp steer: understeer gradient, characteristic speed, linear limit.

The car runs at the entry speed (speed hold) while the road-wheel steer rises slowly,
``RATE_DEG_S`` from ``SETTLE_S`` for ``DURATION_S``. The understeer gradient is the slope of
delta - L r/u over a_y fitted for |a_y| in ``FIT_RANGE_MPS2`` (the linear range; a constant lag
of the response only shifts the intercept), in deg/g; the characteristic speed is sqrt(L/K)
(none for K <= 0). ``linear_limit_ay_mps2`` is the a_y where delta - L r/u first departs from
the fitted line by more than ``LINEAR_TOLERANCE`` of the line's value; ``max_lateral_
acceleration_mps2`` is the largest a_y of the ramp (the limit it reaches in time).
"""

from __future__ import annotations

import math

import numpy as np

from mltd_opt.analysis.handling import metrics as hm
from mltd_opt.analysis.handling.manoeuvres import common
from mltd_opt.units import KMH_TO_MPS

__all__ = ["run", "NAME", "signal", "metrics_of", "steer_at_ay"]

NAME = "ramp_steer"
SETTLE_S, DURATION_S = 1.0, 30.0
RATE_DEG_S = 0.25
FIT_RANGE_MPS2 = (0.5, 3.0)
LINEAR_TOLERANCE = 0.10


def signal(t, rate_deg_s: float = RATE_DEG_S):
    """The steer input [rad]: 0 until SETTLE_S, then rising at rate_deg_s [deg/s].

    Parameters
    ----------
    t : ndarray
        Times [s].
    rate_deg_s : float
        Steer rate [deg/s].

    Returns
    -------
    ndarray
    """
    return math.radians(rate_deg_s) * np.clip(np.asarray(t) - SETTLE_S, 0.0, None)


def metrics_of(tr, wheelbase_m: float, g: float) -> dict:
    """The ramp's metrics from one trace (see the module docstring).

    Parameters
    ----------
    tr : Trace
        The ramp.
    wheelbase_m : float
        L [m].
    g : float
        Gravity [m/s^2].

    Returns
    -------
    dict
    """
    delta, r, u, ay = tr.input("steer"), tr.state("r"), tr.state("u"), tr.output("ay")
    k, c0, _ = hm.understeer_gradient(delta, r, u, ay, wheelbase_m, FIT_RANGE_MPS2)
    x = delta - wheelbase_m * r / u
    line = c0 + k * ay
    rising = np.maximum.accumulate(np.abs(ay))
    off = (np.abs(x - line) > LINEAR_TOLERANCE * np.abs(line)) & (np.abs(ay) > FIT_RANGE_MPS2[1])
    lin_limit = float(np.abs(ay[np.argmax(off)])) if off.any() else float(rising[-1])
    return {
        "understeer_gradient_deg_per_g": math.degrees(k) * g,
        "characteristic_speed_kmh": math.sqrt(wheelbase_m / k) / KMH_TO_MPS if k > 0 else None,
        "linear_limit_ay_mps2": lin_limit,
        "max_lateral_acceleration_mps2": float(np.max(np.abs(ay))),
    }


def steer_at_ay(tr, ay_mps2: float) -> float:
    """The ramp's steer [rad] where |a_y| first reaches ay_mps2 (FMVSS 126's scaling).

    Parameters
    ----------
    tr : Trace
        The ramp.
    ay_mps2 : float
        The level [m/s^2].

    Returns
    -------
    float
    """
    t_x = hm.crossing_time(tr.t, np.abs(tr.output("ay")), ay_mps2)
    if not math.isfinite(t_x):
        raise ValueError(f"the ramp never reaches a_y = {ay_mps2:g} m/s^2")
    return float(np.interp(t_x, tr.t, tr.input("steer")))


def simulate(s, rate_deg_s: float = RATE_DEG_S, duration_s: float = DURATION_S):
    """The ramp's trace for a setup (left turn)."""
    t = s.times(SETTLE_S + duration_s)
    return s.sim.run(s.x0(), common.inputs(signal(t, rate_deg_s), s.speed_mps, 1.0, s.mu))


@common.manoeuvre(
    "Simulate the ramp steer and its ISO 4138 metrics.",
    speed="Speed [km/h].",
    steer="The ramp's final road-wheel steer [deg] (default RATE_DEG_S x DURATION_S = 7.5 deg).",
)
def run(s, speed_kmh, steer_deg):
    rate = RATE_DEG_S if steer_deg is None else steer_deg / DURATION_S
    tr = simulate(s, rate)
    return common.result(
        NAME, s, speed_kmh, [tr], lambda: (metrics_of(tr, s.car.wheelbase, s.car.g), ())
    )
