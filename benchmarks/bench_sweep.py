"""Speed of `gtmr sweep` against a full-strength numpy/scipy baseline with the same number
of threads, after checking both compute the same numbers; and Dask scaling.

    python benchmarks/bench_sweep.py                 # a few minutes on 2 cores
    python benchmarks/bench_sweep.py --quick         # smaller sample, 1-degree Dask grid, 1 repeat
    python benchmarks/bench_sweep.py --sample 200 --repeat 5 --no-dask

The grid is the README's default sweep (`gtmr sweep --rotors 6`): GTMR n = 6, alpha and beta
from -90 to 90 deg in 1-deg steps (181 x 181 = 32761 points), every one of the 24 metrics,
normalised model (l = 1, c_f = u_max = 1, kappa = 0, TWR 2). It prints, all measured in this
one process, medians over --repeat runs:

1. the gtmr sweep engine (gtmr_core.sweep) on the whole grid with 1 and with 2 C++ threads;
   the default sweep in-process with its NetCDF file, and the command line in a subprocess
   (start-up and imports included; absolute times, no ratio);
2. the baseline (benchmarks/baseline.py: every metric from its definition at full strength -
   hover margin at any attitude, robust1/robust2 from every failure set's margin with
   F u = force kept, exact cap volume and tilt) on a random sample of --sample grid points,
   with 1 and with 2 worker processes, extrapolated to the grid; gtmr's own 1-thread time on
   the same points (gtmr_core.analyze per point);
3. the check, BEFORE any ratio: the baseline's numbers at the sample points against the
   sweep's (volumes to 1e-8 relative, angles to 1e-8 rad, margins to 1e-9, counts and flags
   exactly; flags decided within 1e-7 of their threshold are listed as borderline). Exit
   code 1 on any disagreement;
4. the ratios baseline / gtmr: 1 thread vs 1 process and 2 threads vs 2 processes on the
   whole grid (extrapolated), and 1 vs 1 on the same sample points;
5. Dask with 2 local workers against 1 on a grid 4x finer (0.5-deg steps), each worker one
   process with one C++ thread, clusters started before the clock.
"""

from __future__ import annotations

import os

# One thread per process on the baseline's side: numpy's BLAS must not add threads.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import math
import multiprocessing
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import baseline as bl
import gtmr_core
import numpy as np
from gtmr_core import study
from gtmr_core.io import write_dataset

DEG = np.arange(-90.0, 91.0)  # the default grid's alpha and beta values [deg]
NAMES = list(bl.METRIC_ORDER)  # the baseline's metrics (not the design metrics of docs/model.md 14)


def load() -> str:
    return f"[load {os.getloadavg()[0]:.2f}]"


def baseline_point(point: tuple[float, float], timer: bl.Timer | None = None) -> dict:
    """The baseline's metrics at one grid point (alpha, beta) [deg], plus what the check needs."""
    af = bl.gtmr_airframe(6, math.radians(point[0]), math.radians(point[1]))
    r = bl.report(af, failures=2, timer=timer)
    return {
        **{m: r[m] for m in NAMES},
        "level_scale": r["level_scale"],
        "failures": {s: {"hover_margin": c["hover_margin"]} for s, c in r["failures"].items()},
    }


def timed_baseline(
    points: list, processes: int, pool: multiprocessing.pool.Pool, timer: bl.Timer
) -> tuple[float, list]:
    """(wall time [s], results) of the baseline over the points, in this process (timer: where
    the time goes) or on the pool's worker processes."""
    t0 = time.perf_counter()
    if processes == 1:
        results = [baseline_point(p, timer) for p in points]
    else:
        results = pool.map(baseline_point, points, chunksize=1)  # points differ in cost: small chunks
    return time.perf_counter() - t0, results


