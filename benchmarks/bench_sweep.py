"""Speed of `gtmr sweep` against a numpy/scipy baseline, and Dask scaling.

    python benchmarks/bench_sweep.py            # everything (a few minutes on 2 cores)
    python benchmarks/bench_sweep.py --quick    # smaller baseline sample and Dask grid

Prints, all measured in this one process (ratios, not absolute claims):

1. the full default sweep of the README (`gtmr sweep --rotors 6`: 181 x 181 points,
   every metric, NetCDF written) - wall time of the engine + file, and of the whole
   command line in a subprocess (imports, heat maps included);
2. the same metrics computed by a plain numpy/scipy implementation (below) on a
   random subsample of the grid, extrapolated to the whole grid, and the ratio;
3. Dask with 2 local workers against 1 on a grid 4x finer (0.5 deg steps), each
   worker one process with one C++ thread, clusters started before the clock.
"""

from __future__ import annotations

import argparse
import itertools
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import gtmr_core
import numpy as np
from scipy import linalg
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection, QhullError

from gtmr_cli.grid_io import write_grid
from gtmr_cli.sweep import gtmr_plan, run_sweep, to_dataset

# ------------------------------------------------------------------------------------------
# The numpy/scipy baseline: the same metrics the way one would write them without gtmr
# (SVD ranks, determinant sums, vertex enumeration + Qhull, HiGHS LPs, sampled tilt and
# Monte Carlo cap volume). Approximations are marked; they only make the baseline cheaper.


def gtmr_matrices(n: int, alpha: float, beta: float, arm: float = 1.0, kappa: float = 0.0):
    """F, M (3 x n) of the GTMR of MODEL.md section 1, c_f = u_max = 1."""
    def rx(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])

    def ry(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])

    def rz(a):
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])

    F, M = np.zeros((3, n)), np.zeros((3, n))
    for i in range(1, n + 1):
        Rz = rz((i - 1) * 2 * math.pi / n)
        p = Rz @ np.array([arm, 0, 0])
        z = Rz @ ry(beta) @ rx((-1) ** i * alpha) @ np.array([0, 0, 1.0])
        spin = 1 if i % 2 == 1 else -1
        F[:, i - 1] = z
        M[:, i - 1] = np.cross(p, z) + spin * kappa * z
    return F, M


def rank(A: np.ndarray) -> int:
    s = np.linalg.svd(A, compute_uv=False)
    return int(np.sum(s > 1e-10 * s[0])) if s.size and s[0] > 0 else 0


def det_volume(G: np.ndarray) -> float:
    d = G.shape[0]
    if G.shape[1] < d:
        return 0.0
    subsets = np.array(list(itertools.combinations(range(G.shape[1]), d)))
    return float(np.abs(np.linalg.det(np.transpose(G[:, subsets], (1, 0, 2)))).sum())


def slice_vertices(M: np.ndarray, failed=()) -> np.ndarray:
    """Vertices of {u in [0,1]^n : M u = 0, u_failed = 0} by enumeration of bases."""
    n = M.shape[1]
    work = [i for i in range(n) if i not in failed]
    r = rank(M[:, work])
    out = []
    for free in itertools.combinations(work, r):
        B = M[:, free]
        if rank(B) < r:
            continue
        fixed = [i for i in work if i not in free]
        for bits in itertools.product((0.0, 1.0), repeat=len(fixed)):
            u = np.zeros(n)
            u[fixed] = bits
            rhs = -M[:, fixed] @ np.array(bits) if fixed else np.zeros(3)
            sol, *_ = np.linalg.lstsq(B, rhs, rcond=None)
            if np.linalg.norm(B @ sol - rhs) > 1e-9:
                continue
            u[list(free)] = sol
            if np.all(u >= -1e-9) and np.all(u <= 1 + 1e-9):
                out.append(u)
    return np.array(out) if out else np.zeros((1, n))


def hull(points: np.ndarray):
    try:
        return ConvexHull(points)
    except (QhullError, ValueError):
        return None


def hover_lp(F, M, force, failed=()) -> float:
    """max t: M u = 0, F u = force, t <= u_i <= 1 - t (failed rotors 0); -inf when infeasible."""
    n = F.shape[1]
    c = np.zeros(n + 1)
    c[-1] = -1.0
    A_eq = np.hstack([np.vstack([M, F]), np.zeros((6, 1))])
    b_eq = np.concatenate([np.zeros(3), force])
    A_ub, b_ub = [], []
    for i in range(n):
        if i in failed:
            continue
        row = np.zeros(n + 1)
        row[i], row[-1] = -1, 1
        A_ub.append(row)
        b_ub.append(0.0)
        row = np.zeros(n + 1)
        row[i], row[-1] = 1, 1
        A_ub.append(row)
        b_ub.append(1.0)
    bounds = [(0, 0) if i in failed else (None, None) for i in range(n)] + [(-1, 1)]
    res = linprog(c, A_ub=np.array(A_ub), b_ub=b_ub, A_eq=A_eq, b_eq=b_eq, bounds=bounds, method="highs")
    return -res.fun if res.status == 0 else -math.inf


