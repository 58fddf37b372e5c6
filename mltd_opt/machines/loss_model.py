"""Parametric loss model of a permanent-magnet machine (motor only, without inverter).

The motor losses are the parametric PMSM model (see ``PMSM_parametric_loss_models.txt`` in
``mltd_opt/data``)::

    loss_motor(T, omega) = c1 t^2 + c2 |s| + c3 s^2 + c4 s^4 + c5 t^2 s^2     [W]
    t = T / T_ref,  s = omega / omega_ref  (normalised: the coefficients c_k are in W)

with the terms read as Joule loss of the torque current (``t^2``), hysteresis loss plus bearing
friction (``|s|``), eddy-current loss (``s^2``), the Joule loss of the field-weakening d-axis
current that flows even at zero torque at high speed (``s^4``; the Motor-CAD map shows 0.5 kW
of copper loss at zero torque and 10 000 rpm) and load-dependent iron loss / field weakening
under load (``t^2 s^2``). The coefficients are fitted by **non-negative** least squares
(:func:`fit_loss_model`), so each term, and therefore the loss, is ``>= 0`` for every real
``(T, omega)``, including outside the envelope, at zero torque, at zero speed and generating.
``|s|`` is :func:`mltd_opt.numeric.smooth_abs` ``s^2/sqrt(s^2 + e^2)`` with ``e = 1e-3``
(exactly ``>= 0`` in floating point, C-infinity, zero slope at ``s = 0``, within
``e^2/(2|s|)`` of ``|s|``: it matters only within ``e*omega_ref``, 10 rpm for M and 1.5 rpm
for the DM, of standstill). Compared with a B-spline ``casadi.interpolant`` over a loss table,
the polynomial is globally smooth, cheap in SX, extrapolates sensibly and keeps its sign
everywhere; the price is the fit error (:func:`efficiency_fit_error`). The fit residuals are
weighted by ``1/(|T*omega| + loss)``, i.e. they are errors in efficiency points where the
machine works and relative loss errors near zero power.

A model is data (coefficients, exponents, reference torque and speed, provenance); the named
fits of the paper's machines are in :mod:`mltd_opt.machines.catalogue`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import mltd_opt.numeric as mnp
from mltd_opt.cache import cached_array
from mltd_opt.machines._checks import check_scalar

__all__ = ["LOSS_EXPONENTS", "LossModel", "fit_loss_model", "efficiency_fit_error"]


LOSS_EXPONENTS: tuple[tuple[int, int], ...] = ((2, 0), (0, 1), (0, 2), (0, 4), (2, 2))
"""Exponents ``(i, j)`` of the loss terms ``|t|^i |s|^j`` (Joule, hysteresis + friction, eddy,
field-weakening d-axis Joule, load-dependent iron)."""

_SPEED_SMOOTHING = 1e-3  # e of the smoothed |t|, |s| (normalised units)


def _efficiency_from_losses(mech_power_w, loss_w):
    """Efficiency from mechanical output power and losses [-], 0 where ``T*omega = 0``.

    Motoring (``P > 0``): ``P/(P + loss)``; generating (``P < 0``): ``(P + loss)/P``.
    ``|P|`` below ``1e-9 (loss + 1 W)`` counts as zero: a round-off torque of 1e-15 N m (the
    DM in straight driving) must not give an efficiency of -1e14.
    """
    p = mech_power_w
    p_el = p + loss_w
    tol = 1e-9 * (loss_w + 1.0)
    motoring = p > tol
    generating = p < -tol
    eta_mot = p / mnp.if_else(motoring, p_el, 1.0)
    eta_gen = p_el / mnp.if_else(generating, p, 1.0)
    return mnp.if_else(motoring, eta_mot, mnp.if_else(generating, eta_gen, 0.0))


@dataclass(frozen=True)
class LossModel:
    """Parametric machine loss ``sum_k c_k |T/T_ref|^i_k |omega/omega_ref|^j_k`` [W].

    Parameters
    ----------
    coefficients_w : tuple of float
        Non-negative coefficients ``c_k`` [W], one per exponent pair.
    exponents : tuple of (int, int)
        Exponents ``(i_k, j_k)`` of the normalised torque and speed [-].
    torque_ref_nm : float
        Reference torque ``T_ref`` of the normalisation [N m].
    speed_ref_radps : float
        Reference speed ``omega_ref`` of the normalisation [rad/s].
    source : str
        Provenance of the fit (data file and selection).

    Notes
    -----
    Non-negative coefficients on non-negative terms make the loss ``>= 0`` for every real
    input. Odd powers of ``|x|`` use :func:`mltd_opt.numeric.smooth_abs_power` (``e = 1e-3``),
    so the model is C-infinity in ``(T, omega)``.
    """

    coefficients_w: tuple[float, ...]
    exponents: tuple[tuple[int, int], ...]
    torque_ref_nm: float
    speed_ref_radps: float
    source: str = ""

    def __post_init__(self):
        coeffs = tuple(float(c) for c in self.coefficients_w)
        exps = tuple((int(i), int(j)) for i, j in self.exponents)
        if len(coeffs) != len(exps) or not coeffs:
            raise ValueError(
                "coefficients_w and exponents must be non-empty and of equal length; got "
                f"{len(coeffs)} and {len(exps)}"
            )
        for k, c in enumerate(coeffs):
            check_scalar(c, f"coefficients_w[{k}]", lo_open=False)
        for k, (i, j) in enumerate(exps):
            if i < 0 or j < 0:
                raise ValueError(f"exponents[{k}] must be non-negative integers; got {(i, j)}")
        check_scalar(self.torque_ref_nm, "torque_ref_nm")
        check_scalar(self.speed_ref_radps, "speed_ref_radps")
        object.__setattr__(self, "coefficients_w", coeffs)
        object.__setattr__(self, "exponents", exps)
        object.__setattr__(self, "torque_ref_nm", float(self.torque_ref_nm))
        object.__setattr__(self, "speed_ref_radps", float(self.speed_ref_radps))

    def terms(self, torque_nm, omega_radps, torque_scale=1.0, speed_scale=1.0):
        """The individual loss terms ``c_k |t|^i |s|^j`` of the scaled machine [W].

        Parameters
        ----------
        torque_nm, omega_radps : float, ndarray, SX or MX
            Shaft torque [N m] and speed [rad/s].
        torque_scale, speed_scale : float, SX or MX
            ADVISOR scale factors ``kT``, ``kw`` [-].

        Returns
        -------
        list
            One loss term per exponent pair [W], each scaled by ``kT*kw``.
        """
        t = torque_nm / (torque_scale * self.torque_ref_nm)
        s = omega_radps / (speed_scale * self.speed_ref_radps)
        power_scale = torque_scale * speed_scale
        zero = 0.0 * t * s  # broadcast shape / symbolic type of the inputs
        return [
            zero
            + power_scale
            * c
            * mnp.smooth_abs_power(t, i, _SPEED_SMOOTHING)
            * mnp.smooth_abs_power(s, j, _SPEED_SMOOTHING)
            for c, (i, j) in zip(self.coefficients_w, self.exponents, strict=True)
        ]

    def __call__(self, torque_nm, omega_radps, torque_scale=1.0, speed_scale=1.0):
        """Loss of the (scaled) machine [W]: ``kT kw * loss(T/kT, omega/kw)``.

        Parameters
        ----------
        torque_nm, omega_radps : float, ndarray, SX or MX
            Operating point: shaft torque [N m] and shaft speed [rad/s].
        torque_scale, speed_scale : float, SX or MX
            Torque and speed factors ``kT``, ``kw`` of the scaled machine [-].

        Returns
        -------
        float, ndarray, SX or MX
            Loss power [W], ``>= 0``: the sum of :meth:`terms`.
        """
        total = 0.0
        for term in self.terms(torque_nm, omega_radps, torque_scale, speed_scale):
            total = total + term
        return total


def fit_loss_model(
    torque_nm,
    omega_radps,
    loss_w,
    *,
    torque_ref_nm: float,
    speed_ref_radps: float,
    exponents=LOSS_EXPONENTS,
    weights=None,
    source: str = "",
) -> LossModel:
    """Fit a :class:`LossModel` by weighted non-negative least squares.

    The NNLS solution (scipy's) is a function of the weighted data alone: it is kept in the
    user's cache (:func:`mltd_opt.cache.cached_array`, keyed by the data's bytes and scipy's
    version), so a process that finds it does not import scipy.optimize.

    Parameters
    ----------
    torque_nm, omega_radps, loss_w : array_like
        Data points: torque [N m], speed [rad/s], loss [W].
    torque_ref_nm, speed_ref_radps : float
        Normalisation torque [N m] and speed [rad/s].
    exponents : sequence of (int, int)
        Exponents of the loss terms (default :data:`LOSS_EXPONENTS`).
    weights : array_like, optional
        Residual weights [1/W]. Default ``1/(|T*omega| + loss)``: residuals in efficiency
        (fraction) where the power is large, relative loss where it is small.
    source : str
        Provenance stored in the model.

    Returns
    -------
    LossModel
        The fitted model (coefficients ``>= 0``).
    """
    torque = np.asarray(torque_nm, dtype=float).ravel()
    omega = np.asarray(omega_radps, dtype=float).ravel()
    loss = np.asarray(loss_w, dtype=float).ravel()
    if not (torque.shape == omega.shape == loss.shape) or torque.size == 0:
        raise ValueError("torque_nm, omega_radps and loss_w must be non-empty and equal in size")
    exps = tuple((int(i), int(j)) for i, j in exponents)
    unit = LossModel((1.0,) * len(exps), exps, torque_ref_nm, speed_ref_radps)
    basis = np.column_stack(unit.terms(torque, omega))
    if weights is None:
        weights = 1.0 / (np.abs(torque * omega) + loss)
    wts = np.asarray(weights, dtype=float).ravel()
    a, b = np.ascontiguousarray(basis * wts[:, None]), np.ascontiguousarray(loss * wts)
    key = b"|".join([repr(a.shape).encode(), a.tobytes(), b.tobytes(), _scipy_version()])
    coeffs = cached_array("nnls", key, lambda: _nnls(a, b))
    return LossModel(tuple(coeffs.tolist()), exps, torque_ref_nm, speed_ref_radps, source)


def _nnls(a, b) -> np.ndarray:
    """scipy's NNLS (imported here: scipy.optimize takes 0.4-0.6 s to import)."""
    from scipy.optimize import nnls

    return nnls(a, b)[0]


