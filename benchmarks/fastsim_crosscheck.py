"""Cross-check of the cycle simulation's energy per km against FASTSim 3.1 (run manually).

FASTSim is NOT a project dependency: it lives in its own venv, made with::

    python3 -m venv /work/fastsim-venv
    /work/fastsim-venv/bin/pip install "fastsim==3.1.*"

Run (from the repository root, with the project's venv)::

    PYTHONPATH=$PWD .venv/bin/python benchmarks/fastsim_crosscheck.py \
        [--fastsim-python /work/fastsim-venv/bin/python] [--json OUT.json]

The script simulates the speed-only cycles (UDDS, HWFET) and four real drives with ``--flat``
(nds-8 urban, nds-15 suburban, nds-31 highway, nds-30 the 234 km highway drive) with ``--policy
zero`` in mltd-opt, then sends the same speed traces to a worker process in the FASTSim venv
(this file run with ``--fastsim-worker``; it imports only fastsim and json). The FASTSim car is
its ``2016 Nissan Leaf 30 kWh`` resource made into *the same car*: the paper case's mass, drag
coefficient, frontal area, rolling resistance and wheel radius, no wheel inertia, the paper's
transmission efficiency eta_t, M's 80 kW, the paper pack's nominal energy, no accessories (zero
auxiliary load, no cabin, no HVAC, no battery thermal model), sea-level air (elevation 0 m,
FASTSim's density from it), SOC 0.9 at the start with the SOC window opened to [0, 1]. FASTSim
keeps its own Leaf motor efficiency curve (efficiency vs power fraction) and its constant
battery efficiency; mltd-opt uses its M loss map, the DM's no-load loss (MLTD) and the Saft cell
resistance. FASTSim 3.1 stops a whole run with an error at a step it cannot solve (nds-30:
regenerative braking beyond its charge power); such a drive is compared again, both models, up
to that step. The energy compared is the chemical energy out of the battery net of regeneration,
per km (FASTSim ``energy_out_chemical_joules`` / distance; mltd-opt ``energy_wh_per_km``).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

CYCLES = ("udds", "hwfet", "nds-8", "nds-15", "nds-31", "nds-30")
LEAF = "2016 Nissan Leaf 30 kWh thrml.yaml"


def _fastsim_worker() -> None:
    """Read {car, cycles} as JSON on stdin; print {name: {wh_per_km, km}} as JSON."""
    import fastsim as fsim

    job = json.load(sys.stdin)
    car = job["car"]
    d = fsim.Vehicle.from_resource(LEAF).to_dict()
    d["cabin"], d["hvac"] = "None", "None"
    d["pwr_aux_base_watts"] = 0.0
    d["mass_kilograms"] = car["mass_kg"]
    ch = d["chassis"]
    ch["drag_coef"] = car["drag_coefficient"]
    ch["frontal_area_square_meters"] = car["frontal_area_m2"]
    ch["wheel_rr_coef"] = car["rolling_resistance_coefficient"]
    ch["wheel_radius_meters"] = car["wheel_radius_m"]
    ch["wheel_inertia_kilogram_square_meters"] = 0.0
    bev = d["pt_type"]["BEV"]
    bev["res"]["thrml"] = "None"
    bev["res"]["energy_capacity_joules"] = car["battery_energy_j"]
    bev["res"]["min_soc"], bev["res"]["max_soc"] = 0.0, 1.0
    bev["res"]["state"]["soc"] = car["soc_start"]
    bev["em"]["pwr_out_max_watts"] = car["m_power_w"]
    bev["transmission"]["eff_interp"] = car["eta_t"]
    params = fsim.SimParams.default().to_dict()
    params["trace_miss_opts"] = "Allow"  # fall behind where the car cannot follow (as mltd-opt
    # flags it, M beyond its envelope), instead of stopping with an error
    sim_params = fsim.SimParams.from_dict(params)
    out = {"fastsim_version": fsim.__version__}
    for name, cyc in job["cycles"].items():
        veh = fsim.Vehicle.from_dict(d)
        n = len(cyc["time_s"])
        c = fsim.Cycle.from_dict(
            {
                "time_seconds": cyc["time_s"],
                "speed_meters_per_second": cyc["speed_mps"],
                "grade": [0.0] * n,
                "elev_meters": [0.0] * n,
                "name": name,
            }
        )
        sd = fsim.SimDrive(veh, c, sim_params)
        try:
            sd.run()
        except RuntimeError as e:  # FASTSim stops the whole run at a step it cannot solve
            msg = str(e)
            step = msg.split("time step:", 1)[1].split()[0] if "time step:" in msg else "-1"
            out[name] = {"error": " ".join(msg.split())[:600], "failed_step": int(step)}
            continue
        r = sd.to_dict()
        res = r["veh"]["pt_type"]["BEV"]["res"]["state"]
        km = r["veh"]["state"]["dist_meters"] / 1e3
        out[name] = {
            "wh_per_km": res["energy_out_chemical_joules"] / 3600.0 / km,
            "km": km,
            "cyc_met": bool(r["veh"]["state"]["cyc_met_overall"]),
        }
    print(json.dumps(out))


def _run_fastsim(fastsim_python: str, car: dict, loaded: dict) -> dict:
    """FASTSim's results of the cycles ``loaded`` (name -> DriveCycle), from its own venv."""
    traces = {
        name: {"time_s": c.time_s.tolist(), "speed_mps": c.speed_mps.tolist()}
        for name, c in loaded.items()
    }
    p = subprocess.run(
        [fastsim_python, __file__, "--fastsim-worker"],
        input=json.dumps({"car": car, "cycles": traces}),
        capture_output=True,
        text=True,
    )
    if p.returncode != 0:
        raise RuntimeError(f"the FASTSim worker failed: {p.stderr.strip()[-2000:]}")
    return json.loads(p.stdout)


