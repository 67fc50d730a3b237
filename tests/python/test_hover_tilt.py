"""Hover, cap and ball volumes, the tilt curve and static hoverability against
Monte Carlo, scipy hulls, sampled curves and brute-force LPs."""

from __future__ import annotations

import itertools
import math

import gtmr_core
import numpy as np
import pytest
from conftest import force_moment, gtmr, random_platform, z0_points_bruteforce
from fuzz_platforms import build
from hypothesis import given
from hypothesis import strategies as st
from scipy.linalg import null_space
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, HalfspaceIntersection


def scipy_hull(p, failed=()):
    return ConvexHull(z0_points_bruteforce(p, failed))


def inside(hull: ConvexHull, x: np.ndarray, tol: float = 0.0) -> np.ndarray:
    return np.all(x @ hull.equations[:, :3].T + hull.equations[:, 3] <= tol, axis=-1)


# --- ball intersection -------------------------------------------------------------------


def cube(lo, hi):
    return gtmr_core.convex_hull(
        np.array([[x, y, z] for x in (lo, hi) for y in (lo, hi) for z in (lo, hi)], float)
    )


def test_ball_volume_exact_cases():
    r = 0.5
    assert gtmr_core.ball_intersection_volume(cube(-1, 1), r) == pytest.approx(
        4 / 3 * math.pi * r**3, rel=1e-12
    )
    assert gtmr_core.ball_intersection_volume(cube(0, 1), r) == pytest.approx(math.pi * r**3 / 6, rel=1e-12)
    assert gtmr_core.ball_intersection_volume(cube(-1, 1), 10.0) == pytest.approx(8.0, rel=1e-12)
    # Ball of radius sqrt(2) about the centre of a cube of side 2: the cube minus 6 caps of height sqrt(2)-1.
    h = math.sqrt(2) - 1
    cap = math.pi * h**2 * (3 * math.sqrt(2) - h) / 3
    expected = 4 / 3 * math.pi * math.sqrt(2) ** 3 - 6 * cap
    assert gtmr_core.ball_intersection_volume(cube(-1, 1), math.sqrt(2)) == pytest.approx(expected, rel=1e-12)


def test_ball_volume_against_monte_carlo(rng):
    for _ in range(3):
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
    res = linprog(
        [0, 0, 0, -1],
        A_ub=np.column_stack([A, np.linalg.norm(A, axis=1)]),
        b_ub=b,
        bounds=[(None, None)] * 3 + [(0, None)],
        method="highs",
    )
    if res.status != 0 or res.x[3] <= 1e-9:
        return 0.0
    return ConvexHull(HalfspaceIntersection(hs, res.x[:3]).intersections).volume


@pytest.mark.parametrize("alpha,beta,twr", [(35, 10, 2.0), (25, 25, 1.6), (50, 5, 3.0), (15, -20, 1.3)])
def test_hover_and_cap_volume(rng, alpha, beta, twr):
    p = gtmr(6, alpha, beta, kappa=0.02, thrust_to_weight=twr)
    z0 = gtmr_core.zero_moment_polytope(p)
    fh = p.hover_force
    hull = scipy_hull(p)
    assert gtmr_core.hover_volume(z0, fh) == pytest.approx(
        clipped_volume_scipy(hull, fh), rel=1e-9, abs=1e-12
    )
    # Cap volume by Monte Carlo.
    lo, hi = hull.points.min(axis=0), hull.points.max(axis=0)
    N = 400_000
    x = rng.uniform(lo, hi, size=(N, 3))
    hit = inside(hull, x) & (np.linalg.norm(x, axis=1) >= fh)
    box = np.prod(hi - lo)
    sigma = math.sqrt(max(hit.mean() * (1 - hit.mean()), 1e-12) / N) * box
    assert abs(gtmr_core.cap_volume(z0, fh) - hit.mean() * box) <= 4 * sigma + 1e-9
    # A clipped polytope built explicitly has the same volume.
    assert gtmr_core.clip(z0, [0, 0, -1], -fh).volume == pytest.approx(
        gtmr_core.hover_volume(z0, fh), rel=1e-9, abs=1e-12
    )


