"""The drive-cycle section of the report: energy per km over real driving with turns.

Not a reproduction of the paper (it names this as its future work), so the section has no
rows of published numbers: its text holds the energy per km of a chosen set of drives for every
torque-vectoring policy and drivetrain kind, the real drives with cornering resistance off and
on (where the config has the option; on the equilibrium, the default, the paper's model
beside it instead), and the cross-check against FASTSim 3.1 (fixed reference
values, provenance in :data:`FASTSIM_REFERENCE`).
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from mltd_opt import cycles
from mltd_opt.analysis import cycle_sim
from mltd_opt.analysis.tv_policy import POLICIES
from mltd_opt.case import resolve
from mltd_opt.config import Config
from mltd_opt.drivetrain import KINDS
from mltd_opt.paper.figures.cycles import (
    plot_cycle_map,
    plot_cycle_traces,
    plot_energy_by_policy,
)
from mltd_opt.paper.report import Section
from mltd_opt.paper.sections import paper_turns, report_section, save_figure

__all__ = ["DRIVES", "MAP_DRIVE", "FASTSIM_REFERENCE", "section_cycles"]

DRIVES = ("udds", "hwfet", "nds-8", "nds-15", "nds-31", "nds-30")
"""The section's drives: the two EPA schedules and four real drives (urban 8 km, suburban
15 km, highway 52 km, highway 234 km)."""

MAP_DRIVE = "nds-15"
"""The drive drawn on the map and the traces."""

FASTSIM_REFERENCE = {
    "version": "3.1.0",
    "date": "2026-12-14",
    "command": (
        "python3 -m venv /work/fastsim-venv && /work/fastsim-venv/bin/pip install "
        '"fastsim==3.1.*"; PYTHONPATH=$PWD .venv/bin/python benchmarks/fastsim_crosscheck.py'
    ),
    "car": (
        "FASTSim's 2016 Nissan Leaf 30 kWh resource with the paper case's mass, drag, frontal "
        "area, rolling resistance, wheel radius, eta_t, 80 kW M and pack energy; no wheel "
        "inertia, no accessories, cabin, HVAC or battery thermal model; sea-level air; SOC 0.9; "
        "FASTSim's own Leaf motor efficiency curve and constant battery efficiency; "
        "trace_miss_opts = Allow"
    ),
    "wh_per_km": {
        "udds": 105.39,
        "hwfet": 128.87,
        "nds-8": 116.80,
        "nds-15": 114.15,
        "nds-31": 153.80,
        "nds-30": 182.41,
    },
    "trace_met": {
        "udds": True,
        "hwfet": True,
        "nds-8": True,
        "nds-15": False,
        "nds-31": False,
        "nds-30": False,
    },
    "samples": {"nds-30": 6878},
}
"""FASTSim 3.1.0 energy per km at the battery (chemical, net of regeneration) of the flat
drives, with how they were made (``benchmarks/fastsim_crosscheck.py``). ``samples``: a drive
compared on its first samples only (FASTSim stops nds-30 with an error at step 6878, a
regenerative braking beyond its 80 kW charge power; the first 202.4 km)."""


def _has_cornering_resistance(cfg: Config) -> bool:
    names = {f.name for f in dataclasses.fields(cfg.vehicle)}
    return "cornering_resistance" in names


def _status(row: dict) -> str:
    return f"{row['status']} ({row['reason']})" if row["reason"] else row["status"]


def _energy_lines(rows: list[dict], title: str) -> list[str]:
    lines = [
        title,
        "",
        "| drive | kind | policy | E [W h/km] | regen [W h/km] | SOC end | actuator [W h] | "
        "actuator active [s] | grip-limited | beyond grip | actuator-limited | status |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['cycle']} | {r['kind']} | {r['policy']} | {r['energy_wh_per_km']:.2f} | "
            f"{r['regen_wh_per_km']:.2f} | {r['soc_end']:.4f} | {r['actuator_energy_wh']:.2f} | "
            f"{r['actuator_active_s']:.0f} | {100 * r['grip_limited_share']:.1f} % | "
            f"{100 * r['beyond_grip_share']:.1f} % | "
            f"{100 * r['actuator_limited_share']:.1f} % | {_status(r)} |"
        )
    return lines


def _fastsim_lines(cfg: Config) -> list[str]:
    ref = FASTSIM_REFERENCE
    ours = {}
    # the paper's pack empties on nds-30 at 169 km (infeasible, no W h/km), inside the
    # 202.4 km FASTSim drove: the cross-check of the powertrain uses cells of twice the
    # capacity (same resistance tables) so that the pack lasts the compared samples
    big = cfg.replace(battery__cell_capacity_ah=2.0 * cfg.battery.cell_capacity_ah)
    for name in DRIVES:
        drive = cycles.load(name).flat()
        drive = drive.head(ref["samples"][name]) if name in ref["samples"] else drive
        for kind in KINDS:
            c = big if name in ref["samples"] else cfg
            r = cycle_sim.simulate(c.replace(drivetrain__kind=kind), drive, "zero")
            ours[(name, kind)] = r.energy_wh_per_km
    kinds = list(KINDS)
    lines = [
        f"Cross-check, policy zero, every drive flat, against FASTSim {ref['version']} "
        f"({ref['date']}; `{ref['command']}`). The FASTSim car: {ref['car']}.",
        "",
        "| drive | FASTSim [W h/km] | FASTSim met the trace | "
        + " | ".join(f"{k} [W h/km] | {k} vs FASTSim" for k in kinds)
        + " |",
        "|---|---|---|" + "---|---|" * len(kinds),
    ]
    for name in DRIVES:
        fs = ref["wh_per_km"][name]
        cells = " | ".join(
            f"{ours[(name, k)]:.2f} | {100 * (ours[(name, k)] / fs - 1):+.1f} %" for k in kinds
        )
        part = ref["samples"].get(name)
        label = f"{name} (first {part} samples)" if part else name
        met = "yes" if ref["trace_met"][name] else "no"
        lines.append(f"| {label} | {fs:.2f} | {met} | {cells} |")
    lines += [
        "",
        "The differences come from the powertrain models (FASTSim: one efficiency curve of M "
        "against its power fraction and a constant battery efficiency; here M's loss map over "
        "torque and speed, the DM's no-load loss for the MLTD and the cells' resistance) and, "
        "where FASTSim did not meet the trace (M's power limit on the real drives' hardest "
        "accelerations), from the distance it fell behind.",
    ]
    return lines


def _model_lines(cfg: Config, rows: list[dict]) -> list[str]:
    """The real drives on the equilibrium beside the paper's model (cornering resistance off
    and on), MLTD, policy zero: W h/km, the tyres' mean drag and the largest steer."""
    real = [d for d in DRIVES if d.startswith("nds-")]
    eq = {r["cycle"]: r for r in rows if r["kind"] == "mltd" and r["policy"] == "zero"}
    paper = paper_turns(cfg).replace(drivetrain__kind="mltd")
    off = {n: cycle_sim.simulate(paper, cycles.load(n), "zero").summary() for n in DRIVES}
    on_cfg = paper.replace(vehicle__cornering_resistance=True)
    on = {n: cycle_sim.simulate(on_cfg, cycles.load(n), "zero").summary() for n in real}
    lines = [
        "The drives on the equilibrium beside the paper's model (MLTD, policy zero; the paper's "
        "model with `vehicle.cornering_resistance` off and on, its algebraic F_yf sin(alpha_f) + "
        "F_yr sin(alpha_r) at the step's a_y):",
        "",
        "| drive | equilibrium [W h/km] | paper, off [W h/km] | paper, on [W h/km] | "
        "equilibrium - paper off | tyre drag (mean over distance) [N] | largest steer [deg] |",
        "|---|---|---|---|---|---|---|",
    ]
    for n in DRIVES:
        e, o = eq[n], off[n]
        c = on[n]["energy_wh_per_km"] if n in on else float("nan")
        lines.append(
            f"| {n} | {e['energy_wh_per_km']:.2f} | {o['energy_wh_per_km']:.2f} | {c:.2f} | "
            f"{e['energy_wh_per_km'] - o['energy_wh_per_km']:+.2f} | "
            f"{e['cornering_resistance_n'] or 0.0:.1f} | {e['steer_deg'] or 0.0:.1f} |"
        )
    gaps = [
        abs(eq[n]["energy_wh_per_km"] - on[n]["energy_wh_per_km"])
        for n in real
        if math.isfinite(eq[n]["energy_wh_per_km"] or math.nan)
    ]
    worst = max(gaps, default=math.nan)
    lines += [
        "",
        "The EPA schedules have no curvature: there the equilibrium is the straight road "
        "(zero sideslip and steer, the drive force the road load), and its energy is the "
        "paper model's to rounding. On the real drives every turn costs the tyres' slip "
        f"power, so the equilibrium spends more, within {worst:.2f} W h/km of the paper model "
        "with its algebraic cornering resistance on (an independent reading of the same "
        "drag); nan where the pack empties (nds-30).",
    ]
    return lines


