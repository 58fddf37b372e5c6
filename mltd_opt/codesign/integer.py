"""Integer tooth counts of the MLTD near a continuous co-design optimum.

:func:`teeth_candidates` enumerates tooth sets that satisfy the neutral condition exactly and
the planetary rules of :mod:`mltd_opt.drivetrain.planetary`; :func:`integer_designs` re-solves
the co-design with k_r, k_l fixed by the teeth of the candidates nearest the optimum and ranks
them by energy; :func:`paper_teeth` applies the rules to the config's (Table 2) teeth.

Every design also gets the sized gear checks of :mod:`mltd_opt.drivetrain.gear_geometry`
(packaging, undercut and profile shift, planet triangle and clearance, phasing, bending and
contact stress at M's and the DM's rated torques): PL's pinion pair is the one those checks
like best (:func:`~mltd_opt.drivetrain.gear_geometry.choose_planet_pair`), and
:func:`paper_geometry` checks Table 2 the same way. Designs that fail stay listed with
``geometry_ok`` False (``require_geometry=True`` drops them instead).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from fractions import Fraction

from mltd_opt.codesign.design import CodesignResult, Design
from mltd_opt.codesign.nlp import SUN_MIN_TEETH
from mltd_opt.codesign.problem import CodesignProblem
from mltd_opt.codesign.requirements import PARAMETERS
from mltd_opt.config import Config
from mltd_opt.drivetrain.gear_geometry import (
    GearGeometry,
    GearGeometryCheck,
    check_gear_geometry,
    choose_planet_pair,
)
from mltd_opt.drivetrain.planetary import (
    PlanetaryCheck,
    basic_ratio,
    double_pinion_check,
    single_pinion_check,
)

__all__ = [
    "IntegerDesign",
    "teeth_candidates",
    "integer_designs",
    "paper_teeth",
    "paper_geometry",
    "rated_torques",
]


@dataclass(frozen=True)
class IntegerDesign:
    """Integer tooth counts satisfying the neutral condition exactly, with their energy.

    Attributes
    ----------
    z_rr, z_sr, z_rl, z_sl : int
        Ring and sun teeth of PR (single pinion) and PL (double pinion).
    planets : int
        Planets per set N.
    planet_teeth_right, planet_teeth_left : tuple of int
        Planet teeth of PR ``(Z_p,)`` and PL ``(Z_p1, Z_p2)``.
    k_r, k_l : float
        Basic ratios [-].
    result : CodesignResult or None
        The NLP re-solved with k_r, k_l fixed (r_m and the DM re-optimised).
    geometry : GearGeometryCheck or None
        The sized gear checks at the re-optimised r_m and DM rating (None: not checked).
    """

    z_rr: int
    z_sr: int
    z_rl: int
    z_sl: int
    planets: int
    planet_teeth_right: tuple
    planet_teeth_left: tuple
    result: CodesignResult | None = None
    geometry: GearGeometryCheck | None = None

    @property
    def geometry_ok(self) -> bool:
        """Whether the sized gear checks passed (False when not checked)."""
        return self.geometry is not None and self.geometry.ok

    @property
    def profile_shift(self) -> dict | None:
        """Profile shift coefficient of every shifted gear, or None (all standard) [-]."""
        return None if self.geometry is None else self.geometry.profile_shift

    @property
    def k_r(self) -> float:
        """Basic ratio of PR, Z_rr/Z_sr [-]."""
        return basic_ratio(self.z_rr, self.z_sr)

    @property
    def k_l(self) -> float:
        """Basic ratio of PL, -Z_rl/Z_sl [-]."""
        return basic_ratio(self.z_rl, self.z_sl, double_pinion=True)

    @property
    def is_neutral(self) -> bool:
        """Exact integer check Z_rl Z_sr == Z_sl (Z_rr + 2 Z_sr)."""
        return self.z_rl * self.z_sr == self.z_sl * (self.z_rr + 2 * self.z_sr)

    @property
    def energy_wh_per_km(self) -> float:
        """Weighted energy of the re-optimised design [Wh/km] (nan if not solved)."""
        if self.result is None or not self.result.success:
            return math.nan
        return self.result.evaluation.weighted_energy_wh_per_km

    def to_dict(self) -> dict:
        """The CLI contract's keys plus the ratios, r_m and DM rating."""
        d = {
            "z_rr": self.z_rr,
            "z_sr": self.z_sr,
            "z_rl": self.z_rl,
            "z_sl": self.z_sl,
            "planets": self.planets,
            "planet_teeth_right": list(self.planet_teeth_right),
            "planet_teeth_left": list(self.planet_teeth_left),
            "k_r": self.k_r,
            "k_l": self.k_l,
            "energy_wh_per_km": self.energy_wh_per_km,
            "geometry_ok": self.geometry_ok,
            "profile_shift": self.profile_shift,
        }
        if self.geometry is not None:
            d["geometry_reasons"] = list(self.geometry.reasons)
            d["geometry_margins"] = {
                k: v if math.isfinite(v) else None for k, v in self.geometry.margins.items()
            }
        if self.result is not None:
            d["r_m"] = self.result.design.r_m
            d["dm_rated_power_kw"] = self.result.design.dm_rated_power_kw
            d["dm_rated_torque_nm"] = self.result.design.dm_rated_torque_nm
            d["status"] = self.result.status
            d["reason"] = self.result.reason
        return d


