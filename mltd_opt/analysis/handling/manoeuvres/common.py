"""What every manoeuvre shares: its result, the input matrix, the linear steer, duty, status."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from mltd_opt.analysis.handling.integrator import Trace, simulator_for
from mltd_opt.analysis.handling.model import car_of
from mltd_opt.case import resolve
from mltd_opt.units import KMH_TO_MPS

__all__ = [
    "HandlingResult",
    "Setup",
    "setup",
    "inputs",
    "linear_steer_rad",
    "dm_duty",
    "status_of",
    "SATURATION_TOL_NM",
    "amplitude_rad",
    "result",
    "run_doc",
    "manoeuvre",
]

#: A target's excess over its actuator limit that counts as the limit binding [N m].
SATURATION_TOL_NM = 1e-6


@dataclass(frozen=True)
class HandlingResult:
    """One manoeuvre's outcome (the ``handling --json`` contract).

    Attributes
    ----------
    manoeuvre, kind, status, reason : str
        Its name, the drivetrain kind, ok / limited / infeasible / failed and why.
    speed_kmh : float
        Entry speed [km/h].
    metrics : dict
        The standard's metrics by name (units in the names).
    dm_duty : dict or None
        ``peak_torque_nm``, ``peak_power_kw``, ``peak_torque_rate_nm_per_s`` of the DM (None
        for kinds without one).
    traces : list of Trace
        The simulated time histories (not in the JSON).
    """

    manoeuvre: str
    kind: str
    status: str
    reason: str
    speed_kmh: float
    metrics: dict
    dm_duty: dict | None
    traces: list = field(default_factory=list, repr=False)

    def to_dict(self) -> dict:
        """The JSON contract (without the traces)."""
        return {
            "manoeuvre": self.manoeuvre,
            "kind": self.kind,
            "status": self.status,
            "reason": self.reason,
            "speed_kmh": self.speed_kmh,
            "metrics": self.metrics,
            "dm_duty": self.dm_duty,
        }


@dataclass(frozen=True)
class Setup:
    """A manoeuvre's case, simulator and entry speed."""

    case: object
    sim: object
    speed_mps: float
    mu: float

    @property
    def car(self):
        """The twin-track model's car numbers."""
        return self.sim.model.car

    @property
    def h(self) -> float:
        """The RK4 step [s]."""
        return self.sim.h

    def times(self, duration_s: float) -> np.ndarray:
        """Sample times of a manoeuvre of ``duration_s`` [s].

        Parameters
        ----------
        duration_s : float
            Its duration [s].

        Returns
        -------
        ndarray
        """
        return self.h * np.arange(int(round(duration_s / self.h)))

    def x0(self):
        """Straight running at the entry speed."""
        return self.sim.model.initial_state(self.speed_mps)

    def run_all(self, ws: list) -> list[Trace]:
        """One run from straight running at the entry speed per input matrix.

        Parameters
        ----------
        ws : list of ndarray
            Input matrices (5, N) of :func:`inputs`.

        Returns
        -------
        list of Trace
            Batched (:meth:`~.integrator.Simulator.run_many`) where there are several.
        """
        x0 = np.tile(np.asarray(self.x0())[:, None], (1, len(ws)))
        return self.sim.run_many(x0, ws) if len(ws) > 1 else [self.sim.run(x0[:, 0], ws[0])]


def setup(cfg, speed_kmh: float, mu: float, *, car=None, tyre=None, step_s=None) -> Setup:
    """The case and simulator of a config at an entry speed (checked against the domain).

    Parameters
    ----------
    cfg : Config or Case
        The design case.
    speed_kmh : float
        Entry speed [km/h].
    mu : float
        Road adhesion mu_p [-].
    car, tyre, step_s : optional
        As :func:`~mltd_opt.analysis.handling.integrator.simulator_for`'s.

    Returns
    -------
    Setup

    Raises
    ------
    ValueError
        With the domain's reason where the speed is outside it (the caller reports
        ``infeasible``).
    """
    case = resolve(cfg)
    v = float(speed_kmh) * KMH_TO_MPS
    why = case.domain.speed_reason(v)
    if why:
        raise ValueError(why)
    if not 0.05 <= mu <= 2.0:
        raise ValueError(f"mu = {mu:g} is outside the valid range [0.05, 2]")
    car = car if car is not None else car_of(case)
    return Setup(case, simulator_for(case, car=car, tyre=tyre, step_s=step_s), v, float(mu))


