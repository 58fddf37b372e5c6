"""One numeric shim: the same physics code on floats, numpy arrays and CasADi SX/MX.

Physics functions in :mod:`mltd_opt` import their elementary functions from here instead of
``numpy`` or ``casadi`` (as AeroSandbox's ``aerosandbox.numpy``). Each function dispatches on
its arguments: if any argument is a CasADi symbol or matrix, the CasADi operation is used;
otherwise the numpy one, which also serves plain floats.
"""

from __future__ import annotations

import casadi as ca
import numpy as np

pi = np.pi

_CASADI_TYPES = (ca.SX, ca.MX, ca.DM)


def is_casadi(*args) -> bool:
    """True if any argument is a CasADi SX, MX or DM object.

    Parameters
    ----------
    *args : object
        The values to test.

    Returns
    -------
    bool
        Whether at least one of ``args`` is an SX, MX or DM.
    """
    return any(isinstance(a, _CASADI_TYPES) for a in args)


def _unary(np_fun, ca_fun):
    def f(x):
        return ca_fun(x) if is_casadi(x) else np_fun(x)

    f.__name__ = np_fun.__name__
    f.__doc__ = (
        f"Elementwise ``{np_fun.__name__}`` on float, ndarray, SX or MX.\n"
        "\n"
        "Parameters\n"
        "----------\n"
        "x : float, ndarray, SX or MX\n"
        "    The argument; CasADi input selects the CasADi operation.\n"
        "\n"
        "Returns\n"
        "-------\n"
        "float, ndarray, SX or MX\n"
        "    The result, of the backend of ``x``.\n"
    )
    return f


sqrt = _unary(np.sqrt, ca.sqrt)
sin = _unary(np.sin, ca.sin)
cos = _unary(np.cos, ca.cos)
tan = _unary(np.tan, ca.tan)
arcsin = _unary(np.arcsin, ca.asin)
arccos = _unary(np.arccos, ca.acos)
arctan = _unary(np.arctan, ca.atan)
exp = _unary(np.exp, ca.exp)
log = _unary(np.log, ca.log)
fabs = _unary(np.abs, ca.fabs)
abs = fabs  # noqa: A001 - deliberate: mirrors numpy's name
tanh = _unary(np.tanh, ca.tanh)
sign = _unary(np.sign, ca.sign)


def arctan2(y, x):
    """Elementwise ``arctan2(y, x)`` on float, ndarray, SX or MX.

    Parameters
    ----------
    y, x : float, ndarray, SX or MX
        Ordinate and abscissa (same unit); any CasADi input selects the CasADi operation.

    Returns
    -------
    float, ndarray, SX or MX
        The angle of ``(x, y)`` in (-pi, pi] [rad].
    """
    return ca.atan2(y, x) if is_casadi(y, x) else np.arctan2(y, x)


def _binary(np_fun, ca_fun, what: str):
    def f(a, b):
        return ca_fun(a, b) if is_casadi(a, b) else np_fun(a, b)

    f.__name__ = np_fun.__name__
    f.__doc__ = (
        f"Elementwise {what} (non-smooth) on float, ndarray, SX or MX.\n"
        "\n"
        "Parameters\n"
        "----------\n"
        "a, b : float, ndarray, SX or MX\n"
        "    The operands; any CasADi input selects the CasADi operation.\n"
        "\n"
        "Returns\n"
        "-------\n"
        "float, ndarray, SX or MX\n"
        f"    ``{np_fun.__name__}(a, b)`` elementwise.\n"
    )
    return f


fmin = _binary(np.fmin, ca.fmin, "minimum")
fmax = _binary(np.fmax, ca.fmax, "maximum")


def power(x, p):
    """Elementwise ``x**p`` on float, ndarray, SX or MX.

    Parameters
    ----------
    x : float, ndarray, SX or MX
        The base.
    p : float, ndarray, SX or MX
        The exponent.

    Returns
    -------
    float, ndarray, SX or MX
        ``x**p``.
    """
    return x**p


def if_else(cond, if_true, if_false):
    """Elementwise ``cond ? if_true : if_false`` (CasADi ``if_else``, numpy ``where``).

    Parameters
    ----------
    cond : bool, ndarray, SX or MX
        The condition.
    if_true, if_false : float, ndarray, SX or MX
        The values where ``cond`` holds and where it does not.

    Returns
    -------
    float, ndarray, SX or MX
        The selected values; CasADi if any argument is CasADi.
    """
    if is_casadi(cond, if_true, if_false):
        return ca.if_else(cond, if_true, if_false)
    return np.where(cond, if_true, if_false)


def softplus(x, sharpness=1.0):
    """Smooth approximation of ``max(x, 0)``: ``log(1 + exp(k x)) / k`` [same unit as x].

    Numerically stable for large ``|k x|`` on all backends.

    Parameters
    ----------
    x : float, ndarray, SX or MX
        The argument.
    sharpness : float, default 1.0
        ``k`` [1/unit of x]; larger is closer to ``max(x, 0)``.

    Returns
    -------
    float, ndarray, SX or MX
        The smoothed ``max(x, 0)`` [unit of x].
    """
    kx = sharpness * x
    return (fmax(kx, 0.0) + log(1.0 + exp(-fabs(kx)))) / sharpness