#: The drive whose vectoring policies the quick run leaves out (234 km: on the equilibrium
#: each policy solves every step at several splits, about 6 s a policy and kind).
LONG_DRIVE = "nds-30"


@report_section(
    quick="The long drive (:data:`LONG_DRIVE`) with the zero split only, not every policy.",
    out="Directory for the three PNGs.",
)
def section_cycles(cfg: Config, out: Path, quick: bool) -> Section:
    """Energy over drive cycles with turns: every policy and drivetrain kind, FASTSim check."""
    out = Path(out)
    if quick:
        short = [d for d in DRIVES if d != LONG_DRIVE]
        rows = cycle_sim.energy_table(cfg, short)
        rows += cycle_sim.energy_table(cfg, [LONG_DRIVE], ("zero",))
    else:
        rows = cycle_sim.energy_table(cfg, DRIVES)
    text = [
        f"Turn model: {resolve(cfg).turn_model} (`vehicle.turn_model`; on the equilibrium "
        "each step is one steady state of the planar balance, its drive force carrying the "
        "tyres' drag and its wheel speeds the sideslip, by batched Newton on the balance "
        "rows; a policy chooses its split on the states solved at five splits over the "
        "drivetrain's bounds, and the chosen split's own state feeds the machines, T_dm and "
        "the energy).",
        *(
            [
                "",
                f"Quick run: {LONG_DRIVE} with the zero split only (`make reproduce` runs "
                "every policy on it).",
            ]
            if quick
            else []
        ),  # fmt: skip
        "",
        "Quasi-static simulation along each drive (mltd_opt/analysis/cycle_sim.py): a_x from "
        "the speed trace, a_y = v^2 kappa from the measured curvature, grade from the smoothed "
        "GPS elevation, the steady-turn wheel speeds, regeneration through the front axle "
        "within M's envelope, the front grip and the battery's charge limit (friction brakes "
        "for the rest), no auxiliary load, SOC from 0.9. Every drivetrain kind: the twin motors "
        "as two machines, each at its wheel's speed, in its own envelope, with its own loss and "
        "inverter, regenerating through both. Energy = energy drawn from the cells "
        "(V_oc I), net of regeneration. Policies (tv_policy.py): zero = no vectoring; "
        "max_grip = the split that maximises the remaining lateral grip at each step; "
        "min_energy = the split that minimises the machines' input at each step (never above "
        "zero). Grip-limited: share of moving steps whose (a_x, a_y) is beyond the tyres' grip "
        "at the applied split; beyond grip: share beyond the grip at every split in the "
        "drivetrain's bounds (|a_y| > a_y*(v, a_x): the equilibrium's own limit turn on "
        "the equilibrium, the fast cornering solver's on the paper's model); "
        "actuator-limited: share where the actuator's envelope held the policy back. Actuator "
        "energy: the DM's own for the MLTD; for brake_tv, clutch_tvd and twin_motor (no "
        "vectoring machine of their own) the split's cost, the machines' energy at the applied "
        "split minus at zeta = 0. nds-30 (234 km) needs more than the pack holds: the pack "
        "empties at about 169 km (status infeasible, where it empties in the reason; no "
        "energy per km, nan in the table). The FASTSim cross-check of nds-30's first 202.4 km "
        "uses cells of twice the capacity so that the pack lasts.",
        "",
        *_energy_lines(rows, "Energy per km by drive, drivetrain kind and policy:"),
    ]
    if resolve(cfg).on_equilibrium:
        text += ["", *_model_lines(cfg, rows)]
    elif _has_cornering_resistance(cfg):
        real = [d for d in DRIVES if d.startswith("nds-")]
        states = (False, True)
        cr_rows = []
        for on in states:
            c_cfg = cfg.replace(vehicle__cornering_resistance=on)
            for r in cycle_sim.energy_table(c_cfg, real, ("zero",)):
                cr_rows.append(
                    {**r, "policy": f"zero, cornering resistance {'on' if on else 'off'}"}
                )
        text += ["", *_energy_lines(cr_rows, "Real drives with cornering resistance off and on:")]
    text += ["", *_fastsim_lines(cfg)]
    drive = cycles.load(MAP_DRIVE)
    figs = [
        save_figure(plot_cycle_map(drive), out, "cycle_map.png"),
        save_figure(plot_cycle_traces(drive), out, "cycle_traces.png"),
        save_figure(plot_energy_by_policy(rows), out, "cycle_energy_by_policy.png"),
    ]
    kinds = list(dict.fromkeys(r["kind"] for r in rows))
    stats = {"simulations": len(rows), "policies": list(POLICIES), "kinds": kinds}
    return Section("Drive cycles with turns", [], figs, "\n".join(text), stats, kind="study")
