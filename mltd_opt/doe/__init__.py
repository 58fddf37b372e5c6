"""Design of experiments: resumable cornering sweeps over config fields and conditions.

A DOE is declared in a TOML file (example: ``mltd_opt/data/doe_example.toml``)::

    name = "doe_example"
    base_config = "paper_case.toml"   # vehicle config, relative to this file; "paper" = default
    sampler = "sobol"                 # "grid" (full factorial), "lhs" or "sobol"
    n = 1024                          # points (lhs/sobol only; grid: product of the levels)
    seed = 2023                       # seed of the lhs/sobol sampler
    chunk_size = 256                  # points per chunk (one task, one Parquet file)
    batch_size = 128                  # points per vectorised NLP inside a chunk
    outputs = ["dm_requirement"]      # optional extra columns (see OUTPUTS)
    out_dir = "doe-out"               # optional default output directory (relative to the file)

    [fixed]                           # constants: conditions or dotted config fields
    ax_mps2 = 0.0

    [variables]                       # bounds = [lo, hi] and/or levels = [...]; grid: num
    speed_kmh = { bounds = [20.0, 140.0] }
    mu = { bounds = [0.3, 1.2] }
    "vehicle.mass_kg" = { bounds = [1200.0, 2000.0] }
    "gear_train.motor_ratio" = { levels = [6.0, 7.94, 10.0] }

Variables are the conditions ``speed_kmh`` [km/h], ``mu`` [-], ``ax_mps2`` [m/s^2] and any
numeric config field by its dotted path (``vehicle.mass_kg``, ``gear_train.motor_ratio``; the
alias ``mass_kg`` means ``vehicle.mass_kg``). Conditions that are neither variable nor fixed
take the paper's point: 60 km/h, mu = 1.1, a_x = 0. With ``sampler = "grid"`` every variable
needs ``levels`` or ``bounds`` plus ``num`` (evenly spaced levels); with ``"lhs"`` / ``"sobol"``
(``scipy.stats.qmc``, seeded) a variable with ``bounds`` is sampled continuously and one with
``levels`` picks a level from its coordinate. Integer fields (tooth counts) are rounded.
``"saltelli"`` and ``"morris"`` are SALib's designs for the Sobol' indices (n (d + 2) points)
and Morris screening (n trajectories, n (d + 1) points), used by ``mltd-opt sensitivity``
(:mod:`mltd_opt.studies.sensitivity`).

Points are grouped only by what changes the kernel: the numeric vehicle fields vary per point
on the fast solver's one compiled kernel (each point's value checked against its range), so a
DOE over the CG height or the roll stiffnesses costs what one over the mass does; the
drivetrain's numbers (r_m, efficiencies, machine ratings) vary per point too, entering only
the domain and T_dm (:mod:`~mltd_opt.doe.pointwise`). The outputs ``ay_zeta0_mps2`` and
``tv_gain_mps2`` add a_y* at zeta = 0 and the torque-vectoring gain over it.

One module per job:

- :mod:`~mltd_opt.doe.spec`: the spec file (validated with :mod:`mltd_opt.schema`);
- :mod:`~mltd_opt.doe.sampling`: the points (grid, Latin hypercube, Sobol), chunks, hashes;
- :mod:`~mltd_opt.doe.solve`: solving one chunk (the function every worker runs);
- :mod:`~mltd_opt.doe.pointwise`, :mod:`~mltd_opt.doe.domain`: the drivetrain of many points
  and each point's domain (its own top speed), vectorised;
- :mod:`~mltd_opt.doe.store`: Parquet chunk files, the design file and the checksummed manifest;
- :mod:`~mltd_opt.doe.run`: running the chunks on ``dask.distributed`` or in this process;
- the command line is :mod:`mltd_opt.cli.doe` (``mltd-opt doe``, ``python -m mltd_opt.doe``).

Every stored row has a ``status`` of :class:`mltd_opt.status.Status` (``ok``, ``limited``,
``infeasible``: no equilibrium even driving straight, or a point config that fails validation;
``failed``: the solver did not converge) and a free-text ``reason``. Rerunning the same design
into the same directory resumes: stored chunks are verified against their checksums and only
the missing, truncated or altered ones are computed. A different design there is refused,
naming the difference.
"""

from mltd_opt.doe.run import DOERun, run_doe
from mltd_opt.doe.sampling import Design, config_hash, make_design
from mltd_opt.doe.solve import solve_chunk
from mltd_opt.doe.spec import (
    CONDITIONS,
    OUTPUT_GROUPS,
    OUTPUTS,
    SAMPLERS,
    DOEError,
    DOESpec,
    Variable,
    load_spec,
)
from mltd_opt.doe.store import FORMAT, load_results

__all__ = [
    "DOEError",
    "Variable",
    "DOESpec",
    "Design",
    "DOERun",
    "CONDITIONS",
    "OUTPUTS",
    "OUTPUT_GROUPS",
    "SAMPLERS",
    "FORMAT",
    "load_spec",
    "make_design",
    "config_hash",
    "run_doe",
    "load_results",
    "solve_chunk",
]
