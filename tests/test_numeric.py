"""Tests of the shared helpers: the numeric shim's smooth |x| and interpolation, and the one
scalar validator (:func:`mltd_opt.schema.check_number`) as the machine and battery models use it.

Each expected value is a hand calculation or another implementation (numpy), not the helper's
own earlier output.
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import mltd_opt.numeric as mnp
from mltd_opt import battery, machines
from mltd_opt.schema import SchemaError, check_number, fmt_range

# ---- smooth |x| ------------------------------------------------------------------------------


def test_smooth_abs_hand_values():
    # x^2 / sqrt(x^2 + eps^2): 3-4-5 triangle, 9 / 5
    assert mnp.smooth_abs(3.0, 4.0) == pytest.approx(1.8, rel=1e-15)
    assert mnp.smooth_abs(-3.0, 4.0) == pytest.approx(1.8, rel=1e-15)
    assert mnp.smooth_abs(0.0, 1e-3) == 0.0
    # |x| = eps: |x| / sqrt(2)
    assert mnp.smooth_abs(2.0, 2.0) == pytest.approx(2.0 / math.sqrt(2.0), rel=1e-15)
    # far from zero: below |x| by eps^2 / (2 |x|), no constant offset (unlike sqrt(.) - eps)
    x, eps = 100.0, 1e-2
    assert 100.0 - mnp.smooth_abs(x, eps) == pytest.approx(eps**2 / (2 * x), rel=1e-6)


def test_smooth_abs_is_nonnegative_and_flat_at_zero():
    x = np.array([-1e-300, -1e-12, 0.0, 1e-12, 1e-300])
    assert np.all(mnp.smooth_abs(x, 1e-3) >= 0.0)
    s = ca.SX.sym("s")
    grad = ca.Function("g", [s], [ca.gradient(mnp.smooth_abs(s, 0.5), s)])
    assert float(grad(0.0)) == 0.0
    # symbolic and numeric evaluation agree
    f = ca.Function("f", [s], [mnp.smooth_abs(s, 0.5)])
    for v in (-2.0, -0.1, 0.3, 7.0):
        assert float(f(v)) == pytest.approx(mnp.smooth_abs(v, 0.5), rel=1e-15)


def test_smooth_abs_power():
    x = np.array([-2.0, -0.5, 0.0, 0.5, 3.0])
    eps = 1e-3
    assert mnp.smooth_abs_power(x, 0, eps) == 1.0
    np.testing.assert_array_equal(mnp.smooth_abs_power(x, 2, eps), x * x)
    np.testing.assert_array_equal(mnp.smooth_abs_power(x, 4, eps), (x * x) ** 2)
    np.testing.assert_allclose(
        mnp.smooth_abs_power(x, 3, eps), x * x * x * x / np.sqrt(x * x + eps * eps), rtol=1e-15
    )


def test_machine_loss_uses_the_one_smooth_abs():
    """A loss model with only the |s| term is c * smooth_abs(s, 1e-3): hand value at s = 1e-3."""
    omega_ref = 100.0
    model = machines.LossModel((1.0,), ((0, 1),), 1.0, omega_ref)
    s = 1e-3  # = the smoothing width: s^2 / sqrt(2 s^2) = s / sqrt(2)
    assert model(0.0, s * omega_ref) == pytest.approx(s / math.sqrt(2.0), rel=1e-12)
    assert model(0.0, 0.0) == 0.0


# ---- fmin / fmax ---------------------------------------------------------------------------


def test_fmin_fmax_numeric_and_casadi():
    a, b = np.array([1.0, -2.0, 3.0]), np.array([0.0, 5.0, 3.0])
    np.testing.assert_array_equal(mnp.fmin(a, b), [0.0, -2.0, 3.0])
    np.testing.assert_array_equal(mnp.fmax(a, b), [1.0, 5.0, 3.0])
    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [mnp.fmin(x, 2.0), mnp.fmax(x, 2.0)])
    lo, hi = f(3.5)
    assert (float(lo), float(hi)) == (2.0, 3.5)


# ---- interpolation -------------------------------------------------------------------------

XP = [0.0, 0.1, 0.2, 0.4, 0.6, 0.8, 1.0]
FP = [3.0, 3.4, 3.5, 3.6, 3.7, 3.8, 3.9]


def test_interp_linear_numeric_is_np_interp():
    x = np.linspace(-0.5, 1.5, 401)
    np.testing.assert_array_equal(mnp.interp_linear(x, XP, FP), np.interp(x, XP, FP))
    assert mnp.interp_linear(0.3, XP, FP) == pytest.approx(3.55, rel=1e-15)  # by hand
    assert mnp.interp_linear(-1.0, XP, FP) == 3.0  # clamped below
    assert mnp.interp_linear(2.0, XP, FP) == 3.9  # clamped above


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(-10, 10, allow_nan=False), min_size=2, max_size=8, unique=True),
    st.lists(st.floats(-5, 5, allow_nan=False), min_size=8, max_size=8),
    st.floats(-15, 15, allow_nan=False),
)
def test_interp_linear_casadi_matches_np_interp(xs, fs, q):
    xp = sorted(xs)
    if min(np.diff(xp)) < 1e-3:
        return
    fp = fs[: len(xp)]
    x = ca.SX.sym("x")
    f = ca.Function("f", [x], [mnp.interp_linear(x, xp, fp)])
    assert float(f(q)) == pytest.approx(float(np.interp(q, xp, fp)), rel=1e-9, abs=1e-9)


def test_battery_reexports_the_numeric_interpolation():
    assert battery.interp_linear is mnp.interp_linear


# ---- one validator -------------------------------------------------------------------------


def test_check_number_open_and_closed_bounds():
    assert check_number("x", 0.0, 0.0, 1.0) == 0.0
    with pytest.raises(SchemaError, match=r"^x = 0 is out of range; valid range \(0, 1\]$"):
        check_number("x", 0.0, 0.0, 1.0, lo_open=True)
    with pytest.raises(SchemaError, match=r"valid range \[0, 1\) kg"):
        check_number("x", 1.0, 0.0, 1.0, "kg", hi_open=True)
    assert fmt_range(0, math.inf, "W", lo_open=True, hi_open=True) == "(0, inf) W"
    assert fmt_range(1, 2) == "[1, 2]"


def test_machine_arguments_named_with_their_range():
    with pytest.raises(SchemaError, match=r"^max_torque_nm = -1 is out of range; valid range \("):
        machines.leaf_traction_motor(max_torque_nm=-1.0)
    with pytest.raises(SchemaError, match=r"^inverter_efficiency = 1\.2 .*\(0, 1\]$"):
        machines.base_prius_motor(inverter_efficiency=1.2)
    with pytest.raises(SchemaError, match=r"inverter_efficiency must be a number in \(0, 1\], not"):
        machines.leaf_traction_motor(inverter_efficiency=ca.SX.sym("e"))
    # M's ratings may be symbols (the DOE's envelope over them): the numbers' envelope
    t = ca.SX.sym("t")
    sym = machines.leaf_traction_motor(max_torque_nm=t).max_torque_nm(100.0)
    num = machines.leaf_traction_motor(max_torque_nm=250.0).max_torque_nm(100.0)
    assert float(ca.Function("f", [t], [sym])(250.0)) == pytest.approx(num, rel=1e-15)
    # numeric CasADi DM and one-element arrays count as numbers
    dm = machines.prius_distributing_motor(ca.DM(0.8), np.array([0.25]))
    assert dm.peak_torque_nm == pytest.approx(0.8 * 305.0)


def test_battery_arguments_named_with_their_range():
    with pytest.raises(
        SchemaError, match=r"^n_series = 0 is out of range; valid range \[1, 10000\]"
    ):
        battery.saft_6ah_pack(n_series=0)
    with pytest.raises(SchemaError, match=r"^n_parallel must be an integer"):
        battery.saft_6ah_pack(n_parallel=2.5)
    with pytest.raises(SchemaError, match=r"^cell_capacity_ah = 0 .*\(0, 1000\] A h$"):
        battery.saft_6ah_pack(cell_capacity_ah=0.0)
    with pytest.raises(
        SchemaError, match=r"^soc_start = 1\.5 is out of range; valid range \[0, 1\]"
    ):
        battery.discharge(battery.saft_6ah_pack(), 1e4, soc_start=1.5)
    with pytest.raises(SchemaError, match=r"^rtol = 0 .*\(0, 0\.1\]$"):
        battery.charge(battery.saft_6ah_pack(), -1e4, rtol=0.0)


# ---- machines chosen by name ---------------------------------------------------------------


def test_machine_by_name():
    m = machines.machine_by_name("leaf_motorcad", inverter_efficiency=1.0)
    ref = machines.leaf_traction_motor(inverter_efficiency=1.0)
    assert m == ref
    dm = machines.machine_by_name("prius_scaled_dm")
    assert dm.rated_power_w == pytest.approx(0.8 * 0.25 * machines.base_prius_motor().rated_power_w)
    with pytest.raises(SchemaError, match=r"unknown machine 'leaf'; valid: leaf_motorcad, "):
        machines.machine_by_name("leaf")
