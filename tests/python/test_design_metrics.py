"""The design metrics of docs/model.md section 14 against brute force: facet distances of
hulls that scipy builds from vertices enumerated here, scipy's QP, numpy's SVD."""

from __future__ import annotations

import itertools
import math

import gtmr_core
import numpy as np
import pytest
import scipy.optimize as sopt
from conftest import rebuilt
from fuzz_platforms import build
from gtmr_core import study
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial import ConvexHull

NEW = ["force_radius", "moment_radius", "hover_effort", "wrench_sigma_min", "wrench_condition"]


def matrices(p: gtmr_core.Platform):
    a = gtmr_core.allocation(p)
    return a.F, a.M, np.array(p.u_max, dtype=float)


def slice_vertices(A: np.ndarray, rhs: np.ndarray, u_max: np.ndarray) -> np.ndarray:
    """Vertices of {u : A u = rhs, 0 <= u <= u_max} by brute force: every choice of
    rank-many basic inputs, every bound pattern of the others."""
    U, s, _ = np.linalg.svd(A)
    r = int((s > 1e-10 * max(s[0], 1)).sum())
    E, e = U[:, :r].T @ A, U[:, :r].T @ rhs
    n = A.shape[1]
    out = []
    for basic in itertools.combinations(range(n), r):
        B = E[:, basic]
        if abs(np.linalg.det(B)) < 1e-9:
            continue
        rest = [i for i in range(n) if i not in basic]
        for pattern in itertools.product([0, 1], repeat=len(rest)):
            u = np.zeros(n)
            u[rest] = np.array(pattern) * u_max[rest]
            u[list(basic)] = np.linalg.solve(B, e - E[:, rest] @ u[rest])
            if np.all(u >= -1e-9) and np.all(u <= u_max + 1e-9):
                out.append(u)
    return np.array(out)


def inner_radius(points: np.ndarray, center: np.ndarray) -> float:
    """Distance from `center` to the nearest facet plane of the hull (0 when outside)."""
    hull = ConvexHull(points)
    return max(0.0, float(np.min(-(hull.equations[:, :3] @ center + hull.equations[:, 3]))))


def scipy_hover_effort(p: gtmr_core.Platform) -> float:
    """min sum (c_f,i u_i)^2 / f_h^2 over 0 <= u <= u_max with W u = (0, 0, f_h, 0, 0, 0), by
    scipy's SLSQP from the middle of the box."""
    F, M, u_max = matrices(p)
    fh = gtmr_core.hover_force(p)
    W, w = np.vstack([F, M]), np.array([0, 0, fh, 0, 0, 0])
    c_f = np.linalg.norm(F, axis=0)
    res = sopt.minimize(
        lambda u: np.sum((c_f * u) ** 2),
        0.5 * u_max,
        jac=lambda u: 2 * c_f**2 * u,
        constraints=[{"type": "eq", "fun": lambda u: W @ u - w, "jac": lambda u: W}],
        bounds=[(0, b) for b in u_max],
        method="SLSQP",
        options={"ftol": 1e-15, "maxiter": 1000},
    )
    assert res.success
    return float(res.fun / fh**2)


PLATFORMS = [
    (6, 35, 10, 0.0),
    (6, 35, 10, 0.03),
    (6, 20, -15, 0.05),
    (7, 30, 5, 0.02),
    (8, 40, 0, 0.0),
]


@pytest.mark.parametrize(("n", "alpha", "beta", "kappa"), PLATFORMS)
def test_radii_are_facet_distances_of_brute_force_hulls(n, alpha, beta, kappa):
    p = gtmr_core.make_gtmr(n, math.radians(alpha), math.radians(beta), kappa=kappa, thrust_to_weight=2.5)
    r = gtmr_core.analyze(p, failures=0, metrics=NEW + ["level_hover"])
    F, M, u_max = matrices(p)
    fh = gtmr_core.hover_force(p)
    assert r.level_hover
    zero_moment = slice_vertices(M, np.zeros(3), u_max)
    assert r.force_radius == pytest.approx(inner_radius(zero_moment @ F.T, np.array([0, 0, fh])), rel=1e-9)
    level = slice_vertices(F, np.array([0, 0, fh]), u_max)
    assert r.moment_radius == pytest.approx(inner_radius(level @ M.T, np.zeros(3)), rel=1e-9)
    assert r.force_radius > 0 and r.moment_radius > 0


@pytest.mark.parametrize(("n", "alpha", "beta", "kappa"), PLATFORMS)
def test_hover_effort_against_scipy(n, alpha, beta, kappa):
    p = gtmr_core.make_gtmr(n, math.radians(alpha), math.radians(beta), kappa=kappa, c_f=1.7, u_max=0.6)
    effort = gtmr_core.analyze(p, failures=0, metrics=["hover_effort"]).hover_effort
    assert effort == pytest.approx(scipy_hover_effort(p), rel=1e-7)
    assert effort >= 1 / n - 1e-12


def test_hover_effort_bound_of_parallel_vertical_rotors_and_no_level_hover():
    planar = gtmr_core.make_gtmr(6, 0.0, 0.0, kappa=0.01)
    assert gtmr_core.analyze(planar, failures=0, metrics=["hover_effort"]).hover_effort == pytest.approx(
        1 / 6, rel=1e-12
    )
    heavy = gtmr_core.make_gtmr(6, 0.6, 0.2, thrust_to_weight=0.9)
    r = gtmr_core.analyze(heavy, failures=0, metrics=NEW + ["level_hover"])
    assert not r.level_hover and math.isnan(r.hover_effort)
    assert r.force_radius == 0 and r.moment_radius == 0


