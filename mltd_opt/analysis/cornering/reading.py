"""Reading a solved point of the cornering NLP: feasibility, status, binding limits, sensitivities.

:class:`SolutionReading` holds the methods of
:class:`~mltd_opt.analysis.cornering.problem.CorneringProblem` that interpret a solution the
problem has already computed (its rows' bounds, point function and limit rows are the
problem's); :func:`zeta_bound_status` is the drivetrain zeta-bound test shared with the sweep.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from mltd_opt.analysis.cornering.conditions import infeasibility_reason
from mltd_opt.analysis.cornering.limits import (
    _ACTIVE,
    _AT_BOUND,
    binding_rows,
    limit_rows_at,
    limited_status,
)
from mltd_opt.analysis.cornering.result import CorneringResult, state_fields, unsolved
from mltd_opt.analysis.cornering.sensitivity import kkt_function, kkt_sensitivities
from mltd_opt.drivetrain import mltd as mgt
from mltd_opt.drivetrain.base import neutral_motor_torque
from mltd_opt.status import Status, ipopt_succeeded
from mltd_opt.vehicle import cornering_state, road_loads

__all__ = ["SolutionReading", "zeta_bound_status"]

_NP = 5  # p = (v, a_x, mu, m, turn)
_ZETA = 1  # index of zeta in x
_FEASIBLE = 1e-6  # largest scaled violation of an accepted solution


def zeta_bound_status(lam_zeta: float, zeta: float, bounds) -> tuple[Status, str]:
    """``limited`` if the drivetrain's zeta bound binds at a solved point, else ``ok``.

    The bound binds where zeta* is at it (within 1e-6) and its multiplier is non-zero (above
    1e-8); the multiplier alone is not enough: an interior-point solver leaves a small one on
    a bound that zeta* merely approaches.

    Parameters
    ----------
    lam_zeta : float
        Ipopt's multiplier of zeta's bound at the point.
    zeta : float
        zeta* of the turn [-].
    bounds : tuple of float
        The commandable (lo, hi) [-]; a drivetrain with lo == hi cannot vector, so its fixed
        zeta is no binding actuator limit (``ok``).

    Returns
    -------
    tuple
        (Status, reason).
    """
    lo, hi = bounds
    at_bound = min(abs(zeta - lo), abs(zeta - hi)) <= _AT_BOUND
    if lo < hi and at_bound and abs(lam_zeta) > _ACTIVE:
        return Status.LIMITED, f"zeta* at a bound of the drivetrain's range [{lo:g}, {hi:g}]"
    return Status.OK, ""


def _with_turn(p):
    """The condition p with its turn (+1 appended when p has only (v, a_x, mu, m))."""
    p = np.asarray(p, float).ravel()
    return p if p.size == _NP else np.r_[p, 1.0]


class SolutionReading:
    """The solution-reading methods of :class:`~.problem.CorneringProblem` (a mixin).

    They use the problem's ``point_function``, row bounds ``_lbg``/``_ubg``, ``tyre``,
    ``vehicle``, ``drivetrain`` and limit rows; they build nothing of the NLP.
    """

    def violation(self, x, p):
        """Largest scaled violation of the rows at x (0 when feasible), and the rows.

        Parameters
        ----------
        x : array_like
            One point's variables (nx,).
        p : array_like
            Its condition (v [m/s], a_x [m/s^2], mu [-], m [kg]) and optionally the turn
            (+1 left, the default, or -1 right).

        Returns
        -------
        tuple
            (violation [-], row values (ng,)).
        """
        _, g = self.point_function(x, _with_turn(p))
        g = np.array(g).ravel()
        return float(np.max(np.maximum(self._lbg - g, np.maximum(g - self._ubg, 0.0)))), g

    def accepted(self, x, p, stats) -> bool:
        """Whether a solved point counts as a solution (Ipopt converged, rows feasible).

        Parameters
        ----------
        x, p : array_like
            The point's variables and condition, as for :meth:`violation`.
        stats : mapping
            The solver's ``stats()``.

        Returns
        -------
        bool
            True if Ipopt succeeded and no row is violated by more than 1e-6 (scaled).
        """
        return ipopt_succeeded(stats) and self.violation(x, p)[0] < _FEASIBLE

    def unsolved_result(self, x, p, stats) -> CorneringResult:
        """The ``infeasible`` or ``failed`` result of a point Ipopt did not solve.

        ``infeasible`` where the straight-driving screen proves that no turn exists (the
        reason names the tyre or the axle) or where the worst violated row of the last
        iterate is a machine limit (the machines cannot deliver the condition, e.g. M's
        power at a high a_x); ``failed`` otherwise. The reason carries the
        worst violated row, Ipopt's status and the last iterate.

        Parameters
        ----------
        x, p : array_like
            The last iterate (nx,) and the condition, as for :meth:`violation`.
        stats : mapping
            Ipopt's ``stats()`` (its return status and iteration count).

        Returns
        -------
        CorneringResult
            With a_y* and zeta* NaN.
        """
        v, a_x, mu, m = p[:4]
        solver_status = str(stats.get("return_status", ""))
        physical = infeasibility_reason(self.vehicle, v, a_x, mu, m, self.tyre)
        reason = physical or "the solver did not converge"
        viol, g = self.violation(x, p)
        if viol >= _FEASIBLE:
            excess = np.maximum(self._lbg - g, g - self._ubg)
            worst = self.constraint_names[int(np.argmax(excess))]
            reason += f"; worst constraint {worst} violated by {viol:.3g} (scaled)"
            if worst in self.limit_names and not physical:
                # Ipopt found no point inside the machines' envelopes (not a proof: a
                # failed solve whose worst row is a machine limit is reported infeasible)
                physical = f"no point found within the drivetrain's machine limits ({worst})"
                reason = f"{physical}; {reason}"
        reason += f" [ipopt {solver_status}, iterate a_y={x[0]:.4g}, zeta={x[_ZETA]:.4g}]"
        return unsolved(
            Status.INFEASIBLE if physical else Status.FAILED,
            reason,
            p[:4],
            solver_status=solver_status,
            iterations=int(stats.get("iter_count", 0)),
            method="nlp",
            tyre_model=self.tyre.name,
        )

    def limiting_axle(self, x, p, lam_g) -> str:
        """The axle whose tyres limit a solved point (:meth:`TyreModel.limiting_axle`).

        Parameters
        ----------
        x, p : array_like
            The solution (nx,) and its condition, as for :meth:`violation`.
        lam_g : array_like
            Its constraint multipliers (ng,).

        Returns
        -------
        str
            ``front``, ``rear``, ``both`` or ``none``.
        """
        n_tyre = len(self._tyre_nlp.row_names)
        limits = [i for i in range(n_tyre) if self._lbg[i] < self._ubg[i]]  # no equalities
        active = [self.constraint_names[i] for i in limits if abs(lam_g[i]) > _ACTIVE]
        outputs = {}
        if self._tyre_outputs is not None:
            vals = np.array(self._tyre_outputs(x, p)).ravel()
            outputs = dict(zip(self._tyre_nlp.outputs, vals.tolist(), strict=True))
        return self.tyre.limiting_axle(active, outputs)

    def _result(self, x, lam_g, lam_x, stats, p, zeta_fixed, want_sens, sign) -> CorneringResult:
        """The left-turn result of one solved point (``sign``: the turn it stands for)."""
        if not self.accepted(x, p, stats):
            return self.unsolved_result(x, p, stats)
        v, a_x, mu, m = p[:4]
        veh = dataclasses.replace(self.vehicle, mass_kg=m)
        s = cornering_state(
            veh,
            v,
            a_x,
            x[0],
            x[1],
            mu,
            steer_in_yaw_moment=self.steer_in_yaw_moment,
            tyre=self.tyre,
        )
        binding = self.binding_limits(x, lam_g, p)
        active = [
            name
            for i, name in enumerate(self.constraint_names)
            if abs(lam_g[i]) > _ACTIVE and (name not in self.limit_names or name in binding)
        ]
        status, reason = self.point_status(x, lam_g, lam_x, p, zeta_fixed)
        if zeta_fixed is None and reason.startswith("zeta*"):
            active.append("zeta_bound")
        sens = self.sensitivities(x, lam_g, lam_x, p, zeta_fixed) if want_sens else {}
        return CorneringResult(
            status=status,
            reason=reason,
            speed_mps=float(v),
            ax_mps2=float(a_x),
            mu=float(mu),
            mass_kg=float(m),
            ay_max_mps2=float(x[0]),
            zeta_opt=float(x[_ZETA]),
            tdm_nm=self._dm_torque(
                float(x[_ZETA]), float(s.tractive_force), (veh, v, a_x, float(x[0]), p)
            ),
            **state_fields(s),
            active=tuple(active),
            sensitivities=sens,
            solver_status=str(stats.get("return_status", "")),
            iterations=int(stats.get("iter_count", 0)),
            method="nlp",
            tyre_model=self.tyre.name,
            limiting_axle=self.limiting_axle(x, p, lam_g),
        )

    def binding_limits(self, x, lam_g, p) -> tuple[str, ...]:
        """Names of the machine-limit rows that bind at a solved point (:func:`binding_rows`).

        Parameters
        ----------
        x, lam_g : array_like
            The point's variables (nx,) and constraint multipliers (ng,).
        p : array_like
            Its condition (v, a_x, mu, m[, turn]), as for :meth:`violation`.

        Returns
        -------
        tuple of str
            The binding rows' names (empty without machine limits).
        """
        if not self.limit_names:
            return ()
        g = self.violation(x, p)[1]
        return binding_rows(self.limit_names, g, self._lbg, self._ubg, lam_g)

    def limit_rows_unclamped(self) -> list:
        """The machine-limit rows over (x, p) with the turn geometry at a_y itself (SX).

        The NLP's rows (:func:`~.limits.limit_rows_at`) keep the geometry's a_y in
        [1e-3, v^2/L], a non-smooth clamp; on the turn-radius row's feasible side above
        1e-3 these smooth rows are the same functions (the fast solver's kernel uses them).

        Returns
        -------
        list of LimitRow
            The rows (empty without machine limits).
        """
        if not self.machine_limits:
            return []
        a_y, zeta = self._x[0], self._x[1]
        v, a_x, m, turn = self._p[0], self._p[1], self._p[3], self._p[4]
        vm = dataclasses.replace(self.vehicle, mass_kg=m)
        f_trac = road_loads(vm, v, a_x).tractive
        return limit_rows_at(vm, self.drivetrain, v, a_x, a_y, zeta, turn, f_trac, a_geometry=a_y)

    def point_status(self, x, lam_g, lam_x, p, zeta_fixed=None) -> tuple[Status, str]:
        """``limited`` where the zeta bound or a machine limit binds at a solved point.

        Parameters
        ----------
        x, lam_g, lam_x : array_like
            Variables (left-turn frame), constraint and bound multipliers of the point.
        p : array_like
            Its condition (v, a_x, mu, m, turn).
        zeta_fixed : float, optional
            The fixed zeta (fixed-zeta mode: zeta is commanded, its bound is no limit).

        Returns
        -------
        tuple
            (Status, reason): the reason names the zeta bound (starting ``zeta*``) and the
            binding machine limits.
        """
        status, reason = Status.OK, ""
        if zeta_fixed is None:
            sign = float(_with_turn(p)[4])
            status, reason = zeta_bound_status(lam_x[_ZETA], sign * x[_ZETA], self.zeta_bounds)
        return limited_status(status, reason, self.binding_limits(x, lam_g, p))

    def _dm_torque(self, zeta, f_trac, point=None):
        """T_dm at a solution [N m], left-turn frame: the drivetrain's own operating point
        (its configured gear-loss model, as the NLP's dm_torque row) with machine limits,
        else eq 20's lossless relation."""
        if self.gear is None:
            return math.nan
        if self.machine_limits and point is not None:
            veh, v, a_x, a_y, p = point
            turn = float(_with_turn(p)[4])
            rows = limit_rows_at(veh, self.drivetrain, v, a_x, a_y, zeta, turn, f_trac)
            row = next((r for r in rows if r.name == "dm_torque"), None)
            if row is not None:
                return turn * float(row.expression)
        t_m0 = neutral_motor_torque(
            f_trac * self.vehicle.wheel_radius_m, self.gear.r_m, self.gear.eta_t
        )
        return float(mgt.dm_torque_for_zeta(self.gear, zeta, t_m0))

    # ------------------------------------------------------------ sensitivity
    def sensitivities(self, x, lam_g, lam_x, p, zeta_fixed=None) -> dict:
        """Parametric sensitivities of (a_y*, zeta*) by the implicit function theorem.

        The KKT conditions restricted to the active set (constraints and bounds with non-zero
        multipliers) are differentiated with respect to p = (v, a_x, mu, m). With the
        objective -a_y/g, d a_y*/dp equals -g * lam_g^T dg/dp (the envelope theorem); both
        come out of the same linear solve (:func:`~.sensitivity.kkt_sensitivities`).

        Parameters
        ----------
        x : array_like
            Optimum of one point, x = (a_y [m/s^2], zeta [-], tyre variables) (nx,).
        lam_g : array_like
            Constraint multipliers at the optimum (ng,).
        lam_x : array_like
            Bound multipliers at the optimum (nx,).
        p : array_like
            The condition p = (v [m/s], a_x [m/s^2], mu [-], m [kg], turn [-]).
        zeta_fixed : float, optional
            If given, zeta was fixed (fixed-zeta mode) and its bound is treated as active.

        Returns
        -------
        dict
            ``day_dmu`` [m/s^2], ``day_dmass`` [m/s^2/kg], ``day_dv`` [1/s], ``day_dax`` [-],
            ``dzeta_dmu`` [-], ``dzeta_dmass`` [1/kg], ``dzeta_dv`` [s/m].
        """
        if self._kkt is None:
            self._kkt = kkt_function(self._x, self._p, self._f, self._g)
        parts = (np.array(a) for a in self._kkt(x, lam_g, lam_x, _with_turn(p)))
        return kkt_sensitivities(*parts, lam_g, lam_x, zeta_fixed is not None)
