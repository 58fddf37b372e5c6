"""The drive duty of the paper's car, stored: ``mltd_opt/data/codesign_drive_duty.json``.

Simulating the 30 cycles costs about 1 s of the co-design command's time, so the bins of the
default duty (:func:`mltd_opt.codesign.duty.bin_samples` of every packaged cycle, the
``min_energy`` policy, the default band edges) are kept in a small JSON file, as generated
code is. The file holds the fingerprint of its inputs (:func:`input_fingerprint`): the config
(its ``repr`` without name and source), the data files (every file of ``mltd_opt/data`` but
this one: the cycles, the machine and battery tables) and the code on the simulation's path
(:data:`CODE`); :func:`stored_bins` returns the bins only when all three match, otherwise the
duty is simulated. Regenerate after a change to any of them::

    python -m mltd_opt.codesign.duty_data          # write the file
    python -m mltd_opt.codesign.duty_data --check  # exit 1 if it is stale

The check (run by ``tests/test_codesign_duty.py``) compares the fingerprint exactly and the
values with tolerances (:func:`compare_bins`), never the text: the policy's split comes out of a
golden-section search whose last bracket a different machine's rounding can move within
(:data:`ZETA_ATOL`).
"""

from __future__ import annotations

import argparse
import dataclasses
import hashlib
import json
import math
from functools import lru_cache
from importlib import resources
from pathlib import Path

import numpy as np

from mltd_opt.analysis import tv_policy
from mltd_opt.codesign import duty
from mltd_opt.config import Config, load_config
from mltd_opt.files import write_text

__all__ = [
    "DATA_FILE",
    "CODE",
    "ZETA_ATOL",
    "data_path",
    "fingerprint",
    "input_fingerprint",
    "compare_bins",
    "stored_bins",
    "bins_to_dict",
    "main",
]

DATA_FILE = "codesign_drive_duty.json"
"""Name of the stored duty in ``mltd_opt/data/``."""

CODE = (
    "analysis/conditions.py",
    "analysis/cornering/equilibrium.py",
    "analysis/cornering/equilibrium_states.py",
    "analysis/cornering/equilibrium_tyres.py",
    "analysis/cruise_equilibrium.py",
    "analysis/cruise_points.py",
    "analysis/cycle_equilibrium.py",
    "analysis/cycle_regen.py",
    "analysis/cycle_sim.py",
    "analysis/energy_cruise.py",
    "analysis/machine_limits.py",
    "analysis/powertrain.py",
    "analysis/tv_policy.py",
    "battery",
    "case.py",
    "codesign/duty.py",
    "config.py",
    "config_sections.py",
    "cycles",
    "drivetrain",
    "generated",
    "machines",
    "numeric.py",
    "schema.py",
    "tyre",
    "units.py",
    "vehicle",
)
"""The sources (files or packages under ``mltd_opt/``) the stored duty is a function of: the
drive-cycle simulation, its torque-vectoring policy and the models they evaluate."""

ZETA_ATOL = (
    2.0
    * (2.0 / (tv_policy.GRID_POINTS - 1))
    * ((np.sqrt(5.0) - 1.0) / 2.0) ** tv_policy.POLISH_ITERATIONS
)
"""Tolerance of a bin's zeta [-]: the last bracket of the policy's golden-section search (two
grid spacings over [-1, 1] shrunk by the golden ratio per polish step, about 1e-6); the
bin's zeta is a distance-weighted mean of such splits."""

_RTOL = 1e-9  # the kinematic means and distances: sums of products of the cycles' samples

_ARRAYS = ("bands", "speed_mps", "ax_mps2", "ay_abs_mps2", "grade_rad", "zeta", "distance_m")
_EDGES = ("speed_edges_kmh", "ay_edges_mps2", "ax_edges_mps2")


def data_path() -> Path:
    """Path of the stored duty.

    Returns
    -------
    Path
        ``mltd_opt/data/codesign_drive_duty.json``.
    """
    return Path(str(resources.files("mltd_opt") / "data" / DATA_FILE))


def fingerprint(cfg: Config) -> str:
    """SHA-256 of the config's ``repr`` without its name and source.

    Parameters
    ----------
    cfg : Config
        The config to identify (every section; name and source are left out).

    Returns
    -------
    str
        Hex digest, the same for equal configs loaded from different paths.
    """
    plain = dataclasses.replace(cfg, name="", source="")
    return hashlib.sha256(repr(plain).encode()).hexdigest()


def _source_digest(root: Path, entries) -> str:
    h = hashlib.sha256()
    for entry in entries:
        p = root / entry
        if not p.exists():
            raise FileNotFoundError(f"{p}: listed as an input of the stored duty but missing")
        paths = [p] if p.is_file() else sorted(f for f in p.rglob("*") if f.is_file())
        for f in paths:
            if f.name == DATA_FILE or "__pycache__" in f.parts or f.suffix == ".pyc":
                continue
            data = f.read_bytes()
            if f.suffix in (".py", ".toml", ".csv", ".txt", ".json"):
                data = data.replace(b"\r\n", b"\n")  # a CRLF checkout is the same input
            h.update(f.relative_to(root).as_posix().encode() + b"\0" + data + b"\0")
    return h.hexdigest()


@lru_cache(maxsize=1)
def _code_and_data() -> tuple[str, str]:
    root = Path(__file__).resolve().parent.parent  # the mltd_opt package
    return _source_digest(root, CODE), _source_digest(root, ("data",))