def teeth_candidates(
    k_r_range: tuple[float, float],
    *,
    planets: int = 3,
    min_sun: int = 17,
    min_planet: int = 13,
    max_ring: int = 150,
) -> list[IntegerDesign]:
    """All feasible neutral tooth sets with k_r in a range, the most compact per k_r.

    Enumerates Z_sr, Z_rr (single-pinion rules), then Z_sl with
    ``Z_rl = Z_sl (Z_rr + 2 Z_sr)/Z_sr`` integer (neutral exactly) and the double-pinion rules;
    for every distinct k_r keeps the set with the smallest largest ring, then the smallest
    tooth sum.

    Parameters
    ----------
    k_r_range : (float, float)
        Range of k_r [-].
    planets : int
        Planets per set N.
    min_sun, min_planet : int
        Minimum tooth counts.
    max_ring : int
        Largest ring teeth (packaging).
    """
    lo, hi = k_r_range
    best: dict[Fraction, IntegerDesign] = {}
    pl_cache: dict[tuple, PlanetaryCheck] = {}
    for z_sr in range(min_sun, max_ring):
        for z_rr in range(z_sr + 2 * min_planet, max_ring + 1, 2):
            k = Fraction(z_rr, z_sr)
            if not lo - 1e-12 <= float(k) <= hi + 1e-12:
                continue
            pr = single_pinion_check(z_rr, z_sr, planets, min_sun=min_sun, min_planet=min_planet)
            if not pr.feasible:
                continue
            ratio_l = Fraction(z_rr + 2 * z_sr, z_sr)  # |k_l| in lowest terms
            step = ratio_l.denominator
            z_sl0 = step * math.ceil(min_sun / step)
            for z_sl in range(z_sl0, max_ring, step):
                z_rl = int(z_sl * ratio_l)
                if z_rl > max_ring:
                    break
                key = (z_rl, z_sl)
                if key not in pl_cache:
                    pl_cache[key] = double_pinion_check(
                        z_rl, z_sl, planets, min_sun=min_sun, min_planet=min_planet
                    )
                plc = pl_cache[key]
                if not plc.feasible:
                    continue
                cand = IntegerDesign(
                    z_rr, z_sr, z_rl, z_sl, planets, pr.planet_teeth, plc.planet_teeth
                )
                size = (max(z_rr, z_rl), z_rr + z_sr + z_rl + z_sl)
                old = best.get(k)
                if old is None or size < (
                    max(old.z_rr, old.z_rl),
                    old.z_rr + old.z_sr + old.z_rl + old.z_sl,
                ):
                    best[k] = cand
                break  # the smallest feasible PL sun is the most compact
    return sorted(best.values(), key=lambda d: d.k_r)


