"""FMVSS 126 / UN R140 sine with dwell at 80 km/h: yaw-rate ratios and lateral displacement.

The rule's steps (49 CFR 571.126, S7.5-S7.9), on the road-wheel angle (the model has no
steering ratio; the rule's scaling is by ratio, so it carries over):

* amplitude scaling: the steer ``A`` at which a slowly increasing steer at 80 km/h gives
  0.3 g (the :mod:`ramp_steer` manoeuvre, interpolated); the series runs 1.5 A, 2.0 A, ...
  up to 6.5 A (``SCALES``; the rule's 270 deg hand-wheel cap is not applied: no steering
  ratio), all simulated as one batch (``Simulator.run_many``);
* the input: a 0.7 Hz sine whose second peak is held for 500 ms (left first), the throttle
  released at the start of the steer (coast, drive mode 0);
* yaw-rate ratios: the yaw rate 1.00 s and 1.75 s after the completion of steer over the
  peak yaw rate of the reversed steer (its extreme after the steer's first zero crossing),
  at most 35 % and 20 %; the worst over the series is reported;
* lateral displacement of G 1.07 s after the beginning of steer, at least 1.83 m (vehicles of
  3,500 kg GVWR or less) at every amplitude of 5 A or more; the smallest is reported.

``--steer-deg`` runs a single amplitude instead of the series (the displacement rule is then
checked at that amplitude).
"""

from __future__ import annotations

import math

import numpy as np

from mltd_opt.analysis.handling.manoeuvres import common, ramp_steer

__all__ = ["run", "NAME", "signal", "metrics_of", "SCALES"]

NAME = "sine_with_dwell"
FREQ_HZ, DWELL_S = 0.7, 0.5
SETTLE_S, AFTER_S = 1.0, 2.25
SCALES = tuple(np.arange(1.5, 6.51, 0.5))
RATIO_1_00_MAX, RATIO_1_75_MAX = 0.35, 0.20
DISPLACEMENT_MIN_M, DISPLACEMENT_TIME_S, DISPLACEMENT_FROM_SCALE = 1.83, 1.07, 5.0
AY_SCALING_G = 0.3


def completion_s() -> float:
    """Time from the beginning to the completion of steer [s] (1/f + dwell)."""
    return 1.0 / FREQ_HZ + DWELL_S


def signal(t, amplitude_rad: float, onset_s: float = SETTLE_S):
    """The sine-with-dwell steer [rad] at times t (left first).

    Parameters
    ----------
    t : ndarray
        Times [s].
    amplitude_rad : float
        The sine's amplitude, the dwell's steer [rad].
    onset_s : float
        Beginning of steer [s].

    Returns
    -------
    ndarray
    """
    tau = np.asarray(t, float) - onset_s
    f, a = FREQ_HZ, amplitude_rad
    t_dwell = 0.75 / f
    out = np.where((tau >= 0) & (tau < t_dwell), a * np.sin(2 * math.pi * f * tau), 0.0)
    out = np.where((tau >= t_dwell) & (tau < t_dwell + DWELL_S), -a, out)
    back = (tau >= t_dwell + DWELL_S) & (tau < completion_s())
    return np.where(back, a * np.sin(2 * math.pi * f * (tau - DWELL_S)), out)


def metrics_of(tr, onset_s: float = SETTLE_S) -> dict:
    """Yaw-rate ratios and the lateral displacement of one sine with dwell.

    Parameters
    ----------
    tr : Trace
        The run.
    onset_s : float
        Beginning of steer [s].

    Returns
    -------
    dict
    """
    t, r = tr.t, tr.state("r")
    t_cos = onset_s + completion_s()
    after_reversal = t >= onset_s + 0.5 / FREQ_HZ
    peak = float(np.min(r[after_reversal]))  # the reversed (right) steer's yaw rate, < 0
    y = tr.state("Y")
    y0 = float(np.interp(onset_s, t, y))
    return {
        "yaw_rate_ratio_1_00s": float(np.interp(t_cos + 1.0, t, r)) / peak,
        "yaw_rate_ratio_1_75s": float(np.interp(t_cos + 1.75, t, r)) / peak,
        "lateral_displacement_m": float(np.interp(onset_s + DISPLACEMENT_TIME_S, t, y)) - y0,
    }


@common.manoeuvre(
    "The sine-with-dwell series (or one amplitude) and the rule's pass or fail.",
    speed="Entry speed [km/h] (the rule: 80).",
    steer="One road-wheel amplitude [deg] instead of the scaled series.",
    mu="(the rule: a high-mu surface)",
)
def run(s, speed_kmh, steer_deg):
    traces, extra = [], {}
    if steer_deg is None:
        ramp = ramp_steer.simulate(s, duration_s=12.0)
        traces.append(ramp)
        a0 = ramp_steer.steer_at_ay(ramp, AY_SCALING_G * s.car.g)
        scales = SCALES
        extra["amplitude_scale_deg"] = math.degrees(a0)
    else:
        a0, scales = math.radians(steer_deg), (1.0,)
    t = s.times(SETTLE_S + completion_s() + AFTER_S)
    swd = s.run_all(
        [common.inputs(signal(t, k * a0), s.speed_mps, (t < SETTLE_S).astype(float), s.mu)
         for k in scales]
    )  # fmt: skip
    traces += swd

    def measure():
        each = [metrics_of(tr) for tr in swd]
        need_disp = [e for k, e in zip(scales, each, strict=True)
                     if steer_deg is not None or k >= DISPLACEMENT_FROM_SCALE]  # fmt: skip
        m = {
            "yaw_rate_ratio_1_00s": max(e["yaw_rate_ratio_1_00s"] for e in each),
            "yaw_rate_ratio_1_75s": max(e["yaw_rate_ratio_1_75s"] for e in each),
            "lateral_displacement_m": min(e["lateral_displacement_m"] for e in need_disp),
        }
        m["passes"] = bool(
            m["yaw_rate_ratio_1_00s"] <= RATIO_1_00_MAX
            and m["yaw_rate_ratio_1_75s"] <= RATIO_1_75_MAX
            and m["lateral_displacement_m"] >= DISPLACEMENT_MIN_M
        )
        return m | extra | {"amplitudes_deg": [math.degrees(k * a0) for k in scales]}, ()

    return common.result(NAME, s, speed_kmh, traces, measure)