def bench_engine(repeat: int) -> tuple[dict, dict]:
    """Median wall time [s] of the engine on the default grid per thread count, and its values
    by metric name (each a flat array over the grid)."""
    plan = study.plan(6)
    grid = plan.grid
    runs: dict = {1: [], 2: []}
    values = {}
    for _ in range(repeat):  # interleaved, so that a busy spell on the machine hits both
        for threads in (1, 2):
            t0 = time.perf_counter()
            values[threads] = gtmr_core.sweep(grid, list(plan.metrics), threads=threads)
            runs[threads].append(time.perf_counter() - t0)
    times = {t: statistics.median(r) for t, r in runs.items()}
    for threads in (1, 2):
        print(
            f"gtmr sweep engine, 181 x 181, {len(plan.metrics)} metrics, {threads} C++ thread{'s' * (threads > 1)}: "
            f"{times[threads]:.2f} s median of {repeat} ({plan.size / times[threads]:.0f} points/s)   {load()}"
        )
    if not np.array_equal(values[1], values[2], equal_nan=True):
        raise SystemExit("the sweep with 1 and 2 threads gives different numbers")
    return times, {name: values[2][:, k] for k, name in enumerate(plan.metrics)}


def bench_default(tmp: Path, repeat: int) -> None:
    """The default sweep in-process with its NetCDF file (what `gtmr sweep --no-plots` does after start-up)."""
    import xarray  # noqa: F401 - imported before the clock: the command line imports it while the engine runs

    plan = study.plan(6)
    runs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        run = plan.run()
        write_dataset(tmp / "default.nc", plan.dataset(run.values))
        runs.append(time.perf_counter() - t0)
    print(
        f"default sweep in-process (all cores), NetCDF written: {statistics.median(runs):.2f} s median of {repeat}"
    )


def bench_cli(tmp: Path) -> None:
    """The whole command in a subprocess, without and with the heat maps (absolute wall times)."""
    for extra, what in ((["--no-plots"], "NetCDF only"), ([], "NetCDF and heat maps")):
        t0 = time.perf_counter()
        subprocess.run(
            [sys.executable, "-m", "gtmr_cli", "sweep", "--rotors", "6", "-q", *extra], cwd=tmp, check=True
        )
        wall = time.perf_counter() - t0
        maps = len(list((tmp / "gtmr_sweep_n6_plots").glob("*.png")))
        print(
            f"`gtmr sweep --rotors 6 {' '.join(extra)}` as a command ({what}"
            + (f", {maps} maps" if not extra else "")
            + f", start-up and imports included): {wall:.2f} s   {load()}"
        )


