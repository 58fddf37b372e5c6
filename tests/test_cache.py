"""The user's cache of derived artefacts (mltd_opt.cache) and the cached NNLS loss fits."""

from __future__ import annotations

import numpy as np
from scipy.optimize import nnls

from mltd_opt.cache import cached_array
from mltd_opt.machines.loss_model import fit_loss_model


def _data():
    rng = np.random.default_rng(3)
    torque = rng.uniform(5.0, 280.0, 200)
    omega = rng.uniform(50.0, 1000.0, 200)
    loss = 300.0 * (torque / 280) ** 2 + 0.4 * omega + 1e-4 * omega**2 + rng.normal(0, 5, 200)
    return torque, omega, np.abs(loss)


def test_fit_is_scipys_nnls_from_a_cold_and_a_warm_cache(tmp_path, monkeypatch):
    """The fit with an empty cache (computed, then written) and again (read back) gives the
    coefficients of scipy's NNLS on the same weighted system, bit for bit."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    t, w, loss = _data()
    cold = fit_loss_model(t, w, loss, torque_ref_nm=280.0, speed_ref_radps=1047.0)
    assert len(list((tmp_path / "mltd_opt" / "nnls").glob("*.npy"))) == 1
    warm = fit_loss_model(t, w, loss, torque_ref_nm=280.0, speed_ref_radps=1047.0)
    unit = type(cold)((1.0,) * len(cold.exponents), cold.exponents, 280.0, 1047.0)
    basis = np.column_stack(unit.terms(t, w))
    wts = 1.0 / (np.abs(t * w) + loss)
    want = nnls(basis * wts[:, None], loss * wts)[0]
    assert cold.coefficients_w == warm.coefficients_w == tuple(want.tolist())


def test_other_data_is_another_entry_and_an_unwritable_cache_computes(tmp_path, monkeypatch):
    """Different inputs never share an entry; where the cache cannot be written (its
    directory is a file) the value is computed each time."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    calls = []

    def compute(v):
        calls.append(v)
        return np.array([v])

    assert cached_array("t", b"a", lambda: compute(1.0))[0] == 1.0
    assert cached_array("t", b"b", lambda: compute(2.0))[0] == 2.0
    assert cached_array("t", b"a", lambda: compute(3.0))[0] == 1.0
    assert calls == [1.0, 2.0]
    blocked = tmp_path / "file"
    blocked.write_text("")
    monkeypatch.setenv("XDG_CACHE_HOME", str(blocked))
    assert cached_array("t", b"a", lambda: compute(4.0))[0] == 4.0
    assert cached_array("t", b"a", lambda: compute(5.0))[0] == 5.0
