"""Traction motor M from the measured 15x15 Leaf motor and inverter tables, as smooth losses.

The tables (``LEAF_motor_eff_15x15_percent.csv``, ``LEAF_inverter_eff_15x15_percent.csv``; read
rows = speed, see :func:`~mltd_opt.machines.data_files.leaf_motor_table_15x15`) give motoring
efficiencies in whole percent at 15 speeds 203-9684 rpm x 15 torques 4.36-279 N m. They are
converted to losses and fitted by weighted NNLS
(:func:`~mltd_opt.machines.loss_model.fit_loss_model`, residuals in efficiency points), so the
model is smooth, ``>= 0`` and defined at zero torque and generating, where a table is not.

The machine is :func:`~mltd_opt.machines.catalogue.leaf_table_traction_motor` (name
``"leaf_tables"`` in :data:`~mltd_opt.machines.catalogue.MACHINES`).

Motor (:func:`leaf_table_motor_loss_model`)
-------------------------------------------
``loss_motor = P (1/eta_motor - 1)``, ``P = T omega``, at the 140 in-envelope points, basis
:data:`LEAF_TABLE_MOTOR_EXPONENTS` (``t^2, |s|, s^2, s^4, t^2 s^2, |t s|`` with ``t = T/280 N m``,
``s = omega/omega(10 000 rpm)``). The ``|t s|`` term (loss proportional to power) is empirical: it
is what the tables' flat 95-97 % plateau needs; the ``t^2 s^2`` term fits to 0.

* **The 4.36 N m column** reads 86 % at every speed to 4,944 rpm, then 75-76 %: a loss step of
  x2.2 within 680 rpm, which a machine's loss does not do; it is a contour band's label, not a
  reading. A fit without it predicts 85.7-86.6 % there up to 2,912 rpm (the column agrees with
  the other columns at low speed) and then a smooth decline (66 % at 9,684 rpm). The column is
  **kept at full weight** (default ``lowest_torque_weight = 1``): it is the only light-load
  information above 5,000 rpm, and its effect at the paper's 20 km/h point is 0.2 efficiency
  points (motor 0.912 kept, 0.911 down-weighted, 0.910 dropped). ``lowest_torque_weight`` =
  0.1 (down-weighted) or 0 (dropped) give the alternatives.
* **Speeds above 9,684 rpm** (the envelope goes to 10,500 rpm): the polynomial extrapolates 8 %
  in speed. At 10,500 rpm its no-load loss is 1.83 kW, vs 1.75 kW for the Motor-CAD fit
  (:func:`~mltd_opt.machines.catalogue.leaf_loss_model`; Motor-CAD's own data: 1.57 kW at
  10,000 rpm, where this fit gives 1.64 kW): plausible. At 80 kW (72.8 N m) its motor loss is
  4.8 kW vs Motor-CAD's 2.6 kW (motor 94.3 % vs 96.8 %): the tables' machine is less efficient
  at high speed and load than the simulated one, and the fit is 1.3 points below the table's own
  9,684 rpm / 82.9 N m entry (96 %), so there it is conservative by about a point.

Inverter (:func:`leaf_table_inverter_loss_model`)
-------------------------------------------------
``loss_inv = P_ac (1/eta_inv - 1)`` with the inverter's output ``P_ac = P + loss_motor`` (the
fitted motor loss, so the inverter fit does not inherit the motor table's noise), basis
:data:`LEAF_TABLE_INVERTER_EXPONENTS`: a fixed (load- and speed-independent) term, ``|t|``
(switching and the threshold part of conduction, ~ ``|current|``), ``t^2`` (resistive
conduction, ~ ``current^2``), ``|t s|`` (current rising with speed in field weakening) and
``|s|`` (fits to 0). The inverter table's lowest-torque column (72 % at 204 rpm where the other
columns read 85 %) is the signature of the fixed loss and is kept; without it the fixed term is not
identifiable (28 W kept, 3 W dropped).

Four quadrants and zero torque
------------------------------
The tables are motoring only. Generating uses **the same loss at the same ``(|T|, |omega|)``**
(motor and inverter), the model being even in ``T``. The inverter **idles at zero torque**: its
fixed loss applies whenever the machine is enabled, which in this model is always (an NLP
cannot switch it off smoothly); at zero torque and speed ``omega`` the loss is the motor's
no-load (iron, friction, field-weakening) loss plus the inverter's fixed 27.8 W (its ``|s|``
term being 0).

Efficiency interpolation vs losses
----------------------------------
Interpolating the tables' *efficiencies* bilinearly (:func:`interpolate_leaf_tables`) gives
0.876 x 0.913 = 0.800 at the 20 km/h straight point (8.43 N m, 1276 rpm); interpolating their
*losses* gives 0.842, the fit 0.856. Efficiency is strongly concave in torque between the 4.36
and 24 N m columns, so linear interpolation of it is biased low: the fitted (smooth) machine,
sampled on the same grid and interpolated the same way, reads 0.819 instead of its own 0.856,
and the Motor-CAD machine 0.858 instead of 0.892. The tables interpolated this way reproduce
the paper's implied ``eta_M`` of 0.805 (``eta_sys`` 0.781 / ``eta_t`` 0.97); the machine's
physics, read as losses, gives 0.84-0.86. So the paper's 0.78 at 20 km/h most likely reflects
efficiency-map interpolation, not the machine.

Straight cruise of the paper case (``T_m0 = F_trac R_w/(r_m eta_t)``; motor x inverter, motor
alone in brackets):

=========  ===================  ==============  ==============  ==============  ==============
km/h       T [N m] / n [rpm]    Motor-CAD+0.96  this fit        tables, eta     tables, loss
=========  ===================  ==============  ==============  ==============  ==============
20         8.43 / 1276          0.892 (0.929)   0.856 (0.912)   0.800 (0.877)   0.842 (0.905)
60         12.89 / 3829         0.906 (0.943)   0.884 (0.915)   0.865 (0.895)   0.895 (0.924)
115        26.31 / 7340         0.920 (0.958)   0.900 (0.926)   0.885 (0.903)   0.887 (0.905)
=========  ===================  ==============  ==============  ==============  ==============
"""