def inputs(steer_rad, speed_ref_mps, drive, mu, driver=0.0) -> np.ndarray:
    """The input matrix (5, N) of steer, speed reference, drive mode, mu and driver flag.

    Parameters
    ----------
    steer_rad : array (N,)
        Road-wheel steer [rad].
    speed_ref_mps : float or array
        Speed reference [m/s].
    drive : float or array
        Drive mode (1 hold the speed, 0 coast).
    mu : float or array
        Road adhesion mu_p [-].
    driver : float or array
        1 where the path-following driver steers.

    Returns
    -------
    ndarray (5, N)
    """
    steer = np.asarray(steer_rad, float)
    n = steer.size
    return np.vstack(
        [steer, np.broadcast_to(speed_ref_mps, n), np.broadcast_to(drive, n),
         np.broadcast_to(mu, n), np.broadcast_to(driver, n)]
    ).astype(float)  # fmt: skip


def linear_steer_rad(car, speed_mps: float, ay_mps2: float) -> float:
    """Road-wheel steer of the car's linear bicycle for a steady a_y at a speed [rad].

    delta = (L + K u^2) a_y / u^2 with K = m/L (l_r/C_f - l_f/C_r) (axle stiffnesses).

    Parameters
    ----------
    car : Car
        The car's numbers.
    speed_mps : float
        Speed [m/s].
    ay_mps2 : float
        Lateral acceleration [m/s^2].

    Returns
    -------
    float
        Steer [rad].
    """
    L = car.wheelbase
    k = car.m / L * (car.l_r / car.c_f - car.l_f / car.c_r)
    return (L + k * speed_mps**2) * ay_mps2 / speed_mps**2


def dm_duty(case, traces: list[Trace]) -> dict | None:
    """Peak DM torque [N m], mechanical power [kW] and torque rate [N m/s] over the traces.

    Parameters
    ----------
    case : Case
        The resolved config.
    traces : list of Trace
        The simulated runs.

    Returns
    -------
    dict or None
        None for a kind without a DM.
    """
    if case.drivetrain.kind != "mltd":
        return None
    tq = max(float(np.max(np.abs(tr.output("dm_torque")))) for tr in traces)
    pw = max(float(np.max(np.abs(tr.output("dm_torque") * tr.output("dm_speed")))) for tr in traces)
    rate = max(float(np.max(np.abs(tr.output("dm_torque_rate")))) for tr in traces)
    return {"peak_torque_nm": tq, "peak_power_kw": pw / 1e3, "peak_torque_rate_nm_per_s": rate}


def status_of(setup_: Setup, traces: list[Trace]) -> tuple[str, str]:
    """(status, reason) of simulated traces: failed if not finite, limited if a limit bound.

    A limit binds where an actuator's target exceeded its limit (the kind's limit rows:
    machine envelopes, brake and clutch capacities) or a wheel lifted off.

    Parameters
    ----------
    setup_ : Setup
        The manoeuvre's setup.
    traces : list of Trace
        The simulated runs.

    Returns
    -------
    tuple of str
    """
    from mltd_opt.analysis.handling.actuators import CHANNEL_ROWS

    for tr in traces:
        if not (np.all(np.isfinite(tr.x)) and np.all(np.isfinite(tr.y))):
            return "failed", "the integration left the finite numbers (reduce handling.step_s)"
    h = setup_.h
    reasons = []
    runs = f" (summed over {len(traces)} runs)" if len(traces) > 1 else ""
    clipped: dict[str, float] = {}
    for k, rows in enumerate(CHANNEL_ROWS[setup_.case.drivetrain.kind]):
        for bound, row in zip(("hi", "lo"), rows, strict=True):
            out = f"saturated_{bound}_{k}"
            sat = sum(float(np.sum(tr.output(out) > SATURATION_TOL_NM)) * h for tr in traces)
            if sat > 0:
                clipped[row] = clipped.get(row, 0.0) + sat
    for row, sat in clipped.items():
        reasons.append(f"{row} clipped the commanded torque for {sat:.3f} s{runs}")
    lift = sum(float(np.sum(tr.output("fz_min") <= 10.0)) * h for tr in traces)
    if lift > 0:
        reasons.append(f"a wheel lifted off for {lift:.3f} s{runs}")
    return ("limited", "; ".join(reasons)) if reasons else ("ok", "")