def integer_designs(
    problem: CodesignProblem,
    continuous: CodesignResult,
    *,
    fixed_problem: CodesignProblem | None = None,
    planets: int = 3,
    n_candidates: int = 8,
    n_best: int = 5,
    k_r_window: float = 0.4,
    max_ring: int = 150,
    geometry: GearGeometry | None = None,
    require_geometry: bool = False,
) -> list[IntegerDesign]:
    """Integer tooth counts near the continuous optimum, re-optimised and ranked by energy.

    The ``n_candidates`` distinct k_r nearest the continuous k_r* (within ``k_r_window`` and
    the bounds; :func:`teeth_candidates`) are each re-solved with k_r, k_l fixed by their
    teeth and r_m, kT, kw re-optimised (in the neutral problem with k_r fixed, whose neutral
    row then fixes k_l: the teeth satisfy it exactly; or in ``fixed_problem``, a copy without
    the neutral row). The best ``n_best`` feasible ones are returned, best first, each
    with its gear checks at its own rated torques (:func:`rated_torques`) and PL's pinion pair
    chosen by them; failing designs are kept (``geometry_ok`` False) unless
    ``require_geometry``.

    Parameters
    ----------
    problem : CodesignProblem
        The continuous problem (its scenarios, parameters and bounds are reused).
    continuous : CodesignResult
        Its optimum (centre of the search and warm start).
    fixed_problem : CodesignProblem, optional
        Reuse a problem without the neutral row and with widened k_l bounds
        (:meth:`CodesignProblem.without_neutral_row`); default built here.
    planets : int
        Planets per set N.
    n_candidates, n_best : int
        Candidates re-optimised and designs returned.
    k_r_window : float
        Half-width of the k_r search window [-].
    max_ring : int
        Largest ring teeth.
    geometry : GearGeometry, optional
        Module, face width, housing, material; default the config's ``gear_geometry`` if it
        has one, else :class:`GearGeometry` defaults.
    require_geometry : bool
        Drop designs that fail the gear checks (before taking the best ``n_best``).

    Returns
    -------
    list of IntegerDesign
        Best first.
    """
    geo = geometry or getattr(problem.cfg, "gear_geometry", None) or GearGeometry()
    k_star = continuous.design.k_r
    lo = max(problem.bounds.k_r[0], k_star - k_r_window)
    hi = min(problem.bounds.k_r[1], k_star + k_r_window)
    k_max = housing_ratio_limit(problem.geometry)
    cands = [
        c
        for c in teeth_candidates((lo, hi), planets=planets, max_ring=max_ring)
        if max(c.k_r, -c.k_l) <= k_max
    ]
    cands.sort(key=lambda d: abs(d.k_r - k_star))
    cands = cands[:n_candidates]
    if fixed_problem is None and problem.neutral and all(c.is_neutral for c in cands):
        # the teeth satisfy k_l + k_r + 2 = 0 exactly, so the neutral row fixes k_l once k_r
        # is fixed: the same feasible set, without building a second NLP
        fp, fixed_names = problem, ("k_r",)
    else:
        fp = fixed_problem or problem.without_neutral_row(widen_k_l=True)
        fixed_names = ("k_r", "k_l")
    out = []
    for c in cands:
        res = fp.solve(
            replace(continuous.design, k_r=c.k_r, k_l=c.k_l),
            fixed={k: getattr(c, k) for k in fixed_names},
            **_overrides(continuous.parameters),
        )
        if res.success:
            t_ring, t_sun = rated_torques(
                problem.cfg, res.design.r_m, res.design.dm_rated_torque_nm
            )
            pair, chk = choose_planet_pair(
                c.z_rr, c.z_sr, c.z_rl, c.z_sl, c.planets, geo, t_ring, t_sun
            )
            out.append(replace(c, planet_teeth_left=pair, result=res, geometry=chk))
    ok = [d for d in out if d.geometry_ok or not require_geometry]
    ok.sort(key=lambda d: d.result.objective_wh_per_km)
    return ok[:n_best]