def cap_volume_radial(z0, fh: float, apex: np.ndarray, rows: int = 1200) -> float:
    """vol(Z0 outside the ball of radius fh) when only the vertex `apex` lies outside it:
    the integral over directions of (R(d)^3 - fh^3)/3, R the radial function from the
    H-representation, by the midpoint rule in polar angles about the apex. The region lies
    beyond the plane through the points where the apex's edges leave the ball (the sphere
    bulges outwards), so the angle of those points bounds the integration domain."""
    V, A, b = z0.vertices, z0.A, z0.b
    k = int(np.argmin(np.linalg.norm(V - apex, axis=1)))
    axis = apex / np.linalg.norm(apex)
    exits = []
    for i, j in z0.edges:
        if k in (i, j):
            w = V[j if i == k else i] - apex  # the point apex + t w with |.| = fh, t in (0, 1)
            qa, qb, qc = w @ w, 2 * apex @ w, apex @ apex - fh**2
            t = (-qb - math.sqrt(qb * qb - 4 * qa * qc)) / (2 * qa)
            exits.append(apex + t * w)
    theta_max = 1.2 * max(math.acos(min(1.0, e @ axis / np.linalg.norm(e))) for e in exits)
    e1 = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(axis, e1)
    phi = (np.arange(2 * rows) + 0.5) * math.pi / rows
    total = 0.0
    for theta in (np.arange(rows) + 0.5) * theta_max / rows:
        d = np.cos(theta) * axis + np.sin(theta) * (np.outer(np.cos(phi), e1) + np.outer(np.sin(phi), e2))
        ad = d @ A.T
        R = np.min(np.where(ad > 0, b / np.where(ad > 0, ad, 1.0), np.inf), axis=1)
        total += np.maximum(R**3 - fh**3, 0.0).sum() / 3 * math.sin(theta)
    return total * (theta_max / rows) * (math.pi / rows)


@pytest.mark.parametrize(
    "alpha,beta,arm,c_f,near",
    [
        (0, 0, 0.01, 100.0, 0.992),
        (20, -10, 1.0, 1.0, 0.995),
        (35, 10, 0.3, 5.0, 0.9999),
        (-50, 30, 2.0, 0.1, 0.98),
    ],
)
def test_cap_volume_when_hover_nears_the_maximum_force(alpha, beta, arm, c_f, near):
    """A sliver of Z0 at its apex outside a ball nearly as large (f_h = `near` times the
    largest zero-moment force): the closed form keeps its digits (its asin near 1 once lost
    half of them, 2e-9 of vol(Z0) and 0.1 % of such a cap)."""
    p = gtmr(6, alpha, beta, kappa=0.01 * arm * c_f, arm_length=arm, c_f=c_f)
    largest = np.linalg.norm(gtmr_core.zero_moment_polytope(p).vertices, axis=1).max()
    p = gtmr(6, alpha, beta, kappa=0.01 * arm * c_f, arm_length=arm, c_f=c_f, mass=near * largest / 9.81)
    z0, fh = gtmr_core.zero_moment_polytope(p), p.hover_force
    outside = z0.vertices[np.linalg.norm(z0.vertices, axis=1) > fh]
    assert len(outside) == 1
    reference = cap_volume_radial(z0, fh, outside[0])
    # The quadrature's own error, and rounding of vol(Z0) - vol(Z0 and ball) in the closed form.
    assert abs(gtmr_core.cap_volume(z0, fh) - reference) <= 2e-5 * reference + 1e-13 * z0.volume
    assert gtmr_core.hover_volume(z0, fh) <= gtmr_core.cap_volume(z0, fh)


def test_cap_volume_of_the_long_fuzz_run_case():
    """The platform on which benchmarks/fuzz_long.py found cap_volume < hover_volume."""
    p = build("gtmr", 6, 653275326, 0.01, 100.0, False, 1.01)
    z0, fh = gtmr_core.zero_moment_polytope(p), p.hover_force
    (apex,) = z0.vertices[np.linalg.norm(z0.vertices, axis=1) > fh]
    reference = cap_volume_radial(z0, fh, apex)
    assert abs(gtmr_core.cap_volume(z0, fh) - reference) <= 2e-5 * reference + 1e-13 * z0.volume
    assert gtmr_core.hover_volume(z0, fh) <= gtmr_core.cap_volume(z0, fh)


