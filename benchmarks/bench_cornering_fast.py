"""The fast exact cornering solver against batched Ipopt and the paper's algorithm (issue 15).

* solver throughput at 10k, 100k and 1M random points (v 20-140 km/h, mu 0.75-1.1, m
  1200-2000 kg, a_x -1..1 m/s^2, as ``bench_cornering``'s sweep), with the drivetrain's
  machine limits (the default problem) and without (the paper's): the fast path end to end
  through ``cornering.sweep`` (screen, fast solve, Ipopt for what it cannot certify); Ipopt
  (``solver="ipopt"``) and the paper's algorithm only on a subsample, extrapolated (linear in
  n: both solve point by point or in fixed-size batches), as ratios in the same run;
* ``solve_fast`` with one thread against all cores (the blocks in parallel threads);
* memory per point (tracemalloc's peak during a fast sweep at two sizes);
* ``mltd-opt sweep ... --out FILE.parquet`` in a subprocess (interpreter start-up included)
  for 10k and 1M points.

Every timing carries the 1-minute load average: the machine is shared.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

from benchmarks import row
from mltd_opt.analysis import cornering as mc
from mltd_opt.analysis.cornering.fast import solve_fast
from mltd_opt.analysis.cornering.fast_kernel import kernel as fast_kernel
from mltd_opt.config import paper_case
from mltd_opt.units import KMH_TO_MPS

IPOPT_SUBSAMPLE = 2_000
PAPER_SUBSAMPLE = 5


def _points(n, seed=0):
    rng = np.random.default_rng(seed)
    return (
        rng.uniform(20.0, 140.0, n) * KMH_TO_MPS,
        rng.uniform(-1.0, 1.0, n),
        rng.uniform(0.75, 1.1, n),
        rng.uniform(1200.0, 2000.0, n),
    )


def _timed(fn):
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def _load() -> str:
    """The 1-minute load average (the machine is shared: timings are read with it)."""
    return f"load {os.getloadavg()[0]:.1f}"


def bench_fast_vs_ipopt_vs_paper(quick: bool) -> list[dict]:
    """Points per second of the three methods at 10k, 100k, 1M points, as ratios.

    With the default problem (the drivetrain's machine limits in the NLP and in the fast
    kernel) and without them (the paper's problem); Ipopt measured on a subsample of each.
    """
    cfg = paper_case()
    veh = cfg.vehicle
    v, ax, mu, m = _points(PAPER_SUBSAMPLE, 1)
    t_paper, _ = _timed(
        lambda: [mc.paper_method(veh, v[i], ax[i], mu[i]) for i in range(PAPER_SUBSAMPLE)]
    )
    paper_pps = PAPER_SUBSAMPLE / t_paper
    rows = [row("paper algorithm", paper_pps, "points/s", f"{PAPER_SUBSAMPLE} points; {_load()}")]
    for limits in (True, False):
        prob = mc.problem_for(cfg, machine_limits=limits)
        tag = "machine limits" if limits else "no machine limits"
        # build the kernel and the Ipopt batch solver (256 points) before timing
        mc.sweep(prob, *_points(300, 9))
        mc.sweep(prob, *_points(300, 9), solver="ipopt")
        sub = _points(IPOPT_SUBSAMPLE, 1)
        t_ipopt, _ = _timed(lambda prob=prob, sub=sub: mc.sweep(prob, *sub, solver="ipopt"))
        ipopt_pps = IPOPT_SUBSAMPLE / t_ipopt
        detail = f"{IPOPT_SUBSAMPLE} points measured; {_load()}"
        rows.append(row(f"Ipopt batched sweep, {tag}", ipopt_pps, "points/s", detail))
        kn = fast_kernel(prob)
        for n in (10_000, 100_000) if quick else (10_000, 100_000, 1_000_000):
            pts = _points(n, 2)
            e0 = kn.evaluations
            dt, res = _timed(lambda pts=pts, prob=prob: mc.sweep(prob, *pts))
            pps = n / dt
            evals = (kn.evaluations - e0) / n
            by_fast = int(np.sum(np.array(res.solver) == "fast"))
            detail = (
                f"{n:,} points in {dt:.2f} s ({1e6 / pps:.1f} us a point, {evals:.1f} kernel "
                f"evaluations a point), {by_fast:,} by the "
                f"fast path, {n - by_fast:,} by Ipopt; {pps / ipopt_pps:.0f}x Ipopt, "
                f"{pps / paper_pps:.0f}x the paper's algorithm (both extrapolated from "
                f"subsamples: Ipopt {n / ipopt_pps:.0f} s, paper {n / paper_pps:.0f} s); "
                f"{_load()}"
            )
            rows.append(row(f"fast sweep {n:,} points, {tag}", pps, "points/s", detail))
    return rows


def bench_memory_per_point(quick: bool) -> list[dict]:
    """tracemalloc's peak during a fast sweep at n and 3n points: per point and constant.

    The blocks' working memory (one block a thread) does not grow with n, so the peak over
    one size mixes it with the per-point memory; two sizes separate them.
    """
    prob = mc.problem_for(paper_case())
    n = 20_000 if quick else 100_000
    mc.sweep(prob, *_points(100, 4))
    peaks = []
    for size in (n, 3 * n):
        pts = _points(size, 3)
        tracemalloc.start()
        mc.sweep(prob, *pts)
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    slope = (peaks[1] - peaks[0]) / (2 * n)
    const = peaks[0] - slope * n
    detail = (
        f"tracemalloc peak {peaks[0] / 1e6:.0f} MB at {n:,} points ({peaks[0] / n:.0f} B a "
        f"point), {peaks[1] / 1e6:.0f} MB at {3 * n:,}: {const / 1e6:.0f} MB of block working "
        "memory (constant in n) and the rest per point"
    )
    return [row("fast sweep memory", slope, "B/point", detail)]


def bench_threads(quick: bool) -> list[dict]:
    """``solve_fast`` with one thread and with all cores on the same points (machine limits).

    The process's CPU time over the wall time shows how much the threads overlapped (the
    machine is shared: a busy core shows as a ratio near 1).
    """
    prob = mc.problem_for(paper_case())
    n = 65_536 if quick else 262_144
    v, ax, mu, m = _points(n, 5)
    lo, hi = prob.zeta_bounds
    args = (prob, v, ax, mu, m, np.full(n, lo), np.full(n, hi))
    solve_fast(*args[:1], *(a[:100] for a in args[1:]))  # kernel built before timing
    rows = []
    for workers in (1, None):
        c0 = time.process_time()
        dt, _ = _timed(lambda workers=workers: solve_fast(*args, workers=workers))
        cpu = (time.process_time() - c0) / dt
        tag = "1 thread" if workers == 1 else f"{os.cpu_count()} threads"
        detail = f"{n:,} points in {dt:.2f} s, CPU time / wall time {cpu:.2f}; {_load()}"
        rows.append(row(f"solve_fast {tag}, machine limits", n / dt, "points/s", detail))
    return rows


def _cli(n_speed, n_mu, n_ax, out: Path) -> tuple[float, str]:
    cmd = [
        sys.executable,
        "-m",
        "mltd_opt.cli",
        "sweep",
        "--speed-kmh",
        f"20:140:{n_speed}",
        "--mu",
        f"0.75:1.1:{n_mu}",
        f"--ax=-1:1:{n_ax}",
        "--out",
        str(out),
        "--quiet",
    ]
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return time.perf_counter() - t0, proc.stderr.strip().splitlines()[-1]


def bench_cli_end_to_end(quick: bool) -> list[dict]:
    """`mltd-opt sweep --out FILE.parquet` in a subprocess, start-up and writing included.

    Three runs a size (the machine is shared): the median, with the fastest and slowest.
    """
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        sizes = ((10, 10, 100),) if quick else ((10, 10, 100), (100, 100, 100))
        _cli(10, 10, 10, Path(tmp) / "warm.parquet")  # the kernel compiled and cached first
        for dims in sizes:
            n = int(np.prod(dims))
            runs = [_cli(*dims, Path(tmp) / "s.parquet") for _ in range(3)]
            times = sorted(t for t, _ in runs)
            detail = (
                f"median of 3 runs ({times[0]:.2f}-{times[-1]:.2f} s); {runs[-1][1]}; {_load()}"
            )
            rows.append(row(f"mltd-opt sweep {n:,} points to parquet", times[1], "s", detail))
    return rows


BENCHMARKS = [
    bench_fast_vs_ipopt_vs_paper,
    bench_threads,
    bench_memory_per_point,
    bench_cli_end_to_end,
]