def bench_baseline(sample: int, repeat: int, engine: dict, values: dict) -> None:
    """Baseline on a random sample with 1 and 2 processes; check against the sweep; ratios."""
    rng = np.random.default_rng(0)
    flat = rng.choice(len(DEG) ** 2, size=sample, replace=False)
    points = [(float(DEG[i // len(DEG)]), float(DEG[i % len(DEG)])) for i in flat]  # row-major: alpha, beta

    walls: dict = {1: [], 2: []}
    timer = bl.Timer()
    ctx = multiprocessing.get_context("fork")
    with ctx.Pool(2) as pool:
        pool.map(baseline_point, points[:2])  # workers started and warmed up before the clock
        results = None
        for _ in range(repeat):
            for procs in (1, 2):
                wall, res = timed_baseline(points, procs, pool, timer)
                walls[procs].append(wall)
                results = results or res

    # The check, before any ratio: the baseline against the sweep's own numbers at the same points.
    bad, near = [], []
    for (a, b), i, ref in zip(points, flat, results):
        ours = {name: values[name][i] for name in NAMES}
        x, y = bl.compare(ours, ref)
        bad += [f"alpha={a:g} beta={b:g} {s}" for s in x]
        near += [f"alpha={a:g} beta={b:g} {s}" for s in y]
    if bad:
        print(f"gtmr and the baseline DISAGREE at {len(bad)} values:", *bad[:40], sep="\n  ")
        raise SystemExit(1)
    print(
        f"outputs checked: all 24 metrics at the {sample} sample points agree with the sweep"
        + (f" (borderline, either answer right: {'; '.join(near)})" if near else "")
    )

    # gtmr on the same points, one thread (analyze = the sweep's per-point evaluation).
    platforms = [gtmr_core.make_gtmr(6, math.radians(a), math.radians(b)) for a, b in points]
    gruns = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for p in platforms:
            gtmr_core.analyze(p, metrics=NAMES)
        gruns.append(time.perf_counter() - t0)
    g_point = statistics.median(gruns) / sample

    size = len(DEG) ** 2
    print(
        f"baseline (benchmarks/baseline.py, full strength) on {sample} random grid points, median of {repeat}:"
    )
    for procs in (1, 2):
        per = statistics.median(walls[procs]) / sample
        print(
            f"  {procs} process{'es' * (procs > 1)}: {1e3 * per:.2f} ms per point, extrapolated to 181 x 181: "
            f"{per * size:.0f} s ({per * size / 60:.1f} min)"
        )
    print(f"gtmr on the same points, 1 thread (analyze per point): {1e6 * g_point:.0f} us per point")
    print("Ratios baseline / gtmr (same metrics, same definitions, outputs checked):")
    for t in (1, 2):
        per = statistics.median(walls[t]) / sample
        print(
            f"  default 181 x 181 sweep, {t} thread{'s' * (t > 1)} vs {t} process{'es' * (t > 1)}: "
            f"{per * size / engine[t]:.0f}x   (gtmr {engine[t]:.2f} s, baseline {per * size:.0f} s extrapolated)"
        )
    per1 = statistics.median(walls[1]) / sample
    print(f"  same {sample} points, 1 thread vs 1 process: {per1 / g_point:.0f}x")
    total = sum(timer.seconds.values())
    share = sorted(timer.seconds.items(), key=lambda kv: -kv[1])
    print(
        "  the baseline's time goes to "
        + ", ".join(f"{k} {100 * v / total:.0f}%" for k, v in share[:4])
        + " (the honest cost of computing them at full strength)"
    )


def bench_dask(step: float, repeat: int) -> None:
    """Dask with 2 local workers against 1, one C++ thread per worker."""
    import logging

    from distributed import LocalCluster

    deg = np.round(np.arange(-90.0, 90.0 + 1e-9, step), 10)
    plan = study.plan(6, np.radians(deg), np.radians(deg))
    times = {}
    for workers in (1, 2):
        with LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=None,
            silence_logs=logging.ERROR,
        ) as cluster:
            runs = []
            for _ in range(repeat):
                t0 = time.perf_counter()
                run = plan.run(scheduler=cluster.scheduler_address, threads=1)
                runs.append(time.perf_counter() - t0)
            times[workers] = statistics.median(runs)
            print(
                f"Dask, {workers} worker{'s' * (workers > 1)}, {len(deg)} x {len(deg)} ({run.chunks} chunks): "
                f"{times[workers]:.1f} s median of {repeat}   {load()}"
            )
    print(f"  scaling 2 vs 1 workers: {times[1] / times[2]:.2f}x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument(
        "--quick", action="store_true", help="sample 30, repeat 1, Dask on the 1-deg grid once, no CLI runs"
    )
    ap.add_argument("--sample", type=int, default=100, help="baseline sample points (default 100)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per timing, median kept (default 3)")
    ap.add_argument(
        "--dask-repeat", type=int, default=3, help="runs per Dask timing, median kept (default 3)"
    )
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask scaling")
    ap.add_argument("--no-cli", action="store_true", help="skip the command-line and NetCDF timings")
    args = ap.parse_args()
    sample, repeat = (30, 1) if args.quick else (args.sample, args.repeat)
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    print(f"gtmr sweep benchmark, {cores} cores   {load()}")
    engine, values = bench_engine(repeat)
    if not (args.quick or args.no_cli):
        with tempfile.TemporaryDirectory() as d:
            bench_default(Path(d), repeat)
            bench_cli(Path(d))
    bench_baseline(sample, repeat, engine, values)
    if not args.no_dask:
        bench_dask(1.0 if args.quick else 0.5, 1 if args.quick else args.dask_repeat)


if __name__ == "__main__":
    main()
