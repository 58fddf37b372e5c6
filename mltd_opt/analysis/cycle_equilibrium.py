"""The drive cycle's steps on the steady-turn equilibrium: one state at the applied split.

:mod:`mltd_opt.analysis.cycle_sim` on ``vehicle.turn_model = "equilibrium"`` (issue 24): every
moving step is one steady state of the equilibrium (batched Newton,
:func:`~mltd_opt.analysis.cornering.equilibrium_states.equilibrium_states`). A split moves that
state (the yaw balance's steer and slip, the drive force that carries the tyres' drag), so

1. the policy searches on the states the split makes: :func:`split_states` solves each traction
   step at :data:`SPLIT_NODES` over the zeta bounds and interpolates the wheel speeds, the
   wheel torque and the axles' grip margins in zeta (:class:`SplitStates`; on nds-8 the
   chosen split's machine input is within 0.02 W of a dense search over 401 exact states);
2. :func:`at_split` solves the chosen split's own state, and that one state feeds the machines,
   T_dm, the regeneration limits and the energy balance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mltd_opt.analysis import tv_policy
from mltd_opt.case import resolve

__all__ = ["SPLIT_NODES", "SplitStates", "equilibrium_steps", "split_states", "at_split"]


def equilibrium_steps(cfg, cond, zeta, x0=None):
    """Each step one state of the steady-turn equilibrium at its split (None on the paper's
    model): :func:`~mltd_opt.analysis.cruise_equilibrium.equilibrium_condition_points`.

    Parameters
    ----------
    cfg : Config
        The case's config.
    cond : Conditions
        The steps' conditions (speed, a_x, curvature, grade).
    zeta : ndarray
        Each step's split [-].
    x0 : ndarray, optional
        Newton's starting states (one row per step).
    """
    if not resolve(cfg).on_equilibrium:
        return None
    from mltd_opt.analysis.cruise_equilibrium import equilibrium_condition_points

    return equilibrium_condition_points(cfg, cond, zeta, x0=x0)


@dataclass(frozen=True)
class SplitStates:
    """A steady state's wheel speeds, wheel torque and grip margins as polynomials in zeta.

    On the steady-turn equilibrium a split moves the state (the yaw balance's steer and slip,
    the drive force that carries the tyres' drag), so a policy's search needs the wheel speeds
    and the wheel torque at every candidate zeta. They are smooth in zeta; the cycle solves
    the states at a few nodes over the zeta bounds and passes their interpolating polynomials
    (:func:`split_states`), then solves the chosen split's state itself.

    Attributes
    ----------
    coefficients : ndarray
        (3, N, K) or (5, N, K): omega_wl [rad/s], omega_wr [rad/s] and the wheel torque
        F_trac R_w [N m], and optionally the front and rear axles' grip margins [m/s^2]
        (:func:`~mltd_opt.analysis.tv_policy.grip_margin_mps2`; each axle's is smooth in zeta,
        their minimum is not), each
        sum_k c_k zeta^k per sample.
    """

    coefficients: np.ndarray

    @classmethod
    def fit(cls, nodes, values):
        """The interpolating polynomials through the states at ``nodes``.

        Parameters
        ----------
        nodes : array
            (K,) distinct splits [-].
        values : array
            (3, N, K) omega_wl, omega_wr [rad/s] and the wheel torque [N m] at the nodes, or
            (5, N, K) with the front and rear grip margins [m/s^2].

        Returns
        -------
        SplitStates
        """
        nodes = np.asarray(nodes, float)
        vander = nodes[:, None] ** np.arange(nodes.size)[None, :]  # values = c @ vander.T
        return cls(np.asarray(values, float) @ np.linalg.inv(vander).T)

    def at(self, zeta):
        """(omega_wl, omega_wr, wheel torque) at splits ``zeta``: (N,), scalar or (1, G).

        Parameters
        ----------
        zeta : float or ndarray
            Splits [-]: a scalar or (N,) (one per sample), or (1, G) (a grid for every sample).

        Returns
        -------
        tuple of ndarray
            (N,) or (N, G) each.
        """
        return self._values(zeta, self.coefficients[:3])

    def margin(self, zeta):
        """The grip margin (the smaller axle's) at splits ``zeta``, as :meth:`at` [m/s^2].

        Parameters
        ----------
        zeta : float or ndarray
            Splits [-], as for :meth:`at`.

        Returns
        -------
        ndarray
            (N,) or (N, G).
        """
        if self.coefficients.shape[0] < 5:
            raise ValueError("these SplitStates carry no grip margins (3 rows, not 5)")
        front, rear = self._values(zeta, self.coefficients[3:5])
        return np.minimum(front, rear)

    @staticmethod
    def _values(zeta, coefficients):
        z = np.asarray(zeta, float)
        c = coefficients
        if z.ndim == 2:
            c = c[:, :, None, :]
        pw = z[..., None] ** np.arange(c.shape[-1])
        return tuple(np.sum(ci * pw, axis=-1) for ci in c)


_EQ_KEYS = (
    "tractive_force_n",
    "steer_deg",
    "sideslip_deg",
    "cornering_resistance_n",
    "front_grip_n",
    "grip_margin_front_mps2",
    "grip_margin_rear_mps2",
    "steady_state",
    "beyond_steer_lock",
)


#: Nodes of the split's states for the policies' search, as fractions of the zeta bounds.
SPLIT_NODES = (-1.0, -0.5, 0.0, 0.5, 1.0)


def split_states(cfg, dtr, policy, sub, eq0, traction):
    """The traction steps' wheel speeds, wheel torque and grip margins as polynomials in zeta.

    The states at :data:`SPLIT_NODES` over the drivetrain's zeta bounds (one batched solve
    of all steps and nodes, Newton started from zeta = 0's states ``eq0``), interpolated by
    :class:`SplitStates`. A step with no steady state at a node
    keeps zeta = 0's state at every split (its chosen split's own state is solved after).
    None for the ``zero`` policy or a drivetrain that cannot vector.

    Parameters
    ----------
    cfg : Config
        The case's config.
    dtr : Drivetrain
        Its drivetrain (the zeta bounds).
    policy : str
        The torque-vectoring policy.
    sub : Conditions
        The traction steps' conditions.
    eq0 : dict
        The states of zeta = 0 of every step (:func:`equilibrium_steps`).
    traction : ndarray
        Mask of the traction steps among them.
    """
    lo, hi = (float(b) for b in dtr.zeta_bounds)
    if policy == "zero" or lo == hi:
        return None
    nodes = np.array([lo + (hi - lo) * (f + 1.0) / 2.0 for f in SPLIT_NODES])
    n, k = int(traction.sum()), nodes.size
    rw = cfg.vehicle.wheel_radius_m
    base = _node_values(eq0, rw)[:, traction]
    values = np.repeat(base[:, :, None], k, axis=2)
    solve = np.flatnonzero(nodes != 0.0)
    cond = sub.take(np.repeat(np.arange(n), solve.size))  # each step at each solved node
    x0 = np.repeat(np.asarray(eq0["x"])[traction], solve.size, axis=0)  # from zeta = 0's
    pts = equilibrium_steps(cfg, cond, np.tile(nodes[solve], n), x0)
    got = _node_values(pts, rw).reshape(-1, n, solve.size)
    steady = np.asarray(pts["steady_state"], bool).reshape(n, solve.size).all(axis=1)
    steady &= np.all(np.isfinite(got), axis=(0, 2))
    values[:, :, solve] = np.where(steady[None, :, None], got, values[:, :, solve])
    # a step without a steady state at zeta = 0 has margins -inf: held at a finite -1e3 m/s^2
    # (every split equally beyond) so that its polynomials stay finite
    values = np.nan_to_num(values, nan=-1e3, neginf=-1e3, posinf=1e3)
    return SplitStates.fit(nodes, values)


def _node_values(pts, rw):
    """omega_wl, omega_wr [rad/s], wheel torque [N m] and the two axles' grip margins
    [m/s^2] of equilibrium states, stacked (5, ...)."""
    return np.stack([
        np.asarray(pts["op"].omega_wl, float),
        np.asarray(pts["op"].omega_wr, float),
        np.asarray(pts["tractive_force_n"], float) * rw,
        np.asarray(pts["grip_margin_front_mps2"], float),
        np.asarray(pts["grip_margin_rear_mps2"], float),
    ])  # fmt: skip


def at_split(cfg, dtr, policy, cond, eq0, zeta):
    """The equilibrium's state at the applied split: one state feeds everything.

    ``eq0`` holds the states of zeta = 0 (the policy chose its split on the interpolated
    states of :func:`split_states`); the steps with zeta != 0 are solved at their own zeta,
    so the split's effect on the tyres (the yaw balance's steer and slip, the drive force
    that carries the tyres' drag) is in the state whose wheel speeds and drive force feed the
    machines, T_dm and the energy. A step goes back to zeta = 0 where its split's state is
    no steady state while zeta = 0's is, where the split's drive force turns negative (a
    braking step), under ``min_energy`` where the split's state draws more than zeta = 0's,
    and under ``max_grip`` where its grip margin is below zeta = 0's (so neither policy is
    worse than ``zero`` on the one model, whatever the interpolation of :func:`split_states`
    missed).

    Parameters
    ----------
    cfg : Config
        The case's config.
    dtr : Drivetrain
        Its drivetrain.
    policy : str
        The torque-vectoring policy.
    cond : Conditions
        The steps' conditions.
    eq0 : dict
        The states of zeta = 0 (:func:`equilibrium_steps`).
    zeta : ndarray
        The policy's split per step [-].

    Returns
    -------
    tuple
        (state dict with ``omega_wl``, ``omega_wr`` and :data:`_EQ_KEYS`, zeta, reverted).
    """
    st = {k: np.asarray(eq0[k]).copy() for k in _EQ_KEYS}
    st["omega_wl"] = np.asarray(eq0["op"].omega_wl, float).copy()
    st["omega_wr"] = np.asarray(eq0["op"].omega_wr, float).copy()
    zeta = zeta.copy()
    idx = np.flatnonzero(zeta != 0.0)
    reverted = np.zeros(zeta.size, bool)
    if idx.size == 0:
        return st, zeta, reverted
    sub = cond.take(idx)
    pts = equilibrium_steps(cfg, sub, zeta[idx], np.asarray(eq0["x"])[idx])
    f_z = np.asarray(pts["tractive_force_n"], float)
    back = ~pts["steady_state"] & st["steady_state"][idx]
    back |= f_z < 0.0
    if policy == "min_energy":
        rw = cfg.vehicle.wheel_radius_m
        p_z = tv_policy.machine_input_w(dtr, pts["op"])
        op0 = dtr.operating_point(
            st["omega_wl"][idx], st["omega_wr"][idx], st["tractive_force_n"][idx] * rw, 0.0
        )
        back |= p_z > tv_policy.machine_input_w(dtr, op0)
    if policy == "max_grip":
        margin = lambda d, i: np.minimum(  # noqa: E731
            np.asarray(d["grip_margin_front_mps2"])[i], np.asarray(d["grip_margin_rear_mps2"])[i]
        )
        back |= margin(pts, slice(None)) < margin(st, idx)
    keep = ~back
    sel = idx[keep]
    for k in _EQ_KEYS:
        st[k][sel] = np.asarray(pts[k])[keep]
    st["omega_wl"][sel] = np.asarray(pts["op"].omega_wl, float)[keep]
    st["omega_wr"][sel] = np.asarray(pts["op"].omega_wr, float)[keep]
    zeta[idx[back]] = 0.0
    reverted[idx[back]] = True
    return st, zeta, reverted
