"""Why the co-design is infeasible: the rows no design within the bounds meets, even alone.

When Ipopt reports the co-design NLP infeasible, :func:`unattainable_rows` takes the rows the
last point violates and maximises each one by itself over the design bounds (with the
neutral-split equality where the problem imposes it, no other row): a row whose best value
is still negative is one no design meets, whatever the other rows allow. :func:`explain`
turns them into the result's reason, with the physics of the traction motor's rows: M is not
a design variable (the co-design sizes the gears and the DM), so a cruise row beyond M's
power is one of the scenario's turns that needs more power at the wheels than M has (on the
steady-turn equilibrium the limit turn's drive force carries the tyres' drag: at mu 1.1 and
100 km/h about 3 kN, 97 kW at the wheels against the Leaf motor's 80 kW).
"""

from __future__ import annotations

import casadi as ca
import numpy as np

from mltd_opt.analysis.powertrain import TURNS

__all__ = ["unattainable_rows", "explain"]

_IPOPT = {"ipopt.print_level": 0, "print_time": False, "ipopt.max_iter": 200, "ipopt.tol": 1e-8}


def unattainable_rows(problem, pvec, lbx, ubx, names) -> dict:
    """The rows of ``names`` whose largest value over the design bounds is < 0.

    Parameters
    ----------
    problem : CodesignProblem
        The problem (its NLP's rows and the neutral-split equality).
    pvec : ndarray
        Parameter values (:data:`~mltd_opt.codesign.requirements.PARAMETERS`).
    lbx, ubx : ndarray
        Design bounds (fixed variables as equal bounds).
    names : iterable of str
        Candidate rows (e.g. those violated at Ipopt's last point).

    Returns
    -------
    dict
        Row name -> its largest value at any design within the bounds [-] (< 0), in the
        order of ``names``; rows some design meets are left out.
    """
    nlp = problem._nlp
    x = ca.MX.sym("x", len(lbx))
    _, g = nlp.objective_and_constraints(x, ca.DM(pvec))
    eq = [k for k, n in enumerate(nlp.constraints) if nlp.lbg[k] == nlp.ubg[k]]
    g_eq = ca.vertcat(*[g[k] for k in eq]) if eq else ca.MX(0, 1)
    x0 = np.clip(0.5 * (np.asarray(lbx) + np.asarray(ubx)), lbx, ubx)
    out = {}
    for name in names:
        k = nlp.constraints.index(name)
        solver = ca.nlpsol("row_max", "ipopt", {"x": x, "f": -g[k], "g": g_eq}, _IPOPT)
        sol = solver(x0=x0, lbx=lbx, ubx=ubx, lbg=0.0, ubg=0.0)
        best = -float(sol["f"])
        if solver.stats().get("success", False) and best < -1e-6:
            out[name] = best
    return out


def explain(problem, rows: dict) -> str:
    """The reason's text for rows no design meets (empty if none).

    Parameters
    ----------
    problem : CodesignProblem
        The problem (its scenario points and traction motor).
    rows : dict
        :func:`unattainable_rows`'s answer.

    Returns
    -------
    str
        ``"no design within the bounds meets these rows even alone: <row> (best <value>), ...;"``
        and, for M's power rows, the wheel power the turns need and M's rated power.
    """
    if not rows:
        return ""
    listed = ", ".join(f"{n} (best {v:.4g})" for n, v in rows.items())
    text = f"no design within the bounds meets these rows even alone: {listed}"
    pts = problem.points
    labels = pts.column_labels()
    need = []
    for name in rows:
        if not name.endswith(": M power") or not name.startswith("cruise "):
            continue
        turn, label = name[len("cruise ") : -len(": M power")].split(" ", 1)
        i, j = TURNS.index(turn), labels.index(label)
        f = float(pts.row_force_n(i)[j])
        need.append((label, turn, f, f * float(pts.speed_mps[j]) / 1e3))
    if need:
        p_m = float(problem.motor.rated_power_w) / 1e3
        worst = max(need, key=lambda r: r[3])
        drag = pts.turn_state.get("cornering_resistance_n")
        why = (
            f"the {len(need)} turn(s) need up to {worst[3]:.1f} kW at the wheels "
            f"({worst[1]} {worst[0]}: drive force {worst[2]:.0f} N"
        )
        if drag is not None:
            i, j = TURNS.index(worst[1]), labels.index(worst[0])
            why += f", {float(np.asarray(drag)[i, j]):.0f} N of it the tyres' drag"
        why += f"); M is rated {p_m:g} kW and the co-design does not size it"
        text += f"; {why}"
    return text