def housing_ratio_limit(geometry: GearGeometry) -> float:
    """Largest ``|k|`` the NLP's housing rows admit: ``(D/m - 2 h_f - 2 s_R/m)/Z_s,min`` [-].

    Candidates beyond it would fail the continuous problem's packaging rows (which size the
    ring with the sun at :data:`mltd_opt.codesign.nlp.SUN_MIN_TEETH`).

    Parameters
    ----------
    geometry : GearGeometry
        Module, rim and housing of the packaging rows.

    Returns
    -------
    float
        The ratio limit [-].
    """
    teeth = geometry.housing_diameter_mm / geometry.module_mm - 2.5 - 2 * geometry.ring_rim_modules
    return teeth / SUN_MIN_TEETH


def rated_torques(cfg: Config, r_m: float, dm_rated_torque_nm: float) -> tuple[float, float]:
    """Ring-shaft and sun-shaft torques the gears are rated for [N m].

    Parameters
    ----------
    cfg : Config
        Its traction motor's peak torque (280 N m for the Leaf).
    r_m : float
        Reduction M to the rings [-].
    dm_rated_torque_nm : float
        The DM's rated torque [N m].

    Returns
    -------
    tuple of float
        ``(T_m,max r_m, T_dm,rated)`` [N m].
    """
    return cfg.traction_motor.max_torque_nm * r_m, dm_rated_torque_nm


def _overrides(parameters: dict) -> dict:
    return {k: v for k, v in parameters.items() if k in PARAMETERS}


def paper_teeth(cfg: Config, planets: int = 3) -> tuple[PlanetaryCheck, PlanetaryCheck]:
    """The rules applied to the config's teeth (Table 2 for the paper case): (PR, PL).

    Parameters
    ----------
    cfg : Config
        Design case; its gear train gives the ring and sun teeth of both sets.
    planets : int
        Number of planets N of each set (>= 2).

    Returns
    -------
    tuple of PlanetaryCheck
        The checks of the single-pinion set PR and the double-pinion set PL.
    """
    gt = cfg.gear_train
    return (
        single_pinion_check(gt.ring_teeth_right, gt.sun_teeth_right, planets),
        double_pinion_check(gt.ring_teeth_left, gt.sun_teeth_left, planets),
    )


def paper_geometry(
    cfg: Config, geometry: GearGeometry | None = None, planets: int = 3
) -> tuple[GearGeometryCheck, tuple, GearGeometryCheck]:
    """The sized gear checks of the config's (Table 2) teeth at its own r_m and DM rating.

    Parameters
    ----------
    cfg : Config
        Design case: teeth, r_m, M's peak torque and the DM's scales.
    geometry : GearGeometry, optional
        Default the config's ``gear_geometry`` if it has one, else the defaults.
    planets : int
        Planets (pairs) per set N.

    Returns
    -------
    tuple
        ``(check with the pinion pair of the module-normalised rules
        (:func:`paper_teeth`), best pinion pair (Z_p1, Z_p2), its check)``.
    """
    geo = geometry or getattr(cfg, "gear_geometry", None) or GearGeometry()
    gt, design = cfg.gear_train, Design.from_config(cfg)
    t_ring, t_sun = rated_torques(cfg, gt.r_m, design.dm_rated_torque_nm)
    teeth = (gt.ring_teeth_right, gt.sun_teeth_right, gt.ring_teeth_left, gt.sun_teeth_left)
    pr, pl = paper_teeth(cfg, planets)
    rules = check_gear_geometry(
        *teeth, planets, pr.planet_teeth, pl.planet_teeth, geo, t_ring, t_sun
    )
    pair, best = choose_planet_pair(*teeth, planets, geo, t_ring, t_sun)
    return rules, pair, best
