"""Every drivetrain kind's actuators in time: a first-order lag plus a rate limit, within limits.

Each kind has up to three actuator torques (states of the twin-track model). The yaw and speed
controllers ask for a total front wheel torque T_w and a difference dT = T_wr - T_wl; the kind
turns them into its actuators' targets, each target is clipped to the actuator's limit (the
same envelopes and capacities its steady-state ``limit_rows`` use: a machine's
``max_torque_nm(omega)``, ``brake_torque_max_nm``, ``clutch_torque_capacity_nm``), and the
torque follows the clipped target with dT/dt = clip((target - T)/tau, -rate, rate) (the lag
and rate of ``[handling]``). The wheel torques are those the actuators' *actual* torques give.

* ``mltd``: M and the DM; the targets are the machine torques of the commanded wheel torques
  by the drivetrain's own relation, the one the steady analyses' operating point uses
  (:meth:`~mltd_opt.drivetrain.mltd.MLTDDrivetrain.wheel_operating_point`, with the gear
  train's loss model: the mesh losses' power-flow switching included), and the wheel torques
  are that relation inverted at the actual machine torques and wheel spins (chord steps).
* ``open_differential``: M only; equal wheel torques, no yaw moment.
* ``brake_tv``: M and two front brakes; the brake on the side the torque leaves applies dT,
  M makes up the drive torque (T_wl = eta_t r_m T_m/2 - T_bl, ...).
* ``clutch_tvd``: two clutch torques (M holds the drum speed and supplies their sum); a clutch
  passes torque only from the faster drum to a slower wheel: the delivered torque is the
  clutch's torque times tanh(slip/0.1 rad/s), the slip taken between the drum and the wheel's
  free-rolling speed (as the steady model's ``clutch_slip_*`` rows, on kinematic speeds).
* ``twin_motor``: two motors, each wheel's torque eta_t r_m T_mi.
"""

from __future__ import annotations

import casadi as ca

import mltd_opt.numeric as mnp
from mltd_opt.drivetrain import mltd as _mltd
from mltd_opt.generated import clutch_tvd as _cl

__all__ = ["Actuators", "actuators_for", "CHANNEL_ROWS"]

_CLUTCH_SLIP_WIDTH = 0.1  # rad/s: width of the clutch's smooth slip direction

#: Chord steps of the MLTD's wheel torques from its machine torques (see
#: :meth:`Actuators._mltd_wheel_torques`).
INVERSE_STEPS = 2

#: The limit rows of each kind's actuator channels, (upper, lower) bound, for the ``limited``
#: reason: a clutch's lower bound 0 is its slip direction (it cannot brake its wheel).
CHANNEL_ROWS = {
    "mltd": (("m_torque", "m_torque"), ("dm_torque", "dm_torque")),
    "open_differential": (("m_torque", "m_torque"),),
    "brake_tv": (
        ("m_torque", "m_torque"),
        ("brake_torque_left", "brake_torque_left"),
        ("brake_torque_right", "brake_torque_right"),
    ),
    "clutch_tvd": (
        ("clutch_capacity_left", "clutch_slip_left"),
        ("clutch_capacity_right", "clutch_slip_right"),
    ),
    "twin_motor": (("m_left_torque", "m_left_torque"), ("m_right_torque", "m_right_torque")),
}


def _lag(state, target, lo, hi, tau, rate):
    """Rate of a lagged, rate-limited torque and the target's excess over (hi, lo)."""
    clipped = mnp.fmin(mnp.fmax(target, lo), hi)
    excess = (mnp.fmax(target - hi, 0.0), mnp.fmax(lo - target, 0.0))
    return mnp.fmin(mnp.fmax((clipped - state) / tau, -rate), rate), excess


