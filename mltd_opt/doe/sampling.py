"""DOE designs: the points of a spec (full-factorial grid, Latin hypercube or Sobol sample),
their chunks and the hash that identifies them."""

from __future__ import annotations

import hashlib
import json
import re
from dataclasses import dataclass

import numpy as np

from mltd_opt.doe.spec import INPUTS, MASS, DOESpec

__all__ = ["Design", "make_design", "config_hash", "point_hashes"]


def _hash_json(obj) -> str:
    return hashlib.sha256(json.dumps(obj, sort_keys=True).encode()).hexdigest()[:16]


def config_hash(cfg_doc: dict, *, drop_mass: bool = False) -> str:
    """Short SHA-256 of a config document (without its name, optionally without the mass).

    Parameters
    ----------
    cfg_doc : dict
        TOML-shaped config document (:func:`mltd_opt.config.config_to_dict`).
    drop_mass : bool
        Leave ``vehicle.mass_kg`` out (points that differ only in mass share a vehicle).

    Returns
    -------
    str
        16 hex digits.
    """
    d = {k: v for k, v in cfg_doc.items() if k not in ("name", "source")}
    if drop_mass:
        d["vehicle"] = {k: v for k, v in d["vehicle"].items() if k != "mass_kg"}
    return _hash_json(d)


def point_hashes(cfg_doc: dict, vals: dict) -> list[str] | str:
    """:func:`~mltd_opt.doe.sampling.config_hash` (without the mass) of each point's config:
    the group's document with the point's fields set (the hash of that config).

    The document is serialised once with a marker per varied field; each point's text puts
    the values' ``repr`` (what :func:`json.dumps` writes for a float) in their place, so the
    hashes are :func:`~mltd_opt.doe.sampling.config_hash`'s without a dump per point.

    Parameters
    ----------
    cfg_doc : dict
        The group's config document (:func:`mltd_opt.config.config_to_dict`).
    vals : dict of str to ndarray
        ``section.field`` -> (n,) values of the points (an integer field as an integer
        array: the config writes it as an int).

    Returns
    -------
    list of str or str
        One hash per point (16 hex digits), or the document's own where ``vals`` is empty.
    """
    if not vals:
        return config_hash(cfg_doc, drop_mass=True)
    d = {k: v for k, v in cfg_doc.items() if k not in ("name", "source")}
    names = list(vals)
    d["vehicle"] = {k: v for k, v in d["vehicle"].items() if k != "mass_kg"}
    for j, f in enumerate(names):
        sec, fld = f.split(".", 1)
        d[sec] = {**d[sec], fld: f"@@mltd-opt-point-{j}@@"}
    pieces = re.split(r'"@@mltd-opt-point-(\d+)@@"', json.dumps(d, sort_keys=True))
    texts, slots = pieces[0::2], [names[int(j)] for j in pieces[1::2]]
    # the text up to the first value hashed once (copied per point); per point the values'
    # reprs and the texts between them, column by column
    head = hashlib.sha256(texts[0].encode())
    # an integer field's values as ints (as the config writes them), the rest as floats
    cols = {f: np.asarray(vals[f]) for f in names}
    cols = {f: c if c.dtype.kind in "iu" else c.astype(float) for f, c in cols.items()}
    reprs = [list(map(repr, cols[f].tolist())) for f in slots]
    tails = [[r + text for r in col] for col, text in zip(reprs, texts[1:], strict=True)]
    out = []
    for parts in zip(*tails, strict=True):
        h = head.copy()
        h.update("".join(parts).encode())
        out.append(h.hexdigest()[:16])
    return out


