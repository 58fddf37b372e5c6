"""Design studies over vehicle fields on the one fast kernel (issue 26).

* the one-time compile of the kernel (into an empty cache), reported apart;
* a 16,384-point Sobol' DOE over six vehicle fields (CG height, track, both axle distances,
  both roll stiffnesses), mu and speed on a dask LocalCluster of 2 workers (started and
  warmed before timing: cluster start-up and compiles excluded);
* a Sobol' study of 8 parameters, N = 4,096 (the design at 2N: 81,920 evaluations), on the
  same cluster: the DOE and SALib's analysis (indices at N and 2N) timed apart;
* the cache after a 1M-point DOE over continuous vehicle fields holds what it held after the
  first point (the same files, the same bytes);
* a 16,384-point Sobol' DOE over a drivetrain field (the gear ratio r_m), mu and speed, in
  this process: one group, the top speed of every point at once (before: a config, a case
  and a root solve per distinct r_m, 9 ms CPU a point on main 0720c4f).
"""

from __future__ import annotations

import contextlib
import os
import tempfile
import time
from pathlib import Path

from benchmarks import row

SIX = {
    "vehicle.cg_height_m": [0.45, 0.65],
    "vehicle.track_m": [1.45, 1.65],
    "vehicle.cg_to_front_axle_m": [1.15, 1.35],
    "vehicle.cg_to_rear_axle_m": [1.43, 1.63],
    "vehicle.roll_stiffness_front_nm_per_rad": [4.0e4, 1.0e5],
    "vehicle.roll_stiffness_rear_nm_per_rad": [5.0e4, 1.1e5],
}


def _doe_spec(n: int, chunk_size: int) -> dict:
    return {
        "name": "vehicle fields",
        "sampler": "sobol",
        "n": n,
        "seed": 26,
        "chunk_size": chunk_size,
        # the fast kernel covers the paper's turn model (the equilibrium goes to Newton/Ipopt)
        "fixed": {"vehicle.turn_model": "paper"},
        "variables": {
            "speed_kmh": {"bounds": [30.0, 140.0]},
            "mu": {"bounds": [0.4, 1.2]},
            **{k: {"bounds": b} for k, b in SIX.items()},
        },
    }


@contextlib.contextmanager
def _fresh_cache():
    """An empty cache directory for this process and the workers it starts."""
    old = os.environ.get("XDG_CACHE_HOME")
    with tempfile.TemporaryDirectory() as tmp:
        os.environ["XDG_CACHE_HOME"] = tmp
        try:
            yield Path(tmp) / "mltd_opt"
        finally:
            if old is None:
                os.environ.pop("XDG_CACHE_HOME", None)
            else:
                os.environ["XDG_CACHE_HOME"] = old


def _cache_state(root: Path) -> dict:
    return {
        str(f.relative_to(root)): f.stat().st_size for f in sorted(root.rglob("*")) if f.is_file()
    }