def crosscheck(fastsim_python: str) -> dict:
    """Energy per km of mltd-opt (every drivetrain kind, policy zero) and FASTSim per cycle.

    Parameters
    ----------
    fastsim_python : str
        The FASTSim venv's Python.

    Returns
    -------
    dict
        ``{"fastsim_version", "rows": [{cycle, km, fastsim_wh_per_km, <kind>_wh_per_km, ...}]}``;
        a cycle FASTSim cannot finish has ``fastsim_error`` and is compared again up to the
        step where FASTSim stopped (row ``<name>[:<step>]``).
    """
    from mltd_opt import cycles
    from mltd_opt.analysis import cycle_sim
    from mltd_opt.analysis.energy_cruise import battery_pack
    from mltd_opt.config import paper_case
    from mltd_opt.drivetrain import KINDS, from_config

    cfg = paper_case()
    veh = cfg.vehicle
    car = {
        "mass_kg": veh.mass_kg,
        "drag_coefficient": veh.drag_coefficient,
        "frontal_area_m2": veh.frontal_area_m2,
        "rolling_resistance_coefficient": veh.rolling_resistance_coefficient,
        "wheel_radius_m": veh.wheel_radius_m,
        "battery_energy_j": battery_pack(cfg).nominal_energy_j,
        "soc_start": cfg.cycle.soc_start,
        "m_power_w": cfg.traction_motor.rated_power_w,
        "eta_t": from_config(cfg).eta_t,
    }
    loaded = {name: cycles.load(name).flat() for name in CYCLES}
    fs = _run_fastsim(fastsim_python, car, loaded)
    for name, c in list(loaded.items()):
        # where FASTSim failed at a step, both compare on the cycle up to that step
        step = fs[name].get("failed_step", -1) if "error" in fs[name] else None
        if step is not None and step > 2:
            part = c.head(step)
            loaded[part.name] = part
            fs.update(_run_fastsim(fastsim_python, car, {part.name: part}))
    rows = []
    for name, c in loaded.items():
        row = {"cycle": name, "km": c.distance_m / 1e3}
        if "error" in fs[name]:
            row["fastsim_error"] = fs[name]["error"]
        else:
            row["fastsim_wh_per_km"] = fs[name]["wh_per_km"]
            row["fastsim_cycle_met"] = fs[name]["cyc_met"]
        for kind in KINDS:
            r = cycle_sim.simulate(cfg.replace(drivetrain__kind=kind), c, "zero")
            row[f"{kind}_wh_per_km"] = r.energy_wh_per_km
        rows.append(row)
    return {"fastsim_version": fs["fastsim_version"], "car": car, "rows": rows}


def main(argv=None) -> int:
    """Command line (see the module docstring).

    Parameters
    ----------
    argv : list of str, optional
        Arguments.

    Returns
    -------
    int
        0.
    """
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--fastsim-worker", action="store_true", help=argparse.SUPPRESS)
    ap.add_argument("--fastsim-python", default="/work/fastsim-venv/bin/python")
    ap.add_argument("--json", help="also write the result here")
    ns = ap.parse_args(argv)
    if ns.fastsim_worker:
        _fastsim_worker()
        return 0
    out = crosscheck(ns.fastsim_python)
    for r in out["rows"]:
        print(
            ", ".join(
                f"{k} = {v:.2f}" if isinstance(v, float) else f"{k} = {v}" for k, v in r.items()
            )
        )
    if ns.json:
        Path(ns.json).write_text(json.dumps(out, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