from __future__ import annotations

import functools

import numpy as np

from mltd_opt.machines._checks import check_scalar
from mltd_opt.machines.data_files import leaf_inverter_table_15x15, leaf_motor_table_15x15
from mltd_opt.machines.loss_model import LossModel, fit_loss_model
from mltd_opt.units import RPM_TO_RADPS

__all__ = [
    "LEAF_TABLE_MOTOR_EXPONENTS",
    "LEAF_TABLE_INVERTER_EXPONENTS",
    "leaf_table_motor_loss_model",
    "leaf_table_inverter_loss_model",
    "leaf_table_combined_efficiency",
    "interpolate_leaf_tables",
]

LEAF_TABLE_MOTOR_EXPONENTS: tuple[tuple[int, int], ...] = (
    (2, 0),
    (0, 1),
    (0, 2),
    (0, 4),
    (2, 2),
    (1, 1),
)
"""Motor loss terms ``|t|^i |s|^j`` of the table fit: Joule, hysteresis + friction, eddy,
field-weakening d-axis Joule, load-dependent iron, and the empirical power-proportional term."""

LEAF_TABLE_INVERTER_EXPONENTS: tuple[tuple[int, int], ...] = (
    (0, 0),
    (1, 0),
    (2, 0),
    (1, 1),
    (0, 1),
)
"""Inverter loss terms: fixed, switching ~ ``|t|``, conduction ~ ``t^2``, ``|t s|``, ``|s|``."""