@given(alpha=st.floats(-85, 85), beta=st.floats(-85, 85), kappa=st.floats(0, 0.1), twr=st.floats(1.05, 6))
def test_volume_order(alpha, beta, kappa, twr):
    r = gtmr_core.analyze(
        gtmr(6, alpha, beta, kappa=kappa, thrust_to_weight=twr), failures=0, tilt_samples=0, certify=False
    )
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


def tilt_curve_numpy(hull: ConvexHull, fh: float, psi: np.ndarray) -> np.ndarray:
    """delta_max(psi) [rad] from scipy's H-representation (a . f + c <= 0, unit a): along
    d(delta) = sin(delta) [cos psi, sin psi, 0] + cos(delta) e3 each facet reads
    R cos(delta - phi) <= -c / f_h and is violated on an arc (phi - w, phi + w); the curve is the
    first arc start at delta >= 0, capped at pi. psi [rad], f_h [N]."""
    a, c = hull.equations[:, :3], hull.equations[:, 3]
    ac = np.cos(psi)[:, None] * a[None, :, 0] + np.sin(psi)[:, None] * a[None, :, 1]  # (psi, facet)
    R = np.hypot(ac, a[None, :, 2])
    h = -c[None, :] / fh
    with np.errstate(invalid="ignore", divide="ignore"):
        w = np.arccos(np.clip(h / R, -1.0, 1.0))
    start = np.mod(np.arctan2(ac, a[None, :, 2]) - w, 2 * np.pi)
    start = np.where(R > h, start, np.inf)  # facets the arc never crosses
    return np.minimum(start.min(axis=1), np.pi)


def max_level_force(p: gtmr_core.Platform, failed=()) -> float:
    """The largest s [N] with F u = s e3, M u = 0, 0 <= u <= u_max (failed rotors at 0), by
    scipy's LP: level hover holds iff s >= f_h (Z0 is convex and holds u = 0)."""
    F, M = force_moment(p)
    n = p.n
    A_eq = np.vstack([np.column_stack([M, np.zeros(3)]), np.column_stack([F, -np.eye(3)[:, 2]])])
    bounds = [(0.0, 0.0) if i in failed else (0.0, float(p.u_max[i])) for i in range(n)] + [(None, None)]
    c = np.zeros(n + 1)
    c[n] = -1.0
    res = linprog(c, A_eq=A_eq, b_eq=np.zeros(6), bounds=bounds, method="highs")
    assert res.status == 0, res.message
    return float(-res.fun)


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
    np.testing.assert_allclose(exact, tilt_curve_numpy(hull, fh, psis), rtol=0, atol=1e-9)
    dense = tilt_curve_numpy(hull, fh, np.linspace(-math.pi, math.pi, 20001))
    assert_tilt_limits_exact(gtmr_core.tilt_limits(z0, fh), hull, fh, dense)


def assert_tilt_limits_exact(
    lim: gtmr_core.TiltLimits, hull: ConvexHull, fh: float, dense: np.ndarray
) -> None:
    """The reported extremes [rad] are attained at their azimuths and no point of `dense` (the
    numpy curve on any grid) beats them; roll and pitch are the curve on the body axes."""

    def ref(psi: float) -> float:
        return float(tilt_curve_numpy(hull, fh, np.array([psi]))[0])

    assert ref(lim.tilt_max_azimuth) == pytest.approx(lim.tilt_max, abs=1e-9)
    assert dense.max() <= lim.tilt_max + 1e-12  # the candidates are exact: no sample beats them
    assert ref(lim.tilt_omni_azimuth) == pytest.approx(lim.tilt_omni, abs=1e-9)
    assert dense.min() >= lim.tilt_omni - 1e-8
    assert lim.roll_max == pytest.approx(ref(math.pi / 2), abs=1e-9)
    assert lim.roll_min == pytest.approx(-ref(-math.pi / 2), abs=1e-9)
    assert lim.pitch_max == pytest.approx(ref(math.pi), abs=1e-9)  # R = Ry(theta): psi = 180 deg
    assert lim.pitch_min == pytest.approx(-ref(0.0), abs=1e-9)


