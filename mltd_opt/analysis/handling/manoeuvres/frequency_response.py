"""ISO 7401 frequency response: yaw-rate gain and phase over the steer, and the bandwidth.

A batch of sinusoidal steers (``FREQS_HZ``, one manoeuvre each, simulated together with
``Simulator.run_many``) at the entry speed, the speed held; each runs ``SETTLE_S`` straight,
then ``DURATION_S`` of sine. Gain and phase are those of the yaw rate's fundamental over the
steer's (projection on whole cycles after the first ``TRANSIENT_S``). The steady (0 Hz) gain
is that of a held steer of the same amplitude, run in the same batch; the -3 dB bandwidth is
where the gain first falls below it over sqrt(2). Default amplitude: the linear bicycle's
steer for 2 m/s^2 (inside the linear range).
"""

from __future__ import annotations

import math

import numpy as np

from mltd_opt.analysis.handling import metrics as hm
from mltd_opt.analysis.handling.manoeuvres import common

__all__ = ["run", "NAME", "FREQS_HZ"]

NAME = "frequency_response"
FREQS_HZ = tuple(float(f) for f in np.geomspace(0.2, 4.0, 14)) + (1.0,)
SETTLE_S, DURATION_S, TRANSIENT_S = 0.5, 10.0, 2.5
DEFAULT_AY_MPS2 = 2.0


def _gain_phase(tr, f: float):
    start = SETTLE_S + TRANSIENT_S
    a_r = hm.harmonic(tr.t, tr.state("r"), f, start)
    a_d = hm.harmonic(tr.t, tr.input("steer"), f, start)
    h = a_r / a_d
    return abs(h), math.degrees(math.atan2(h.imag, h.real))


@common.manoeuvre(
    "Gain and phase of the yaw rate at 1 Hz and the -3 dB bandwidth.",
    speed="Speed [km/h].",
    steer="Road-wheel amplitude [deg]; default the linear bicycle's for 2 m/s^2.",
)
def run(s, speed_kmh, steer_deg):
    amp = common.amplitude_rad(s, steer_deg, DEFAULT_AY_MPS2)
    t = s.times(SETTLE_S + DURATION_S)
    on = t >= SETTLE_S
    ws = [common.inputs(amp * on * np.sin(2 * math.pi * f * (t - SETTLE_S)), s.speed_mps, 1.0, s.mu)
          for f in FREQS_HZ]  # fmt: skip
    ws.append(common.inputs(amp * np.clip((t - SETTLE_S) / 0.1, 0.0, 1.0), s.speed_mps, 1.0, s.mu))
    traces = s.run_all(ws)

    def measure():
        held = traces[-1]
        dc = float(np.mean(held.state("r")[t >= t[-1] - 1.0])) / amp
        gp = [_gain_phase(tr, f) for tr, f in zip(traces[:-1], FREQS_HZ, strict=True)]
        order = np.argsort(FREQS_HZ)
        freqs = np.asarray(FREQS_HZ)[order]
        gains = np.asarray([g for g, _ in gp])[order]
        g1, p1 = gp[FREQS_HZ.index(1.0)]
        m = {
            "yaw_rate_gain_1hz_per_s": g1,
            "yaw_rate_phase_1hz_deg": p1,
            "bandwidth_hz": common.finite_or_none(hm.bandwidth(freqs, gains, dc)),
            "yaw_rate_gain_steady_per_s": dc,
            "steer_deg": math.degrees(amp),
        }
        open_band = f"the gain stays above -3 dB up to {freqs[-1]:g} Hz"
        return m, (open_band,) if m["bandwidth_hz"] is None else ()

    return common.result(NAME, s, speed_kmh, traces, measure)