def finite_or_none(x: float):
    """``x`` as a float, or None where it is NaN or infinite (JSON null)."""
    x = float(x)
    return x if math.isfinite(x) else None


def amplitude_rad(s: Setup, steer_deg: float | None, ay_mps2: float) -> float:
    """A road-wheel amplitude [rad]: ``steer_deg``, else the linear steer for ``ay_mps2``.

    Parameters
    ----------
    s : Setup
        The manoeuvre's setup (its car and entry speed).
    steer_deg : float or None
        The amplitude asked for [deg].
    ay_mps2 : float
        The default's steady lateral acceleration [m/s^2] (:func:`linear_steer_rad`).

    Returns
    -------
    float
    """
    if steer_deg is not None:
        return math.radians(steer_deg)
    return linear_steer_rad(s.car, s.speed_mps, ay_mps2)


def result(
    name: str, s: Setup, speed_kmh: float, traces: list, measure=None, notes=(), always=None
):
    """A manoeuvre's :class:`HandlingResult` from its traces.

    Parameters
    ----------
    name : str
        The manoeuvre.
    s : Setup
        Its setup.
    speed_kmh : float
        Entry speed [km/h] (reported).
    traces : list of Trace
        The runs the status (:func:`status_of`) and the DM's duty (:func:`dm_duty`) are over.
    measure : callable, optional
        ``measure() -> (metrics, notes)``, called unless the integration failed.
    notes : sequence of str
        Further reasons, always joined to the status's.
    always : dict, optional
        Metrics reported whatever the status (after the measured ones).

    Returns
    -------
    HandlingResult
    """
    status, reason = status_of(s, traces)
    m, more = measure() if measure is not None and status != "failed" else ({}, ())
    m = m | (always or {})
    reason = "; ".join(x for x in (reason, *more, *notes) if x)
    return HandlingResult(
        name, s.case.drivetrain.kind, status, reason, float(speed_kmh), m,
        dm_duty(s.case, traces), list(traces),
    )  # fmt: skip


_RUN_DOC = """{summary}

    Parameters
    ----------
    cfg : Config or Case
        The design case.{name}
    speed_kmh : float
        {speed}
    steer_deg : float, optional
        {steer}
    mu : float
        {mu}
    **kw : object
        ``car``, ``tyre``, ``step_s`` passed to :func:`~.common.setup` (tests).

    Returns
    -------
    HandlingResult{returns}
    """


def run_doc(summary: str, *, steer: str, speed="Entry speed [km/h].", mu="", returns="", name=""):
    """A decorator giving a manoeuvre's ``run(cfg, speed_kmh, steer_deg, mu, **kw)`` its docstring.

    Parameters
    ----------
    summary : str
        The first line.
    steer : str
        What ``steer_deg`` is.
    speed : str
        What ``speed_kmh`` is.
    mu : str
        A note after "Road adhesion mu_p [-]".
    returns : str
        A note on the result.
    name : str
        Documents a ``name`` argument (the runner's).

    Returns
    -------
    callable
    """
    text = _RUN_DOC.format(
        summary=summary,
        steer=steer,
        speed=speed,
        mu=f"Road adhesion mu_p [-]{' ' + mu if mu else ''}.",
        returns=f"\n        {returns}" if returns else "",
        name=f"\n    name : str\n        {name}" if name else "",
    )

    def decorate(fn):
        fn.__doc__ = text
        return fn

    return decorate


def manoeuvre(summary: str, *, steer: str, speed="Entry speed [km/h].", mu="", returns=""):
    """A decorator making a manoeuvre's ``run(cfg, speed_kmh, steer_deg, mu, **kw)`` from its
    body ``body(s, speed_kmh, steer_deg)``, ``s`` the run's :func:`setup` (one per run), with
    :func:`run_doc`'s docstring.

    Parameters
    ----------
    summary, steer, speed, mu, returns : str
        As :func:`run_doc`'s.

    Returns
    -------
    callable
    """
    doc = run_doc(summary, steer=steer, speed=speed, mu=mu, returns=returns)

    def decorate(body):
        def run(
            cfg, speed_kmh: float = 80.0, steer_deg: float | None = None, mu: float = 1.0, **kw
        ):
            return body(setup(cfg, speed_kmh, mu, **kw), speed_kmh, steer_deg)

        run.__module__, run.__name__, run.__qualname__ = body.__module__, "run", "run"
        return doc(run)

    return decorate