def test_tilt_max_at_a_jump_is_the_limit_of_the_curve_there():
    """GTMR n = 7 at (41, -5) deg without drag: the curve peaks where it jumps, on a meridian
    tangent to a cap (touched there, not entered). tilt_max is the limit of scipy's curve
    approached from the top of the jump, to 1e-13 rad - a sample 1e-9 rad beside it is 2e-10
    rad lower - and its azimuth lies 1e-9 rad beside the jump, on the top (docs/model.md 4.4)."""
    p = gtmr(7, 41, -5)
    z0 = gtmr_core.zero_moment_polytope(p)
    fh = p.hover_force
    lim = gtmr_core.tilt_limits(z0, fh)
    hull = scipy_hull(p)
    psi0 = lim.tilt_max_azimuth
    # Toward the jump from the azimuth, on either side (one of them nears the jump to 1e-15).
    closer = 1e-9 * (1.0 - np.logspace(-1, -6, 30))
    near = tilt_curve_numpy(hull, fh, np.concatenate([psi0 - closer, psi0 + closer]))
    assert lim.tilt_max == pytest.approx(near.max(), abs=1e-13)
    assert float(tilt_curve_numpy(hull, fh, np.array([psi0]))[0]) == pytest.approx(lim.tilt_max, abs=1e-9)
    # The premise: past the jump, 1e-9 rad beyond it, the curve is far lower.
    beyond = tilt_curve_numpy(hull, fh, np.array([psi0 - 2e-9, psi0 + 2e-9]))
    assert beyond.min() < lim.tilt_max - 0.1


def test_a_tilt_grid_below_eight_is_refused_everywhere():
    """One rule (the option limit tilt_grid): the free function, a failure case and a report
    refuse a grid of fewer than 8 azimuths with the same message, instead of widening it."""
    p = gtmr(6, 35, 10)
    z0 = gtmr_core.zero_moment_polytope(p)
    message = "tilt_grid = 7: expected an integer >= 8"
    for call in (
        lambda: gtmr_core.tilt_limits(z0, p.hover_force, 7),
        lambda: gtmr_core.analyze_failure(p, [0], tilt_grid=7),
        lambda: gtmr_core.analyze(p, tilt_grid=7),
    ):
        with pytest.raises(ValueError, match=message):
            call()
    assert gtmr_core.tilt_limits(z0, p.hover_force, 8).tilt_max > 0.0


@pytest.mark.parametrize("fh", [0.0, -1.0, math.nan, math.inf])
def test_the_queries_on_z0_refuse_a_bad_hover_force_or_azimuth(fh):
    """f_h = m g is a finite number > 0 [N] and an azimuth is finite: a ValueError naming the
    value, not a NaN, pi or a volume of a meaningless clip."""
    p = gtmr(6, 35, 10)
    z0 = gtmr_core.zero_moment_polytope(p)
    for query in (
        gtmr_core.level_hover,
        gtmr_core.hover_volume,
        gtmr_core.cap_volume,
        gtmr_core.tilt_limits,
        lambda z, f: gtmr_core.tilt_limit(z, f, 0.3),
        lambda z, f: gtmr_core.tilt_curve(z, f, np.zeros(3)),
    ):
        with pytest.raises(ValueError, match=r"hover_force = .*: expected a finite number > 0"):
            query(z0, fh)
    fh_ok = p.hover_force
    with pytest.raises(ValueError, match=r"psi = nan: expected a finite number"):
        gtmr_core.tilt_limit(z0, fh_ok, math.nan)
    with pytest.raises(ValueError, match=r"psi\[1\] = inf: expected a finite number"):
        gtmr_core.tilt_curve(z0, fh_ok, np.array([0.0, math.inf]))


