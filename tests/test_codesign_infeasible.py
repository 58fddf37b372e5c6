"""``mltd-opt codesign --duty file`` on the equilibrium: infeasible, and the result says why.

Regression (issue 24's open gap): on the steady-turn equilibrium the file's duty (cruise on
the mu = 1.1 limit turn at 20-140 km/h) was ``infeasible`` with only "Ipopt
Infeasible_Problem_Detected: no design within the bounds meets every requirement". It is
physics, not a bug: the equilibrium's limit turn carries the tyres' drag (about 2.9 kN at
100-140 km/h), so the turns need more power at the wheels than the traction motor M has,
and M is not a design variable. The reason now names the rows no design meets even alone.

Facts checked: the named rows' best values agree with a random search over the design bounds
(no sampled design does better, none meets them); the worst turn's wheel power, from an
independent Ipopt solve of the equilibrium's limit turn, exceeds M's rating.
"""

from __future__ import annotations

import numpy as np
import pytest

from mltd_opt.analysis.cornering.equilibrium import equilibrium_problem
from mltd_opt.codesign.duty import codesign_scenarios
from mltd_opt.codesign.problem import CodesignProblem
from mltd_opt.codesign.requirements import VARIABLES
from mltd_opt.config import paper_case

pytestmark = pytest.mark.slow  # one co-design solve and its diagnosis: about 10 s


@pytest.fixture(scope="module")
def solved():
    cfg = paper_case()
    assert cfg.vehicle.turn_model == "equilibrium"
    prob = CodesignProblem(cfg, codesign_scenarios(cfg, "file"))
    return prob, prob.solve()


def _named_rows(reason):
    text = reason.split("even alone: ", 1)[1].split(";", 1)[0]
    return {part.split(" (best ")[0]: float(part.split(" (best ")[1].rstrip(")"))
            for part in text.split("), ")}  # fmt: skip


def test_file_duty_names_the_rows_no_design_meets(solved):
    """The reason lists each unattainable row with its best value; the right turn at 140 km/h
    (the most power) is among them, and every named row is violated at the solver's point."""
    prob, res = solved
    assert res.status == "infeasible"
    rows = _named_rows(res.reason)
    assert "cruise right 140 km/h: M power" in rows
    assert all(name.endswith(": M power") for name in rows)
    assert all(v < 0 for v in rows.values())
    assert set(rows) <= set(res.evaluation.violations)
    assert "M is rated 80 kW and the co-design does not size it" in res.reason


def test_named_rows_best_values_against_random_designs(solved):
    """4000 random neutral designs within the bounds: none meets a named row, and none beats
    the row's reported best (Ipopt's maximum of the row alone) beyond its 4 printed digits."""
    prob, res = solved
    rows = _named_rows(res.reason)
    lo, hi = prob.bounds.lower(), prob.bounds.upper()
    rng = np.random.default_rng(3)
    x = rng.uniform(lo, hi, (4000, len(VARIABLES)))
    i_r, i_l = VARIABLES.index("k_r"), VARIABLES.index("k_l")
    x[:, i_l] = -(x[:, i_r] + 2.0)  # the neutral split
    x = x[(x[:, i_l] >= lo[i_l]) & (x[:, i_l] <= hi[i_l])]
    assert x.shape[0] > 500
    _, g = prob.objective_and_constraints(x)
    for name, best in rows.items():
        col = g[:, prob.constraints.index(name)]
        assert np.max(col) < 0.0, name
        assert np.max(col) <= best + 1e-3 * max(1.0, abs(best)), name  # 4 digits printed


def test_worst_turn_needs_more_than_m_at_the_wheels(solved):
    """The equilibrium's right limit turn at 140 km/h, mu 1.1 (Ipopt, no machine rows): its
    drive force times v is above M's rated power (80 kW): no gear ratio changes M's power."""
    prob, _ = solved
    v = 140.0 / 3.6
    eq = equilibrium_problem(prob.cfg, machine_limits=False)
    r = eq.solve(v, 0.0, 1.1, turn="right")
    assert r.ok
    assert r.tractive_force_n * v > 1.5 * prob.motor.rated_power_w
    assert r.cornering_resistance_n > 2000.0  # the tyres' drag carries most of it
