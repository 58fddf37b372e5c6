"""The drive-cycle type: time, speed, signed curvature and grade as equal-length sample arrays.

Conventions (SI): time [s] strictly increasing; speed [m/s] >= 0; curvature kappa [1/m] signed,
> 0 for a left turn, so the lateral acceleration is a_y = v^2 kappa (> 0 to the left); grade
[rad] > 0 uphill. Between samples every channel is linear in time: this is the rule behind
:attr:`DriveCycle.distance_m` (trapezoidal), :meth:`DriveCycle.resample` and the bridging of gaps
(a gap is just a longer step; :meth:`DriveCycle.gaps` lists those above a threshold).

Validation on construction refuses, with one line naming the sample, the column and the valid
range: unequal lengths, non-finite values, time not strictly increasing, speed outside
[0, :data:`V_MAX_MPS`] m/s, |kappa| above :data:`~mltd_opt.cycles.signals.KAPPA_MAX_1PM` 1/m
(a 3 m turning radius), |grade| above :data:`GRADE_MAX_RAD` rad.
"""

from __future__ import annotations

import dataclasses
import types
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from mltd_opt.cycles.signals import KAPPA_MAX_1PM, cumulative_distance
from mltd_opt.schema import SchemaError, fmt_range

__all__ = ["CycleError", "DriveCycle", "V_MAX_MPS", "GRADE_MAX_RAD", "check_samples", "check_time"]

V_MAX_MPS = 100.0  #: upper bound of a valid speed [m/s] (360 km/h)
GRADE_MAX_RAD = 0.35  #: upper bound of a valid |grade| [rad] (about 36 %)


class CycleError(SchemaError):
    """A drive cycle (or the file it comes from) is missing, malformed or out of range."""


def check_samples(
    column: str,
    values: np.ndarray,
    lo: float,
    hi: float,
    unit: str,
    rows: Sequence | None = None,
) -> None:
    """Refuse the first non-finite or out-of-range sample of a column, naming row and column.

    Parameters
    ----------
    column : str
        Column name for the message (e.g. ``"speed_mps"``).
    values : ndarray
        The samples.
    lo, hi : float
        Inclusive valid range, in ``unit``.
    unit : str
        Unit of the values.
    rows : sequence, optional
        Label of each sample in messages (e.g. the file's line numbers); default
        ``"sample <index>"``.

    Raises
    ------
    CycleError
        Naming the row, the column, the value and the valid range.
    """
    values = np.asarray(values, dtype=float)
    bad = ~(np.isfinite(values) & (values >= lo) & (values <= hi))
    if bad.any():
        i = int(np.argmax(bad))
        where = f"sample {i}" if rows is None else str(rows[i])
        raise CycleError(
            f"{where}, column {column}: {float(values[i]):g} is out of range; "
            f"valid range {fmt_range(lo, hi, unit)}"
        )


def check_time(time_s: np.ndarray, rows: Sequence | None = None) -> None:
    """Refuse non-finite times and a time that does not increase strictly.

    Parameters
    ----------
    time_s : ndarray
        Sample times [s].
    rows : sequence, optional
        Label of each sample in messages; default ``"sample <index>"``.

    Raises
    ------
    CycleError
        Naming the first offending row.
    """
    t = np.asarray(time_s, dtype=float)
    check_samples("time_s", t, -np.inf, np.inf, "s", rows)
    steps = np.diff(t)
    if (steps <= 0).any():
        i = int(np.argmax(steps <= 0)) + 1
        where = f"sample {i}" if rows is None else str(rows[i])
        raise CycleError(
            f"{where}, column time_s: {float(t[i]):g} s does not increase after "
            f"{float(t[i - 1]):g} s; time must be strictly increasing"
        )