def test_the_polytope_queries_refuse_non_finite_input():
    """A NaN point, normal, offset or radius is a ValueError naming it, not a False, a NaN or
    a volume of 0; a radius of 0 or inf and a negative tolerance stay valid."""
    c = cube(-1, 1)
    nan = math.nan
    for call, message in [
        (lambda: c.contains(np.array([nan, 0.0, 0.0])), r"x\[0\] = nan: expected a finite number"),
        (lambda: c.contains(np.zeros(3), nan), r"tol = nan"),
        (lambda: gtmr_core.clip(c, np.array([0.0, 0.0, 1.0]), nan), r"b = nan: expected a finite number"),
        (lambda: gtmr_core.clipped_volume(c, np.array([0.0, math.inf, 1.0]), 0.0), r"a\[1\] = inf"),
        (lambda: gtmr_core.radial_function(c, np.array([0.0, 0.0, nan])), r"direction\[2\] = nan"),
        (lambda: gtmr_core.ball_intersection_volume(c, -1.0), r"radius = -1: expected a number >= 0"),
        (lambda: gtmr_core.ball_intersection_volume(c, nan), r"radius = nan"),
    ]:
        with pytest.raises(ValueError, match=message):
            call()
    assert gtmr_core.ball_intersection_volume(c, 0.0) == 0.0
    assert gtmr_core.ball_intersection_volume(c, math.inf) == pytest.approx(8.0, rel=1e-15)
    assert not c.contains(np.array([0.0, 0.0, 1.0]), -1e-9) and c.contains(np.zeros(3), -0.5)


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


def test_a_zero_tilt_is_plus_zero():
    """The planar hexarotor hovers level with no tilt to spare: every tilt angle is +0, not
    -0 (which the command line and JSON would print as "-0")."""
    r = gtmr_core.analyze(gtmr(6, 0, 0))
    for name in ("roll_min", "roll_max", "pitch_min", "pitch_max", "tilt_omni"):
        value = getattr(r, name)
        assert value == 0.0 and math.copysign(1.0, value) == 1.0, (name, value)


@given(
    n=st.sampled_from([4, 6, 8]),
    alpha=st.floats(-80, 80),
    beta=st.floats(-80, 80),
    kappa=st.floats(0, 0.05),
    psi=st.floats(-math.pi, math.pi),
)
def test_tilt_symmetry_and_level_hover(n, alpha, beta, kappa, psi):
    p = gtmr(n, alpha, beta, kappa=kappa)
    z0 = gtmr_core.zero_moment_polytope(p)
    fh = p.hover_force
    d = gtmr_core.tilt_limit(z0, fh, psi)
    top = max_level_force(p)
    if abs(top - fh) > 1e-9 * fh:  # at the boundary itself rounding decides either way
        assert gtmr_core.level_hover(z0, fh) == (top > fh)
        assert math.isnan(d) == (top < fh)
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
    res = linprog(
        c,
        A_ub=np.array(A_ub),
        b_ub=b_ub,
        A_eq=A_eq,
        b_eq=np.r_[np.zeros(3), force],
        bounds=bounds,
        method="highs",
    )
    return -res.fun if res.status == 0 else -np.inf


@pytest.mark.parametrize("twr", [1.5, 2.0, 4.0, 8.0])
def test_static_margin_against_lp_over_directions(rng, twr):
    for _ in range(2):
        p0 = random_platform(rng, 6)
        p = gtmr_core.Platform(
            p0.positions, p0.axes, p0.spins, c_f=p0.c_f, kappa=p0.kappa, u_max=p0.u_max, thrust_to_weight=twr
        )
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
        # The margin and hoverability by the brute force (not from the core's own margin and rank).
        ref = margin_bruteforce(p)
        assert sh.margin == pytest.approx(ref, abs=1e-9)
        assert sh.hoverable == (
            np.linalg.matrix_rank(force_moment(p)[1]) == 3 and ref > 1e-10 * p.u_max.max()
        )


def test_margin_with_failures_against_lp(rng):
    p = gtmr(6, 33, 2, arm_length=0.25, kappa=0.016)
    for failed in ([0], [3], [0, 3]):
        sh = gtmr_core.static_hover(p, failed)
        sampled = max(lp_margin(p, failed, p.hover_force * d) for d in fibonacci_sphere(400))
        assert sampled <= sh.margin + 1e-9
        assert lp_margin(p, failed, p.hover_force * sh.direction) == pytest.approx(sh.margin, abs=1e-7)
        assert sh.margin == pytest.approx(margin_bruteforce(p, failed), abs=1e-9)