@contextlib.contextmanager
def _cluster(workers: int = 2):
    from distributed import Client, LocalCluster

    with (
        LocalCluster(
            n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
    ):
        yield client


def bench_vehicle_doe(quick: bool) -> list[dict]:
    """The one-time compile, then a 16,384-point Sobol' DOE over 6 vehicle fields, mu, v."""
    from mltd_opt import doe
    from mltd_opt.analysis.cornering import fast_kernel

    n = 4_096 if quick else 16_384
    rows = []
    with _fresh_cache() as root, tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        fast_kernel.compiled(fast_kernel.Structure(True, None, False))
        compile_s = time.perf_counter() - t0
        rows.append(
            row(
                "fast kernel compile (once per structure)",
                compile_s,
                "s",
                "rows derived, C generated and compiled into an empty cache; every vehicle "
                "shares the library",
            )
        )
        spec = doe.load_spec(_doe_spec(n, chunk_size=n // 8))
        warm = doe.load_spec(_doe_spec(64, chunk_size=32) | {"seed": 1})
        with _cluster(2) as client:
            doe.run_doe(warm, Path(tmp) / "warm", scheduler=client, progress=False)
            run = doe.run_doe(spec, Path(tmp) / "run", scheduler=client, progress=False)
        c = run.status_counts
        libs = len(list((root / "fast_kernels").glob("*.so")))
        rows.append(
            row(
                f"Sobol' DOE, 6 vehicle fields + mu + v, {n:,} points, 2 workers",
                run.seconds,
                "s",
                f"{n / run.seconds:,.0f} points/s; {run.n_chunks} chunks; {c['ok']} ok, "
                f"{c['limited']} limited, {c['infeasible']} infeasible, {c['failed']} failed; "
                f"{libs} kernel library in the cache; cluster start-up and compile excluded; "
                f"load {os.getloadavg()[0]:.1f} (target < 10 s)",
            )
        )
    return rows


def bench_sobol_study(quick: bool) -> list[dict]:
    """A Sobol' study of 8 parameters at N = 4,096 (81,920 evaluations) on 2 workers."""
    from mltd_opt.studies import sensitivity as sa

    n = 512 if quick else 4_096
    rows = []
    doc = {
        "name": "8 parameters",
        "method": "sobol",
        "n": n,
        "seed": 8,
        "chunk_size": 8_192,
        "outputs": ["ay_max_mps2", "zeta_opt", "t_dm_nm"],
        "fixed": {"ax_mps2": 0.0, "vehicle.turn_model": "paper"},  # the fast kernel's model
        "variables": {
            "speed_kmh": {"bounds": [40.0, 120.0]},
            "mu": {"bounds": [0.6, 1.1]},
            **{k: {"bounds": b} for k, b in SIX.items()},
        },
    }
    with tempfile.TemporaryDirectory() as tmp, _cluster(2) as client:
        warm = sa.load_study(doc | {"n": 8, "seed": 1})
        sa.run_study(warm, Path(tmp) / "warm", scheduler=client)
        study = sa.load_study(doc)
        w0, c0 = _worker_cpu(client), time.process_time()
        t0 = time.perf_counter()
        outputs = sa._doe_outputs(study, Path(tmp) / "run", client, None, False)
        t_doe = time.perf_counter() - t0
        c_doe, c_workers = time.process_time() - c0, _worker_cpu(client) - w0
        x = sa.unit_sample("saltelli", len(study.variables), 2 * n, study.seed)
        t1, c1 = time.perf_counter(), time.process_time()
        res = sa.analyse(study, x, outputs)
        t_an, c_an = time.perf_counter() - t1, time.process_time() - c1
    conv = ", ".join(f"{k} {'yes' if v else 'no'}" for k, v in res["converged"].items())
    cpu = c_doe + c_workers + c_an
    rows.append(
        row(
            f"Sobol' study, 8 parameters, N = {n:,}, 3 outputs, 2 workers",
            t_doe + t_an,
            "s",
            f"{res['evaluations']:,} evaluations: DOE {t_doe:.1f} s ({c_workers:.1f} s CPU in "
            f"the workers, {c_doe:.1f} s in this process: design, Parquet), analysis (SALib's "
            f"estimator at N and 2N, 100 resamples at 2N) {t_an:.1f} s ({c_an:.1f} s CPU); "
            f"{cpu:.1f} s CPU in all (on 2 idle cores about {cpu / 2:.1f} s or more of wall); "
            f"converged: {conv}; load {os.getloadavg()[0]:.1f}; target < 30 s",
        )
    )
    return rows


def _worker_cpu(client) -> float:
    """CPU seconds the dask workers' processes have used so far (summed)."""
    return float(sum(client.run(time.process_time).values()))


def bench_cache_after_many_points(quick: bool) -> list[dict]:
    """The cache after one point and after a 1M-point DOE over continuous vehicle fields."""
    from mltd_opt import doe

    n = 131_072 if quick else 1_048_576
    with _fresh_cache() as root, tempfile.TemporaryDirectory() as tmp:
        doe.run_doe(
            doe.load_spec(_doe_spec(1, chunk_size=1) | {"sampler": "lhs"}),
            Path(tmp) / "one",
            scheduler="serial",
            progress=False,
        )
        first = _cache_state(root)
        with _cluster(2) as client:
            run = doe.run_doe(
                doe.load_spec(_doe_spec(n, chunk_size=65_536)),
                Path(tmp) / "many",
                scheduler=client,
                progress=False,
            )
        after = _cache_state(root)
    same = first == after
    diff = sorted(set(first.items()) ^ set(after.items()))
    return [
        row(
            f"cache after a {n:,}-point DOE over 6 vehicle fields",
            sum(after.values()) / 1e3,
            "kB",
            f"{'the same files and bytes as' if same else 'DIFFERENT from'} after the first "
            f"point ({len(first)} files, {sum(first.values()) / 1e3:.0f} kB"
            f"{'' if same else f'; differing: {diff}'}); DOE "
            f"{run.seconds:.1f} s, {n / run.seconds:,.0f} points/s on 2 workers",
        )
    ]


# field -> (bounds, the measured cost before it varied per point: commit, ms CPU a point)
_DRIVETRAIN_FIELDS = {
    "gear_train.motor_ratio": ([5.0, 12.0], "main 0720c4f: one group per r_m value, 9.0"),
    "traction_motor.rated_power_kw": ([40.0, 160.0], "main 5d9de5f: M built per value, 0.55"),
    "battery.motor_resistance_ohm": ([0.0, 0.5], "main 5d9de5f: one group per value, 9.9"),
}


def bench_drivetrain_doe(quick: bool) -> list[dict]:
    """A 16,384-point Sobol' DOE over mu, speed and one of r_m, M's rated power or the
    battery's R_mg, in this process (serial)."""
    from mltd_opt import doe

    n = 2_048 if quick else 16_384

    def spec(name, points, seed=26):
        return doe.load_spec(
            {
                "name": "drivetrain field",
                "sampler": "sobol",
                "n": points,
                "seed": seed,
                "chunk_size": min(points, 4_096),
                "fixed": {"ax_mps2": 0.0, "vehicle.turn_model": "paper"},
                "variables": {
                    "speed_kmh": {"bounds": [30.0, 200.0]},
                    "mu": {"bounds": [0.4, 1.2]},
                    name: {"bounds": _DRIVETRAIN_FIELDS[name][0]},
                },
            }
        )

    rows = []
    for name, (_, before) in _DRIVETRAIN_FIELDS.items():
        with tempfile.TemporaryDirectory() as tmp:
            doe.run_doe(spec(name, 64, seed=1), Path(tmp) / "warm", scheduler="serial",
                        progress=False)  # fmt: skip
            c0 = time.process_time()
            run = doe.run_doe(spec(name, n), Path(tmp) / "run", scheduler="serial", progress=False)
            cpu = time.process_time() - c0
            reasons = doe.load_results(Path(tmp) / "run").column("reason").to_pylist()
        above = sum("above the car's top speed" in r for r in reasons)
        c = run.status_counts
        rows.append(
            row(
                f"Sobol' DOE, {name} + mu + v, {n:,} points, in-process",
                1e3 * cpu / n,
                "ms/point CPU",
                f"{run.seconds:.1f} s wall, {cpu:.1f} s CPU; {c['ok']} ok, {c['limited']} "
                f"limited, {c['infeasible']} infeasible ({above} above their own top speed), "
                f"{c['failed']} failed; one group per chunk (before, {before} ms CPU a point "
                f"on 2,048 points); load {os.getloadavg()[0]:.1f}",
            )
        )
    return rows


BENCHMARKS = [
    bench_vehicle_doe,
    bench_sobol_study,
    bench_cache_after_many_points,
    bench_drivetrain_doe,
]
