"""Hover, cap and ball volumes, the tilt curve and static hoverability against
Monte Carlo, scipy hulls, sampled curves and brute-force LPs."""

import itertools
import math

import gtmr_core
import numpy as np
import pytest
from conftest import force_moment, gtmr, random_platform, z0_points_bruteforce
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection


def scipy_hull(p, failed=()):
    return ConvexHull(z0_points_bruteforce(p, failed))


def inside(hull: ConvexHull, x: np.ndarray, tol: float = 0.0) -> np.ndarray:
    return np.all(x @ hull.equations[:, :3].T + hull.equations[:, 3] <= tol, axis=-1)


# --- ball intersection -------------------------------------------------------------------

def cube(lo, hi):
    return gtmr_core.convex_hull(np.array([[x, y, z] for x in (lo, hi) for y in (lo, hi) for z in (lo, hi)], float))


def test_ball_volume_exact_cases():
    r = 0.5
    assert gtmr_core.ball_intersection_volume(cube(-1, 1), r) == pytest.approx(4 / 3 * math.pi * r**3, rel=1e-12)
    assert gtmr_core.ball_intersection_volume(cube(0, 1), r) == pytest.approx(math.pi * r**3 / 6, rel=1e-12)
    assert gtmr_core.ball_intersection_volume(cube(-1, 1), 10.0) == pytest.approx(8.0, rel=1e-12)
    # Ball of radius sqrt(2) about the centre of a cube of side 2: the cube minus 6 caps of height sqrt(2)-1.
    h = math.sqrt(2) - 1
    cap = math.pi * h**2 * (3 * math.sqrt(2) - h) / 3
    expected = 4 / 3 * math.pi * math.sqrt(2) ** 3 - 6 * cap
    assert gtmr_core.ball_intersection_volume(cube(-1, 1), math.sqrt(2)) == pytest.approx(expected, rel=1e-12)


def test_ball_volume_against_monte_carlo(rng):
    for trial in range(3):
        pts = rng.normal(size=(30, 3)) + rng.normal(scale=0.5, size=3)
        poly = gtmr_core.convex_hull(pts)
        hull = ConvexHull(pts)
        r = float(rng.uniform(0.5, 2.0))
        lo, hi = pts.min(axis=0), pts.max(axis=0)
        N = 400_000
        x = rng.uniform(lo, hi, size=(N, 3))
        hit = inside(hull, x) & (np.linalg.norm(x, axis=1) <= r)
        box = np.prod(hi - lo)
        mc = hit.mean() * box
        sigma = math.sqrt(hit.mean() * (1 - hit.mean()) / N) * box
        assert abs(gtmr_core.ball_intersection_volume(poly, r) - mc) <= 4 * sigma + 1e-12
        assert poly.volume == pytest.approx(hull.volume, rel=1e-12)


# --- hover and cap volumes ---------------------------------------------------------------

def clipped_volume_scipy(hull: ConvexHull, fh: float) -> float:
    """vol(hull with f_z >= f_h) by scipy's halfspace intersection."""
    hs = np.vstack([hull.equations, [0.0, 0.0, -1.0, fh]])
    # An interior point: the Chebyshev centre by linprog.
    A, b = hs[:, :3], -hs[:, 3]
    res = linprog([0, 0, 0, -1], A_ub=np.column_stack([A, np.linalg.norm(A, axis=1)]), b_ub=b,
                  bounds=[(None, None)] * 3 + [(0, None)], method="highs")
    if res.status != 0 or res.x[3] <= 1e-9:
        return 0.0
    return ConvexHull(HalfspaceIntersection(hs, res.x[:3]).intersections).volume


