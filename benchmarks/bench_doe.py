"""DOE runner benchmarks (``mltd_opt.doe``).

* a 20,000-point Latin-hypercube cornering sweep (v, mu_p, m, a_x, 3 motor ratios) end to
  end on a dask ``LocalCluster`` of 1 and of 2 worker processes (cluster start-up included),
  and in this process;
* the overhead per chunk on a dask ``LocalCluster`` (2 single-threaded worker processes):
  200 chunks of 10 points, overhead = (wall x workers - time spent solving the same chunks in
  this process) / chunks, i.e. scheduling, serialisation, result transfer and the Parquet
  write with its checksum, per chunk (cluster start-up excluded);
* the DOE's points solved in this process by the fast path and by Ipopt, in the same run.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from benchmarks import row
from mltd_opt import doe


def _spec(n: int, chunk_size: int, batch_size: int = 256) -> dict:
    return {
        "name": "bench",
        "base_config": "paper",
        "sampler": "lhs",
        "n": n,
        "seed": 0,
        "chunk_size": chunk_size,
        "batch_size": batch_size,
        "variables": {
            "speed_kmh": {"bounds": [20.0, 140.0]},
            "mu": {"bounds": [0.3, 1.2]},
            "ax_mps2": {"bounds": [-2.0, 2.0]},
            "vehicle.mass_kg": {"bounds": [1200.0, 2000.0]},
            "gear_train.motor_ratio": {"levels": [6.0, 7.94, 10.0]},
        },
    }


def bench_local_workers(quick: bool) -> list[dict]:
    """Points/s of an LHS sweep on a LocalCluster of 1 and 2 workers and in-process."""
    n = 2_000 if quick else 20_000
    spec = doe.load_spec(_spec(n, chunk_size=500))
    rows = []
    for label, kw in (
        ("1 dask worker", {"workers": 1}),
        ("2 dask workers", {"workers": 2}),
        ("in-process", {"scheduler": "serial"}),
    ):
        with tempfile.TemporaryDirectory() as tmp:
            run = doe.run_doe(spec, Path(tmp) / "out", progress=False, **kw)
        counts = run.status_counts
        detail = (
            f"{n:,} points, {run.n_chunks} chunks of 500, batch 256, in {run.seconds:.2f} s; "
            f"{counts['ok']} ok, {counts['infeasible']} infeasible, {counts['failed']} failed"
        )
        rows.append(row(f"DOE sweep, {label}", n / run.seconds, "points/s", detail))
    return rows


def bench_chunk_overhead(quick: bool) -> list[dict]:
    """Per-chunk overhead of a dask LocalCluster (2 processes).

    200 chunks of 10 points; overhead = (wall x 2 - wall of the same chunks solved in this
    process) / chunks: scheduling, serialisation, result transfer, Parquet write and CPU
    contention with the scheduler, per chunk. Workers are started and warmed up (problem and
    solver caches) before timing.
    """
    from distributed import Client, LocalCluster

    n_chunks = 50 if quick else 200
    spec = doe.load_spec(_spec(10 * n_chunks, chunk_size=10, batch_size=32))
    warm = doe.load_spec(_spec(40, chunk_size=10, batch_size=32) | {"seed": 1})
    with tempfile.TemporaryDirectory() as tmp:
        doe.run_doe(warm, Path(tmp) / "warm", scheduler="serial", progress=False)
        base = doe.run_doe(spec, Path(tmp) / "serial", scheduler="serial", progress=False)
    rows = [
        row(
            "chunks solved in-process (baseline)",
            base.seconds / n_chunks * 1e3,
            "ms/chunk",
            f"{n_chunks} chunks of 10 points in {base.seconds:.2f} s",
        )
    ]
    with (
        LocalCluster(
            n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None
        ) as cluster,
        Client(cluster) as client,
        tempfile.TemporaryDirectory() as tmp,
    ):
        doe.run_doe(warm, Path(tmp) / "warm", scheduler=client, progress=False)
        run = doe.run_doe(spec, Path(tmp) / "run", scheduler=client, progress=False)
    per = (run.seconds * 2 - base.seconds) / n_chunks
    detail = f"{n_chunks} chunks of 10 points, wall {run.seconds:.2f} s on 2 workers"
    rows.append(row("chunk overhead, dask LocalCluster (2)", per * 1e3, "ms/chunk", detail))
    return rows


def bench_fast_vs_ipopt(quick: bool) -> list[dict]:
    """The DOE's points solved in this process by the fast path and by Ipopt, in one run."""
    import os

    from mltd_opt.doe.sampling import make_design
    from mltd_opt.doe.solve import solve_points

    n = 1_000 if quick else 4_000
    design = make_design(doe.load_spec(_spec(n, chunk_size=n)))
    spec = design.spec
    solve_points(
        {c: a[:64] for c, a in design.columns.items()}, spec.base, 256, spec.outputs
    )  # build the kernel before timing
    times = {}
    for solver in ("ipopt", "fast"):
        t0 = time.perf_counter()
        solve_points(design.columns, spec.base, spec.batch_size, spec.outputs, solver=solver)
        times[solver] = time.perf_counter() - t0
    ratio = times["ipopt"] / times["fast"]
    load = f"load {os.getloadavg()[0]:.1f}"
    return [
        row(
            f"DOE points in-process, {solver}",
            n / times[solver],
            "points/s",
            f"{n:,} LHS points (3 motor ratios) in {times[solver]:.2f} s; fast {ratio:.0f}x "
            f"Ipopt; {load}",
        )
        for solver in ("ipopt", "fast")
    ]


BENCHMARKS = [bench_local_workers, bench_chunk_overhead, bench_fast_vs_ipopt]