_TORQUE_REF_NM = 280.0  # the paper's rating of M (the tables' top torque: 279 N m)
_SPEED_REF_RPM = 10000.0  # as the Motor-CAD fit, so coefficients compare directly
_LOWEST_TORQUE_NM = 5.0  # selects the tables' first column (4.36 / 4.35 N m)


def _grid(table):
    """``(T [N m], omega [rad/s], eta [-], inside)`` on a table's grid, rows = speed."""
    speed_rpm, torque_nm, eta = table
    n, t = np.meshgrid(speed_rpm, torque_nm, indexing="ij")
    return t, n * RPM_TO_RADPS, eta, eta > 0


def _column_weights(torque_nm, lowest_torque_weight):
    """Weight factor per point: ``lowest_torque_weight`` on the first column, 1 elsewhere."""
    return np.where(torque_nm < _LOWEST_TORQUE_NM, lowest_torque_weight, 1.0)


def _fit_table(table, output_power, exponents, lowest_torque_weight, source):
    """NNLS loss fit to an efficiency table: ``loss = P_out (1/eta - 1)`` at its in-envelope points.

    ``output_power(T, omega)`` is the stage's output power [W] (shaft power for the motor, the
    motor's input for the inverter); residuals are weighted by ``1/(P_out + loss)`` (efficiency
    points) times the first column's weight factor.
    """
    wc = check_scalar(lowest_torque_weight, "lowest_torque_weight", hi=1.0, lo_open=False)
    t, w, eta, inside = _grid(table)
    t, w, eta = t[inside], w[inside], eta[inside]
    p_out = output_power(t, w)
    loss = p_out * (1.0 / eta - 1.0)
    return fit_loss_model(
        t,
        w,
        loss,
        torque_ref_nm=_TORQUE_REF_NM,
        speed_ref_radps=_SPEED_REF_RPM * RPM_TO_RADPS,
        exponents=exponents,
        weights=_column_weights(t, wc) / (p_out + loss),
        source=f"{source}, at {t.size} in-envelope points, first column weight {wc:g}; "
        "weighted NNLS",
    )


@functools.cache
def leaf_table_motor_loss_model(lowest_torque_weight: float = 1.0) -> LossModel:
    """Motor loss of M fitted to the 15x15 Leaf motor table (motor only) [W].

    The model is even in torque: generating is the same loss at the same ``(|T|, |omega|)``.

    Parameters
    ----------
    lowest_torque_weight : float
        Weight factor in [0, 1] of the 4.36 N m column, the suspected digitising artefact [-]:
        1 kept (default), 0.1 down-weighted, 0 dropped.

    Returns
    -------
    LossModel
        ``T_ref = 280 N m``, ``omega_ref = 10 000 rpm``, basis
        :data:`LEAF_TABLE_MOTOR_EXPONENTS`; see the module docstring.
    """
    return _fit_table(
        leaf_motor_table_15x15(),
        lambda t, w: t * w,
        LEAF_TABLE_MOTOR_EXPONENTS,
        lowest_torque_weight,
        "LEAF_motor_eff_15x15_percent.csv (rows = speed): loss = (1/eta - 1) T w",
    )


@functools.cache
def leaf_table_inverter_loss_model(lowest_torque_weight: float = 1.0) -> LossModel:
    """Inverter loss of M fitted to the 15x15 Leaf inverter table, vs shaft torque and speed [W].

    Parameters
    ----------
    lowest_torque_weight : float
        Weight factor in [0, 1] of the 4.35 N m column [-]: 1 kept (default), 0 dropped.

    Returns
    -------
    LossModel
        ``loss_inv(T, omega)`` with ``T_ref = 280 N m``, ``omega_ref = 10 000 rpm``, basis
        :data:`LEAF_TABLE_INVERTER_EXPONENTS`; the inverter's output power is the shaft power
        plus :func:`leaf_table_motor_loss_model` (default weights).
    """
    motor = leaf_table_motor_loss_model()
    return _fit_table(
        leaf_inverter_table_15x15(),
        lambda t, w: t * w + motor(t, w),
        LEAF_TABLE_INVERTER_EXPONENTS,
        lowest_torque_weight,
        "LEAF_inverter_eff_15x15_percent.csv (motoring block, rows = speed): loss = "
        "(1/eta - 1) P_ac, P_ac = T w + fitted motor loss",
    )