def clipped_volume(h, fh: float) -> float:
    """vol(hull with f_z >= fh) by half-space intersection."""
    if h is None or h.points[h.vertices][:, 2].max() <= fh + 1e-12:
        return 0.0
    halfspaces = np.vstack([h.equations, [0, 0, -1, fh]])
    # Chebyshev centre as the interior point.
    A, b = halfspaces[:, :3], -halfspaces[:, 3]
    norm = np.linalg.norm(A, axis=1)
    res = linprog([0, 0, 0, -1], A_ub=np.column_stack([A, norm]), b_ub=b, bounds=[(None, None)] * 3 + [(0, None)],
                  method="highs")
    if res.status != 0 or res.x[3] < 1e-12:
        return 0.0
    try:
        return float(ConvexHull(HalfspaceIntersection(halfspaces, res.x[:3]).intersections).volume)
    except QhullError:
        return 0.0


def tilt_sampled(h, fh: float, azimuths: int = 72, steps: int = 30):
    """tilt_max, tilt_omni, roll/pitch ranges by bisection on delta per sampled azimuth (approximate)."""
    if h is None:
        return (math.nan,) * 6
    A, b = h.equations[:, :3], -h.equations[:, 3]

    def inside(f):
        return np.all(A @ f <= b + 1e-9)

    if not inside(np.array([0, 0, fh])):
        return (math.nan,) * 6

    def limit(psi):
        lo, hi = 0.0, math.pi
        for _ in range(steps):
            mid = (lo + hi) / 2
            d = np.array([math.sin(mid) * math.cos(psi), math.sin(mid) * math.sin(psi), math.cos(mid)])
            lo, hi = (mid, hi) if inside(fh * d) else (lo, mid)
        return lo

    curve = np.array([limit(p) for p in np.linspace(-math.pi, math.pi, azimuths, endpoint=False)])
    return (curve.max(), curve.min(), -limit(-math.pi / 2), limit(math.pi / 2), -limit(0.0), limit(math.pi))


def cap_volume_mc(h, fh: float, samples: int = 20000, seed: int = 1) -> float:
    """vol(hull outside the f_h ball), Monte Carlo (approximate)."""
    if h is None:
        return 0.0
    pts = h.points[h.vertices]
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    x = np.random.default_rng(seed).uniform(lo, hi, size=(samples, 3))
    inside = np.all(x @ h.equations[:, :3].T + h.equations[:, 3] <= 1e-12, axis=1)
    outside_ball = np.linalg.norm(x, axis=1) > fh
    return float(np.prod(hi - lo) * np.mean(inside & outside_ball))


def rref_kernel(M: np.ndarray) -> np.ndarray:
    """Kernel basis in echelon form (first rows the identity), as SageMath returns it."""
    K = linalg.null_space(M)
    k = K.shape[1]
    top = K[:k, :]
    if abs(np.linalg.det(top)) < 1e-12:
        return K
    return K @ np.linalg.inv(top)


def thesis_z0_volume(F: np.ndarray, M: np.ndarray) -> float:
    B = rref_kernel(M)
    B = B - B.min(axis=0)
    B = B / B.max(axis=0)
    sums = []
    for bits in itertools.product((0, 1), repeat=B.shape[1]):
        w = B @ np.array(bits, dtype=float)
        if w.max() > 1:
            w = w / w.max()
        sums.append(F @ w)
    h = hull(np.array(sums))
    return h.volume if h is not None else 0.0


def baseline_point(n: int, alpha: float, beta: float, twr: float = 2.0) -> dict:
    """Every metric of MODEL.md section 10 at one GTMR configuration, numpy/scipy only."""
    F, M = gtmr_matrices(n, alpha, beta)
    W = np.vstack([F, M])
    fh = n / twr
    out = {"rank_F": rank(F), "rank_M": rank(M), "rank_W": rank(W)}
    out["fully_actuated"] = out["rank_W"] == 6
    out["force_volume"] = det_volume(F)
    out["moment_volume"] = det_volume(M)
    out["wrench_volume"] = det_volume(W)
    V = slice_vertices(M)
    h = hull(V @ F.T)
    out["z0_volume"] = h.volume if h is not None else 0.0
    out["z0_vertices"] = len(h.vertices) if h is not None else len(V)
    out["z0_volume_thesis"] = thesis_z0_volume(F, M)
    out["max_force"] = float(np.linalg.norm(V @ F.T, axis=1).max())
    out["level_hover"] = hover_lp(F, M, np.array([0, 0, fh])) > -1e-9
    margin = hover_lp(F, M, np.array([0, 0, fh]))  # at level attitude only (approximate)
    out["hover_margin"] = margin
    out["hoverable"] = margin > 1e-9 and out["rank_M"] == 3
    out["hover_volume"] = clipped_volume(h, fh)
    out["cap_volume"] = cap_volume_mc(h, fh)
    keys = ("tilt_max", "tilt_omni", "roll_min", "roll_max", "pitch_min", "pitch_max")
    out.update(zip(keys, tilt_sampled(h, fh)))
    for k, name in ((1, "robust1"), (2, "robust2")):
        out[name] = all(hover_lp(F, M, np.array([0, 0, fh]), failed=s) > 1e-9
                        for s in itertools.combinations(range(n), k))
    return out


