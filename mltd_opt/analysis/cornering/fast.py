"""An exact vectorised solver of the max-a_y problem (friction-circle tyre), Ipopt its cross-check.

The NLP of :class:`~mltd_opt.analysis.cornering.problem.CorneringProblem` has two essential
unknowns, (a_y, zeta): at an optimum each front wheel's auxiliary capacity y sits on its
friction circle wherever the front row binds, so the *reduced* rows are the NLP's own rows with
y = w sqrt(circle row at y = 0) substituted (CasADi ``substitute`` on the problem's expressions,
no second copy of the physics):

    c = (front adhesion, rear adhesion, F_z >= 0 x 4, turn radius,
         front circles at y = 0 x 2) >= 0,   zeta in [lo, hi]

(the last two: a front wheel's longitudinal force alone within its circle, where its
capacity y reaches 0).

A KKT point has two equations in (a_y, zeta), each either a row at its bound (c_j = 0), the
stationarity of a single binding row (grad f parallel to grad c_j) or a zeta bound. Every such
pair is a *candidate* (:func:`candidates`); each is solved by Newton per point with exact first
and second derivatives (CasADi AD of the same rows, generated C called on numpy arrays:
:mod:`~mltd_opt.analysis.cornering.fast_kernel`). Per point the solver keeps the converged
candidate that is feasible (every row within 1e-9 of its bound or inside, the front circles'
arguments non-negative), has non-negative multipliers and the best objective
-a_y/g + 1e-9 zeta^2: that point is *certified*.

Not every candidate is solved everywhere: the candidates of a *relaxation* (a subset of the
rows, with or without the zeta bounds) are solved first, starting from the front row alone with
zeta free; where the relaxation's best point violates a row or a bound, that joins and the
enlarged relaxation's candidates are solved (each candidate once per point). A relaxation's
best point that is feasible for every row and bound is the optimum, since the relaxation's
feasible set contains the problem's. Points no candidate certifies go to Ipopt
(:func:`~mltd_opt.analysis.cornering.sweep.sweep`). The first-order conditions are necessary,
not sufficient: the enumeration finds each candidate's root from one start (two for a vertex
with the turn radius), which is why Ipopt cross-checks (``sweep(..., cross_check=N)``).

Machine limits (a problem with a drivetrain and ``machine_limits``): the drivetrain's limit
rows are more rows of ``c``, each finite side one smooth row (``m_torque_upper`` = 1 - T_m/T_max
>= 0, ``m_torque_lower``, ... for the MLTD's M and DM torque, power and speed), generated per
problem from the NLP's own limit expressions with the turn geometry at a_y itself (the NLP
clamps the geometry's a_y to [1e-3, v^2/L]; on the turn-radius row's feasible side the two are
the same function, without the clamp's kinks); the MLTD's envelopes are already split into
smooth torque, power (T omega) and speed rows, and its mesh losses use smooth tanh signs. Each
such row adds its alone, pair and bound candidates and joins a relaxation where violated. A
limit row with a non-smooth operation (min, max, abs, a branch: e.g. the other kinds'
T/T_max(omega) rows) is left out of ``c`` (``Kernel.unchecked``) and checked after the solve:
the fast path then solves a relaxation, and points beyond such a row go to Ipopt.

Infeasibility: a relaxation with the tyre rows, the turn radius, the front circles (the rows'
domain), the zeta bounds and a machine-limit row is compact; where its candidates (from further
starts too) have no feasible KKT point while a smaller relaxation had one, it is empty and so is
the problem: the point is ``infeasible`` (the machines cannot deliver the condition), proved by
the fast path (the same reliance on finding each candidate's root as the certification).
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from itertools import combinations

import numpy as np

from mltd_opt.analysis.cornering.fast_kernel import BASE_ROWS, kernel
from mltd_opt.tyre import FrictionCircle

__all__ = ["BASE_ROWS", "FastSolution", "candidates", "solve_fast", "covers"]

_NO_LIMITS = ("",) * len(BASE_ROWS)
_RADIUS = BASE_ROWS.index("turn_radius_below_wheelbase")
_CIRCLES = 3 << BASE_ROWS.index("friction_circle_front_left")  # both front circles at y = 0
_FIRST = 1 << 0  # the first relaxation: the front row alone, zeta free
_FEAS = 1e-9  # largest violation of a certified point (scaled rows)
_MULT = -1e-12  # smallest multiplier of a certified point (the regulariser's are ~1e-9)
_ACTIVE = 1e-8  # a multiplier above this makes the point "limited" (zeta bound, machine limit)
_MAX_ITER = 20  # Newton iterations per candidate (converged ones need <= 14 here)
BLOCK = 32768  # points per block (bounds the working memory; fewer Python-level calls)
_MIN_BLOCK = 4096  # points per block at least where a balanced split would be smaller
# further starts (a_y as a fraction of min(1.1 mu g, v^2/L), zeta as one of its range) of the
# candidates of a relaxation before it is taken to have no feasible KKT point
_STARTS = ((0.5, 0.5), (0.9, 0.25), (0.9, 0.75), (0.25, 0.5))
# equation kinds of a candidate
_ROW, _STAT, _ZLO, _ZHI = 0, 1, 2, 3


def _masks(nc: int) -> tuple[int, int, int, int]:
    """Relaxation masks over nc rows: (zeta-bound bit, adhesion, wider, everything).

    The bit of the zeta bounds follows the rows' bits; "adhesion" is both adhesion rows and
    the zeta bounds, "wider" also the front circles at y = 0 and the turn radius.
    """
    bounds = nc
    adhesion = 1 << 0 | 1 << 1 | 1 << bounds
    wider = adhesion | 1 << _RADIUS | _CIRCLES
    return bounds, adhesion, wider, (1 << (nc + 1)) - 1


def covers(problem) -> bool:
    """Whether the fast solver covers this problem (the friction-circle tyre).

    Parameters
    ----------
    problem : CorneringProblem
        The problem.

    Returns
    -------
    bool
        True for the friction circle where a C compiler builds the kernel.
    """
    return isinstance(problem.tyre, FrictionCircle) and kernel(problem) is not None


def candidates(rows=None, bounds: bool = True, stationary=None) -> list:
    """The candidate active sets over some rows: pairs of KKT equations and a start.

    Parameters
    ----------
    rows : tuple of int
        Indices into the kernel's rows (default those of :data:`BASE_ROWS`).
    bounds : bool
        Include the candidates with a zeta bound.
    stationary : tuple of int, optional
        The rows that can bind alone with zeta free (default all; see
        :func:`~mltd_opt.analysis.cornering.fast_kernel.stationary_rows`).

    Returns
    -------
    list
        ``((_ROW, j), (_STAT, j), start)`` (row j alone, zeta free), ``((_ROW, i), (_ROW,
        j), start)`` (a vertex) and ``((_ROW, j), (_ZLO or _ZHI, -1), start)`` (row j and a
        zeta bound). ``start`` 0 starts zeta at the balanced split, 1 at zeta = 0 (clipped):
        a vertex with the turn-radius row fixes a_y, and its other row then has a root on
        each side of the zeta that suits it best; the regulariser wants the one nearer 0.
    """
    rows = tuple(range(len(BASE_ROWS))) if rows is None else rows
    alone = rows if stationary is None else [j for j in rows if j in stationary]
    out = [((_ROW, j), (_STAT, j), 0) for j in alone]
    out += [((_ROW, i), (_ROW, j), 0) for i, j in combinations(rows, 2)]
    out += [((_ROW, j), (k, -1), 0) for j in rows for k in (_ZLO, _ZHI) if bounds]
    out += [((_ROW, i), (_ROW, j), 1) for i, j in combinations(rows, 2) if _RADIUS in (i, j)]
    return out


@dataclass(frozen=True)
class FastSolution:
    """What the fast solver found per point (left-turn frame).

    Attributes
    ----------
    ay_mps2 : ndarray
        a_y* [m/s^2] (NaN where not certified).
    zeta : ndarray
        zeta* in the left-turn frame [-] (NaN where not certified).
    certified : ndarray of bool
        A feasible KKT point with non-negative multipliers and the best objective of all
        candidates.
    limited : ndarray of bool
        The zeta bound binds (multiplier above 1e-8, lo < hi).
    candidate : ndarray of int
        Index of the winning candidate in :func:`candidates` (-1 where none).
    active : ndarray of bool
        (n, nc) rows of the kernel (``rows``) within 1e-9 of their bound at the point.
    binding : ndarray of bool
        (n, nc) rows of the winning candidate with a multiplier above 1e-8.
    infeasible : ndarray of int
        Per point 0, or the mask of a relaxation (bit j: row j, bit nc: the zeta bounds) with
        the adhesion, radius and front-circle rows, the zeta bounds and a machine-limit row
        that has no feasible KKT point (from every start) while a smaller relaxation had
        one: its set is compact, so it is empty, and so is the problem's.
    rows : tuple of str
        The kernel's row names (:data:`BASE_ROWS`, then the machine-limit sides).
    limit_of : tuple of str
        Per row its machine-limit row's name (``""`` for the base rows).
    """

    ay_mps2: np.ndarray
    zeta: np.ndarray
    certified: np.ndarray
    limited: np.ndarray
    candidate: np.ndarray
    active: np.ndarray
    binding: np.ndarray
    infeasible: np.ndarray
    rows: tuple = BASE_ROWS
    limit_of: tuple = _NO_LIMITS


def _newton(kernel, cand, a, z, p, lo, hi):
    """Newton on every (candidate, point) pair in C; returns (a, z, converged, outputs)."""
    (k1, r1), (k2, r2) = cand
    spec = np.column_stack([k1, r1, k2, r2])
    return kernel.newton(spec, a, z, p, lo, hi, _MAX_ITER)


def _front_start(kernel, p, lo, hi, a_small):
    """A start on the front row inside both circles: its root with the balanced split.

    The split F_xl : F_xr = F_zfl : F_zfr (zeta = (F_zfr - F_zfl)/(F_zfr + F_zfl), the loads
    from the wheel-lift rows) maximises the front circles' lateral capacity for the drive
    force; it is updated with a_y while a Newton step in a_y walks the front row to zero
    (halving back where a step leaves the circles).

    Returns
    -------
    tuple
        (a_y, zeta) per point; a_y is NaN where no start was found.
    """
    a, z = a_small.copy(), np.clip(0.0, lo, hi)
    a_good = np.full(a.size, np.nan)
    step = np.zeros(a.size)
    live = np.arange(a.size)
    for _ in range(15):
        o = kernel.base(a[live], z[live], p[live])  # row b's value at 6 b, d/da_y next
        c, c_a = o[:, 0], o[:, 1]
        fl, fr = o[:, 6 * 2], o[:, 6 * 3]
        ok = np.isfinite(c) & np.isfinite(c_a) & (c_a < 0)
        with np.errstate(all="ignore"):
            da = np.clip(-c / c_a, -2.0, 2.0)
            zb = np.clip(np.nan_to_num((fr - fl) / (fr + fl)), lo[live], hi[live])
        # the loads are finite outside the circles too: the split follows them everywhere
        st = np.where(ok, da, 0.5 * step[live])
        ag = a_good[live]
        base = np.where(ok, a[live], np.where(np.isfinite(ag), ag, a[live]))
        a_good[live] = np.where(ok, a[live], ag)
        settled = ok & (np.abs(da) < 1e-6) & (np.abs(zb - z[live]) < 1e-6)
        step[live], z[live] = st, zb
        a[live] = np.maximum(base + st, 1e-3)
        live = live[~settled]
        if live.size == 0:
            break
    return np.where(np.isfinite(a_good), a, np.nan), z


def _row_roots(kernel, p, z0, a0, rows):
    """a_y with c_j(a_y, z0) = 0 for each row j (NaN where not found): (nc, n) start values."""
    n = p.shape[0]
    out = np.full((kernel.nc, n), np.nan)
    nr = len(rows)
    k1 = np.full(nr * n, _ROW)
    r1 = np.repeat(rows, n)
    k2 = np.full(nr * n, _ZLO)
    r2 = np.full(nr * n, -1)
    zz = np.tile(z0, nr)
    a, _, conv, _ = _newton(
        kernel, ((k1, r1), (k2, r2)), np.tile(a0, nr), zz.copy(), np.tile(p, (nr, 1)), zz, zz
    )
    out[list(rows)] = np.where(conv, a, np.nan).reshape(nr, n)
    return out


def _multipliers(kernel, out, cand, lo, hi):
    """KKT multipliers of the candidate's two equations: (signs ok, bound's, rows' (n, 2))."""
    (k1, r1), (k2, r2) = cand[:2]
    n = out.shape[0]
    idx = np.arange(n)
    fa, fz = out[:, kernel.off_f + 1], out[:, kernel.off_f + 2]

    def grad(row):
        r_ = np.clip(row, 0, kernel.nc - 1)
        return out[idx, kernel.off_j + r_], out[idx, kernel.off_j + kernel.nc + r_]

    a1, z1 = grad(r1)
    a2, z2 = grad(r2)
    with np.errstate(all="ignore"):
        lam_single = fa / a1
        # vertex: [a1 a2; z1 z2] lam = grad f
        det = a1 * z2 - a2 * z1
        l1 = (fa * z2 - a2 * fz) / det
        l2 = (a1 * fz - fa * z1) / det
        # bound: grad f = lam c' + mu e_z, mu >= 0 at lo, <= 0 at hi (free when lo == hi)
        mu_b = fz - lam_single * z1
    is_stat = k2 == _STAT
    is_vertex = k2 == _ROW
    is_bound = (k2 == _ZLO) | (k2 == _ZHI)
    lam1 = np.where(is_vertex, l1, lam_single)
    lam2 = np.select([is_vertex, is_bound], [l2, mu_b], 0.0)
    ok = lam1 >= _MULT
    ok &= ~is_vertex | (lam2 >= _MULT)
    fixed = lo == hi
    ok &= ~is_bound | fixed | np.where(k2 == _ZLO, mu_b >= _MULT, mu_b <= -_MULT)
    ok &= is_stat | is_vertex | is_bound
    bound_mult = np.where(is_bound & ~fixed, np.abs(mu_b), 0.0)
    rows_mult = np.column_stack([lam1, np.where(is_vertex, l2, 0.0)])
    return ok, bound_mult, rows_mult


