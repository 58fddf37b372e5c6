"""Trade-offs around the co-design optimum: DM rated torque vs energy, and the neutral split.

:func:`pareto_front` sweeps the ``dm_torque_max_nm`` cap (epsilon constraint) from the energy
optimum's DM rated torque down to the least torque with a feasible design, each solve
warm-started from the previous one, and the same sweep with the config's (Table 2) gear
ratios held. The DM's rated torque is what sets its mass and cost (an optional price per
N m is the ``dm_torque_price_wh_per_km_per_nm`` parameter).

:func:`non_neutral_study` drops the neutral-split row ``k_l + k_r + 2 = 0`` (the DM then
carries torque in straight driving, a permanently loaded traction motor) and imposes offsets
from neutrality at the neutral optimum's k_l (the housing holds |k_l|; the offset moves k_r).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from mltd_opt.codesign.design import CodesignResult, Design
from mltd_opt.codesign.problem import CodesignProblem

__all__ = ["ParetoFront", "pareto_front", "NonNeutralStudy", "non_neutral_study"]


@dataclass(frozen=True)
class ParetoFront:
    """Epsilon-constraint sweep of the DM rated torque against the weighted energy.

    Attributes
    ----------
    dm_torque_nm, energy_wh_per_km : ndarray
        DM rated torque [N m] and weighted energy [Wh/km] of the energy-optimal design under
        each swept cap (k_r free), ascending in torque; the last point is the energy optimum.
    pareto_mask : ndarray of bool
        Points not dominated by another (less torque *and* less energy).
    results : tuple of CodesignResult
    optimum : CodesignResult
        The energy optimum.
    below_minimum : CodesignResult
        The first cap without a feasible design (below the least torque).
    fixed_gears : dict
        Same sweep with k_r, k_l held at the config's (Table 2) values: ``dm_torque_nm``,
        ``energy_wh_per_km`` arrays and ``results``.
    """

    dm_torque_nm: np.ndarray
    energy_wh_per_km: np.ndarray
    pareto_mask: np.ndarray
    results: tuple
    optimum: CodesignResult
    below_minimum: CodesignResult
    fixed_gears: dict

    @property
    def minimum_dm_torque_nm(self) -> float:
        """Least DM rated torque of a feasible design found [N m]."""
        return float(np.min(self.dm_torque_nm))

    @property
    def dm_power_kw(self) -> np.ndarray:
        """DM rated power of each point [kW]."""
        return np.array([r.design.dm_rated_power_kw for r in self.results])


def _sweep_caps(problem, start: CodesignResult, fraction: float, n_points: int, fixed=None):
    """Caps from the start's DM torque down by ``fraction`` steps until infeasible."""
    out, prev, failed = [start], start, None
    t0 = start.design.dm_rated_torque_nm
    for k in range(1, n_points + 1):
        cap = t0 * (1.0 - fraction * k)
        if cap <= 0:
            break
        r = problem.solve(prev.design, fixed=fixed, lam_g0=prev.lam_g_raw, dm_torque_max_nm=cap)
        if not r.success:
            failed = r
            break
        out.append(r)
        prev = r
    return out[::-1], failed


def _non_dominated(tq: np.ndarray, en: np.ndarray) -> np.ndarray:
    return np.array(
        [
            not np.any((tq < t - 1e-9) & (en <= e + 1e-9) | (tq <= t + 1e-9) & (en < e - 1e-9))
            for t, e in zip(tq, en, strict=True)
        ]
    )


