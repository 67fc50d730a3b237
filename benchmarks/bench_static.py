"""Speed of the exact static analysis against baselines in the same process.

For n = 6 and n = 8 GTMRs over a set of (alpha, beta) configurations, times per
configuration (medians):

* Z0 exact (vertices, H-representation, volume): gtmr_core.zero_moment_polytope
  vs a vectorised numpy vertex enumeration + scipy ConvexHull, and vs pycapacity's
  iterative_convex_hull_method with the zero-moment equality constraint (+ a scipy
  hull of its vertices for the volume);
* the full report (every metric of MODEL.md section 10 and a 1-degree tilt curve)
  vs a numpy/scipy implementation of the same quantities.

Targets (2-core machine): Z0 <= 10 us, >= 10x scipy, >= 150x pycapacity; full
report <= 50 us. Run:  python benchmarks/bench_static.py   (pip install ".[bench]")
"""

from __future__ import annotations

import itertools
import math
import statistics
import time

import gtmr_core
import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection

CONFIGS = [(a, b) for a in (15.0, 25.0, 35.0, 45.0) for b in (-20.0, 2.0, 10.0, 30.0)]


def median_time(fn, repeats: int) -> float:
    """Median wall time of fn() [s] over `repeats` calls (after one warm-up)."""
    fn()
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


# ---------------------------------------------------------------- numpy/scipy baseline

def matrices(p):
    return np.asarray(gtmr_core.force_matrix(p)), np.asarray(gtmr_core.moment_matrix(p)), np.asarray(p.u_max)


def scipy_z0(F: np.ndarray, M: np.ndarray, umax: np.ndarray):
    """Z0 by vectorised enumeration of basic solutions and a scipy (qhull) hull."""
    n = F.shape[1]
    patterns = np.array(list(itertools.product((0.0, 1.0), repeat=n - 3)))
    pts = []
    for basis in itertools.combinations(range(n), 3):
        B = M[:, basis]
        if abs(np.linalg.det(B)) < 1e-12:
            continue
        rest = [i for i in range(n) if i not in basis]
        uN = patterns * umax[rest]
        uB = -np.linalg.solve(B, M[:, rest] @ uN.T).T
        ok = np.all((uB >= -1e-12) & (uB <= umax[list(basis)] + 1e-12), axis=1)
        pts.append(uB[ok] @ F[:, basis].T + uN[ok] @ F[:, rest].T)
    hull = ConvexHull(np.vstack(pts))
    return hull


def scipy_report(p) -> dict:
    """The same metrics with numpy/scipy: hulls, halfspace intersection, LPs, sampled tilt bisection."""
    F, M, umax = matrices(p)
    n = F.shape[1]
    fh = p.hover_force
    out = {"rank_F": np.linalg.matrix_rank(F), "rank_M": np.linalg.matrix_rank(M),
           "rank_W": np.linalg.matrix_rank(np.vstack([F, M]))}
    G = F * umax
    out["force_volume"] = sum(abs(np.linalg.det(G[:, list(c)])) for c in itertools.combinations(range(n), 3))
    Mg = M * umax
    out["moment_volume"] = sum(abs(np.linalg.det(Mg[:, list(c)])) for c in itertools.combinations(range(n), 3))
    W = np.vstack([F, M]) * umax
    out["wrench_volume"] = sum(abs(np.linalg.det(W[:, list(c)])) for c in itertools.combinations(range(n), 6))
    hull = scipy_z0(F, M, umax)
    out["z0_volume"], out["z0_vertices"] = hull.volume, len(hull.vertices)
    V = hull.points[hull.vertices]
    out["max_force"] = np.linalg.norm(V, axis=1).max()
    A, b = hull.equations[:, :3], -hull.equations[:, 3]
    out["level_hover"] = bool(np.all(A @ [0, 0, fh] <= b + 1e-12))
    hs = np.vstack([hull.equations, [0.0, 0.0, -1.0, fh]])
    c = linprog([0, 0, 0, -1], A_ub=np.column_stack([hs[:, :3], np.linalg.norm(hs[:, :3], axis=1)]), b_ub=-hs[:, 3],
                bounds=[(None, None)] * 3 + [(0, None)], method="highs")
    out["hover_volume"] = (ConvexHull(HalfspaceIntersection(hs, c.x[:3]).intersections).volume
                           if c.status == 0 and c.x[3] > 1e-9 else 0.0)
    rng = np.random.default_rng(0)  # cap volume by Monte Carlo (no closed form in scipy)
    lo, hi = V.min(axis=0), V.max(axis=0)
    x = rng.uniform(lo, hi, size=(20000, 3))
    inside = np.all(x @ A.T <= b, axis=1) & (np.linalg.norm(x, axis=1) >= fh)
    out["cap_volume"] = inside.mean() * np.prod(hi - lo)
    # Tilt curve: bisection on delta per azimuth (1 degree), to 1e-9 rad.
    psi = np.radians(np.arange(-180.0, 180.0, 1.0))
    lo_d, hi_d = np.zeros_like(psi), np.full_like(psi, math.pi)
    if out["level_hover"]:
        for _ in range(32):
            mid = 0.5 * (lo_d + hi_d)
            d = np.stack([np.sin(mid) * np.cos(psi), np.sin(mid) * np.sin(psi), np.cos(mid)], axis=1) * fh
            ok = np.all(d @ A.T <= b + 1e-12, axis=1)
            lo_d, hi_d = np.where(ok, mid, lo_d), np.where(ok, hi_d, mid)
        out["tilt_max"], out["tilt_omni"] = lo_d.max(), lo_d.min()
    # Hoverability and robustness by LPs: max t with t <= u_i <= u_max - t at the best sampled attitude.
    def margin(failed):
        work = [i for i in range(n) if i not in failed]
        res = linprog(np.r_[np.zeros(n), -1.0],
                      A_ub=np.vstack([np.c_[-np.eye(n)[work], np.ones(len(work))], np.c_[np.eye(n)[work], np.ones(len(work))]]),
                      b_ub=np.r_[np.zeros(len(work)), umax[work]], A_eq=np.c_[M, np.zeros(3)], b_eq=np.zeros(3),
                      bounds=[(0, 0) if i in failed else (None, None) for i in range(n)] + [(None, None)], method="highs")
        return -res.fun if res.status == 0 else -1.0
    out["hoverable"] = margin([]) > 0 and out["max_force"] > fh
    out["robust1"] = all(margin([i]) > 0 for i in range(n))
    out["robust2"] = all(margin(list(s)) > 0 for s in itertools.combinations(range(n), 2))
    return out