def _frozen_array(a) -> np.ndarray:
    out = np.array(a, dtype=float)  # a copy: the caller's array stays theirs
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class DriveCycle:
    """A drive cycle: equal-length sample arrays of time, speed, curvature and grade.

    Attributes
    ----------
    time_s : ndarray
        Sample times [s], strictly increasing (need not start at 0 or be uniform).
    speed_mps : ndarray
        Vehicle speed [m/s], in [0, 100].
    kappa_1pm : ndarray
        Signed path curvature [1/m], > 0 turning left (a_y = v^2 kappa), |kappa| <= 1/3.
    grade_rad : ndarray
        Road grade angle [rad], > 0 uphill, |grade| <= 0.35.
    name : str
        Short name (``"udds"``, ``"nds-30"``, a file stem).
    source : str
        Provenance (the data file's header line, or a description).
    bridged : ndarray of bool, optional
        True at samples inserted to bridge a gap in the recording (not measured); default all
        False.
    notes : mapping, optional
        Preprocessing statistics (e.g. ``kappa_clipped``, ``gaps_bridged``, ``blanks_filled``).
    """

    time_s: np.ndarray
    speed_mps: np.ndarray
    kappa_1pm: np.ndarray
    grade_rad: np.ndarray
    name: str = "cycle"
    source: str = ""
    bridged: np.ndarray | None = None
    notes: Mapping = field(default_factory=dict)

    def __post_init__(self):
        arrays = {
            "time_s": self.time_s,
            "speed_mps": self.speed_mps,
            "kappa_1pm": self.kappa_1pm,
            "grade_rad": self.grade_rad,
        }
        arrays = {k: np.asarray(v, dtype=float) for k, v in arrays.items()}
        for k, v in arrays.items():
            if v.ndim != 1:
                raise CycleError(f"column {k} must be one-dimensional, got {v.ndim} dimensions")
        lengths = {k: len(v) for k, v in arrays.items()}
        if len(set(lengths.values())) != 1:
            raise CycleError(
                "columns must have equal lengths, got "
                + ", ".join(f"{k} {n}" for k, n in lengths.items())
            )
        if lengths["time_s"] < 2:
            raise CycleError(f"a drive cycle needs at least 2 samples, got {lengths['time_s']}")
        check_time(arrays["time_s"])
        check_samples("speed_mps", arrays["speed_mps"], 0.0, V_MAX_MPS, "m/s")
        check_samples("kappa_1pm", arrays["kappa_1pm"], -KAPPA_MAX_1PM, KAPPA_MAX_1PM, "1/m")
        check_samples("grade_rad", arrays["grade_rad"], -GRADE_MAX_RAD, GRADE_MAX_RAD, "rad")
        for k, v in arrays.items():
            object.__setattr__(self, k, _frozen_array(v))
        n = lengths["time_s"]
        bridged = np.zeros(n, bool) if self.bridged is None else np.asarray(self.bridged, bool)
        if bridged.shape != (n,):
            raise CycleError(f"bridged must have {n} samples, got shape {bridged.shape}")
        bridged = bridged.copy()
        bridged.setflags(write=False)
        object.__setattr__(self, "bridged", bridged)
        object.__setattr__(self, "notes", types.MappingProxyType(dict(self.notes)))

    def __len__(self) -> int:
        return len(self.time_s)

    def __reduce__(self):
        # rebuilt through the constructor (validated, arrays frozen again); the read-only notes
        # mapping is passed as a plain dict, so the cycle pickles (multiprocessing, dask)
        fields = [getattr(self, f.name) for f in dataclasses.fields(self)]
        return (type(self), (*fields[:-1], dict(self.notes)))

    @property
    def duration_s(self) -> float:
        """Last minus first sample time [s]."""
        return float(self.time_s[-1] - self.time_s[0])

    @property
    def distance_along_m(self) -> np.ndarray:
        """Distance travelled at each sample, trapezoidal [m] (0 at the first sample)."""
        return cumulative_distance(self.time_s, self.speed_mps)

    @property
    def distance_m(self) -> float:
        """Distance of the whole cycle, trapezoidal rule (speed linear between samples) [m]."""
        return float(self.distance_along_m[-1])

    @property
    def ax(self) -> np.ndarray:
        """Longitudinal acceleration from the speed trace [m/s^2].

        Second-order central differences on the (possibly non-uniform) time grid inside,
        first-order one-sided differences at the two ends (``numpy.gradient`` with the sample
        times as coordinates).
        """
        return np.gradient(self.speed_mps, self.time_s)

    @property
    def ay(self) -> np.ndarray:
        """Lateral acceleration a_y = v^2 kappa [m/s^2] (> 0 to the left, turning left)."""
        return self.speed_mps**2 * self.kappa_1pm

    @property
    def has_curvature(self) -> bool:
        """Whether any sample has non-zero curvature (False for a speed-only schedule)."""
        return bool(np.any(self.kappa_1pm != 0.0))

    @property
    def xy_m(self) -> np.ndarray:
        """Dead-reckoned path from curvature and speed [m], shape (n, 2), starting at the origin
        heading along +x (heading = integral of kappa over distance, trapezoidal)."""
        s = self.distance_along_m
        ds = np.diff(s)
        heading = np.concatenate(
            ([0.0], np.cumsum(0.5 * (self.kappa_1pm[1:] + self.kappa_1pm[:-1]) * ds))
        )
        mid = 0.5 * (heading[1:] + heading[:-1])
        steps = np.stack([np.cos(mid) * ds, np.sin(mid) * ds], axis=1)
        return np.vstack([np.zeros((1, 2)), np.cumsum(steps, axis=0)])

    def gaps(self, threshold_s: float) -> list[tuple[float, float]]:
        """Steps between samples longer than ``threshold_s``.

        Parameters
        ----------
        threshold_s : float
            Steps longer than this count as gaps [s].

        Returns
        -------
        list of (float, float)
            ``(start time [s], length [s])`` of each gap, in time order.
        """
        steps = np.diff(self.time_s)
        idx = np.flatnonzero(steps > threshold_s)
        return [(float(self.time_s[i]), float(steps[i])) for i in idx]

    def flat(self) -> DriveCycle:
        """The same cycle with zero grade everywhere (``--flat``).

        Returns
        -------
        DriveCycle
            A copy with ``grade_rad`` all 0 and ``notes["flat"] = True``.
        """
        return dataclasses.replace(
            self,
            grade_rad=np.zeros(len(self)),
            notes={**self.notes, "flat": True},
        )

    def head(self, samples: int) -> DriveCycle:
        """The cycle's first ``samples`` samples (e.g. where another model stopped).

        Parameters
        ----------
        samples : int
            Number of samples kept, at least 2.

        Returns
        -------
        DriveCycle
            The shortened copy, named ``<name>[:<samples>]``.
        """
        n = int(samples)
        cols = ("time_s", "speed_mps", "kappa_1pm", "grade_rad", "bridged")
        return dataclasses.replace(
            self, **{k: getattr(self, k)[:n] for k in cols}, name=f"{self.name}[:{n}]"
        )

    def resample(self, dt_s: float) -> DriveCycle:
        """The cycle on a uniform time grid, every channel interpolated linearly in time.

        The grid is ``t0 + k dt_s`` for k = 0 .. floor(duration / dt_s); a tail shorter than
        ``dt_s`` is dropped. Because the speed is piecewise linear in time either way, the
        distance is preserved exactly when the grid contains every original sample time (e.g.
        1 Hz data resampled at 0.5 or 0.1 s) and otherwise changes by at most the trapezoidal
        error of the coarser grid plus the dropped tail. A sample is ``bridged`` if either
        neighbouring original sample is.

        Parameters
        ----------
        dt_s : float
            Time step [s], in (0, duration].

        Returns
        -------
        DriveCycle
            The resampled cycle (same name, source and notes, plus ``notes["resampled_dt_s"]``).
        """
        if not (np.isfinite(dt_s) and 0.0 < dt_s <= self.duration_s):
            raise CycleError(
                f"resample dt_s = {float(dt_s):g} is out of range; valid range "
                f"(0, {self.duration_s:g}] s"
            )
        n = int(np.floor(self.duration_s / dt_s * (1 + 1e-12))) + 1
        t = self.time_s[0] + dt_s * np.arange(n)
        t[-1] = min(t[-1], self.time_s[-1])  # no extrapolation from rounding
        interp = lambda a: np.interp(t, self.time_s, a)  # noqa: E731
        k = np.searchsorted(self.time_s, t, side="right") - 1  # sample at or before t
        j = np.minimum(k, len(self) - 2)
        b = self.bridged
        bridged = np.where(t == self.time_s[k], b[k], b[j] | b[j + 1])
        return DriveCycle(
            time_s=t,
            speed_mps=interp(self.speed_mps),
            kappa_1pm=interp(self.kappa_1pm),
            grade_rad=interp(self.grade_rad),
            name=self.name,
            source=self.source,
            bridged=bridged,
            notes={**self.notes, "resampled_dt_s": float(dt_s)},
        )

    def summary(self) -> dict:
        """The catalogue entry of this cycle (plain Python types, JSON-ready).

        Returns
        -------
        dict
            ``{"name", "source", "duration_s", "distance_km", "has_curvature"}``.
        """
        return {
            "name": self.name,
            "source": self.source,
            "duration_s": round(self.duration_s, 3),
            "distance_km": round(self.distance_m / 1e3, 4),
            "has_curvature": self.has_curvature,
        }
