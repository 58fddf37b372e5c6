"""The drive cycle's steps on the steady-turn equilibrium: one state at the applied split.

:mod:`mltd_opt.analysis.cycle_sim` on ``vehicle.turn_model = "equilibrium"`` (issue 24): every
moving step is one steady state of the equilibrium (batched Newton,
:func:`~mltd_opt.analysis.cornering.equilibrium_states.equilibrium_states`). A split moves that
state (the yaw balance's steer and slip, the drive force that carries the tyres' drag), so

1. the policy searches on the states the split makes: :func:`split_states` solves each traction
   step at :data:`SPLIT_NODES` over the zeta bounds and interpolates the wheel speeds and the
   wheel torque in zeta (:class:`~mltd_opt.analysis.tv_policy.SplitStates`; on nds-8 the
   chosen split's machine input is within 0.02 W of a dense search over 401 exact states);
2. :func:`at_split` solves the chosen split's own state, and that one state feeds the machines,
   T_dm, the regeneration limits and the energy balance.
"""

from __future__ import annotations

import numpy as np

from mltd_opt.analysis import tv_policy
from mltd_opt.analysis.conditions import Conditions
from mltd_opt.case import resolve

__all__ = ["SPLIT_NODES", "equilibrium_steps", "split_states", "at_split"]


def equilibrium_steps(cfg, cond, zeta):
    """Each step one state of the steady-turn equilibrium at its split (None on the paper's
    model): :func:`~mltd_opt.analysis.cruise_equilibrium.equilibrium_condition_points`."""
    if not resolve(cfg).on_equilibrium:
        return None
    from mltd_opt.analysis.cruise_equilibrium import equilibrium_condition_points

    return equilibrium_condition_points(cfg, cond, zeta)


_EQ_KEYS = ("tractive_force_n", "steer_deg", "sideslip_deg", "cornering_resistance_n",
            "front_grip_n", "steady_state")  # fmt: skip


#: Nodes of the split's states for the policies' search, as fractions of the zeta bounds.
SPLIT_NODES = (-1.0, -0.5, 0.0, 0.5, 1.0)


def split_states(cfg, dtr, policy, sub, eq0, traction):
    """The traction steps' wheel speeds and wheel torque as polynomials in zeta (equilibrium).

    The states at :data:`SPLIT_NODES` over the drivetrain's zeta bounds (one batched solve
    of all steps and nodes; zeta = 0's are ``eq0``'s), interpolated by
    :class:`~mltd_opt.analysis.tv_policy.SplitStates`. A step with no steady state at a node
    keeps zeta = 0's state at every split (its chosen split's own state is solved after).
    None for the ``zero`` policy or a drivetrain that cannot vector.
    """
    lo, hi = (float(b) for b in dtr.zeta_bounds)
    if policy == "zero" or lo == hi:
        return None
    nodes = np.array([lo + (hi - lo) * (f + 1.0) / 2.0 for f in SPLIT_NODES])
    n, k = int(traction.sum()), nodes.size
    rw = cfg.vehicle.wheel_radius_m
    base = np.stack([np.asarray(eq0["op"].omega_wl, float)[traction],
                     np.asarray(eq0["op"].omega_wr, float)[traction],
                     np.asarray(eq0["tractive_force_n"], float)[traction] * rw])  # fmt: skip
    values = np.repeat(base[:, :, None], k, axis=2)
    solve = np.flatnonzero(nodes != 0.0)
    rep = lambda a: np.repeat(np.asarray(a, float)[:, None], solve.size, axis=1).ravel()  # noqa: E731
    cond = Conditions.create(
        *(rep(a) for a in (sub.speed_mps, sub.ax_mps2, sub.curvature_per_m, sub.grade_rad))
    )
    pts = equilibrium_steps(cfg, cond, np.tile(nodes[solve], n))
    op = pts["op"]
    got = np.stack([np.asarray(op.omega_wl, float), np.asarray(op.omega_wr, float),
                    np.asarray(pts["tractive_force_n"], float) * rw])  # fmt: skip
    got = got.reshape(3, n, solve.size)
    steady = np.asarray(pts["steady_state"], bool).reshape(n, solve.size).all(axis=1)
    values[:, :, solve] = np.where(steady[None, :, None], got, values[:, :, solve])
    return tv_policy.SplitStates.fit(nodes, values)


def at_split(cfg, dtr, policy, cond, eq0, zeta):
    """The equilibrium's state at the applied split: one state feeds everything (issue 24).

    ``eq0`` holds the states of zeta = 0 (the policy chose its split on their wheel speeds and
    drive force); the steps with zeta != 0 are solved again at their own zeta, so the split's
    effect on the tyres (the yaw balance's steer and slip, the drive force that carries the
    tyres' drag) is in the state whose wheel speeds and drive force feed the machines, T_dm
    and the energy. A step goes back to zeta = 0 where its split's state is no steady state
    while zeta = 0's is, where the split's drive force turns negative (a braking step), or,
    under ``min_energy``, where the split's state draws more than zeta = 0's (so the policy is
    never worse than ``zero`` on the one model).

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
    sub = Conditions.create(
        *(np.asarray(a, float)[idx] for a in (cond.speed_mps, cond.ax_mps2,
                                               cond.curvature_per_m, cond.grade_rad))
    )  # fmt: skip
    pts = equilibrium_steps(cfg, sub, zeta[idx])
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
    keep = ~back
    sel = idx[keep]
    for k in _EQ_KEYS:
        st[k][sel] = np.asarray(pts[k])[keep]
    st["omega_wl"][sel] = np.asarray(pts["op"].omega_wl, float)[keep]
    st["omega_wr"][sel] = np.asarray(pts["op"].omega_wr, float)[keep]
    zeta[idx[back]] = 0.0
    reverted[idx[back]] = True
    return st, zeta, reverted