# ---------------------------------------------------------------- pycapacity

def pycapacity_z0(F: np.ndarray, M: np.ndarray, umax: np.ndarray) -> float:
    from pycapacity.algorithms import iterative_convex_hull_method

    verts, *_ = iterative_convex_hull_method(np.eye(3), F, np.zeros(F.shape[1]), umax, 1e-6, G_eq=M, h_eq=np.zeros(3))
    return ConvexHull(np.asarray(verts).T).volume


def main() -> None:
    all_metrics = list(gtmr_core.METRICS)
    print(f"{'n':>2}  {'quantity':<34} {'gtmr [us]':>10} {'scipy [us]':>11} {'ratio':>7} {'pycapacity [us]':>16} {'ratio':>7}")
    for n in (6, 8):
        platforms = [gtmr_core.make_gtmr(n, math.radians(a), math.radians(b), kappa=0.01) for a, b in CONFIGS]
        reps = 200 if n == 6 else 40
        t_z0 = statistics.median(median_time(lambda p=p: gtmr_core.zero_moment_polytope(p), reps) for p in platforms)
        t_sc = statistics.median(median_time(lambda p=p: scipy_z0(*matrices(p)), max(reps // 20, 3)) for p in platforms)
        try:
            t_pc = statistics.median(median_time(lambda p=p: pycapacity_z0(*matrices(p)), 2) for p in platforms[:4])
        except ImportError:
            t_pc = float("nan")
        for p in platforms[:3]:  # same answer
            assert abs(gtmr_core.zero_moment_polytope(p).volume - scipy_z0(*matrices(p)).volume) < 1e-9
        print(f"{n:>2}  {'Z0 (vertices, H-rep, volume)':<34} {t_z0 * 1e6:>10.1f} {t_sc * 1e6:>11.1f} {t_sc / t_z0:>7.1f}x"
              f" {t_pc * 1e6:>16.1f} {t_pc / t_z0:>7.1f}x")
        t_metrics = statistics.median(median_time(lambda p=p: gtmr_core.analyze(p, metrics=all_metrics), reps // 2)
                                      for p in platforms)
        t_full = statistics.median(median_time(lambda p=p: gtmr_core.analyze(p, failures=0, robust2=True, tilt_samples=360,
                                                                             certify=False), reps // 2) for p in platforms)
        t_sr = statistics.median(median_time(lambda p=p: scipy_report(p), 2) for p in platforms[:6])
        print(f"{n:>2}  {'all metrics (sweep evaluation)':<34} {t_metrics * 1e6:>10.1f} {t_sr * 1e6:>11.1f} {t_sr / t_metrics:>7.1f}x")
        print(f"{n:>2}  {'full report + 1-degree tilt curve':<34} {t_full * 1e6:>10.1f} {t_sr * 1e6:>11.1f} {t_sr / t_full:>7.1f}x")
    print("targets: Z0 <= 10 us (>= 10x scipy, >= 150x pycapacity); full report with tilt curve <= 50 us")


if __name__ == "__main__":
    main()
