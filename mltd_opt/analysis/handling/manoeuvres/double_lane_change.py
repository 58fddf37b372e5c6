"""ISO 3888-2 double lane change: the highest entry speed that stays inside the cones.

The course and the driver's path are :mod:`~mltd_opt.analysis.handling.iso3888`; the car is
steered by the path-following driver of :mod:`~mltd_opt.analysis.handling.controller`
(preview point, steering lag) from ``RUN_IN_M`` before the entry, holds the entry speed up to
the entry and coasts from 2 m after it (the standard's throttle release). A run is clean when
no corner of the body (``handling.vehicle_width_m`` x ``vehicle_length_m``, overhangs equal,
G at mid-length of the wheelbase's overhang split) leaves a lane while it is over that lane
(a cone would be hit). The entry speeds ``SPEEDS_KMH`` run as one batch; the reported speed
is the highest grid speed below the first unclean one, refined on a 0.25 km/h grid in one
more batch. The status and the DM's duty are those of the clean runs (the entry speeds up to
the reported one). ``--steer-deg`` has no meaning here.
"""

from __future__ import annotations

import math

import numpy as np

from mltd_opt.analysis.handling import iso3888
from mltd_opt.analysis.handling.manoeuvres import common
from mltd_opt.analysis.handling.model import STATES
from mltd_opt.units import KMH_TO_MPS

__all__ = ["run", "NAME", "clean", "SPEEDS_KMH"]

NAME = "double_lane_change"
RUN_IN_M = 15.0
SPEEDS_KMH = tuple(float(v) for v in np.arange(40.0, 130.1, 5.0))
REFINE_KMH = 0.25


def clean(tr, car, width_m: float, length_m: float) -> bool:
    """Whether the body stayed inside every lane while over it (no cone hit).

    Parameters
    ----------
    tr : Trace
        A run (its X, Y, psi).
    car : Car
        The car (axle positions).
    width_m, length_m : float
        Body width and length [m].

    Returns
    -------
    bool
    """
    over = (length_m - car.wheelbase) / 2
    xs = (car.l_f + over, -(car.l_r + over))
    x, y, psi = tr.state("X"), tr.state("Y"), tr.state("psi")
    c, s = np.cos(psi), np.sin(psi)
    for x0, x1, yc, wl in iso3888.lanes(width_m):
        for bx in xs:
            for by in (width_m / 2, -width_m / 2):
                cx, cy = x + bx * c - by * s, y + bx * s + by * c
                inside = (cx >= x0) & (cx <= x1)
                if np.any(inside & (np.abs(cy - yc) > wl / 2)):
                    return False
    return True


def _batch(s, speeds_kmh):
    h = s.case.config.handling
    duration = (RUN_IN_M + iso3888.COURSE_END_M + 10.0) / (min(speeds_kmh) * KMH_TO_MPS)
    t = s.times(duration)
    x0s, ws = [], []
    for v in speeds_kmh:
        x0 = np.asarray(s.sim.model.initial_state(v * KMH_TO_MPS))
        x0[STATES.index("X")] = -RUN_IN_M
        x0s.append(x0)
        ws.append(common.inputs(0.0 * t, v * KMH_TO_MPS, 1.0, s.mu, driver=1.0))
    traces = s.sim.run_many(np.column_stack(x0s), ws)
    ok = [clean(tr, s.car, h.vehicle_width_m, h.vehicle_length_m) for tr in traces]
    return traces, ok


def _highest(speeds, ok):
    """The highest speed below the first unclean one (None if the lowest is unclean)."""
    best = None
    for v, good in zip(speeds, ok, strict=True):
        if not good:
            break
        best = v
    return best


@common.manoeuvre(
    "The highest clean entry speed of the ISO 3888-2 double lane change.",
    speed="Not used for the search (the grid is ``SPEEDS_KMH``); reported as given.",
    steer="Not used.",
    returns="``max_entry_speed_kmh`` (None if even the lowest grid speed hits a cone).",
)
def run(s, speed_kmh, steer_deg):
    traces, ok = _batch(s, SPEEDS_KMH)
    speeds = list(SPEEDS_KMH)
    best = _highest(SPEEDS_KMH, ok)
    if best is not None and best < SPEEDS_KMH[-1]:
        fine = tuple(float(v) for v in np.arange(best + REFINE_KMH, best + 5.0, REFINE_KMH))
        more, ok2 = _batch(s, fine)
        best2 = _highest(fine, ok2)
        best = best if best2 is None else best2
        traces += more
        speeds += list(fine)
    # status and the DM's duty over the clean runs (up to the best speed), not the failed ones
    top = best if best is not None else SPEEDS_KMH[0]
    traces = [tr for v, tr in sorted(zip(speeds, traces, strict=True)) if v <= top]
    notes = ()
    if best is None:
        notes = (f"cones hit at {SPEEDS_KMH[0]:g} km/h",)
    elif best >= SPEEDS_KMH[-1]:
        notes = (f"clean up to the grid's top {best:g} km/h",)
    return common.result(
        NAME, s, speed_kmh, traces, notes=notes, always={"max_entry_speed_kmh": best}
    )


def steer_amplitude_deg(tr) -> float:
    """The driver's largest road-wheel steer in a run [deg]."""
    return math.degrees(float(np.max(np.abs(tr.output("steer_total")))))