class _Block:
    """One block of points: each candidate (and each row's start) is solved once per point."""

    def __init__(self, kernel, p, lo, hi):
        self.kernel, self.p, self.lo, self.hi = kernel, p, lo, hi
        n = p.shape[0]
        a0 = np.minimum(0.8 * p[:, 2] * kernel.gravity, p[:, 0] ** 2 / kernel.wheelbase)
        self.a_small = 0.05 * a0
        self.a_cap = np.minimum(1.1 * p[:, 2] * kernel.gravity, p[:, 0] ** 2 / kernel.wheelbase)
        self.a_front, self.z_start = _front_start(kernel, p, lo, hi, self.a_small)
        self.roots = {0: self.a_front}
        self.solved: dict = {}  # candidate -> [position of each point's result, results]
        self.n = n

    def _root(self, row, pts):
        """Start values: row's root at the start zeta (cached per row)."""
        if row not in self.roots:
            self.roots[row] = np.full(self.n, np.nan)
            self.roots[(row, "done")] = np.zeros(self.n, bool)
        if row == 0:
            return self.roots[0][pts]
        done = self.roots[(row, "done")]
        new = pts[~done[pts]]
        if new.size:
            self.roots[row][new] = _row_roots(
                self.kernel, self.p[new], self.z_start[new], self.a_small[new], (row,)
            )[row]
            done[new] = True
        return self.roots[row][pts]

    def candidate(self, cand, pts):
        """(a, z, KKT ok, bound multiplier, rows c, objective) of a candidate at points.

        Each candidate keeps its results only at the points it was solved at (a position per
        point of the block), so the memory grows with the work done, not with the block.
        """
        if cand not in self.solved:
            self.solved[cand] = [np.full(self.n, -1, np.int32), None]
        entry = self.solved[cand]
        pos = entry[0]
        new = pts[pos[pts] < 0]
        if new.size:
            got = self._solve(cand, new)
            have = entry[1]
            pos[new] = np.arange(new.size) + (0 if have is None else have["a"].size)
            entry[1] = got if have is None else {k: np.concatenate([have[k], got[k]]) for k in got}
        at = pos[pts]
        return {k: v[at] for k, v in entry[1].items()}

    def _solve(self, cand, pts):
        (k1, r1), (k2, r2), start = cand
        m = pts.size
        lo, hi = self.lo[pts], self.hi[pts]
        if start >= 2:  # one of the further starts (a fraction of a_cap, of the zeta range)
            fa, fz = _STARTS[start - 2]
            a = fa * self.a_cap[pts]
            z = lo + fz * (hi - lo)
        else:
            z = np.clip(0.0, lo, hi) if start else self.z_start[pts].copy()
            # start at the first row's root; a vertex at the smaller root of its two rows
            a = self._root(r1, pts)
            if k2 == _ROW:
                a = np.fmin(a, self._root(r2, pts))
            a = np.where(np.isfinite(a) & (a > 0), a, self.a_small[pts])
        z = lo.copy() if k2 == _ZLO else hi.copy() if k2 == _ZHI else z
        spec = (np.full(m, k1), np.full(m, r1)), (np.full(m, k2), np.full(m, r2))
        a, z, conv, out = _newton(self.kernel, spec, a, z, self.p[pts], lo, hi)
        kn = self.kernel
        mult_ok, mu_b, lam = _multipliers(kn, out, spec, lo, hi)
        with np.errstate(invalid="ignore"):
            inside = np.all(out[:, kn.off_d : kn.off_d + 2] >= -_FEAS, axis=1)
        c = out[:, kn.off_c : kn.off_c + kn.nc]
        bits = 1 << np.arange(kn.nc, dtype=np.int64)
        with np.errstate(invalid="ignore"):
            viol = ~(c >= -_FEAS) @ bits  # NaN: outside a circle
            act = (np.abs(c) <= _FEAS) @ bits
        return dict(
            a=a,
            z=z,
            kkt=conv & mult_ok & inside & (a > 0),
            mu=mu_b,
            lam=lam,
            viol=viol,  # bit j: row j violated by more than 1e-9
            act=act,  # bit j: row j within 1e-9 of its bound
            f=out[:, kn.off_f].copy(),  # not a view of all outputs
        )

    def best(self, pts, rows, bounds, more_starts: bool = False):
        """The best KKT candidate of the relaxation (rows, bounds) at each point.

        ``more_starts`` adds the vertex and zeta-bound candidates from each of
        :data:`_STARTS` too.
        """
        cands = candidates(rows, bounds, self.kernel.stationary)
        if more_starts:
            pairs = [c for c in cands if c[1][0] != _STAT]
            cands += [(c[0], c[1], 2 + i) for c in pairs for i in range(len(_STARTS))]
        sols = [self.candidate(c, pts) for c in cands]
        lo, hi = self.lo[pts], self.hi[pts]
        rows_mask = sum(1 << r for r in rows)
        obj = np.full((len(cands), pts.size), np.inf)
        for i, r in enumerate(sols):
            ok = r["kkt"] & (r["viol"] & rows_mask == 0)
            if bounds:
                ok &= (r["z"] >= lo - 1e-12) & (r["z"] <= hi + 1e-12)
            obj[i] = np.where(ok, r["f"], np.inf)
        k, found = _best(obj)
        pick = {key: np.empty_like(sols[0][key]) for key in ("a", "z", "mu", "lam", "viol", "act")}
        for i in np.unique(k):
            at = k == i
            for key in pick:
                pick[key][at] = sols[i][key][at]
        return cands, k, found, pick