def pareto_front(
    problem: CodesignProblem,
    optimum: CodesignResult | None = None,
    n_points: int = 8,
    step: float = 0.08,
    fixed_problem: CodesignProblem | None = None,
) -> ParetoFront:
    """DM rated torque vs weighted energy by an epsilon-constraint sweep on the DM torque.

    Caps ``T_opt (1 - step k)``, k = 1..n_points, below the energy optimum's DM torque
    ``T_opt``, each solve warm-started from the previous one, until a cap has no feasible
    design (then the least torque lies between the last two caps). Above ``T_opt`` the cap
    is inactive (the energy optimum). The same sweep with the config's (Table 2) gear ratios
    held shows what the paper's k_r costs at each DM torque.

    Parameters
    ----------
    problem : CodesignProblem
        A neutral problem.
    optimum : CodesignResult, optional
        Its energy optimum (solved if not given).
    n_points : int
        Largest number of caps per sweep.
    step : float
        Relative step of the cap [-].
    fixed_problem : CodesignProblem, optional
        Reuse a problem without the neutral row and with widened k_l bounds for the sweep at
        the config's gears (:meth:`CodesignProblem.without_neutral_row`); default built here.

    Returns
    -------
    ParetoFront
        The swept front.
    """
    opt = optimum or problem.solve()
    res, below = _sweep_caps(problem, opt, step, n_points)
    if below is None:
        below = problem.solve(opt.design, dm_torque_max_nm=1e-3)
    tq = np.array([r.design.dm_rated_torque_nm for r in res])
    en = np.array([r.evaluation.weighted_energy_wh_per_km for r in res])
    fixed_problem = fixed_problem or problem.without_neutral_row(widen_k_l=True)
    base = Design.from_config(problem.cfg)
    fix = {"k_r": base.k_r, "k_l": base.k_l}
    f0 = fixed_problem.solve(replace(opt.design, k_r=base.k_r, k_l=base.k_l), fixed=fix)
    fixed = {"dm_torque_nm": np.array([]), "energy_wh_per_km": np.array([]), "results": ()}
    if f0.success:
        fres, _ = _sweep_caps(fixed_problem, f0, step, n_points, fixed=fix)
        fixed = {
            "dm_torque_nm": np.array([r.design.dm_rated_torque_nm for r in fres]),
            "energy_wh_per_km": np.array([r.evaluation.weighted_energy_wh_per_km for r in fres]),
            "results": tuple(fres),
        }
    return ParetoFront(tq, en, _non_dominated(tq, en), tuple(res), opt, below, fixed)


@dataclass(frozen=True)
class NonNeutralStudy:
    """What dropping the neutral-split condition does (``neutral=False``).

    Attributes
    ----------
    free : CodesignResult
        The optimum with ``k_l`` free (no ``neutral_split`` row).
    offsets : ndarray
        Imposed ``delta = k_l + k_r + 2`` at the neutral optimum's k_l [-].
    energy_wh_per_km : ndarray
        Weighted energy with that offset, r_m and the DM re-optimised [Wh/km].
    energy_change_wh_per_km : ndarray
        Minus the neutral optimum's energy [Wh/km] (> 0: a penalty).
    straight_dm_torque_nm, grade_dm_torque_nm : ndarray
        Largest |T_dm| in straight cruise and on the gradeability point [N m].
    results : tuple of CodesignResult
        The solves with the offsets imposed.
    neutral : CodesignResult
        The neutral optimum.
    neutral_multiplier : float
        ``d f*/d delta`` at the neutral optimum, from the ``neutral_split`` multiplier
        [Wh/km per unit of delta].
    """

    free: CodesignResult
    offsets: np.ndarray
    energy_wh_per_km: np.ndarray
    energy_change_wh_per_km: np.ndarray
    straight_dm_torque_nm: np.ndarray
    grade_dm_torque_nm: np.ndarray
    results: tuple
    neutral: CodesignResult
    neutral_multiplier: float


def non_neutral_study(
    problem: CodesignProblem,
    optimum: CodesignResult,
    offsets=(-0.3, -0.1, 0.1, 0.3),
) -> NonNeutralStudy:
    """Solve without the neutral row, and impose offsets from neutrality at k_l*.

    Parameters
    ----------
    problem : CodesignProblem
        The neutral problem.
    optimum : CodesignResult
        Its optimum.
    offsets : sequence of float
        ``delta = k_l + k_r + 2`` values to impose by moving k_r at the optimum's k_l [-]
        (each re-optimises r_m, kT, kw).

    Returns
    -------
    NonNeutralStudy
        The free optimum and the imposed offsets' energies and DM torques.
    """
    free_problem = problem.without_neutral_row()
    free = free_problem.solve(optimum.design)
    k_l = optimum.design.k_l  # held: the housing row binds |k_l|, so the offset moves k_r
    res = []
    for d in offsets:
        k_r = -(k_l + 2.0) + float(d)
        res.append(
            free_problem.solve(replace(optimum.design, k_r=k_r), fixed={"k_r": k_r, "k_l": k_l})
        )
    e0 = optimum.evaluation.weighted_energy_wh_per_km
    en = np.array([r.evaluation.weighted_energy_wh_per_km for r in res])
    return NonNeutralStudy(
        free=free,
        offsets=np.asarray(offsets, float),
        energy_wh_per_km=en,
        energy_change_wh_per_km=en - e0,
        straight_dm_torque_nm=np.array([r.evaluation.straight_dm_torque_nm for r in res]),
        grade_dm_torque_nm=np.array([r.evaluation.grade_dm_torque_nm for r in res]),
        results=tuple(res),
        neutral=optimum,
        neutral_multiplier=float(optimum.multipliers.get("neutral_split", math.nan)),
    )
