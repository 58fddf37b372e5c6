"""Operating conditions as explicit data: speed, a_x, signed curvature and grade.

A :class:`Conditions` is one or many driving states (arrays broadcast together): speed v [m/s],
longitudinal acceleration a_x [m/s^2], signed path curvature kappa [1/m] of the centre of
gravity (> 0 a left turn, < 0 a right turn, 0 straight; a_y = v^2 kappa) and road grade
[rad]. Powertrain and energy analyses take conditions, so a drive cycle (one row per time
step) feeds the same code as the paper's three cruise cases; those are
:meth:`Conditions.limit_turns` (left, straight and right at the limit turn of each speed, the
left/right mirror being the sign of kappa). :func:`wheel_speeds` gives the front wheel speeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mltd_opt.vehicle import turn_geometry

__all__ = ["TURNS", "Conditions", "wheel_speeds", "turn_of"]

TURNS = ("left", "straight", "right")
"""Labels of the rows of :meth:`Conditions.limit_turns` (kappa > 0, = 0, < 0)."""


def _finite(name: str, value, unit: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numbers [{unit}], got {value!r}") from None
    if np.any(np.isinf(arr)):
        raise ValueError(f"{name} must be finite [{unit}], got {value!r}")
    return arr


@dataclass(frozen=True)
class Conditions:
    """Driving conditions, arrays of one common shape.

    Build with :meth:`create` (broadcasts and validates) or :meth:`limit_turns`. The turn is
    stored as the signed lateral acceleration a_y = v^2 kappa (the quantity the cornering
    geometry takes, so a limit turn's a_y* is kept exactly); :attr:`curvature_per_m` is kappa.

    Parameters
    ----------
    speed_mps : ndarray
        Speed v [m/s] (> 0).
    ax_mps2 : ndarray
        Longitudinal acceleration a_x [m/s^2].
    ay_mps2 : ndarray
        Signed lateral acceleration v^2 kappa [m/s^2]: > 0 left turn, 0 straight, < 0 right.
    grade_rad : ndarray
        Road grade [rad], in (-pi/2, pi/2).

    Notes
    -----
    NaN is accepted and propagates (e.g. the curvature of a limit turn whose solve failed).
    """

    speed_mps: np.ndarray
    ax_mps2: np.ndarray
    ay_mps2: np.ndarray
    grade_rad: np.ndarray

    @classmethod
    def create(
        cls, speed_mps, ax_mps2=0.0, curvature_per_m=0.0, grade_rad=0.0, *, ay_mps2=None
    ) -> Conditions:
        """Validated conditions; the inputs broadcast to one shape.

        Parameters
        ----------
        speed_mps : float or array
            Speed [m/s], > 0.
        ax_mps2 : float or array
            Longitudinal acceleration [m/s^2].
        curvature_per_m : float or array
            Signed curvature [1/m] (> 0 left).
        grade_rad : float or array
            Grade [rad], |grade| < pi/2.
        ay_mps2 : float or array, optional
            Signed lateral acceleration [m/s^2] instead of ``curvature_per_m`` (a_y = v^2
            kappa); give one of the two.

        Returns
        -------
        Conditions
            Arrays of the broadcast shape.

        Raises
        ------
        ValueError
            Non-numeric or infinite input, speed <= 0, |grade| >= pi/2, or shapes that do not
            broadcast.
        """
        v = _finite("speed_mps", speed_mps, "m/s")
        ax = _finite("ax_mps2", ax_mps2, "m/s^2")
        kappa = _finite("curvature_per_m", curvature_per_m, "1/m")
        grade = _finite("grade_rad", grade_rad, "rad")
        if ay_mps2 is not None:
            if np.any(kappa != 0):
                raise ValueError("give curvature_per_m or ay_mps2, not both")
            kappa = _finite("ay_mps2", ay_mps2, "m/s^2")  # stands in for kappa until scaled
        if np.any(v <= 0):
            raise ValueError(f"speed_mps must be > 0 [m/s], got {speed_mps!r}")
        if np.any(np.abs(grade) >= math.pi / 2):
            raise ValueError(f"grade_rad must be in (-pi/2, pi/2) [rad], got {grade_rad!r}")
        try:
            v, ax, kappa, grade = np.broadcast_arrays(v, ax, kappa, grade)
        except ValueError:
            raise ValueError(
                "speed_mps, ax_mps2, curvature_per_m and grade_rad do not broadcast: shapes "
                f"{np.shape(speed_mps)}, {np.shape(ax_mps2)}, {np.shape(curvature_per_m)}, "
                f"{np.shape(grade_rad)}"
            ) from None
        ay = kappa.copy() if ay_mps2 is not None else v * v * kappa
        return cls(v.copy(), ax.copy(), ay, grade.copy())

    @classmethod
    def limit_turns(cls, speed_mps, ay_mps2) -> Conditions:
        """The paper's cruise cases: left, straight and right at each speed's limit turn.

        Parameters
        ----------
        speed_mps : array (n,)
            Speeds [m/s].
        ay_mps2 : array (n,)
            Lateral acceleration of the limit turn a_y* at each speed [m/s^2] (> 0).

        Returns
        -------
        Conditions
            Shape (3, n), rows :data:`TURNS`: kappa = +a_y/v^2, 0, -a_y/v^2; a_x = 0, level.
        """
        ay = np.asarray(ay_mps2, float)
        rows = np.vstack([ay, np.zeros_like(ay), -ay])
        return cls.create(np.asarray(speed_mps, float)[None, :], 0.0, ay_mps2=rows)

    def take(self, index) -> Conditions:
        """The conditions at ``index`` (numpy indexing of each array: a mask or indices, which
        may repeat), the stored a_y kept exactly.

        Parameters
        ----------
        index : ndarray or slice
            Boolean mask or integer indices.

        Returns
        -------
        Conditions
        """
        arrays = (self.speed_mps, self.ax_mps2, self.ay_mps2, self.grade_rad)
        return Conditions(*(np.asarray(a)[index] for a in arrays))

    @property
    def shape(self) -> tuple:
        """The common shape of the arrays."""
        return self.speed_mps.shape

    @property
    def curvature_per_m(self) -> np.ndarray:
        """Signed curvature kappa = a_y / v^2 of G's path [1/m] (> 0 in a left turn)."""
        return self.ay_mps2 / (self.speed_mps * self.speed_mps)

    @property
    def radius_m(self) -> np.ndarray:
        """Turn radius of G, 1/|kappa| [m] (inf when straight)."""
        with np.errstate(divide="ignore"):
            return 1.0 / np.abs(self.curvature_per_m)

    @property
    def turn(self) -> np.ndarray:
        """``"left"``, ``"straight"`` or ``"right"`` per condition (the sign of kappa)."""
        return turn_of(self.curvature_per_m)


def turn_of(curvature_per_m) -> np.ndarray:
    """Turn label of signed curvatures: ``"left"`` (> 0), ``"straight"`` (0), ``"right"``.

    Parameters
    ----------
    curvature_per_m : float or array
        Signed curvature [1/m].

    Returns
    -------
    ndarray of str
        Labels of :data:`TURNS`.
    """
    k = np.asarray(curvature_per_m, float)
    return np.where(k > 0, TURNS[0], np.where(k < 0, TURNS[2], TURNS[1]))


def wheel_speeds(veh, conditions: Conditions):
    """Front wheel speeds (omega_wl, omega_wr) of steady turns or straight driving [rad/s].

    Turns use the cornering geometry (eqs 36-48) at a_y = v^2 |kappa| for a left turn and swap
    the wheels for a right turn (kappa < 0); straight driving (kappa = 0) has both at v/R_w.

    Parameters
    ----------
    veh : Vehicle
        Vehicle parameters.
    conditions : Conditions
        Speeds and curvatures.

    Returns
    -------
    omega_wl, omega_wr : ndarray
        Left and right front wheel speeds [rad/s], shape ``conditions.shape``.
    geometry : TurnGeometry
        The left-turn geometry at a_y = v^2 |kappa| (NaN where straight).
    """
    v, k = conditions.speed_mps, conditions.ay_mps2
    turning = k != 0
    geo = turn_geometry(veh, v, np.where(turning, np.abs(k), np.nan))
    straight = v / veh.wheel_radius_m
    inner = np.where(turning, np.asarray(geo.omega_wl), straight)
    outer = np.where(turning, np.asarray(geo.omega_wr), straight)
    left = k > 0
    return np.where(left, inner, outer), np.where(left, outer, inner), geo