class Actuators:
    """The actuators of one drivetrain (see the module docstring).

    Parameters
    ----------
    drivetrain : mltd_opt.drivetrain.Drivetrain
        The case's drivetrain.
    handling : mltd_opt.config_handling.Handling
        Lags and rate limits.
    """

    def __init__(self, drivetrain, handling):
        self.dt = drivetrain
        self.kind = drivetrain.kind
        self.h = handling
        self.rows = CHANNEL_ROWS[self.kind]
        h = handling
        m = (h.machine_time_constant_s, h.machine_torque_rate_nm_per_s)
        b = (h.brake_time_constant_s, h.brake_torque_rate_nm_per_s)
        c = (h.clutch_time_constant_s, h.clutch_torque_rate_nm_per_s)
        self.lags = {
            "mltd": (m, m),
            "open_differential": (m,),
            "brake_tv": (m, b, b),
            "clutch_tvd": (c, c),
            "twin_motor": (m, m),
        }[self.kind]
        if self.kind == "mltd":
            g = drivetrain.gear
            # d(T_wl, T_wr)/d(T_m, T_dm) of eqs 15-16 times eta_t: the inverse's fixed slope
            self._slope = [
                [float(f(*e, g.r_m, g.k_r, g.k_l)) * drivetrain.eta_t for e in ((1, 0), (0, 1))]
                for f in (_mltd._g.wheel_torque_left, _mltd._g.wheel_torque_right)
            ]
            self._machines = _machine_torques_function(drivetrain)

    @property
    def has_dm(self) -> bool:
        """Whether the kind carries the MLTD's distributing motor."""
        return self.kind == "mltd"

    def _targets(self, t_w, d_t, w_l, w_r):
        """Targets and (lo, hi) limits of the channels for T_w, dT at wheel speeds (and,
        for the MLTD, the commanded wheel torques with their machine torques: the start of
        :meth:`_mltd_wheel_torques`; None for the other kinds)."""
        dt, k = self.dt, self.kind
        t_l, t_r = 0.5 * (t_w - d_t), 0.5 * (t_w + d_t)
        if k == "mltd":
            g = dt.gear
            m = self._machines(ca.vertcat(t_l, t_r), w_l, w_r)
            em = dt.electric_machines
            lim_m = em["m"].max_torque_nm(_mltd.motor_speed(g, w_l, w_r))
            lim_dm = em["dm"].max_torque_nm(_mltd.dm_speed(g, w_l, w_r))
            return (m[0], m[1]), ((-lim_m, lim_m), (-lim_dm, lim_dm)), ((t_l, t_r), m)
        em = dt.electric_machines
        if k == "open_differential":
            lim = em["m"].max_torque_nm(dt.r_m * 0.5 * (w_l + w_r))
            return (t_w / (dt.eta_t * dt.r_m),), ((-lim, lim),), None
        if k == "brake_tv":
            cap = dt.params.brake_torque_max_nm
            t_bl, t_br = mnp.fmax(d_t, 0.0 * d_t), mnp.fmax(-d_t, 0.0 * d_t)
            t_m = (t_w + t_bl + t_br) / (dt.eta_t * dt.r_m)
            lim = em["m"].max_torque_nm(dt.r_m * 0.5 * (w_l + w_r))
            return (t_m, t_bl, t_br), ((-lim, lim), (0.0, cap), (0.0, cap)), None
        if k == "clutch_tvd":
            cap = dt.params.clutch_torque_capacity_nm
            return (t_l, t_r), ((0.0, cap), (0.0, cap)), None
        # twin_motor
        lim_l = em["m_left"].max_torque_nm(dt.r_m * w_l)
        lim_r = em["m_right"].max_torque_nm(dt.r_m * w_r)
        f = dt.eta_t * dt.r_m
        return (t_l / f, t_r / f), ((-lim_l, lim_l), (-lim_r, lim_r)), None

    def _wheel_torques(self, a, w_l, w_r, wk_l, wk_r, start):
        """(T_wl, T_wr) of the actuators' actual torques."""
        dt, k = self.dt, self.kind
        if k == "mltd":
            return self._mltd_wheel_torques(a[0], a[1], w_l, w_r, start)
        if k == "open_differential":
            t = 0.5 * dt.eta_t * dt.r_m * a[0]
            return t, t
        if k == "brake_tv":
            t = 0.5 * dt.eta_t * dt.r_m * a[0]
            return t - a[1], t - a[2]
        if k == "clutch_tvd":
            drum = _cl.drum_speed(wk_l, wk_r, dt.s)
            return (
                a[0] * mnp.tanh((drum - wk_l) / _CLUTCH_SLIP_WIDTH),
                a[1] * mnp.tanh((drum - wk_r) / _CLUTCH_SLIP_WIDTH),
            )
        f = dt.eta_t * dt.r_m
        return f * a[0], f * a[1]

    def _mltd_wheel_torques(self, t_m, t_dm, w_l, w_r, start):
        """(T_wl, T_wr) the MLTD delivers from (T_m, T_dm) at wheel spins (w_l, w_r).

        The drivetrain's own relation
        (:meth:`~mltd_opt.drivetrain.mltd.MLTDDrivetrain.wheel_operating_point`: machine
        torques of wheel torques, with the gear train's loss model) inverted by
        :data:`INVERSE_STEPS` chord steps W <- W - S (M(W) - (T_m, T_dm)), S the fixed slope
        of eqs 15-16 times eta_t, from the commanded wheel torques ``start`` (whose machine
        torques M are the targets, so at a steady state the first step lands on the root
        exactly). The relation is linear but for the mesh model's direction factors, which
        move the torques by a few per cent: each step shrinks the error more than tenfold
        (at most 0.08 of it over 3,000 random torques and spins; after the two steps, at most
        0.6 % of the gap between the commanded and the actual wheel torques). A Newton step is
        not used: where the pinion stage's lossless power crosses zero the smoothed relation
        is not monotone (its Jacobian changes sign within ~0.1 N m, with up to three roots
        there), and a Newton step divides by ~0; a chord step stays within the few per cent."""
        c = self._slope
        (t_l, t_r), m = start
        for step in range(INVERSE_STEPS):
            if step:
                m = self._machines(ca.vertcat(t_l, t_r), w_l, w_r)
            r_m, r_dm = m[0] - t_m, m[1] - t_dm
            t_l = t_l - (c[0][0] * r_m + c[0][1] * r_dm)
            t_r = t_r - (c[1][0] * r_m + c[1][1] * r_dm)
        return t_l, t_r

    def evaluate(self, a, t_w, d_t, w_l, w_r, wk_l, wk_r) -> dict:
        """Rates of the actuator states, wheel torques and the DM's duty at one state.

        Parameters
        ----------
        a : list of SX
            The three actuator states [N m] (unused ones stay 0).
        t_w, d_t : SX
            Commanded total front wheel torque and T_wr - T_wl [N m].
        w_l, w_r : SX
            Front wheel spins [rad/s].
        wk_l, wk_r : SX
            Their free-rolling (kinematic) speeds from the body motion [rad/s].

        Returns
        -------
        dict
            ``rates`` (3), ``t_wl``, ``t_wr`` [N m], ``dm_torque`` [N m], ``dm_speed``
            [rad/s], ``dm_torque_rate`` [N m/s], ``saturated`` (each channel's target excess
            over its (upper, lower) limit [N m], three pairs).
        """
        targets, limits, start = self._targets(t_w, d_t, w_l, w_r)
        rates, excess = [], []
        for i, (tgt, (lo, hi)) in enumerate(zip(targets, limits, strict=True)):
            tau, rate = self.lags[i]
            rt, ex = _lag(a[i], tgt, lo, hi, tau, rate)
            rates.append(rt)
            excess.append(ex)
        zero = 0.0 * t_w
        rates += [zero] * (3 - len(rates))
        excess += [(zero, zero)] * (3 - len(excess))
        t_wl, t_wr = self._wheel_torques(a, w_l, w_r, wk_l, wk_r, start)
        out = {"rates": rates, "t_wl": t_wl, "t_wr": t_wr, "saturated": excess}
        if self.has_dm:
            out |= {
                "dm_torque": a[1],
                "dm_speed": _mltd.dm_speed(self.dt.gear, w_l, w_r),
                "dm_torque_rate": rates[1],
            }
        else:
            out |= {"dm_torque": zero, "dm_speed": zero, "dm_torque_rate": zero}
        return out

    def initial(self, speed_mps: float, controllers) -> list:
        """Actuator torques of straight running at speed_mps (the road load's drive torque).

        Parameters
        ----------
        speed_mps : float
            Speed [m/s].
        controllers : Controllers
            For the road load.

        Returns
        -------
        list of float
            Three torques [N m].
        """
        t_w = float(controllers.road_load(speed_mps)) * controllers.car.r_w
        w = speed_mps / controllers.car.r_w
        targets, _, _ = self._targets(t_w, 0.0, w, w)
        vals = [float(t) for t in targets]
        return vals + [0.0] * (3 - len(vals))


def _machine_torques_function(drivetrain) -> ca.Function:
    """``(T_wl, T_wr), omega_wl, omega_wr -> (T_m, T_dm)`` of the MLTD's
    :meth:`~mltd_opt.drivetrain.mltd.MLTDDrivetrain.wheel_operating_point` (SX)."""
    w = ca.SX.sym("t_w", 2)
    w_l, w_r = ca.SX.sym("omega_wl"), ca.SX.sym("omega_wr")
    op = drivetrain.wheel_operating_point(w_l, w_r, w[0], w[1])
    m = ca.vertcat(op.torque["m"], op.torque["dm"])
    return ca.Function("mltd_machine_torques", [w, w_l, w_r], [m])


def actuators_for(case) -> Actuators:
    """The actuators of a resolved case's drivetrain.

    Parameters
    ----------
    case : Case
        The resolved config (its drivetrain and ``[handling]``).

    Returns
    -------
    Actuators
    """
    return Actuators(case.drivetrain, case.config.handling)
