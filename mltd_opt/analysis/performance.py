"""Longitudinal performance of a front-wheel-drive car: acceleration, gradeability, top speed.

One model, used by the co-design NLP, by the powertrain's driving performance (Fig 18,
:func:`mltd_opt.analysis.powertrain.driving_performance`), by the case's top speed and by every
reported number (:class:`LongitudinalDrive`; :meth:`LongitudinalDrive.of_case` builds it for
any drivetrain kind: the MLTD through its gear train with its DM, the other kinds through their
straight-drive machine, r_m and eta_t, with no DM):

* **Drive force** in straight driving (``zeta = 0``): the MLTD's straight operating point is
  linear in the tractive force ``F`` (:func:`straight_point_per_newton`: ``T_m' = a_m F``,
  ``T_dm = a_dm F``), so the largest ``F`` the machines deliver is
  ``min(T_m,max(omega_m)/|a_m|, T_dm,max(omega_dm)/|a_dm|)``. For a neutral train ``a_dm = 0``:
  the DM adds no drive torque and only M limits; a non-neutral train must drive with the DM,
  whose envelope then limits too. Envelopes ``min(T_peak, P/|omega|)``
  (:meth:`mltd_opt.machines.ElectricMachine.max_torque_nm`).
* **Battery**: ``F v <= eta_t eta_e P_b,max(SOC)`` with the pack's discharge power limit
  (:func:`mltd_opt.battery.max_discharge_power_w`) at a stated SOC (default 0.2, the low end
  of the co-design's SOC window: the worst case) and a stated electrical-to-shaft efficiency
  ``eta_e = 0.85`` of the machines and inverters at full load (a lower bound of the Leaf
  map's full-load efficiency). For the paper's pack (96s18p, 581 kW at SOC 0.2) it never
  binds against M's 80 kW.
* **Traction** (front axle, FWD): with the front axle load ``W_f = (W l_r cos(theta) -
  F h_g)/L`` (load transfer of the tractive force at the ground; rolling resistance and drag
  moments neglected), ``F <= mu W_f`` gives ``F <= mu W l_r cos(theta)/(L + mu h_g)``
  (:func:`front_axle_traction_limit_n`): 7.83 kN at mu 1.1 and 5.98 kN at mu 0.8 for the
  paper's car, against Table 2's launch thrust ``280 x 7.94 x 0.97/0.33 = 6.54 kN``.
* **Road loads** (eq 24) and the **equivalent mass** ``m_eq = m + 4 J_w/R_w^2 + J_m
  (r_m/R_w)^2`` (:func:`equivalent_mass_kg`): wheel and tyre ``J_w = 0.9 kg m^2`` each (a 16"
  steel wheel with a 205/55 R16 tyre, 0.8-1.0 kg m^2), M's rotor ``J_m = 0.05 kg m^2`` (an
  80 kW interior-PM rotor). Assumed typical values: the wheel term is the ``1.04`` of
  Wong's / Gillespie's mass factor ``1.04 + 0.0025 xi^2`` (Wong, Theory of Ground Vehicles,
  eq 3.x; Gillespie, Fundamentals of Vehicle Dynamics, eq 2-12), whose ``0.0025 xi^2``
  engine term (0.44 kg m^2 of crank and flywheel here) is replaced by the much lighter
  rotor; gear and DM inertias are neglected. Table 2: ``m_eq = 1.039 m``.

Acceleration times: :meth:`LongitudinalDrive.acceleration_time_s` integrates
``m_eq dv/dt = F_net(v)`` with :func:`scipy.integrate.solve_ivp` and events at the target
speeds (the reference); :meth:`LongitudinalDrive.acceleration_time_quadrature_s` is the
smooth surrogate of the NLP, ``t = int m_eq/F_net dv`` by Gauss-Legendre on a fixed speed
grid with a p-norm smooth minimum of the limits (never above the true minimum, so the
surrogate is conservative: never faster than the integration; within 0.5 % of it, tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import mltd_opt.numeric as mnp
from mltd_opt.analysis.straight_drive import (
    StraightTrain,
    front_axle_traction_limit_n,
    grade_pct_from_force,
    launch_traction_grade_pct,
    straight_drive_motor,
    straight_point_per_newton,
)
from mltd_opt.machines import ElectricMachine
from mltd_opt.vehicle import road_loads

__all__ = [
    "WHEEL_INERTIA_KGM2",
    "ROTOR_INERTIA_KGM2",
    "ELECTRIC_EFFICIENCY",
    "SMOOTH_P",
    "equivalent_mass_kg",
    "front_axle_traction_limit_n",
    "launch_traction_grade_pct",
    "straight_point_per_newton",
    "grade_pct_from_force",
    "LongitudinalDrive",
    "StraightTrain",
    "straight_drive_motor",
    "LOW_SOC",
    "battery_limit_w",
    "straight_requirement_rows",
]

WHEEL_INERTIA_KGM2 = 0.9
"""Polar inertia of one wheel with its tyre [kg m^2] (assumed typical, 16" wheel)."""
ROTOR_INERTIA_KGM2 = 0.05
"""Polar inertia of M's rotor [kg m^2] (assumed typical, 80 kW interior-PM machine)."""
ELECTRIC_EFFICIENCY = 0.85
"""Electrical-to-shaft efficiency of the machines and inverters at full load [-] (bound)."""
SMOOTH_P = 32
"""Exponent of the p-norm smooth minimum of the drive limits in the NLP surrogate [-]."""
LOW_SOC = 0.2
"""The SOC of the battery's discharge power limit in :meth:`LongitudinalDrive.of_case` [-]
(the low end of the co-design's SOC window: the worst case)."""
_GAUSS = np.polynomial.legendre.leggauss(4)


def equivalent_mass_kg(
    veh, r_m, wheel_inertia_kgm2=WHEEL_INERTIA_KGM2, rotor_inertia_kgm2=ROTOR_INERTIA_KGM2
):
    """Translational equivalent mass ``m + 4 J_w/R_w^2 + J_m (r_m/R_w)^2`` [kg].

    Parameters
    ----------
    veh : Vehicle
        Mass [kg] and wheel radius [m].
    r_m : float or casadi.SX
        Motor reduction [-].
    wheel_inertia_kgm2, rotor_inertia_kgm2 : float
        Inertia of one wheel with tyre and of M's rotor [kg m^2].

    Returns
    -------
    float or casadi.SX
        m_eq [kg].
    """
    rw2 = veh.wheel_radius_m**2
    return veh.mass_kg + (4.0 * wheel_inertia_kgm2 + rotor_inertia_kgm2 * r_m**2) / rw2


@dataclass(frozen=True)
class LongitudinalDrive:
    """Straight-line performance of one design (numeric; see the module docstring).

    Parameters
    ----------
    veh : Vehicle
        The vehicle.
    gear : GearRatios or GearTrain
        ``k_r``, ``k_l``, ``r_m``, ``eta_t`` (floats, or CasADi symbols for the surrogate).
    motor : ElectricMachine
        Traction motor M (or the drivetrain's straight-drive machine).
    dm : ElectricMachine or None
        Distributing motor (its torque limits only a non-neutral train, its speed the top
        speed); None for a drivetrain without one.
    battery_power_w : float
        Pack discharge power limit at the stated SOC [W].
    mu : float
        Peak adhesion of the traction limit [-].
    electric_efficiency : float
        Electrical-to-shaft efficiency at full load [-].
    wheel_inertia_kgm2, rotor_inertia_kgm2 : float
        Inertias [kg m^2].
    """

    veh: Any
    gear: Any
    motor: ElectricMachine
    dm: ElectricMachine | None
    battery_power_w: float
    mu: float = 1.1
    electric_efficiency: float = ELECTRIC_EFFICIENCY
    wheel_inertia_kgm2: float = WHEEL_INERTIA_KGM2
    rotor_inertia_kgm2: float = ROTOR_INERTIA_KGM2
    _cache: dict = field(default_factory=dict, repr=False, compare=False)

    @classmethod
    def of_case(cls, cfg, *, motor=None, mu: float = 1.1, soc=LOW_SOC) -> LongitudinalDrive:
        """The straight-line drive of a resolved case, for any drivetrain kind.

        Parameters
        ----------
        cfg : Config or Case
            Design case (:func:`mltd_opt.case.resolve`): its vehicle, drivetrain and battery.
        motor : ElectricMachine, optional
            Override the straight-drive machine (default :func:`straight_drive_motor`).
        mu : float
            Peak adhesion of the traction limit [-].
        soc : float or tuple of float
            SOC of the battery's discharge power limit (:func:`battery_limit_w`).

        Returns
        -------
        LongitudinalDrive
            With a DM the config's gear train and the DM; else a :class:`StraightTrain` of
            the drivetrain's r_m and eta_t and no DM.
        """
        from mltd_opt.case import resolve

        case = resolve(cfg)
        return cls.of_drivetrain(
            case.vehicle,
            case.drivetrain,
            case.config.gear_train,
            battery_limit_w(case.battery, soc),
            motor=motor,
            mu=mu,
        )

    @classmethod
    def of_drivetrain(
        cls, veh, dt, gear_train, battery_power_w, *, motor=None, mu: float = 1.1
    ) -> LongitudinalDrive:
        """The straight-line drive of a vehicle and a drivetrain (:meth:`of_case`'s parts).

        Parameters
        ----------
        veh : Vehicle
            The vehicle (its fields may be arrays, one value per design).
        dt : Drivetrain
            The drivetrain with its machines (its numbers may be arrays too).
        gear_train : GearTrain or None
            Its gear train (read where it has a DM).
        battery_power_w : float
            Pack discharge power limit [W].
        motor : ElectricMachine, optional
            Override the straight-drive machine (default :func:`straight_drive_motor`).
        mu : float
            Peak adhesion of the traction limit [-].

        Returns
        -------
        LongitudinalDrive
            As :meth:`of_case`.
        """
        dm = dt.electric_machines.get("dm")
        gear = gear_train if dm is not None else StraightTrain(dt.r_m, dt.eta_t)
        motor = straight_drive_motor(dt) if motor is None else motor
        return cls(veh, gear, motor, dm, battery_power_w, mu)

    @property
    def equivalent_mass_kg(self):
        """m_eq [kg] (:func:`equivalent_mass_kg`)."""
        return equivalent_mass_kg(
            self.veh, self.gear.r_m, self.wheel_inertia_kgm2, self.rotor_inertia_kgm2
        )

    def force_limits_n(self, speed_mps, grade_rad=0.0) -> dict:
        """Every limit on the tractive force at a speed in straight driving [N].

        Parameters
        ----------
        speed_mps : float or array
            Speed [m/s] (>= 0).
        grade_rad : float
            Road grade [rad] (for the traction limit).

        Returns
        -------
        dict
            ``M``, ``DM`` (inf for a neutral train), ``battery`` (inf at standstill) and
            ``traction`` [N]; M and DM are zero above their top speeds.
        """
        v = np.asarray(speed_mps, float)
        a_m, a_dm, w_m, w_dm = (
            np.asarray(q, float) for q in straight_point_per_newton(self.gear, self.veh, v)
        )
        with np.errstate(divide="ignore", invalid="ignore"):
            f_m = np.asarray(self.motor.max_torque_nm(w_m), float) / np.abs(a_m)
            if self.dm is None:
                f_dm = np.full(np.shape(f_m), np.inf)
            else:
                dm_t = np.asarray(self.dm.max_torque_nm(w_dm), float)
                f_dm = np.where(np.abs(a_dm) < 1e-12, np.inf, dm_t / np.abs(a_dm))
            p = self.gear.eta_t * self.electric_efficiency * self.battery_power_w
            f_b = np.where(v > 0, p / v, np.inf)
        f_t = front_axle_traction_limit_n(self.veh, self.mu, grade_rad) + 0.0 * v
        return {"M": f_m, "DM": f_dm, "battery": f_b, "traction": f_t}

    def force_available_n(self, speed_mps, grade_rad=0.0):
        """Largest tractive force in straight driving: the least of :meth:`force_limits_n` [N].

        Parameters
        ----------
        speed_mps : float or array
            Speed [m/s].
        grade_rad : float
            Road grade [rad].

        Returns
        -------
        float or ndarray
            F_avail [N].
        """
        lim = self.force_limits_n(speed_mps, grade_rad)
        out = np.minimum.reduce(np.broadcast_arrays(*(np.asarray(x, float) for x in lim.values())))
        return float(out) if np.ndim(out) == 0 else out

    def limiting(self, speed_mps, grade_rad=0.0) -> str:
        """Name of the limit that sets the force at one speed (``M``, ``DM``, ...).

        Parameters
        ----------
        speed_mps : float
            Speed [m/s].
        grade_rad : float
            Road grade [rad].

        Returns
        -------
        str
        """
        lim = self.force_limits_n(speed_mps, grade_rad)
        return min(lim, key=lambda k: float(lim[k]))

    def net_force_n(self, speed_mps):
        """F_avail - road loads on the flat [N].

        Parameters
        ----------
        speed_mps : float or array
            Speed [m/s].

        Returns
        -------
        float or ndarray
        """
        return self.force_available_n(speed_mps) - np.asarray(
            road_loads(self.veh, speed_mps, 0.0, 0.0).tractive, float
        )

    def acceleration_time_s(self, v0_kmh: float, v1_kmh: float) -> float:
        """Full-load time from ``v0`` to ``v1``: ``m_eq dv/dt = F_net(v)`` by solve_ivp [s].

        Parameters
        ----------
        v0_kmh, v1_kmh : float
            Start and end speed [km/h].

        Returns
        -------
        float
            The time [s]; inf if the car cannot reach ``v1``.
        """
        key = ("t", v0_kmh, v1_kmh)
        if key in self._cache:
            return self._cache[key]
        m_eq = float(self.equivalent_mass_kg)
        v0, v1 = v0_kmh / 3.6, v1_kmh / 3.6

        def rhs(t, y):
            return [float(self.net_force_n(y[0])) / m_eq]

        def reach(t, y):
            return y[0] - v1

        reach.terminal = True
        from scipy.integrate import solve_ivp  # imported where used: the CLI's start-up

        sol = solve_ivp(rhs, (0.0, 600.0), [v0], events=reach, rtol=1e-9, atol=1e-9, max_step=0.5)
        t = float(sol.t_events[0][0]) if sol.t_events[0].size else math.inf
        self._cache[key] = t
        return t

    def acceleration_time_quadrature_s(self, v0_kmh: float, v1_kmh: float, segments: int = 12):
        """Smooth surrogate of :meth:`acceleration_time_s`: ``int m_eq/F_net dv`` [s].

        Gauss-Legendre (4 points) on ``segments`` equal speed intervals; the limits combine
        in a p-norm smooth minimum ``F = 1/||(|a_m|/T_peak, |a_m| omega_m/P_m, |a_dm|/T_dm,
        |a_dm| omega_dm/P_dm, 1/F_trac, v/(eta P_b))||_p`` (:data:`SMOOTH_P`), never above
        the true minimum. Works on CasADi symbols (the gear ratios and the DM scales); M's
        and the DM's top speeds are not modelled here (the top-speed requirement keeps them
        above the end speed).

        Parameters
        ----------
        v0_kmh, v1_kmh : float
            Start and end speed [km/h].
        segments : int
            Number of speed intervals.

        Returns
        -------
        float or casadi.SX
            The time [s].
        """
        g, gw = _GAUSS
        edges = np.linspace(v0_kmh / 3.6, v1_kmh / 3.6, segments + 1)
        nodes = np.concatenate(
            [0.5 * (b - a) * g + 0.5 * (a + b) for a, b in zip(edges[:-1], edges[1:], strict=True)]
        )
        wts = np.concatenate(
            [0.5 * (b - a) * gw for a, b in zip(edges[:-1], edges[1:], strict=True)]
        )
        f = self.smooth_force_n(nodes)
        loads = np.asarray(road_loads(self.veh, nodes, 0.0, 0.0).tractive, float)
        m_eq = self.equivalent_mass_kg
        total = 0.0
        for k in range(nodes.size):
            total = total + wts[k] * m_eq / (f[k] - loads[k])
        return total

    def smooth_force_n(self, nodes) -> list:
        """The p-norm smooth minimum of the drive limits at fixed speeds [N] (one per node).

        Parameters
        ----------
        nodes : ndarray
            Speeds [m/s] (> 0).

        Returns
        -------
        list
            Floats or CasADi expressions, one per node.
        """
        p = SMOOTH_P
        m, dm = self.motor, self.dm
        f_t = float(front_axle_traction_limit_n(self.veh, self.mu))
        p_b = self.gear.eta_t * self.electric_efficiency * self.battery_power_w
        out = []
        for v in nodes:
            a_m, a_dm, w_m, w_dm = straight_point_per_newton(self.gear, self.veh, float(v))
            terms = (
                a_m / m.peak_torque_nm,
                a_m * w_m / m.rated_power_w,
                a_dm / dm.peak_torque_nm,
                a_dm * w_dm / dm.rated_power_w,
                1.0 / f_t,
                float(v) / p_b,
            )
            s = 0.0
            for t in terms:
                s = s + t**p
            out.append(s ** (-1.0 / p))
        return out

    def gradeability_pct(self, speed_mps: float) -> float:
        """Steepest grade held at ``speed_mps`` with the available force [%] (0 if none).

        The traction limit is taken at that grade (a fixed point, solved by bracketing).

        Parameters
        ----------
        speed_mps : float
            The steady climbing speed [m/s].

        Returns
        -------
        float
            Gradeability [%]: 0 where the flat road is not held, at most tan(60 deg).
        """

        def surplus(theta):
            f = self.force_available_n(speed_mps, theta)
            return f - float(road_loads(self.veh, speed_mps, 0.0, theta).tractive)

        hi = math.radians(60)
        if surplus(0.0) < 0:
            return 0.0
        if surplus(hi) > 0:
            return 100 * math.tan(hi)
        from scipy.optimize import brentq  # imported where used: the CLI's start-up

        return 100 * math.tan(brentq(surplus, 0.0, hi, xtol=1e-12))

    def speed_caps_mps(self) -> tuple[float, float]:
        """The road speeds at M's and at the DM's top speed in straight driving [m/s].

        Returns
        -------
        tuple of float
            (v at M's top speed, v at the DM's; inf without a DM or where it stands still).
        """
        _, _, w_m1, w_dm1 = (
            abs(float(q)) for q in straight_point_per_newton(self.gear, self.veh, 1.0)
        )
        v_m = self.motor.max_speed_radps / w_m1
        has_dm = self.dm is not None and w_dm1 > 0
        return v_m, self.dm.max_speed_radps / w_dm1 if has_dm else math.inf

    def top_speed(self) -> tuple[float, str]:
        """Top speed on the flat [km/h] and what sets it (``M speed``, ``DM speed``, a force).

        Returns
        -------
        tuple
            ``(top speed [km/h], limit name)``.
        """
        v_m, v_dm = self.speed_caps_mps()
        v_cap = min(v_m, v_dm) * (1 - 1e-9)  # the envelopes are read just below it
        if self.net_force_n(v_cap) > 0:  # the machine's top speed itself
            return 3.6 * min(v_m, v_dm), ("M speed" if v_m <= v_dm else "DM speed")
        from scipy.optimize import brentq

        v = brentq(lambda x: float(self.net_force_n(x)), 1.0, v_cap, xtol=1e-10)
        return 3.6 * v, f"{self.limiting(v)} force (road load)"

    def top_speed_per_point(self) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`top_speed` of many designs at once: the drive's fields are arrays, one value
        per point (the vehicle's, the gear's, the machines' envelopes, the battery's).

        The same model and the same decisions as :meth:`top_speed` elementwise: the machines'
        top speed where the surplus is still positive just below it, else the root of the
        surplus on [1 m/s, that speed], found by bisection (the surplus falls with speed:
        every envelope is non-increasing, the road load increasing) to 1e-12 m/s, inside
        brentq's ``xtol = 1e-10`` of :meth:`top_speed`.

        Returns
        -------
        tuple of ndarray
            ``(top speed [km/h], limit name)`` per point (the names as :meth:`top_speed`'s).
        """
        per_newton = straight_point_per_newton(self.gear, self.veh, 1.0)
        _, _, w_m1, w_dm1 = (np.abs(np.asarray(q, float)) for q in per_newton)
        with np.errstate(divide="ignore", invalid="ignore"):
            v_m = np.asarray(self.motor.max_speed_radps, float) / w_m1
            if self.dm is None:
                v_dm = np.full(np.shape(v_m), np.inf)
            else:
                w_dm = np.asarray(self.dm.max_speed_radps, float)
                v_dm = np.where(w_dm1 > 0, w_dm / np.where(w_dm1 > 0, w_dm1, 1.0), np.inf)
        v_lim = np.minimum(v_m, v_dm)
        v_cap = v_lim * (1 - 1e-9)
        net_cap = np.asarray(self.net_force_n(v_cap), float)
        v_lim, v_cap, v_m, v_dm, net_cap = np.broadcast_arrays(v_lim, v_cap, v_m, v_dm, net_cap)
        top = v_lim.copy()
        names = np.where(v_m <= v_dm, "M speed", "DM speed").astype(object)
        road = ~(net_cap > 0)
        if road.any():
            lo, hi = np.ones(v_cap.shape), v_cap.copy()
            for _ in range(200):  # each halves the bracket: ~50 reach 1e-12 m/s
                mid = 0.5 * (lo + hi)
                up = np.asarray(self.net_force_n(mid), float) > 0
                lo, hi = np.where(up, mid, lo), np.where(up, hi, mid)
                if np.all((hi - lo)[road] <= 1e-12):
                    break
            lim = self.force_limits_n(hi)
            keys = list(lim)
            table = np.stack([np.broadcast_to(np.asarray(lim[k], float), hi.shape) for k in keys])
            which = np.argmin(table, axis=0)
            top = np.where(road, hi, top)
            for j, k in enumerate(keys):
                names[road & (which == j)] = f"{k} force (road load)"
        return 3.6 * top, names


def battery_limit_w(pack, soc) -> float:
    """The pack's discharge power limit at a SOC, or at the low end of a SOC window [W].

    Parameters
    ----------
    pack : BatteryPack
        The battery.
    soc : float or tuple of float
        A SOC, or a window ``(low, high)`` (its low end is the worst case).

    Returns
    -------
    float
        :func:`mltd_opt.battery.max_discharge_power_w` there [W].
    """
    from mltd_opt.battery import max_discharge_power_w  # scipy's import: where used

    s = min(soc) if isinstance(soc, tuple) else soc
    return float(max_discharge_power_w(pack, s))


def straight_requirement_rows(drive: LongitudinalDrive, speed_mps, grade_pct, speed_rows: bool):
    """Rows ``>= 0`` iff the straight drive holds ``speed_mps`` on ``grade_pct`` [-].

    One row per limit of :meth:`LongitudinalDrive.force_limits_n` at the tractive force of
    eq 24 (a_x = 0): M's and the DM's torque and power (``1 - (T/T_peak)^2``,
    ``1 - (T omega/P)^2``; the DM's torque is zero for a neutral train), optionally their
    speeds, the front-axle traction ``1 - F/F_trac`` and the battery ``1 - F v/(eta P_b)``.
    At a float speed of 0 (a launch) the power and speed rows are dropped (trivially met).
    Works on CasADi symbols: the NLP's rows and the numeric gradeability are one model.

    Parameters
    ----------
    drive : LongitudinalDrive
        The drive (floats or CasADi symbols).
    speed_mps : float or casadi.SX
        Speed [m/s].
    grade_pct : float or casadi.SX
        Grade [%].
    speed_rows : bool
        Include the machines' speed rows.

    Returns
    -------
    list of tuple
        ``(name, row)``: names ``M torque``, ``M power``, ``M speed``, ``DM ...``,
        ``traction``, ``battery``.
    """
    veh = drive.veh
    theta = mnp.arctan(grade_pct / 100.0)
    f = road_loads(veh, speed_mps, 0.0, theta).tractive
    a_m, a_dm, w_m, w_dm = straight_point_per_newton(drive.gear, veh, speed_mps)
    launch = isinstance(speed_mps, float | int) and speed_mps == 0
    out = []
    for tag, mach, a, w in (("M", drive.motor, a_m, w_m), ("DM", drive.dm, a_dm, w_dm)):
        t_row, p_row, s_row = mach.envelope_constraints(a * f, w)
        out.append((f"{tag} torque", t_row))
        if not launch:
            out.append((f"{tag} power", p_row))
            if speed_rows:
                out.append((f"{tag} speed", s_row))
    out.append(("traction", 1.0 - f / front_axle_traction_limit_n(veh, drive.mu, theta)))
    if not launch:
        p_b = drive.gear.eta_t * drive.electric_efficiency * drive.battery_power_w
        out.append(("battery", 1.0 - f * speed_mps / p_b))
    return out