@pytest.mark.parametrize("n", [4, 6, 8, 10, 12])
@pytest.mark.parametrize("alpha", [60.0, -60.0])
def test_hover_effort_where_level_hover_needs_every_rotor_at_full_thrust(n, alpha):
    # cos(alpha) = 1 / TWR: the one level-hover input is u = u_max, so the effort is
    # n u_max^2 / f_h^2 = 4 / n with f_h = n / 2. Level hover holds to 1e-10 (docs/model.md
    # 4.1) with f_h e3 on the corner of Z0, where rounding may put it just outside; the effort
    # is then that of U widened by the rounding (14), not NaN.
    p = gtmr_core.make_gtmr(n, math.radians(alpha), 0.0, thrust_to_weight=2.0)
    r = gtmr_core.analyze(p, failures=0, metrics=["hover_effort", "level_hover", "force_radius"])
    assert r.level_hover and r.force_radius == pytest.approx(0.0, abs=1e-12)
    assert r.hover_effort == pytest.approx(4 / n, rel=1e-12)


def test_hover_effort_is_defined_wherever_level_hover_holds_whatever_the_numbering():
    # A platform of the long fuzz run (seed 3131) whose f_h e3 lies on the boundary of Z0:
    # one numbering of its rotors left the exact QP infeasible by 4e-18 and gave NaN.
    p = build("mixed", 8, 1587217783, 0.0001, 1.0, True, 20.0)
    q = rebuilt(p, np.random.default_rng(6250).permutation(p.n))
    efforts = []
    for platform in (p, q):
        r = gtmr_core.analyze(platform, failures=0, metrics=["hover_effort", "level_hover"])
        assert r.level_hover
        efforts.append(r.hover_effort)
    assert efforts[1] == pytest.approx(efforts[0], rel=1e-12)
    assert efforts[0] == pytest.approx(scipy_hover_effort(p), rel=1e-6)


@settings(max_examples=25, deadline=None)
@given(
    n=st.integers(4, 8),
    alpha=st.floats(-80, 80),
    beta=st.floats(-80, 80),
    kappa=st.floats(0, 0.1),
    twr=st.floats(1.2, 5),
)
def test_hover_effort_is_at_least_one_over_n(n, alpha, beta, kappa, twr):
    p = gtmr_core.make_gtmr(n, math.radians(alpha), math.radians(beta), kappa=kappa, thrust_to_weight=twr)
    e = gtmr_core.analyze(p, failures=0, metrics=["hover_effort"]).hover_effort
    assert math.isnan(e) or e >= 1 / n - 1e-12


@pytest.mark.parametrize(("n", "alpha", "beta", "kappa"), PLATFORMS)
def test_wrench_singular_values_against_numpy(n, alpha, beta, kappa):
    p = gtmr_core.make_gtmr(n, math.radians(alpha), math.radians(beta), arm_length=0.3, kappa=kappa, c_f=2.0)
    F, M, _ = matrices(p)
    length = gtmr_core.characteristic_length(p)
    s = np.linalg.svd(np.vstack([F, M / length]), compute_uv=False)
    r = gtmr_core.analyze(p, failures=0, metrics=["wrench_sigma_min", "wrench_condition"])
    assert r.wrench_sigma_min == pytest.approx(s[5], rel=1e-10)
    assert r.wrench_condition == pytest.approx(s[0] / s[5], rel=1e-10)
    # Invariance: the same platform in mm and with inputs in other units.
    mm = gtmr_core.Platform(
        p.positions * 1000,
        p.axes,
        p.spins,
        c_f=2.0 / 4,
        kappa=kappa * 1000 / 4,
        u_max=np.asarray(p.u_max) * 4,
        mass=p.mass,
    )
    q = gtmr_core.analyze(mm, failures=0, metrics=["wrench_sigma_min", "wrench_condition"])
    assert q.wrench_condition == pytest.approx(r.wrench_condition, rel=1e-10)
    assert q.wrench_sigma_min == pytest.approx(r.wrench_sigma_min / 4, rel=1e-10)


def test_rank_deficient_wrench_metrics():
    r = gtmr_core.analyze(gtmr_core.make_gtmr(6, 0.0, 0.0), failures=0)
    assert r.rank_W < 6 and r.wrench_sigma_min == 0 and r.wrench_condition == math.inf


def test_the_sweep_files_and_optimize_pick_the_metrics_up(tmp_path):
    ds = study.sweep(n=6, alpha=np.radians([20.0, 35.0]), beta=np.radians([0.0, 10.0]), metrics=NEW)
    for name in NEW:
        info = gtmr_core.metric_info(name)
        assert ds[name].attrs["units"] == info.unit and ds[name].attrs["description"] == info.description
    p = gtmr_core.make_gtmr(6, math.radians(35), math.radians(10))
    full = gtmr_core.analyze(p, failures=0)
    for name in NEW:
        assert float(ds[name].sel(alpha=35.0, beta=10.0)) == pytest.approx(getattr(full, name), rel=1e-12)
    best = study.optimize(n=6, objective="force_radius", step=math.radians(15))
    assert best.value > 0