class SliceForces:
    """min |F u| and max |F u| [N] over the slice {M u = 0, lo <= u <= hi} (u in input units),
    by brute force over the faces of the box: each choice of free coordinates, the others at a
    bound. Free coordinates with a unique solution of M u = 0 give the vertices (the maximum of
    the convex |F u| is at one); otherwise the face's least |F u| over its affine hull is a
    candidate for the minimum (the minimiser lies on the smallest face containing one, and is
    unique there). numpy only, independent of the core's LP and vertex code. The matrices of
    each face do not depend on the bounds and are factored once."""

    def __init__(self, F: np.ndarray, M: np.ndarray, tol: float = 1e-12) -> None:
        self.F, self.M, self.tol = F, M, tol
        self.scale = max(1.0, float(np.abs(M).max(initial=0.0)))
        self.faces = []
        for free_mask in itertools.product((False, True), repeat=F.shape[1]):
            free = np.flatnonzero(free_mask)
            fixed = np.flatnonzero(np.logical_not(free_mask))
            at_hi = np.array(list(itertools.product((False, True), repeat=len(fixed))), dtype=bool)
            at_hi = at_hi.reshape(2 ** len(fixed), len(fixed))  # one row per bound pattern
            Mf, Ff = M[:, free], F[:, free]
            K = null_space(Mf, rcond=1e-12) if len(free) else np.zeros((0, 0))
            to_least = np.linalg.pinv(Ff @ K, rcond=1e-12).T @ K.T if K.shape[1] else None
            self.faces.append(
                (free, fixed, at_hi, Mf, Ff, np.linalg.pinv(Mf).T if len(free) else None, to_least)
            )

    def extremes(self, lo: np.ndarray, hi: np.ndarray, nearest: bool = True) -> tuple[float, float]:
        """(min |F u|, max |F u|) [N], (inf, -inf) for an empty slice; without `nearest` the
        minimum is not computed (inf)."""
        tol = self.tol
        if np.any(lo > hi + tol):
            return math.inf, -math.inf
        least, most = math.inf, -math.inf
        for free, fixed, at_hi, Mf, Ff, solve, to_least in self.faces:
            if to_least is not None and not nearest:
                continue
            V = np.where(at_hi, hi[fixed], lo[fixed])
            rhs = -V @ self.M[:, fixed].T
            f = V @ self.F[:, fixed].T
            if solve is None:
                ok = np.linalg.norm(rhs, axis=1) <= tol * self.scale
            else:
                x = rhs @ solve
                ok = np.linalg.norm(x @ Mf.T - rhs, axis=1) <= tol * self.scale
                if to_least is not None:  # move within the face's affine hull to the least |F u|
                    x = x - (x @ Ff.T + f) @ to_least
                ok &= np.all((x >= lo[free] - tol) & (x <= hi[free] + tol), axis=1)
                f = f + x @ Ff.T
            if ok.any():
                norms = np.linalg.norm(f[ok], axis=1)
                least = min(least, float(norms.min()))
                if to_least is None:
                    most = max(most, float(norms.max()))
        return least, most


def margin_bruteforce(p: gtmr_core.Platform, failed=()) -> float:
    """The static-hover margin [units of u] by bisection on t, from its definition: the largest t
    with some u, t <= u_i <= u_max,i - t (working), u_i = 0 (failed), M u = 0, |F u| = f_h.
    The slice's forces form a convex set, so |F u| = f_h is reachable iff min |F u| <= f_h <=
    max |F u|; both bounds only tighten as t grows, so feasibility is monotone in t. -inf when
    no t works."""
    F, M = force_moment(p)
    working = [i for i in range(p.n) if i not in failed]
    umax = np.asarray(p.u_max, float)[working]
    forces = SliceForces(F[:, working], M[:, working])
    fh = p.hover_force

    def feasible(t: float) -> bool:
        # For t <= 0 the slice holds u = 0: the nearest force is 0.
        least, most = forces.extremes(np.full(len(working), t), umax - t, nearest=t > 0)
        return most >= fh and (t <= 0 or least <= fh)

    lo, hi = -float(umax.max()), 0.5 * float(umax.min()) * (1 + 1e-12)  # above hi the box is empty
    for _ in range(60):  # a negative margin can lie below -u_max: widen until feasible
        if feasible(lo):
            break
        lo, hi = 2 * lo, lo
    else:
        return -math.inf
    while hi - lo > 1e-12:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if feasible(mid) else (lo, mid)
    return lo