# ------------------------------------------------------------------------------------------


def bench_default(tmp: Path) -> float:
    import xarray  # noqa: F401 - imported before the clock: the command line imports it while the engine runs

    plan = gtmr_plan(6)
    t0 = time.perf_counter()
    run = run_sweep(plan)
    ds = to_dataset(plan, run.values)
    write_grid(ds, tmp / "default.nc")
    wall = time.perf_counter() - t0
    print(f"default sweep in-process, 181 x 181, {len(plan.metrics)} metrics, NetCDF written: {wall:.2f} s wall "
          f"(engine {run.seconds:.2f} s, {plan.size / run.seconds:.0f} points/s)")
    return wall


def bench_cli(tmp: Path) -> None:
    for extra, what in ((["--no-plots"], "NetCDF only"), ([], "NetCDF and heat maps")):
        t0 = time.perf_counter()
        subprocess.run([sys.executable, "-m", "gtmr_cli", "sweep", "--rotors", "6", "-q", *extra], cwd=tmp,
                       check=True)
        wall = time.perf_counter() - t0
        maps = len(list((tmp / "gtmr_sweep_n6_plots").glob("*.png")))
        print(f"`gtmr sweep --rotors 6 {' '.join(extra)}` as a command ({what}"
              + (f", {maps} maps" if not extra else "") + f", Python start-up and imports included): "
              f"{wall:.2f} s wall" + ("   target <= 3 s" if extra else "")
              + f"   [load {os.getloadavg()[0]:.2f}]")


def bench_baseline(sample: int, engine_wall: float) -> None:
    deg = np.arange(-90.0, 91.0)
    rng = np.random.default_rng(0)
    pts = rng.choice(deg, size=(sample, 2))
    t0 = time.perf_counter()
    results = [baseline_point(6, math.radians(a), math.radians(b)) for a, b in pts]
    per_point = (time.perf_counter() - t0) / sample
    total = per_point * 181 * 181
    # The core on the very same points, one thread, for a per-point comparison.
    names = list(gtmr_core.METRICS)
    t0 = time.perf_counter()
    ours = []
    for a, b in pts:
        r = gtmr_core.analyze(gtmr_core.make_gtmr(6, math.radians(a), math.radians(b)), metrics=names, failures=0,
                              tilt_samples=0, certify=False)
        ours.append([r.metric(m) for m in names])
    engine_point = (time.perf_counter() - t0) / sample
    ours = np.array(ours)
    print(f"numpy/scipy baseline: {1e3 * per_point:.1f} ms per point on {sample} random points, "
          f"extrapolated to 181 x 181: {total:.0f} s ({total / 60:.1f} min)")
    print(f"  ratio baseline / gtmr sweep (wall, default sweep): {total / engine_wall:.0f}x;  per point, "
          f"one thread each: {per_point / engine_point:.0f}x")
    for name in ("force_volume", "z0_volume", "hover_volume", "tilt_omni"):
        mine = ours[:, names.index(name)]
        theirs = np.array([r[name] for r in results], dtype=float)
        ok = np.isfinite(mine) & np.isfinite(theirs)
        err = np.max(np.abs(mine[ok] - theirs[ok])) if ok.any() else float("nan")
        print(f"  check {name:<13} max |gtmr - baseline| = {err:.2e} over {ok.sum()} points")


def bench_dask(step: float) -> None:
    import logging

    from distributed import LocalCluster

    deg = np.round(np.arange(-90.0, 90.0 + 1e-9, step), 10)
    plan = gtmr_plan(6, alpha=deg, beta=deg)
    times = {}
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                          silence_logs=logging.ERROR) as cluster:
            t0 = time.perf_counter()
            run = run_sweep(plan, scheduler=cluster.scheduler_address, threads=1)
            times[workers] = time.perf_counter() - t0
            print(f"Dask, {workers} worker{'s' if workers > 1 else ''}, {len(deg)} x {len(deg)} "
                  f"({run.chunks} chunks): {times[workers]:.1f} s   [load {os.getloadavg()[0]:.2f}]")
    print(f"  scaling 2 vs 1 workers: {times[1] / times[2]:.2f}x   target >= 1.7x")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="baseline on 20 points, Dask on the 1-deg grid")
    ap.add_argument("--no-dask", action="store_true")
    args = ap.parse_args()
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    print(f"gtmr sweep benchmark, {cores} cores, load average {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        wall = bench_default(tmp)
        bench_cli(tmp)
        bench_baseline(20 if args.quick else 100, wall)
    if not args.no_dask:
        bench_dask(1.0 if args.quick else 0.5)


if __name__ == "__main__":
    main()
