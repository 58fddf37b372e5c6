"""ISO 7401 step steer: yaw-rate and lateral-acceleration response times, peak time, overshoot.

The car runs straight at the entry speed (held by the driver's speed hold) for ``SETTLE_S``;
the road-wheel steer then ramps to its amplitude in ``RAMP_S`` (ISO 7401 asks for a 10-90 %
rise within 0.15 s: a linear 0.1 s ramp has 0.08 s) and is held for ``HOLD_S``. Times are
measured from the 50 % point of the steer input; the steady values are the means over the
last second. Default amplitude: the steer of the car's linear bicycle for a steady a_y of
4 m/s^2 (ISO 7401's reference level).
"""

from __future__ import annotations

import math

import numpy as np

from mltd_opt.analysis.handling import metrics as hm
from mltd_opt.analysis.handling.manoeuvres import common

__all__ = ["run", "NAME", "signal", "metrics_of"]

NAME = "step_steer"
SETTLE_S, RAMP_S, HOLD_S = 1.0, 0.1, 4.0
DEFAULT_AY_MPS2 = 4.0


def signal(t, amplitude_rad: float):
    """The steer input [rad] at times t: 0, a 0.1 s linear ramp at SETTLE_S, then held.

    Parameters
    ----------
    t : ndarray
        Times [s].
    amplitude_rad : float
        Amplitude [rad].

    Returns
    -------
    ndarray
    """
    return amplitude_rad * np.clip((np.asarray(t) - SETTLE_S) / RAMP_S, 0.0, 1.0)


def metrics_of(tr) -> dict:
    """The step's metrics from one trace (see the module docstring).

    Parameters
    ----------
    tr : Trace
        The run.

    Returns
    -------
    dict
    """
    t = tr.t
    t_ref = SETTLE_S + 0.5 * RAMP_S
    last = t >= t[-1] - 1.0
    out = {}
    r, ay = tr.state("r"), tr.output("ay")
    r_ss = float(np.mean(r[last]))
    ay_ss = float(np.mean(ay[last]))
    sgn = 1.0 if r_ss >= 0 else -1.0
    t_pk, r_pk = hm.peak(t, sgn * r, t_ref)
    out["yaw_rate_steady_dps"] = math.degrees(r_ss)
    out["yaw_rate_response_time_s"] = common.finite_or_none(hm.response_time(t, r, t_ref, r_ss))
    out["yaw_rate_peak_time_s"] = t_pk - t_ref
    out["yaw_rate_overshoot_pct"] = 100.0 * (r_pk - abs(r_ss)) / abs(r_ss)
    out["lateral_acceleration_steady_mps2"] = ay_ss
    out["lateral_acceleration_response_time_s"] = common.finite_or_none(
        hm.response_time(t, ay, t_ref, ay_ss)
    )
    return out


@common.manoeuvre(
    "Simulate the step steer and its ISO 7401 metrics.",
    steer="Road-wheel amplitude [deg] (negative: a right step); default the linear bicycle's\n"
    "        steer for 4 m/s^2.",
)
def run(s, speed_kmh, steer_deg):
    amp = common.amplitude_rad(s, steer_deg, DEFAULT_AY_MPS2)
    t = s.times(SETTLE_S + RAMP_S + HOLD_S)
    tr = s.sim.run(s.x0(), common.inputs(signal(t, amp), s.speed_mps, 1.0, s.mu))
    return common.result(
        NAME, s, speed_kmh, [tr], lambda: (metrics_of(tr), ()),
        always={"steer_deg": math.degrees(amp)},
    )  # fmt: skip