def _best(obj):
    """Index of the best candidate per point and whether any exists."""
    k = np.argmin(obj, axis=0)
    return k, np.isfinite(obj[k, np.arange(obj.shape[1])])


def _solve_block(kernel, p, lo, hi):
    """Candidates of a growing relaxation per point until its best is feasible for all.

    The first relaxation is the front row alone with zeta free; where its best candidate
    violates a row or a zeta bound, that joins and the point's candidates over the larger set
    are solved (each candidate once per point), until the best is feasible for every row and
    bound (then it is the optimum: a relaxation's feasible set contains the problem's) or
    everything is in.
    """
    n, nc = p.shape[0], kernel.nc
    bounds_bit, adhesion, wider, every = _masks(nc)
    block = _Block(kernel, p, lo, hi)
    res_a, res_z = np.full(n, np.nan), np.full(n, np.nan)
    res_k, res_mu = np.full(n, -1), np.zeros(n)
    res_act = np.zeros(n, np.int64)
    res_bind = np.zeros((n, nc), bool)
    res_infeasible = np.zeros(n, np.int64)
    had_kkt = np.zeros(n, bool)
    limit_bits = sum(1 << j for j, name in enumerate(kernel.limit_of) if name)
    all_cands = candidates(tuple(range(nc)))
    index = {c[:2]: i for i, c in reversed(list(enumerate(all_cands)))}
    # per candidate its two equations' rows (-1 for stationarity's second and a zeta bound)
    eq_rows = np.array([[c[0][1], c[1][1] if c[1][0] == _ROW else -1] for c in all_cands])
    rows_of = np.full(n, _FIRST)
    pending = np.arange(n)
    while pending.size:
        grow = []
        for mask in np.unique(rows_of[pending]):
            pts = pending[rows_of[pending] == mask]
            rows = tuple(r for r in range(nc) if mask >> r & 1)
            bounded = bool(mask >> bounds_bit & 1)
            cands, k, found, pick = block.best(pts, rows, bounded)
            kk = np.array([index[cands[j][:2]] for j in k], int)
            # a relaxation may count as empty where a smaller one had a feasible KKT point
            # (the tyre's set is not empty or thin there: the machine limits emptied it)
            had_kkt[pts] |= found
            certify = mask & wider == wider and mask & limit_bits
            if certify and not found.all():
                # before a relaxation counts as empty: its candidates from further starts
                nf = ~found
                c2, k2, f2, p2 = block.best(pts[nf], rows, bounded, more_starts=True)
                kk[nf] = [index[c2[j][:2]] for j in k2]
                found[nf] = f2
                for key in pick:
                    pick[key][nf] = p2[key]
            zk = pick["z"]
            violated = pick["viol"]
            outside = (zk < lo[pts] - 1e-12) | (zk > hi[pts] + 1e-12)
            violated = violated | np.where(outside, 1 << bounds_bit, 0)
            ok = found & (violated == 0)
            i = pts[ok]
            res_a[i], res_z[i], res_mu[i] = pick["a"][ok], zk[ok], pick["mu"][ok]
            kk = kk[ok]
            res_k[i] = kk
            res_act[i] = pick["act"][ok]
            lam = pick["lam"][ok]
            for e in (0, 1):
                row = eq_rows[kk, e] if kk.size else np.zeros(0, int)
                hit = (row >= 0) & (lam[:, e] > _ACTIVE)
                res_bind[i[hit], row[hit]] = True
            # nothing found: on to the adhesion rows and bounds, the circles and the radius,
            # then everything; with everything in and still nothing it stays uncertified
            fallback = next((m | mask for m in (adhesion, wider) if m | mask != mask), every)
            more = ~ok & (mask != every)
            if certify:
                # a compact relaxation (the tyre rows, the radius, the zeta bounds, the front
                # circles: the rows' domain) with a machine limit and no feasible KKT point:
                # no point of it, hence of the problem, is feasible (the machines cannot
                # deliver the condition)
                none = ~found & had_kkt[pts]
                res_infeasible[pts[none]] = mask
                more &= found
            rows_of[pts[more]] = np.where(found[more], mask | violated[more], fallback)
            grow.append(pts[more])
        pending = np.concatenate(grow) if grow else np.zeros(0, int)
    active = (res_act[:, None] >> np.arange(nc) & 1).astype(bool)
    return res_a, res_z, res_k >= 0, res_k, res_mu, active, res_bind, res_infeasible