def test_margin_of_symmetric_failures_is_symmetric():
    """Every single failure of a GTMR with even n is the same up to a rotation or a mirror
    image, so the margins agree; degenerate slices (many singular bases, bounds meeting at
    t = 0) once lost the optimum for some rotor labels."""
    rng = np.random.default_rng(5)
    for _ in range(150):
        n = int(rng.choice([4, 6, 8]))
        a, b = rng.uniform(-90, 90, 2)
        p = gtmr(
            n,
            a,
            b,
            kappa=float(rng.choice([0.0, 0.01, 0.064])),
            thrust_to_weight=float(rng.choice([1.2, 2, 3])),
        )
        m = [gtmr_core.static_hover(p, [i]).margin for i in range(n)]
        # -inf for all when no widening helps (n = 4: three working rotors, rank M = 3)
        assert max(m) - min(m) <= 1e-9 or max(m) == -math.inf, (n, a, b, m)


def random_with_twr(seed: int, n: int, twr: float) -> gtmr_core.Platform:
    """random_platform(default_rng(seed), n) with the given thrust-to-weight ratio."""
    p0 = random_platform(np.random.default_rng(seed), n)
    return gtmr_core.Platform(
        p0.positions, p0.axes, p0.spins, c_f=p0.c_f, kappa=p0.kappa, u_max=p0.u_max, thrust_to_weight=twr
    )


MARGIN_CASES = [
    # GTMR, negative margins (only the farthest force binds)
    pytest.param(lambda: gtmr(6, 50, 0, kappa=0.064), [0], id="gtmr-50-0-drag-fail1"),
    pytest.param(lambda: gtmr(6, 50, 0, kappa=0.064), [2], id="gtmr-50-0-drag-fail3"),
    pytest.param(lambda: gtmr(6, 49.6, -17.36), [1], id="gtmr-49.6--17.36-fail2"),
    # GTMR, margin 0: no zero-moment input keeps every working rotor above 0
    pytest.param(lambda: gtmr(6, 33.45, 1.18), [3], id="gtmr-33.45-1.18-fail4"),
    pytest.param(lambda: gtmr(6, 20, 10), [0], id="gtmr-20-10-fail1"),
    pytest.param(
        lambda: gtmr(6, math.degrees(0.6), math.degrees(0.17), thrust_to_weight=10.0),
        [0],
        id="gtmr-twr10-fail1",
    ),
    # GTMR, positive margins: the farthest force binds, or the nearest (high thrust-to-weight)
    pytest.param(lambda: gtmr(6, 35, 10), [], id="gtmr-35-10"),
    pytest.param(lambda: gtmr(6, 33, 2, arm_length=0.25, kappa=0.016), [0], id="gtmr-33-2-drag-fail1"),
    pytest.param(
        lambda: gtmr(6, math.degrees(0.6), math.degrees(0.17), thrust_to_weight=10.0), [], id="gtmr-twr10"
    ),
    # irregular platforms
    pytest.param(lambda: random_with_twr(3, 6, 6.0), [0], id="random3-twr6-fail1"),
    pytest.param(lambda: random_with_twr(5, 6, 6.0), [], id="random5-twr6"),
    pytest.param(lambda: random_with_twr(0, 6, 6.0), [], id="random0-twr6"),  # the first core was low
    pytest.param(lambda: random_with_twr(5, 7, 8.0), [], id="random5-n7-twr8"),  # ... and high
    # below -u_max: a 1-D slice, u = s k with |F u| = f_h fixing s, margin -1.0670521 in closed form
    pytest.param(
        lambda: gtmr(6, 20, 15, arm_length=0.5, kappa=0.05, thrust_to_weight=1.5),
        [1, 3],
        id="gtmr-20-15-fail2,4",
    ),  # the first core floored it at -max u_max
]