@pytest.mark.parametrize("alpha,beta,twr", [(35, 10, 2.0), (25, 25, 1.6), (50, 5, 3.0), (15, -20, 1.3)])
def test_hover_and_cap_volume(rng, alpha, beta, twr):
    p = gtmr(6, alpha, beta, kappa=0.02, thrust_to_weight=twr)
    z0 = gtmr_core.zero_moment_polytope(p)
    fh = p.hover_force
    hull = scipy_hull(p)
    assert gtmr_core.hover_volume(z0, fh) == pytest.approx(clipped_volume_scipy(hull, fh), rel=1e-9, abs=1e-12)
    # Cap volume by Monte Carlo.
    lo, hi = hull.points.min(axis=0), hull.points.max(axis=0)
    N = 400_000
    x = rng.uniform(lo, hi, size=(N, 3))
    hit = inside(hull, x) & (np.linalg.norm(x, axis=1) >= fh)
    box = np.prod(hi - lo)
    sigma = math.sqrt(max(hit.mean() * (1 - hit.mean()), 1e-12) / N) * box
    assert abs(gtmr_core.cap_volume(z0, fh) - hit.mean() * box) <= 4 * sigma + 1e-9
    # A clipped polytope built explicitly has the same volume.
    assert gtmr_core.clip(z0, [0, 0, -1], -fh).volume == pytest.approx(gtmr_core.hover_volume(z0, fh), rel=1e-9, abs=1e-12)


@given(alpha=st.floats(-85, 85), beta=st.floats(-85, 85), kappa=st.floats(0, 0.1), twr=st.floats(1.05, 6))
def test_volume_order(alpha, beta, kappa, twr):
    r = gtmr_core.analyze(gtmr(6, alpha, beta, kappa=kappa, thrust_to_weight=twr), failures=0, tilt_samples=0,
                          certify=False)
    eps = 1e-9 * max(1.0, r.z0_volume)
    assert 0.0 <= r.hover_volume <= r.cap_volume + eps
    assert r.cap_volume <= r.z0_volume + eps
    assert r.z0_volume <= r.force_volume + eps


# --- tilt --------------------------------------------------------------------------------

def sampled_tilt(hull: ConvexHull, fh: float, psi: float, step: float) -> float:
    """First sampled delta (step [rad]) at which f_h d(delta, psi) leaves the hull."""
    delta = np.arange(0.0, math.pi + step, step)
    d = np.column_stack([np.sin(delta) * math.cos(psi), np.sin(delta) * math.sin(psi), np.cos(delta)])
    ok = inside(hull, fh * d, tol=1e-12)
    bad = np.nonzero(~ok)[0]
    return delta[bad[0]] if len(bad) else math.pi


@pytest.mark.parametrize("alpha,beta,kappa", [(35, 10, 0.0), (33, 2, 0.016), (20, -15, 0.05)])
def test_tilt_curve_bounds_and_approaches_sampling(alpha, beta, kappa):
    p = gtmr(6, alpha, beta, kappa=kappa, arm_length=0.25 if kappa else 1.0)
    z0 = gtmr_core.zero_moment_polytope(p)
    fh = p.hover_force
    hull = scipy_hull(p)
    step = math.radians(0.01)
    psis = np.linspace(-math.pi, math.pi, 37)
    exact = gtmr_core.tilt_curve(z0, fh, psis)
    for psi, e in zip(psis, exact):
        s = sampled_tilt(hull, fh, psi, step)
        assert s - step - 1e-9 <= e <= s + 1e-9
    lim = gtmr_core.tilt_limits(z0, fh)
    dense = gtmr_core.tilt_curve(z0, fh, np.linspace(-math.pi, math.pi, 20001))
    assert lim.tilt_max >= dense.max() - 1e-12
    assert lim.tilt_max <= dense.max() + 1e-5
    assert lim.tilt_omni <= dense.min() + 1e-12
    assert lim.tilt_omni >= dense.min() - 1e-6
    assert gtmr_core.tilt_limit(z0, fh, lim.tilt_max_azimuth) == pytest.approx(lim.tilt_max, abs=1e-12)
    assert gtmr_core.tilt_limit(z0, fh, lim.tilt_omni_azimuth) == pytest.approx(lim.tilt_omni, abs=1e-9)