def _scipy_version() -> bytes:
    """The version of scipy (its NNLS computes the cached fits), without importing it."""
    from importlib.metadata import version

    return version("scipy").encode()


def efficiency_fit_error(loss_model, torque_nm, omega_radps, loss_w):
    """RMS and maximum efficiency error of a loss model against loss data [efficiency points].

    Parameters
    ----------
    loss_model : callable
        ``loss_model(torque_nm, omega_radps)`` [W], e.g. a :class:`LossModel` or the
        ``loss_w`` method of an :class:`~mltd_opt.machines.ElectricMachine`.
    torque_nm, omega_radps, loss_w : array_like
        Reference points: torque [N m], speed [rad/s], loss [W] (``T*omega != 0``).

    Returns
    -------
    tuple of float
        ``(rms, max)`` of ``100*(eta_model - eta_data)`` [percentage points].
    """
    torque = np.asarray(torque_nm, dtype=float)
    omega = np.asarray(omega_radps, dtype=float)
    power = torque * omega
    eta_data = _efficiency_from_losses(power, np.asarray(loss_w, dtype=float))
    eta_model = _efficiency_from_losses(power, loss_model(torque, omega))
    err = 100.0 * (np.asarray(eta_model) - np.asarray(eta_data))
    return float(np.sqrt(np.mean(err**2))), float(np.max(np.abs(err)))