def solve_fast(
    problem,
    speed_mps,
    ax_mps2,
    mu,
    mass_kg,
    zeta_lo,
    zeta_hi,
    turn=1.0,
    workers: int | None = None,
    block: int = BLOCK,
) -> FastSolution:
    """Solve the max-a_y problem at n points by candidate active sets (left-turn frame).

    Parameters
    ----------
    problem : CorneringProblem
        A friction-circle problem (see :func:`covers`); with machine limits its smooth limit
        rows are rows of the enumeration.
    speed_mps, ax_mps2, mu, mass_kg : ndarray
        The conditions (n,): v [m/s], a_x [m/s^2], mu_p [-], m [kg]; points should pass the
        straight-driving screen (others are simply not certified).
    zeta_lo, zeta_hi : ndarray
        zeta bounds of each point in the left-turn frame [-] (equal: fixed zeta).
    turn : float or ndarray
        +1 (left) or -1 (right) per point: the machine limits are not mirror-symmetric.
    workers : int, optional
        Threads solving the blocks in parallel (default ``os.cpu_count()``; at most one a
        block). The kernel's C calls release the GIL and share no mutable state, and every
        point's result depends on that point alone: the results are the same for any count.
    block : int
        Points per block at most (bounds the working memory) [-]; the points are split into
        equal blocks, as many as a multiple of the threads (the result does not depend on
        the split).

    Returns
    -------
    FastSolution
        a_y*, zeta*, and per point whether it is certified; uncertified points are NaN.
    """
    kn = kernel(problem)
    n = np.size(speed_mps)
    cols = (speed_mps, ax_mps2, mu, mass_kg, turn)
    p = np.column_stack([np.asarray(a, float) + np.zeros(n) for a in cols])
    lo = np.asarray(zeta_lo, float) + np.zeros(n)
    hi = np.asarray(zeta_hi, float) + np.zeros(n)
    if block < 1 or (workers is not None and workers < 1):
        raise ValueError(f"workers ({workers}) and block ({block}) must be at least 1")
    threads = workers or os.cpu_count() or 1
    # as many blocks of at most `block` points as a multiple of the threads, of equal size
    # (the threads finish together), at least _MIN_BLOCK points each where block allows
    blocks = -(-n // block)
    blocks = -(-blocks // threads) * threads
    size = max(-(-n // blocks), min(block, _MIN_BLOCK)) if n else block
    starts = range(0, n, size)
    count = min(threads, len(starts))

    def solve(s):
        return _solve_block(kn, p[s : s + size], lo[s : s + size], hi[s : s + size])

    if count > 1:
        with ThreadPoolExecutor(count, thread_name_prefix="mltd-fast") as pool:
            parts = list(pool.map(solve, starts))
    else:
        parts = [solve(s) for s in starts]
    if not parts:
        e = np.zeros(0)
        c0 = np.zeros((0, kn.nc), bool)
        parts = [(e, e, e > 0, e.astype(int), e, c0, c0, e.astype(np.int64))]
    a, z, done, k, mu_b, active, bind, infeasible = (
        np.concatenate([q[i] for q in parts]) for i in range(8)
    )
    limited = done & (lo < hi) & (mu_b > _ACTIVE)
    return FastSolution(a, z, done, limited, k, active, bind, infeasible, kn.rows, kn.limit_of)