def smooth_abs(x, eps):
    """Smooth ``|x|``: ``x^2 / sqrt(x^2 + eps^2)`` [unit of x], the one convention of the package.

    Properties: C-infinity; zero with zero slope at ``x = 0``; exactly ``>= 0`` in floating
    point; below ``|x|`` by about ``eps^2 / (2 |x|)`` for ``|x| >> eps``, i.e. the error vanishes
    away from zero (at ``|x| = eps`` it is ``|x| (1 - 1/sqrt(2))``, the largest relative error
    is near ``x = 0``). The other common forms were not chosen: ``sqrt(x^2 + eps^2)`` is ``eps``
    above ``|x|`` everywhere and not zero at zero (a loss term would idle at ``eps``);
    ``sqrt(x^2 + eps^2) - eps`` is zero at zero but keeps a constant offset ``-eps`` for
    ``|x| >> eps``, so every operating point far from zero would lose ``eps`` of the modelled
    value. The machine loss models (:mod:`mltd_opt.machines`) are built on this form.

    Parameters
    ----------
    x : float, ndarray, SX or MX
        The argument.
    eps : float, SX or MX
        Smoothing width [unit of x], > 0; the smoothing matters only for ``|x|`` of a few
        ``eps``.

    Returns
    -------
    float, ndarray, SX or MX
        The smoothed ``|x|`` [unit of x].
    """
    x2 = x * x
    return x2 / sqrt(x2 + eps * eps)


def smooth_abs_power(x, n: int, eps):
    """``|x|^n`` for an integer ``n >= 0``: exact for even ``n``, smooth for odd ``n``.

    Odd powers are ``x^(n-1) * smooth_abs(x, eps)`` (see :func:`smooth_abs`), so the result is
    C-infinity and ``>= 0`` for every real ``x``; ``n = 0`` gives 1.

    Parameters
    ----------
    x : float, ndarray, SX or MX
        The argument.
    n : int
        The exponent, ``>= 0``.
    eps : float
        Smoothing width of :func:`smooth_abs` [unit of x] (used for odd ``n`` only).

    Returns
    -------
    float, ndarray, SX or MX
        ``|x|^n`` [unit of x to the n].
    """
    if n == 0:
        return 1.0
    even = (x * x) ** (n // 2) if n >= 2 else 1.0
    return even * smooth_abs(x, eps) if n % 2 else even


def interp_linear(x, xp, fp):
    """Piecewise-linear interpolation, clamped at the ends, on float, ndarray, SX or MX.

    The one interpolation helper of the package. Numeric inputs use :func:`numpy.interp`
    (same values, bit for bit). CasADi inputs use the equivalent sum of ramps
    ``f0 + s0 (x_c - x0) + sum_i (s_i - s_{i-1}) max(x_c - x_i, 0)`` with ``x_c`` clamped to
    ``[x0, x_{n-1}]`` (built from :func:`fmax` / :func:`fmin`).

    Parameters
    ----------
    x : float, ndarray, SX or MX
        Query points [unit of xp].
    xp : sequence of float
        Strictly increasing breakpoints (at least 2) [any unit].
    fp : sequence of float
        Values at the breakpoints [any unit].

    Returns
    -------
    float, ndarray, SX or MX
        Interpolated values [unit of fp]; ``fp[0]`` below ``xp[0]``, ``fp[-1]`` above
        ``xp[-1]``.
    """
    xp = np.asarray(xp, dtype=float)
    fp = np.asarray(fp, dtype=float)
    if not is_casadi(x):
        return np.interp(x, xp, fp)
    slopes = np.diff(fp) / np.diff(xp)
    xc = fmin(fmax(x, float(xp[0])), float(xp[-1]))
    out = float(fp[0]) + float(slopes[0]) * (xc - float(xp[0]))
    for i in range(1, len(slopes)):
        out = out + float(slopes[i] - slopes[i - 1]) * fmax(xc - float(xp[i]), 0.0)
    return out


def as_array(x):
    """Convert a float, list, ndarray or CasADi DM to a numpy array (SX/MX pass through).

    Parameters
    ----------
    x : float, list, ndarray, DM, SX or MX
        The value.

    Returns
    -------
    ndarray, SX or MX
        A float array (a DM is squeezed), or ``x`` itself if it is SX or MX.
    """
    if isinstance(x, ca.DM):
        return np.array(x.full()).squeeze()
    if isinstance(x, (ca.SX, ca.MX)):
        return x
    return np.asarray(x, dtype=float)


#: ``f.map(n)`` per (function, n), built once: building a map costs tens of ms, and batched
#: Newton or a DOE maps the same function at the same size again and again (the value holds f,
#: so an id is never reused while its entry lives).
_MAPPED: dict = {}


def mapped(f, n: int):
    """``f.map(n)`` of a CasADi function, cached per function and size.

    Parameters
    ----------
    f : casadi.Function
        The function of one point.
    n : int
        Number of points.

    Returns
    -------
    casadi.Function
        ``f`` evaluated over n columns.
    """
    key = (id(f), n)
    hit = _MAPPED.get(key)
    if hit is None or hit[0] is not f:
        if len(_MAPPED) > 64:
            _MAPPED.clear()
        hit = _MAPPED[key] = (f, f.map(n))
    return hit[1]