def test_roll_and_pitch_are_the_tilt_curve_on_the_axes():
    p = gtmr(6, 35, 10)
    z0 = gtmr_core.zero_moment_polytope(p)
    fh = p.hover_force
    lim = gtmr_core.tilt_limits(z0, fh)
    assert lim.roll_max == pytest.approx(gtmr_core.tilt_limit(z0, fh, math.pi / 2), abs=1e-15)
    assert lim.roll_min == pytest.approx(-gtmr_core.tilt_limit(z0, fh, -math.pi / 2), abs=1e-15)
    # Rolled by roll_max, the required body force f_h Rx(phi)^T e3 is on the boundary of Z0.
    phi = lim.roll_max
    f = fh * np.array([0.0, math.sin(phi), math.cos(phi)])
    assert z0.contains(f, 1e-9)
    assert not z0.contains(fh * np.array([0.0, math.sin(phi + 1e-6), math.cos(phi + 1e-6)]), 1e-12)
    theta = lim.pitch_max  # R = Ry(theta): d = [-sin theta, 0, cos theta]
    assert z0.contains(fh * np.array([-math.sin(theta), 0.0, math.cos(theta)]), 1e-9)


@given(n=st.sampled_from([4, 6, 8]), alpha=st.floats(-80, 80), beta=st.floats(-80, 80), kappa=st.floats(0, 0.05),
       psi=st.floats(-math.pi, math.pi))
def test_tilt_symmetry_and_level_hover(n, alpha, beta, kappa, psi):
    p = gtmr(n, alpha, beta, kappa=kappa)
    z0 = gtmr_core.zero_moment_polytope(p)
    fh = p.hover_force
    d = gtmr_core.tilt_limit(z0, fh, psi)
    assert gtmr_core.level_hover(z0, fh) == (not math.isnan(d))
    if not math.isnan(d):
        # Shifting the rotor numbering by two maps the GTMR onto itself rotated by 4 pi / n.
        assert gtmr_core.tilt_limit(z0, fh, psi + 4 * math.pi / n) == pytest.approx(d, abs=1e-7)


def test_no_level_hover_gives_nan_tilt():
    p = gtmr(6, 60, 10)  # thesis figure 3.9b: all zero-moment forces below f_h
    r = gtmr_core.analyze(p)
    assert not r.level_hover
    assert r.tilt_max is not None and math.isnan(r.tilt_max)
    assert r.to_dict()["roll_max"] != r.to_dict()["roll_max"]  # NaN in the dict, None in JSON


# --- static hoverability -----------------------------------------------------------------

def fibonacci_sphere(k: int) -> np.ndarray:
    i = np.arange(k) + 0.5
    phi = np.arccos(1 - 2 * i / k)
    theta = math.pi * (1 + 5**0.5) * i
    return np.column_stack([np.cos(theta) * np.sin(phi), np.sin(theta) * np.sin(phi), np.cos(phi)])


def lp_margin(p, failed, force):
    """max t s.t. M u = 0, F u = force, t <= u_i <= u_max,i - t (working), u_i = 0 (failed)."""
    F, M = force_moment(p)
    n = p.n
    working = [i for i in range(n) if i not in failed]
    A_ub, b_ub = [], []
    for i in working:
        row = np.zeros(n + 1)
        row[i], row[n] = -1.0, 1.0
        A_ub.append(row)
        b_ub.append(0.0)
        row = np.zeros(n + 1)
        row[i], row[n] = 1.0, 1.0
        A_ub.append(row)
        b_ub.append(p.u_max[i])
    A_eq = np.hstack([np.vstack([M, F]), np.zeros((6, 1))])
    bounds = [(0, 0) if i in failed else (None, None) for i in range(n)] + [(-p.u_max.max(), None)]
    c = np.zeros(n + 1)
    c[n] = -1.0
    res = linprog(c, A_ub=np.array(A_ub), b_ub=b_ub, A_eq=A_eq, b_eq=np.r_[np.zeros(3), force], bounds=bounds,
                  method="highs")
    return -res.fun if res.status == 0 else -np.inf