@pytest.mark.parametrize("make,failed", MARGIN_CASES)
def test_margin_against_bruteforce(make, failed):
    p = make()
    ref = margin_bruteforce(p, failed)
    assert math.isfinite(ref)
    assert gtmr_core.static_hover(p, failed).margin == pytest.approx(ref, abs=1e-9)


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


def test_level_hover_matches_lp():
    """Thesis (3.9)-(3.10): for the GTMR with even n the largest level zero-moment force is
    e3^T F 1 u_max = n cos(alpha) cos(beta); f_h = 3, so the boundary is at alpha = 59.49 deg."""
    for alpha in (10, 35, 50, 55, 59.4, 59.6, 60):
        p = gtmr(6, alpha, 10)
        z0 = gtmr_core.zero_moment_polytope(p)
        top = max_level_force(p)
        assert top == pytest.approx(6 * math.cos(math.radians(alpha)) * math.cos(math.radians(10)), rel=1e-9)
        assert gtmr_core.level_hover(z0, p.hover_force) == (top > p.hover_force)


def rotation_onto_e3(v: np.ndarray) -> np.ndarray:
    """The rotation matrix about the axis v x e3 taking the direction of v onto e3 (Rodrigues)."""
    v = v / np.linalg.norm(v)
    axis = np.cross(v, [0.0, 0.0, 1.0])
    s, c = np.linalg.norm(axis), v[2]
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / s
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


@pytest.mark.parametrize("seed", range(12))
def test_tilt_limits_are_exact_on_random_platforms(seed):
    """Irregular platforms, f_h between 30 % and 95 % of the largest level zero-moment force
    (so every seed has level hover): the core's curve, extremes and roll/pitch limits, with the
    coarsest and the default safety grid, against the numpy curve of scipy's hull."""
    rng = np.random.default_rng(seed)
    for _ in range(5):  # a few random platforms have Z0 = {0}: draw again
        p0 = random_platform(rng, int(rng.integers(6, 9)))
        pts = z0_points_bruteforce(p0)
        if np.linalg.matrix_rank(pts, tol=1e-9) == 3:
            break
    else:
        pytest.fail("no random platform with a solid Z0 in 5 draws")
    # Most random platforms have no upward zero-moment force at all: choose the body frame so
    # that e3 points at the centroid of Z0's vertices, an interior point.
    R = rotation_onto_e3(pts.mean(axis=0))
    p1 = gtmr_core.Platform(
        p0.positions @ R.T, p0.axes @ R.T, p0.spins, c_f=p0.c_f, kappa=p0.kappa, u_max=p0.u_max
    )
    fh = float(rng.uniform(0.3, 0.95)) * max_level_force(p1)
    total = float(np.sum(p0.c_f * p0.u_max))
    p = gtmr_core.Platform(
        p1.positions,
        p1.axes,
        p1.spins,
        c_f=p1.c_f,
        kappa=p1.kappa,
        u_max=p1.u_max,
        thrust_to_weight=total / fh,
    )
    assert p.hover_force == pytest.approx(fh, rel=1e-12)
    z0 = gtmr_core.zero_moment_polytope(p)
    assert gtmr_core.level_hover(z0, fh)  # every seed is exercised
    hull = ConvexHull(pts @ R.T)  # Z0 rotates with the body frame
    psis = np.linspace(-math.pi, math.pi, 721)
    ref = tilt_curve_numpy(hull, fh, psis)

    # The reference itself: just inside the hull below its curve, outside above it.
    def force(delta: np.ndarray) -> np.ndarray:
        return fh * np.column_stack(
            [np.sin(delta) * np.cos(psis), np.sin(delta) * np.sin(psis), np.cos(delta)]
        )

    assert inside(hull, force(ref - 1e-7), tol=1e-12).all()
    assert not inside(hull, force(ref + 1e-7), tol=1e-12)[ref < math.pi].any()
    np.testing.assert_allclose(gtmr_core.tilt_curve(z0, fh, psis), ref, rtol=0, atol=1e-9)
    dense = tilt_curve_numpy(hull, fh, np.linspace(-math.pi, math.pi, 20001))
    for grid in (8, 36):
        assert_tilt_limits_exact(gtmr_core.tilt_limits(z0, fh, grid), hull, fh, dense)
