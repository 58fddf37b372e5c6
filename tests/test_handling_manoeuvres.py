"""The manoeuvres: left and right mirror, the step size does not move the metrics, the contract.

* A left-right symmetric car (every kind here: the MLTD's neutral gear train splits evenly
  with the DM idle, the tyres are mirrored) gives the mirror image of a right step: the same
  metrics, the yaw rate of opposite sign (to 1e-9 relative). The MLTD's mirror is exact on
  the constant-eta_t gear losses; its mesh losses are not symmetric (next test's docstring).
* Halving the RK4 step changes every metric by under 0.1 % (the metrics are converged).
* ``mltd-opt handling --json`` prints the issue's contract.
"""

from __future__ import annotations

import json
import math

import pytest

from mltd_opt.analysis.handling import manoeuvres
from mltd_opt.cli import main
from mltd_opt.config import paper_case


def _cfg(kind, **changes):
    return paper_case().replace(drivetrain__kind=kind, **changes)


@pytest.mark.parametrize(
    ("kind", "steer_deg"),
    [("open_differential", 1.5), ("mltd", 0.1), ("brake_tv", 1.5), ("twin_motor", 1.5)],
)
def test_left_and_right_step_steers_mirror(kind, steer_deg):
    """The MLTD at 0.1 deg: its DM stays inside its envelope (see the next tests), on the
    constant-eta_t losses (eta_t on the net power: a mirrored loss)."""
    changes = {"gear_train__loss_model": "constant_eta_t"} if kind == "mltd" else {}
    left = manoeuvres.run(_cfg(kind, **changes), "step_steer", 80.0, steer_deg)
    right = manoeuvres.run(_cfg(kind, **changes), "step_steer", 80.0, -steer_deg)
    assert left.status == right.status
    if kind == "mltd":
        assert left.status == "ok"
    for k, v in left.metrics.items():
        sign = -1.0 if k in ("yaw_rate_steady_dps", "lateral_acceleration_steady_mps2",
                             "steer_deg") else 1.0  # fmt: skip
        assert right.metrics[k] == pytest.approx(sign * v, rel=1e-9, abs=1e-12), k
    for k, v in (left.dm_duty or {}).items():
        if k != "peak_power_kw":  # the DM's speed is not mirrored (eq 14): its power is not
            assert right.dm_duty[k] == pytest.approx(v, rel=1e-9), k


def test_mltd_mesh_losses_are_not_mirrored():
    """With the mesh losses (the default) the MLTD's DM needs a different torque left and
    right for the same yaw response: the DM sits on the sun shaft and bypasses the pinion
    stage, so M carries a different power in the two turns (the compensation of eq 18 has
    the DM's sign), and the two planetary sets differ (single and double pinion, eta_0 0.985
    and 0.975). The yaw controller still holds the mirrored reference: the steady yaw rate
    and a_y mirror (1e-8), the DM's peak torque differs by more than 1e-3 and by less than
    the stages' loss fractions together (3 + 1.5 + 2.5 %)."""
    left = manoeuvres.run(_cfg("mltd"), "step_steer", 80.0, 0.1)
    right = manoeuvres.run(_cfg("mltd"), "step_steer", 80.0, -0.1)
    assert left.status == right.status == "ok"
    for k in ("yaw_rate_steady_dps", "lateral_acceleration_steady_mps2"):
        assert right.metrics[k] == pytest.approx(-left.metrics[k], rel=1e-8), k
    t_l, t_r = left.dm_duty["peak_torque_nm"], right.dm_duty["peak_torque_nm"]
    assert 1e-3 < abs(t_r / t_l - 1.0) < 0.07


def test_mltd_is_asymmetric_where_its_dm_saturates():
    """The DM turns at 78 rad/s in a left turn with wheels at 60/70 rad/s and at 52 rad/s in
    the mirrored right turn (eq 14 with k_r = 1.667, k_l = -3.667): at its 6 kW limit it
    has more torque in the right turn, so a large right step turns harder."""
    left = manoeuvres.run(_cfg("mltd"), "step_steer", 80.0, 1.5)
    right = manoeuvres.run(_cfg("mltd"), "step_steer", 80.0, -1.5)
    assert left.status == right.status == "limited"
    assert -right.metrics["yaw_rate_steady_dps"] > left.metrics["yaw_rate_steady_dps"]


