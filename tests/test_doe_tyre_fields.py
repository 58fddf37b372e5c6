"""A DOE over tyre numbers its model does not read runs in one group (issue 26, item 2).

The friction circle (and the Magic Formula) do not read ``tyre.c`` or ``tyre.fz0_n``, the
load-sensitive model's parameters: the model built with them changed is equal to the config's
own. Such a field changes no answer, so its points share one group; the load-sensitive model
reads both, and there they stay group fields (a model per value).
"""

from __future__ import annotations

import numpy as np
import pytest

from mltd_opt.config import config_to_dict, load_config, paper_case_path
from mltd_opt.doe import config_hash, solve
from mltd_opt.doe.pointwise import unread_tyre_fields
from tests.conftest import solve_points_counting_groups

C, FZ0 = "tyre.c", "tyre.fz0_n"


@pytest.fixture(scope="module")
def base():
    """The paper's car on the paper's turn model (the fast path's), friction circle."""
    return load_config(paper_case_path()).replace(vehicle__turn_model="paper")


@pytest.mark.parametrize(
    ("model", "unread"),
    [("friction_circle", [C, FZ0]), ("magic_formula", [C, FZ0]), ("load_sensitive", [])],
)
def test_unread_fields_follow_the_model(base, model, unread):
    """Which varied tyre numbers a model ignores (mass and vehicle fields are never tyre's)."""
    cfg = base.replace(tyre__model=model)
    assert unread_tyre_fields(cfg, [C, FZ0, "vehicle.cg_height_m"]) == unread


@pytest.fixture(scope="module")
def run(base):
    """A 16-point DOE over c, F_z0, speed and mu, counting its groups (the domain check runs
    once per group)."""
    rng = np.random.default_rng(3)
    n = 16
    cols = {
        "speed_kmh": rng.uniform(30.0, 140.0, n),
        "mu": rng.uniform(0.4, 1.2, n),
        "ax_mps2": np.zeros(n),
        "vehicle.mass_kg": np.full(n, base.vehicle.mass_kg),
        C: rng.uniform(-0.3, 0.0, n),
        FZ0: rng.uniform(3000.0, 5000.0, n),
    }
    out, groups = solve_points_counting_groups(cols, base, ())
    return cols, out, groups


def test_unread_tyre_fields_are_one_group_and_change_no_answer(base, run):
    """One group of 16 (was one per distinct value); each point's status, a_y* and zeta*
    are those of the same condition with the base tyre fields (no field varied), exactly:
    the friction circle does not read them; each point's hash is its own config's."""
    cols, out, groups = run
    assert groups == [16]
    plain = {k: v for k, v in cols.items() if k not in (C, FZ0)}
    ref = solve.solve_points(plain, config_to_dict(base), 64, ())
    assert list(out["status"]) == list(ref["status"])
    np.testing.assert_array_equal(out["ay_max_mps2"], ref["ay_max_mps2"])
    np.testing.assert_array_equal(out["zeta_opt"], ref["zeta_opt"])
    for i in range(16):
        cfg = base.replace(tyre__c=float(cols[C][i]), tyre__fz0_n=float(cols[FZ0][i]))
        assert out["config_hash"][i] == config_hash(config_to_dict(cfg), drop_mass=True)
    assert len(set(out["config_hash"])) == 16


def test_out_of_range_unread_field_is_refused_by_name(base):
    """A point with c outside its schema range is ``infeasible`` naming the field, as a
    config with that value is refused (the field is still a config field)."""
    cols = {
        "speed_kmh": np.array([60.0, 60.0]),
        "mu": np.array([1.0, 1.0]),
        "ax_mps2": np.zeros(2),
        "vehicle.mass_kg": np.full(2, base.vehicle.mass_kg),
        C: np.array([-0.1, -50.0]),
    }
    out = solve.solve_points(cols, config_to_dict(base), 64, ())
    assert out["status"][0] in ("ok", "limited")
    assert out["status"][1] == "infeasible" and "tyre.c" in out["reason"][1]