@functools.cache
def leaf_table_combined_efficiency():
    """Motor x inverter efficiency on the motor table's grid, entry by entry [-].

    The two tables' grids agree to 0.5 % in speed and 0.4 % in torque (203.2 / 204.1 rpm,
    4.364 / 4.348 N m, ...); the product is taken entry by entry, inside both envelopes.

    Returns
    -------
    tuple of ndarray
        ``(speed_rpm (15,), torque_nm (15,), efficiency (15, 15))`` [rpm, N m, -]; 0 outside
        either envelope; read-only.
    """
    speed_rpm, torque_nm, eta_m = leaf_motor_table_15x15()
    _, _, eta_i = leaf_inverter_table_15x15()
    eta = eta_m * eta_i
    eta.setflags(write=False)
    return speed_rpm, torque_nm, eta


def _bilinear(table, values, torque_nm, speed_rpm):
    """Bilinear interpolation of ``values`` on a table's grid; NaN outside the envelope."""
    speed_grid, torque_grid, eta = table
    data = np.where(eta > 0, values, np.nan)
    from scipy.interpolate import RegularGridInterpolator  # ~0.35 s to import: used here only

    interp = RegularGridInterpolator((speed_grid, torque_grid), data, bounds_error=False)
    points = np.stack(np.broadcast_arrays(speed_rpm, torque_nm), axis=-1)
    return interp(points.reshape(-1, 2)).reshape(points.shape[:-1])


def interpolate_leaf_tables(torque_nm, omega_radps, quantity: str = "loss"):
    """Motor and motor x inverter efficiency by bilinear interpolation of the Leaf tables [-].

    Parameters
    ----------
    torque_nm, omega_radps : float or ndarray
        Motoring operating points: shaft torque [N m] > 0 and speed [rad/s] > 0.
    quantity : str
        ``"efficiency"``: interpolate each table's efficiency (ADVISOR-style map lookup);
        ``"loss"``: interpolate the losses ``P (1/eta_m - 1)`` and ``P_ac (1/eta_inv - 1)``
        (``P_ac = P/eta_m`` entry by entry, the grids agreeing to 0.5 %) and form the
        efficiency from them.

    Returns
    -------
    tuple of ndarray
        ``(eta_motor, eta_system)`` [-], ``eta_system`` = motor with inverter; NaN where a
        grid cell touches the envelope's edge or the point is off the grid.
    """
    if quantity not in ("efficiency", "loss"):
        raise ValueError(f"quantity must be 'efficiency' or 'loss'; got {quantity!r}")
    torque = np.asarray(torque_nm, dtype=float)
    omega = np.asarray(omega_radps, dtype=float)
    speed_rpm = omega / RPM_TO_RADPS
    motor, inverter = leaf_motor_table_15x15(), leaf_inverter_table_15x15()
    if quantity == "efficiency":
        eta_m = _bilinear(motor, motor[2], torque, speed_rpm)
        return eta_m, eta_m * _bilinear(inverter, inverter[2], torque, speed_rpm)
    t, w, eta, inside = _grid(motor)
    eta_safe = np.where(inside, eta, 1.0)
    loss_m = _bilinear(motor, t * w * (1.0 / eta_safe - 1.0), torque, speed_rpm)
    ti, wi, eta_i, inside_i = _grid(inverter)
    p_ac = ti * wi / np.where(inside, eta, 1.0)
    loss_i = _bilinear(
        inverter, p_ac * (1.0 / np.where(inside_i, eta_i, 1.0) - 1.0), torque, speed_rpm
    )
    power = torque * omega
    return power / (power + loss_m), power / (power + loss_m + loss_i)