@pytest.mark.parametrize("twr", [1.5, 2.0, 4.0, 8.0])
def test_static_margin_against_lp_over_directions(rng, twr):
    for _ in range(2):
        p0 = random_platform(rng, 6)
        p = gtmr_core.Platform(p0.positions, p0.axes, p0.spins, c_f=p0.c_f, kappa=p0.kappa, u_max=p0.u_max,
                               thrust_to_weight=twr)
        sh = gtmr_core.static_hover(p, certify=True)
        fh = p.hover_force
        sampled = max(lp_margin(p, [], fh * d) for d in fibonacci_sphere(400))
        assert sampled <= sh.margin + 1e-9
        # The LP at the reported attitude attains the margin (our exact LP and scipy's agree).
        assert lp_margin(p, [], fh * sh.direction) == pytest.approx(sh.margin, abs=1e-7)
        if sh.certified:
            assert sh.lp_margin == pytest.approx(sh.margin, abs=1e-9)
            F, M = force_moment(p)
            np.testing.assert_allclose(M @ sh.input, 0.0, atol=1e-9)
            assert np.linalg.norm(F @ sh.input) == pytest.approx(fh, rel=1e-9)
        assert sh.hoverable == (sh.rank_M == 3 and sh.margin > 1e-10 * p.u_max.max())


def test_margin_with_failures_against_lp(rng):
    p = gtmr(6, 33, 2, arm_length=0.25, kappa=0.016)
    for failed in ([0], [3], [0, 3]):
        sh = gtmr_core.static_hover(p, failed)
        sampled = max(lp_margin(p, failed, p.hover_force * d) for d in fibonacci_sphere(400))
        assert sampled <= sh.margin + 1e-9
        assert lp_margin(p, failed, p.hover_force * sh.direction) == pytest.approx(sh.margin, abs=1e-7)


def farthest_force_bruteforce(F, M, umax, working, t):
    """max |F u| over {M u = 0, t <= u_i <= u_max,i - t (working), u_i = 0 (failed)}: every
    basic solution, solved with numpy's least squares."""
    idx = [i for i in range(len(umax)) if working[i]]
    lo, hi = np.full(len(idx), t), umax[idx] - t
    Mw, Fw, k = M[:, idx], F[:, idx], len(idx)
    r = np.linalg.matrix_rank(Mw)
    best = -1.0
    for basis in itertools.combinations(range(k), r):
        if np.linalg.matrix_rank(Mw[:, basis]) < r:
            continue
        rest = [j for j in range(k) if j not in basis]
        for upper in itertools.product([False, True], repeat=len(rest)):
            x = np.zeros(k)
            x[rest] = np.where(upper, hi[rest], lo[rest])
            xb = np.linalg.lstsq(Mw[:, basis], -Mw[:, rest] @ x[rest], rcond=None)[0]
            x[list(basis)] = xb
            if np.abs(Mw @ x).max() <= 1e-9 and (x >= lo - 1e-12).all() and (x <= hi + 1e-12).all():
                best = max(best, float(np.linalg.norm(Fw @ x)))
    return best


def margin_bruteforce(p, failed):
    """The static-hover margin for t <= 0 (where u = 0 is in the slice, so only the farthest
    force can bind) by bisection on t."""
    F, M, umax = gtmr_core.force_matrix(p), gtmr_core.moment_matrix(p), np.asarray(p.u_max)
    working = [i not in failed for i in range(p.n)]
    lo, hi = -umax.max(), 0.0
    if farthest_force_bruteforce(F, M, umax, working, hi) >= p.hover_force:
        return None  # positive margins: see the LP tests
    for _ in range(45):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if farthest_force_bruteforce(F, M, umax, working, mid) >= p.hover_force else (lo, mid)
    return lo