@pytest.mark.parametrize(
    ("kind", "name"),
    [
        ("open_differential", "step_steer"),
        ("mltd", "step_steer"),
        ("open_differential", "ramp_steer"),
        ("mltd", "frequency_response"),
    ],
)
def test_halving_the_step_keeps_every_metric(kind, name):
    """From the default ``handling.step_s`` to half of it."""
    h = paper_case().handling.step_s
    coarse = manoeuvres.run(_cfg(kind), name, 80.0, None)
    fine = manoeuvres.run(_cfg(kind), name, 80.0, None, step_s=h / 2)
    assert coarse.status == fine.status
    for k, v in coarse.metrics.items():
        if isinstance(v, float) and math.isfinite(v):
            assert fine.metrics[k] == pytest.approx(v, rel=1e-3), k


def test_handling_json_contract(capsys):
    code = main(["handling", "--manoeuvre", "step_steer", "--json"])
    d = json.loads(capsys.readouterr().out)
    assert code == 0
    assert set(d) == {"manoeuvre", "kind", "status", "reason", "speed_kmh", "metrics", "dm_duty"}
    assert d["manoeuvre"] == "step_steer" and d["kind"] == "mltd" and d["speed_kmh"] == 80.0
    assert {"yaw_rate_steady_dps", "yaw_rate_response_time_s", "yaw_rate_peak_time_s",
            "yaw_rate_overshoot_pct"} <= set(d["metrics"])  # fmt: skip
    assert set(d["dm_duty"]) == {"peak_torque_nm", "peak_power_kw", "peak_torque_rate_nm_per_s"}


def test_open_differential_has_no_dm_duty(capsys):
    main(["handling", "--manoeuvre", "step_steer", "--set", "drivetrain.kind=open_differential",
          "--json"])  # fmt: skip
    assert json.loads(capsys.readouterr().out)["dm_duty"] is None


@pytest.mark.parametrize(
    ("argv", "field"),
    [
        (["--manoeuvre", "nope"], "--manoeuvre"),
        (["--manoeuvre", "step_steer", "--speed-kmh", "500"], "--speed-kmh"),
        (["--manoeuvre", "step_steer", "--mu", "5"], "--mu"),
        (["--manoeuvre", "step_steer", "--set", "handling.step_s=1"], "handling.step_s"),
    ],
)
def test_bad_input_names_the_field(argv, field, capsys):
    with pytest.raises(SystemExit) as exc:
        code = main(["handling", *argv, "--json"])
        raise SystemExit(code)
    assert exc.value.code == 2
    assert field in capsys.readouterr().err


class _Run:
    """A straight run at a lateral offset from lane 1's centre up to X = x_end (a stand-in
    trace for the cone check)."""

    def __init__(self, offset_m, x_end):
        import numpy as np

        x = np.linspace(-10.0, x_end, 2001)
        self.x = {"X": x, "Y": np.full(x.size, offset_m), "psi": np.zeros(x.size)}

    def state(self, name):
        return self.x[name]


@pytest.mark.parametrize(
    ("offset_m", "x_end", "clean"),
    [(0.0, 14.0, True), (0.20, 14.0, True), (-0.20, 14.0, True), (0.23, 14.0, False),
     (0.0, 70.0, False)],
)  # fmt: skip
def test_cone_check_lane_margins(offset_m, x_end, clean):
    """ISO 3888-2 for a 1.77 m car: lane 1 is 1.1 w + 0.25 = 2.197 m wide, 0.2135 m to spare
    each side; lane 3 lies w1/2 + 1 + w3/2 = 3.48 m to the left, so running straight on hits
    its cones."""
    from mltd_opt.analysis.handling.manoeuvres import common, double_lane_change

    car = common.setup(paper_case(), 80.0, 1.0).car
    assert double_lane_change.clean(_Run(offset_m, x_end), car, 1.77, 4.445) is clean