@dataclass
class Design:
    """All points of a DOE, their chunks and the identity of the design.

    Attributes
    ----------
    spec : DOESpec
        The declaration.
    columns : dict of str to ndarray
        Input columns, one value per point (index = point id): ``speed_kmh`` [km/h], ``mu``
        [-], ``ax_mps2`` [m/s^2], ``vehicle.mass_kg`` [kg], then the other config variables.
    chunk_id : ndarray of int
        Chunk of each point.
    chunks : list of ndarray
        Point ids of each chunk.
    config_hash : str
        Hash of the base config.
    design_hash : str
        Hash of everything that identifies the stored results (config, points, chunks,
        outputs); ``batch_size`` and the executor are not part of it.
    """

    spec: DOESpec
    columns: dict
    chunk_id: np.ndarray
    chunks: list
    config_hash: str
    design_hash: str = ""

    @property
    def n_points(self) -> int:
        """Number of points."""
        return int(self.chunk_id.size)

    @property
    def n_chunks(self) -> int:
        """Number of chunks."""
        return len(self.chunks)

    def fingerprint(self) -> dict:
        """What a stored design must match (JSON-ready)."""
        return {
            "config_hash": self.config_hash,
            "columns": list(self.columns),
            "n_points": self.n_points,
            "chunk_size": self.spec.chunk_size,
            "outputs": list(self.spec.outputs),
        }


def _sample_unit(sampler: str, d: int, n: int, seed: int) -> np.ndarray:
    """Points in the unit cube [0, 1]^d: a seeded Latin hypercube or Sobol' sequence (n), or
    SALib's Saltelli design (n (d + 2): Sobol' first-order and total indices) or Morris
    trajectories (n (d + 1), 4 levels)."""
    from scipy.stats import qmc

    if sampler in ("saltelli", "morris"):
        from mltd_opt.studies.sensitivity import unit_sample

        return unit_sample(sampler, d, n, seed)

    cls = qmc.LatinHypercube if sampler == "lhs" else qmc.Sobol
    try:
        eng = cls(d, rng=seed)
    except TypeError:  # scipy < 1.15
        eng = cls(d, seed=seed)
    return eng.random(n)


def make_design(spec: DOESpec) -> Design:
    """Points of a spec (reproducible: a function of the spec and its seed only).

    Point ids follow the sampler's order (a grid in C order: the last variable fastest).
    Chunks are cut from the ids stably sorted by the non-mass config variables, so points
    sharing a vehicle and gear train are contiguous.

    Parameters
    ----------
    spec : DOESpec
        The validated DOE declaration (variables, sampler, n, seed, chunk size, base config).

    Returns
    -------
    Design
        All points, their chunk ids and the design's identity.
    """
    names = [v.name for v in spec.variables]
    if spec.sampler == "grid":
        axes = [v.grid_levels() for v in spec.variables]
        mesh = np.meshgrid(*axes, indexing="ij")
        vals = {nm: m.ravel() for nm, m in zip(names, mesh, strict=True)}
    else:
        u = _sample_unit(spec.sampler, len(names), spec.n, spec.seed)
        vals = {v.name: v.from_unit(u[:, j]) for j, v in enumerate(spec.variables)}
    n = next(iter(vals.values())).size
    cols: dict[str, np.ndarray] = {}
    for c in INPUTS:
        if c in vals:
            cols[c] = np.asarray(vals[c], float)
        elif c == MASS:
            cols[c] = np.full(n, float(spec.base["vehicle"]["mass_kg"]))
        else:
            cols[c] = np.full(n, spec.fixed_conditions[c])
    for nm in names:
        if nm not in cols:
            cols[nm] = np.asarray(vals[nm], float)
    cfg_vars = [c for c in cols if c not in INPUTS]
    order = np.lexsort([cols[c] for c in reversed(cfg_vars)]) if cfg_vars else np.arange(n)
    chunks = [np.sort(order[i : i + spec.chunk_size]) for i in range(0, n, spec.chunk_size)]
    chunk_id = np.empty(n, np.int64)
    for k, ids in enumerate(chunks):
        chunk_id[ids] = k
    design = Design(
        spec=spec,
        columns=cols,
        chunk_id=chunk_id,
        chunks=chunks,
        config_hash=config_hash(spec.base),
    )
    h = hashlib.sha256(json.dumps(design.fingerprint(), sort_keys=True).encode())
    for c, a in cols.items():
        h.update(c.encode())
        h.update(np.ascontiguousarray(a, "<f8").tobytes())
    h.update(np.ascontiguousarray(chunk_id, "<i8").tobytes())
    design.design_hash = h.hexdigest()[:16]
    return design