def test_margin_of_symmetric_failures_is_symmetric():
    """Every single failure of a GTMR with even n is the same up to a rotation or a mirror
    image, so the margins agree; degenerate slices (many singular bases, bounds meeting at
    t = 0) once lost the optimum for some rotor labels."""
    rng = np.random.default_rng(5)
    for _ in range(150):
        n = int(rng.choice([4, 6, 8]))
        a, b = rng.uniform(-90, 90, 2)
        p = gtmr(n, a, b, kappa=float(rng.choice([0.0, 0.01, 0.064])), thrust_to_weight=float(rng.choice([1.2, 2, 3])))
        m = [gtmr_core.static_hover(p, [i]).margin for i in range(n)]
        assert max(m) - min(m) <= 1e-9, (n, a, b, m)


@pytest.mark.parametrize("alpha,beta,kappa,failed", [(50, 0, 0.064, [0]), (50, 0, 0.064, [2]), (49.6, -17.36, 0.0, [1]),
                                                     (33.45, 1.18, 0.0, [3]), (20, 10, 0.0, [0])])
def test_negative_margin_against_bruteforce(alpha, beta, kappa, failed):
    p = gtmr(6, alpha, beta, kappa=kappa)
    ref = margin_bruteforce(p, failed)
    m = gtmr_core.static_hover(p, failed).margin
    if ref is None:
        assert m >= -1e-12
    else:
        assert m == pytest.approx(ref, abs=1e-9)


def test_planar_hexarotor_not_hoverable_after_any_failure():
    """Michieletto et al.: the planar hexarotor with alternating spins is not robust to one failure."""
    p = gtmr(6, 0, 0, kappa=0.016, arm_length=0.25)
    assert gtmr_core.static_hover(p).hoverable
    for i in range(6):
        assert not gtmr_core.static_hover(p, [i]).hoverable
    r = gtmr_core.analyze(p)
    assert r.hoverable and r.robust1 is False


def test_tilted_hexarotor_is_robust_to_one_failure():
    p = gtmr(6, 33, 2, arm_length=0.25, kappa=0.016)
    r = gtmr_core.analyze(p)
    assert r.robust1 is True
    assert all(c.hoverable and c.rank_M == 3 for c in r.failures)
    assert gtmr_core.robust_to_failures(p, 1)


def test_level_hover_matches_lp(rng):
    for alpha in (10, 35, 50, 55, 60):
        p = gtmr(6, alpha, 10)
        z0 = gtmr_core.zero_moment_polytope(p)
        lp = lp_margin(p, [], np.array([0, 0, p.hover_force]))
        assert gtmr_core.level_hover(z0, p.hover_force) == (lp >= -1e-9)


@pytest.mark.parametrize("seed", range(12))
def test_tilt_max_is_exact_on_random_platforms(seed):
    """The exact candidates find the maximum even with the coarsest safety grid."""
    rng = np.random.default_rng(seed)
    p0 = random_platform(rng, int(rng.integers(6, 11)))
    p = gtmr_core.Platform(p0.positions, p0.axes, p0.spins, c_f=p0.c_f, kappa=p0.kappa, u_max=p0.u_max,
                           thrust_to_weight=float(rng.choice([1.5, 3.0, 10.0])))
    z0 = gtmr_core.zero_moment_polytope(p)
    fh = p.hover_force
    if not gtmr_core.level_hover(z0, fh):
        return
    dense = gtmr_core.tilt_curve(z0, fh, np.linspace(-math.pi, math.pi, 100001))
    for grid in (8, 36):
        lim = gtmr_core.tilt_limits(z0, fh, grid)
        assert lim.tilt_max >= dense.max() - 1e-12
        assert lim.tilt_max <= dense.max() + 1e-4
        assert lim.tilt_omni <= dense.min() + 1e-12