def input_fingerprint(cfg: Config) -> dict:
    """What a stored duty is a function of: config, data files and code, each a SHA-256.

    Parameters
    ----------
    cfg : Config
        The config the duty is (or would be) made for.

    Returns
    -------
    dict
        ``config`` (:func:`fingerprint`), ``data`` (the files of ``mltd_opt/data`` but the
        stored duty) and ``code`` (the sources of :data:`CODE`), hex digests.
    """
    code, data = _code_and_data()
    return {"config": fingerprint(cfg), "data": data, "code": code}


def compare_bins(stored: duty.DutyBins, fresh: duty.DutyBins) -> list[str]:
    """How two duties differ beyond the simulation's tolerances (empty: they agree).

    Parameters
    ----------
    stored, fresh : DutyBins
        The stored duty and one simulated now.

    Returns
    -------
    list of str
        One line per quantity that differs: the bins and their labels exactly, distances and
        the kinematic means to 1e-9 relative, zeta to :data:`ZETA_ATOL`.
    """
    if stored.labels() != fresh.labels() or stored.bands.tolist() != fresh.bands.tolist():
        return ["the bins differ"]
    out = []
    for k in _ARRAYS[1:]:
        a, b = np.asarray(getattr(stored, k), float), np.asarray(getattr(fresh, k), float)
        atol = ZETA_ATOL if k == "zeta" else 0.0
        rtol = 0.0 if k == "zeta" else _RTOL
        if a.shape != b.shape or not np.allclose(a, b, rtol=rtol, atol=atol):
            err = float(np.max(np.abs(a - b))) if a.shape == b.shape else math.inf
            out.append(
                f"{k}: largest difference {err:.3g} (tolerance rtol {rtol:g}, atol {atol:.3g})"
            )
    return out


def bins_to_dict(bins: duty.DutyBins, cfg: Config) -> dict:
    """The JSON document of a duty.

    Parameters
    ----------
    bins : DutyBins
        The duty.
    cfg : Config
        The config it was computed for.

    Returns
    -------
    dict
        Fingerprint, policy, cycles, edges and the arrays as lists.
    """
    doc = {"fingerprint": input_fingerprint(cfg), "policy": bins.policy}
    # an unfinished cycle's energy is NaN: null in the file (standard JSON)
    doc["cycles"] = [[None if x != x else x for x in c] for c in bins.cycles]
    doc |= {k: list(getattr(bins, k)) for k in _EDGES}
    doc |= {k: np.asarray(getattr(bins, k)).tolist() for k in _ARRAYS}
    return doc


def _from_dict(doc: dict) -> duty.DutyBins:
    arrays = {k: np.asarray(doc[k], int if k == "bands" else float) for k in _ARRAYS}
    edges = {k: tuple(float(e) for e in doc[k]) for k in _EDGES}
    cycles = tuple(tuple(math.nan if x is None else x for x in c) for c in doc["cycles"])
    return duty.DutyBins(**arrays, **edges, cycles=cycles, policy=doc["policy"])


def stored_bins(cfg: Config) -> duty.DutyBins | None:
    """The stored default duty, if it was made for ``cfg`` with the default edges and policy.

    Parameters
    ----------
    cfg : Config
        The design case the duty is wanted for.

    Returns
    -------
    DutyBins or None
        None when the file is missing or made from other inputs (config, data, code), policy
        or band edges.
    """
    p = data_path()
    if not p.is_file():
        return None
    doc = json.loads(p.read_text())
    defaults = (duty.SPEED_EDGES_KMH, duty.AY_EDGES_MPS2, duty.AX_EDGES_MPS2)
    if doc.get("fingerprint") != input_fingerprint(cfg) or doc.get("policy") != duty.POLICY:
        return None
    if any(tuple(doc[k]) != e for k, e in zip(_EDGES, defaults, strict=True)):
        return None
    return _from_dict(doc)


def _computed(cfg: Config) -> dict:
    return bins_to_dict(duty.bin_samples(duty.drive_samples(cfg)), cfg)


def _stale(p: Path, cfg: Config) -> list[str]:
    """Why the stored duty is stale for ``cfg`` (empty: current)."""
    if not p.is_file():
        return ["missing"]
    doc = json.loads(p.read_text())
    stored_fp, now = doc.get("fingerprint"), input_fingerprint(cfg)
    if not isinstance(stored_fp, dict):
        return ["no input fingerprint"]
    why = [f"its {k} changed" for k in now if stored_fp.get(k) != now[k]]
    if why:
        return why
    return compare_bins(_from_dict(doc), duty.bin_samples(duty.drive_samples(cfg)))


def main(argv=None) -> int:
    """Write the stored duty of the paper case, or check that it is current.

    Parameters
    ----------
    argv : list of str, optional
        ``["--check"]`` to compare instead of writing.

    Returns
    -------
    int
        0 when written or current, 1 when stale.
    """
    ap = argparse.ArgumentParser(prog="python -m mltd_opt.codesign.duty_data")
    ap.add_argument("--check", action="store_true", help="exit 1 if the stored file is stale")
    ns = ap.parse_args(argv)
    cfg = load_config()
    p = data_path()
    if ns.check:
        why = _stale(p, cfg)
        fix = "run python -m mltd_opt.codesign.duty_data"
        print(f"{p}: current" if not why else f"{p}: STALE ({'; '.join(why)}): {fix}")
        return 0 if not why else 1
    doc = _computed(cfg)
    text = json.dumps(doc, indent=0) + "\n"
    write_text(p, text)
    print(f"wrote {p} ({len(doc['speed_mps'])} bins)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
