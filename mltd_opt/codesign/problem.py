"""The co-design problem: build the NLP once, evaluate designs, solve from a guess.

:class:`CodesignProblem` holds the NLP of :func:`mltd_opt.codesign.nlp.build_nlp` for one config
and scenario set; :meth:`~CodesignProblem.solve` returns a
:class:`~mltd_opt.codesign.design.CodesignResult` with its status, active rows, multipliers and
parameter sensitivities; :meth:`~CodesignProblem.evaluate` gives every metric of any design.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace

import numpy as np

import mltd_opt.numeric as mnp
from mltd_opt.analysis.energy import battery_pack
from mltd_opt.analysis.performance import LongitudinalDrive, battery_limit_w
from mltd_opt.analysis.powertrain import TURNS, traction_motor
from mltd_opt.codesign.design import CodesignResult, Design, Evaluation, base_dm
from mltd_opt.codesign.duty import duty_points
from mltd_opt.codesign.infeasible import explain, unattainable_rows
from mltd_opt.codesign.nlp import (
    F_SCALE,
    IPOPT_OPTIONS,
    GearRatios,
    build_nlp,
    neutral_motor_torque,
)
from mltd_opt.codesign.requirements import OWN, OWN_REQUIREMENTS, PARAMETERS, VARIABLES, Bounds
from mltd_opt.codesign.scenarios import (
    ScenarioPoints,
    ScenarioSet,
    load_scenarios,
    scenario_points,
)
from mltd_opt.codesign.transient import sine_with_dwell_duty
from mltd_opt.config import Config
from mltd_opt.drivetrain import mltd as mgt
from mltd_opt.drivetrain.gear_geometry import GearGeometry
from mltd_opt.status import Status, ipopt_succeeded
from mltd_opt.units import MPS_TO_KMH
from mltd_opt.vehicle import road_loads

__all__ = ["CodesignProblem", "optimise", "requirement_margins"]

_ACTIVE_TOL = 1e-6
_FEAS_TOL = 1e-7
_IPOPT_INFEASIBLE = "Infeasible_Problem_Detected"
_TIME_ROWS = {"0-100 km/h time": "accel_0_100_s", "80-120 km/h time": "elasticity_80_120_s"}


def _least(cons: dict, prefix: str) -> float:
    vals = [v for k, v in cons.items() if k.startswith(prefix)]
    return float(min(vals)) if vals else math.nan


def requirement_margins(perf: dict, pv: dict, cons: dict) -> dict:
    """Every stated requirement of a design: its value, limit and margin (>= 0 met).

    Parameters
    ----------
    perf : dict
        ``top_speed_kmh``, ``gradeability_pct``, ``launch_grade_pct``, ``accel_0_100_s``,
        ``elasticity_80_120_s`` of the design (the integration and the exact gradeability).
    pv : dict
        Parameter values (the limits).
    cons : dict
        The NLP's rows at the design (for the DM and packaging requirements: their least row).

    Returns
    -------
    dict
        name -> ``{"value", "limit", "margin", "unit", "sense"}``, each requirement under the
        output name of its quantity (``top_speed_kmh``, ``launch_grade_pct``, ...); ``margin``
        in the requirement's unit (for the row-based ones, the least row value [-] or [mm]).
    """
    v45 = pv["grade_speed_kmh"]
    spec = [
        ("top_speed_kmh", perf["top_speed_kmh"], pv["top_speed_kmh"], "km/h", ">="),
        (f"gradeability_pct_at_{v45:g}kmh", perf["gradeability_pct"], pv["grade_pct"], "%", ">="),
        ("launch_grade_pct", perf["launch_grade_pct"], pv["launch_grade_pct"], "%", ">="),
        ("accel_0_100_s", perf["accel_0_100_s"], pv["accel_0_100_max_s"], "s", "<="),
        (
            "elasticity_80_120_s",
            perf["elasticity_80_120_s"],
            pv["elasticity_80_120_max_s"],
            "s",
            "<=",
        ),
    ]
    out = {}
    for name, val, lim, unit, sense in spec:
        margin = val - lim if sense == ">=" else lim - val
        out[name] = {"value": val, "limit": lim, "margin": margin, "unit": unit, "sense": sense}
    for name, prefix, unit in (
        ("dm_holds_zeta_accel", "accel ", "-"),
        ("dm_holds_zeta_cruise", "cruise ", "-"),
        ("housing", "housing ", "mm"),
        ("dm_holds_sine_with_dwell", "sine with dwell ", "-"),  # only where required
    ):
        least = _least(cons, prefix)
        if prefix == "sine with dwell " and math.isnan(least):
            continue
        out[name] = {"value": least, "limit": 0.0, "margin": least, "unit": unit, "sense": ">="}
    return out


class CodesignProblem:
    """The MLTD co-design NLP for one config and scenario set.

    Parameters
    ----------
    cfg : Config
        Vehicle, traction motor M, battery; its gear train and DM are only the initial guess.
    scenarios : ScenarioSet, optional
        Default :func:`load_scenarios` (the default mix).
    bounds : Bounds, optional
        Default the scenario set's.
    neutral : bool
        Impose the neutral-split equality ``k_l + k_r + 2 = 0`` (row ``neutral_split``).
        Without it ``k_l`` is free within its bounds and the DM must work in straight driving.
    points : ScenarioPoints, optional
        Precomputed energy scenarios of ``cfg`` and ``scenarios`` (to share them between
        problems): :func:`scenario_points`, or with a drive duty
        :func:`~mltd_opt.codesign.duty.duty_points`; default computed here.
    limit_points : ScenarioPoints, optional
        Precomputed limit turns of the DM requirement (:func:`scenario_points`); default
        ``points`` for the file's duty, else computed here.
    ipopt_options : dict, optional
        Merged over :data:`~mltd_opt.codesign.nlp.IPOPT_OPTIONS`.
    geometry : GearGeometry, optional
        Module, ring rim and housing of the packaging rows; default the config's
        ``gear_geometry`` if it has one, else the :class:`GearGeometry` defaults.

    Attributes
    ----------
    constraints : tuple of str
        Name of every constraint row (``neutral_split`` is an equality, the rest ``>= 0``).
    variables, parameters : tuple of str
        :data:`VARIABLES`, :data:`PARAMETERS`.
    """

    variables = VARIABLES
    parameters = PARAMETERS

    def __init__(
        self,
        cfg: Config,
        scenarios: ScenarioSet | None = None,
        *,
        bounds: Bounds | None = None,
        neutral: bool = True,
        points: ScenarioPoints | None = None,
        ipopt_options: dict | None = None,
        geometry: GearGeometry | None = None,
        limit_points: ScenarioPoints | None = None,
    ):
        self.cfg = cfg
        self.scenarios = scenarios or load_scenarios()
        self.neutral = bool(neutral)
        self.bounds = bounds or self.scenarios.bounds
        duty = self.scenarios.duty
        if duty is None:
            self.points = points or limit_points or scenario_points(cfg, self.scenarios)
            self.limit_points = limit_points or self.points
        else:
            self.points = points or duty_points(cfg, duty)
            self.limit_points = limit_points or scenario_points(cfg, self.scenarios)
        self.motor = traction_motor(cfg)
        self.pack = battery_pack(cfg)
        self.geometry = geometry or getattr(cfg, "gear_geometry", None) or GearGeometry()
        self.battery_power_w = battery_limit_w(self.pack, self.scenarios.soc)
        v_swd = self.scenarios.requirements.sine_with_dwell_speed_kmh
        self.transient = sine_with_dwell_duty(cfg, v_swd) if v_swd > 0 else None
        self._opts = {**IPOPT_OPTIONS, **(ipopt_options or {})}
        self._nlp = build_nlp(
            cfg,
            self.points,
            self.scenarios.soc,
            self.motor,
            self.pack,
            neutral=self.neutral,
            ipopt_options=self._opts,
            mu=self.scenarios.mu,
            geometry=self.geometry,
            limit_points=self.limit_points,
            transient=self.transient,
        )
        self.constraints = self._nlp.constraints
        self.own_performance = self._own_performance()

    def without_neutral_row(self, *, widen_k_l: bool = False) -> CodesignProblem:
        """The same problem without the ``neutral_split`` row (same scenarios and points).

        Parameters
        ----------
        widen_k_l : bool
            Widen the k_l bounds to every neutral k_l of the k_r range
            (:meth:`Bounds.admitting_neutral_k_l`): for solves with k_r and k_l fixed by
            integer teeth or the config's gears.

        Returns
        -------
        CodesignProblem
            A problem with ``neutral=False``.
        """
        bounds = self.bounds.admitting_neutral_k_l() if widen_k_l else self.bounds
        return CodesignProblem(
            self.cfg,
            self.scenarios,
            neutral=False,
            bounds=bounds,
            ipopt_options=self._opts,
            points=self.points,
            geometry=self.geometry,
            limit_points=self.limit_points,
        )

    # ---- parameters ----------------------------------------------------------------------

    def parameter_values(self, **overrides) -> dict:
        """Parameter values: the scenario set's requirements with ``overrides`` applied.

        Parameters
        ----------
        **overrides : float
            Parameter values (see :data:`PARAMETERS`), in their units (e.g. ``top_speed_kmh``
            [km/h], ``grade_pct`` [%], ``dm_power_max_kw`` [kW]).

        Returns
        -------
        dict
            Every name of :data:`PARAMETERS` with its value.

        Raises
        ------
        ValueError
            If an override is not a name of :data:`PARAMETERS` or is out of its range.
        """
        bad = sorted(set(overrides) - set(PARAMETERS))
        if bad:
            raise ValueError(f"unknown parameter(s) {bad}; valid: {list(PARAMETERS)}")
        req = replace(self.scenarios.requirements, **overrides)
        out = {k: getattr(req, k) for k in PARAMETERS}
        for k in OWN_REQUIREMENTS:
            if out[k] == OWN:
                out[k] = self.own_performance[k]
        return out

    def _own_performance(self) -> dict:
        """The config design's own performance as requirement limits (for :data:`OWN`).

        0-100 km/h exactly; 80-120 km/h rounded up to 0.1 s; launch grade rounded down to a
        whole per cent (see :class:`~mltd_opt.codesign.requirements.Requirements`).
        """
        drive = self.drive(Design.from_config(self.cfg))
        return {
            "accel_0_100_max_s": drive.acceleration_time_s(0.0, 100.0),
            "elasticity_80_120_max_s": math.ceil(10 * drive.acceleration_time_s(80.0, 120.0)) / 10,
            "launch_grade_pct": float(math.floor(drive.gradeability_pct(0.0))),
        }

    def drive(self, design: Design) -> LongitudinalDrive:
        """The straight-line performance model of a design (M, DM, battery, traction).

        Parameters
        ----------
        design : Design
            The design.

        Returns
        -------
        LongitudinalDrive
            At the scenario set's mu and the battery limit at its SOC (low end of a window).
        """
        gear = GearRatios(design.k_r, design.k_l, design.r_m, self.cfg.gear_train.eta_t)
        dm = base_dm().scaled(design.torque_scale, design.speed_scale)
        return LongitudinalDrive(
            self.cfg.vehicle, gear, self.motor, dm, self.battery_power_w, self.scenarios.mu
        )

    def _parameter_vector(self, overrides: dict) -> tuple[dict, np.ndarray]:
        pv = self.parameter_values(**overrides)
        return pv, np.array([pv[k] for k in PARAMETERS])

    # ---- evaluation ----------------------------------------------------------------------

    def evaluate(self, design: Design, **overrides) -> Evaluation:
        """Every metric of ``design`` under this problem's model (no optimisation).

        Parameters
        ----------
        design : Design
            The design to evaluate.
        **overrides : float
            Parameter values, as for :meth:`parameter_values`.

        Returns
        -------
        Evaluation
            Energies, operating points, performance and every constraint row.
        """
        pv, pvec = self._parameter_vector(overrides)
        out = self._nlp.evaluate(design.vector(), pvec)
        obj, weighted, e_all, g, t_m, w_m, t_dm, w_dm, p_mg = (np.array(o.full()) for o in out)
        cons = dict(zip(self.constraints, g.ravel().tolist(), strict=True))
        drive = self.drive(design)
        top, limit = drive.top_speed()
        perf = {
            "top_speed_kmh": top,
            "gradeability_pct": drive.gradeability_pct(pv["grade_speed_kmh"] / MPS_TO_KMH),
            "launch_grade_pct": drive.gradeability_pct(0.0),
            "accel_0_100_s": drive.acceleration_time_s(0.0, 100.0),
            "elasticity_80_120_s": drive.acceleration_time_s(80.0, 120.0),
        }
        reqs = requirement_margins(perf, pv, cons)
        # the time rows are the NLP's conservative surrogate; feasibility is the integration's
        exact = {k: reqs[r]["margin"] for k, r in _TIME_ROWS.items()}
        viol = {}
        for k, val in cons.items():
            val = exact.get(k, val)
            if (abs(val) > _FEAS_TOL) if k == "neutral_split" else (val < -_FEAS_TOL):
                viol[k] = val
        dm = base_dm().scaled(design.torque_scale, design.speed_scale)
        s = TURNS.index("straight")
        return Evaluation(
            design=design,
            speed_kmh=self.points.speed_kmh,
            energy_wh_per_km=e_all,
            weighted_energy_wh_per_km=weighted.item(),
            objective=obj.item(),
            t_m_nm=t_m,
            omega_m_radps=w_m,
            t_dm_nm=t_dm,
            omega_dm_radps=w_dm,
            p_mg_w=p_mg,
            top_speed_kmh=top,
            top_speed_limited_by=limit,
            gradeability_pct_at_45kmh=perf["gradeability_pct"],
            launch_grade_pct=perf["launch_grade_pct"],
            accel_0_100_s=perf["accel_0_100_s"],
            elasticity_80_120_s=perf["elasticity_80_120_s"],
            requirements=reqs,
            constraints=cons,
            violations=viol,
            straight_dm_torque_nm=float(np.max(np.abs(t_dm[s]))),
            grade_dm_torque_nm=self._grade_dm_torque(design, pv),
            min_margin_m=float(np.min(self.motor.envelope_margin(t_m, w_m))),
            min_margin_dm=float(np.min(dm.envelope_margin(t_dm, w_dm))),
        )

    def _grade_dm_torque(self, design: Design, pv: dict) -> float:
        veh = self.cfg.vehicle
        v = pv["grade_speed_kmh"] / MPS_TO_KMH
        f = float(road_loads(veh, v, 0.0, math.atan(pv["grade_pct"] / 100.0)).tractive)
        gear = GearRatios(design.k_r, design.k_l, design.r_m, self.cfg.gear_train.eta_t)
        t_m0 = neutral_motor_torque(gear, f, veh.wheel_radius_m)
        return abs(float(mgt.dm_torque_for_zeta(gear, 0.0, t_m0)))

    def objective_and_constraints(self, designs) -> tuple[np.ndarray, np.ndarray]:
        """Objective [Wh/km] and constraint rows of many designs at once (for grid checks).

        Parameters
        ----------
        designs : array (k, 5)
            Designs in the order of :data:`VARIABLES`.

        Returns
        -------
        tuple of ndarray
            ``(f (k,), g (k, n_g))`` at the default parameters.
        """
        xs = np.atleast_2d(np.asarray(designs, float))
        _, pvec = self._parameter_vector({})
        fmap = mnp.mapped(self._nlp.objective_and_constraints, xs.shape[0])
        f, g = fmap(xs.T, np.repeat(pvec[:, None], xs.shape[0], axis=1))
        return np.array(f.full()).ravel(), np.array(g.full()).T

    # ---- solve ---------------------------------------------------------------------------

    def solve(
        self,
        x0: Design | None = None,
        *,
        fixed: dict | None = None,
        lam_g0=None,
        lam_x0=None,
        **overrides,
    ) -> CodesignResult:
        """Solve the NLP.

        Parameters
        ----------
        x0 : Design, optional
            Initial guess; default the config's design (Table 2), made neutral if needed.
        fixed : dict, optional
            Variables held at given values, e.g. ``{"k_r": 5/3, "k_l": -11/3}`` (integer
            teeth). With ``neutral=True`` do not fix ``k_l`` and ``k_r`` together (the
            equality row would become constant): use ``neutral=False`` for that.
        lam_g0, lam_x0 : array, optional
            Multiplier warm start (e.g. from a previous :class:`CodesignResult`).
        **overrides : float
            Parameter values, as for :meth:`parameter_values`.

        Returns
        -------
        CodesignResult
            The solution with its status (``ok``, ``infeasible`` or ``failed``) and reason.
        """
        pv, pvec = self._parameter_vector(overrides)
        lbx, ubx = self.bounds.lower(), self.bounds.upper()
        fixed = dict(fixed or {})
        bad = sorted(set(fixed) - set(VARIABLES))
        if bad:
            raise ValueError(f"unknown fixed variable(s) {bad}; valid: {list(VARIABLES)}")
        for name, val in fixed.items():
            i = VARIABLES.index(name)
            lbx[i] = ubx[i] = float(val)
        if x0 is None:
            x0 = Design.from_config(self.cfg)
            if self.neutral:
                x0 = replace(x0, k_l=-(x0.k_r + 2.0))
        nlp = self._nlp
        xv = np.clip(x0.vector(), lbx, ubx)
        args = {"x0": xv, "p": pvec, "lbx": lbx, "ubx": ubx, "lbg": nlp.lbg, "ubg": nlp.ubg}
        if lam_g0 is not None:
            args["lam_g0"] = lam_g0
        if lam_x0 is not None:
            args["lam_x0"] = lam_x0
        t0 = time.perf_counter()
        sol = nlp.solver(**args)
        dt = time.perf_counter() - t0
        st = nlp.solver.stats()
        ret = st.get("return_status", "unknown")
        iterations = int(st.get("iter_count", -1))
        xs = np.array(sol["x"].full()).ravel()
        lam_g = np.array(sol["lam_g"].full()).ravel()
        lam_x = np.array(sol["lam_x"].full()).ravel()
        # CasADi returns lam_p = -d f*/d p (Lagrangian sign); report d f*/d p itself
        lam_p = -np.array(sol["lam_p"].full()).ravel() * F_SCALE
        g = np.array(sol["g"].full()).ravel()
        design = Design.from_vector(xs)
        ev = self.evaluate(design, **overrides)
        if ipopt_succeeded(st) and ev.violations:
            status = Status.FAILED
            reason = (
                f"Ipopt {ret}, but the point violates {len(ev.violations)} rows "
                f"(first: {next(iter(ev.violations))})"
            )
            ret = f"{ret} (but violates {len(ev.violations)} rows)"
        elif ipopt_succeeded(st):
            status, reason = Status.OK, ""
        elif ret == _IPOPT_INFEASIBLE:
            status = Status.INFEASIBLE
            reason = f"Ipopt {ret}: no design within the bounds meets every requirement"
            alone = unattainable_rows(self, pvec, lbx, ubx, ev.violations)
            if alone:  # the rows that decide it, named (physics, not the solver)
                reason = f"{reason}; {explain(self, alone)}"
        else:
            status = Status.FAILED
            reason = f"Ipopt {ret} after {iterations} iterations"
        active, mult, bmult = [], {}, {}
        for k, name in enumerate(self.constraints):
            is_eq = nlp.ubg[k] == nlp.lbg[k]
            if is_eq or g[k] < _ACTIVE_TOL or abs(lam_g[k]) * F_SCALE > 1e-6:
                active.append(name)
                mult[name] = float(-lam_g[k] * F_SCALE)
        for i, name in enumerate(VARIABLES):
            if name in fixed:
                continue
            for side, bound in (("lower", lbx[i]), ("upper", ubx[i])):
                if abs(xs[i] - bound) < _ACTIVE_TOL * max(1.0, abs(bound)):
                    active.append(f"{name} {side}")
                    bmult[f"{name} {side}"] = float(-lam_x[i] * F_SCALE)
        return CodesignResult(
            status=status,
            reason=reason,
            success=status == Status.OK,
            return_status=ret,
            design=design,
            evaluation=ev,
            objective_wh_per_km=float(sol["f"]) * F_SCALE,
            iterations=iterations,
            solve_time_s=dt,
            active=tuple(active),
            multipliers=mult,
            bound_multipliers=bmult,
            sensitivities=dict(zip(PARAMETERS, lam_p.tolist(), strict=True)),
            parameters=pv,
            neutral=self.neutral,
            fixed=tuple(fixed),
            x_raw=xs,
            lam_g_raw=lam_g,
            lam_x_raw=lam_x,
        )


def optimise(
    cfg: Config, scenarios: ScenarioSet | None = None, *, neutral: bool = True, **overrides
) -> CodesignResult:
    """Build the co-design problem and solve it from the config's design (Table 2).

    Parameters
    ----------
    cfg : Config
        Design case; its gear train and DM are the initial guess.
    scenarios : ScenarioSet, optional
        Default the default mix.
    neutral : bool
        Impose ``k_l + k_r + 2 = 0``.
    **overrides : float
        Parameter values, as for :meth:`CodesignProblem.parameter_values`.

    Returns
    -------
    CodesignResult
        The solution.
    """
    return CodesignProblem(cfg, scenarios, neutral=neutral).solve(**overrides)
