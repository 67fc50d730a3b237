"""The exact zero-moment polytope Z0 against brute force (numpy enumeration,
scipy ConvexHull) and LP certificates (scipy linprog), on random platforms."""

import gtmr_core
import numpy as np
import pytest
from conftest import force_moment, gtmr, random_platform, z0_points_bruteforce
from hypothesis import given
from hypothesis import strategies as st
from scipy.optimize import linprog
from scipy.spatial import ConvexHull
from test_hover_tilt import max_level_force


def extreme_points(pts: np.ndarray) -> tuple[int, np.ndarray, float]:
    """Affine dimension, extreme points and volume of a point set, with scipy in its own dimension."""
    c = pts.mean(axis=0)
    _U, s, Vt = np.linalg.svd(pts - c)
    scale = max(np.abs(pts).max(), 1e-300)
    dim = int(np.sum(s > 1e-9 * scale))
    if dim == 0:
        return 0, pts[:1], 0.0
    X = (pts - c) @ Vt[:dim].T
    if dim == 1:
        return 1, pts[[X[:, 0].argmin(), X[:, 0].argmax()]], 0.0
    hull = ConvexHull(X)
    return dim, pts[hull.vertices], hull.volume if dim == 3 else 0.0


def lp_feasible_force(p, failed, f):
    """Is there u in the box with M u = 0 and F u = f?"""
    F, M = force_moment(p)
    ub = p.u_max.copy()
    ub[list(failed)] = 0.0
    res = linprog(
        np.zeros(p.n),
        A_eq=np.vstack([M, F]),
        b_eq=np.r_[np.zeros(3), f],
        bounds=list(zip(np.zeros(p.n), ub)),
        method="highs",
    )
    return res.status == 0


def lp_support(p, failed, a):
    """max a . F u over the zero-moment slice."""
    F, M = force_moment(p)
    ub = p.u_max.copy()
    ub[list(failed)] = 0.0
    res = linprog(-(a @ F), A_eq=M, b_eq=np.zeros(3), bounds=list(zip(np.zeros(p.n), ub)), method="highs")
    assert res.status == 0
    return -res.fun


@pytest.mark.parametrize("n", range(4, 11))
@pytest.mark.parametrize("failures", [0, 1])
def test_z0_matches_bruteforce_hull(rng, n, failures):
    for _ in range(2 if n <= 8 else 1):
        p = random_platform(rng, n)
        failed = sorted(rng.choice(n, size=failures, replace=False).tolist())
        z0 = gtmr_core.zero_moment_polytope(p, failed)
        dim, hv, vol = extreme_points(z0_points_bruteforce(p, failed))
        assert z0.dimension == dim
        assert z0.volume == pytest.approx(vol, rel=1e-9, abs=1e-15)
        # Same vertex set: every brute-force extreme point is a vertex of Z0 and vice versa.
        d = np.linalg.norm(z0.vertices[:, None] - hv[None], axis=2)
        assert d.min(axis=1).max() < 1e-9 and d.min(axis=0).max() < 1e-9


@pytest.mark.parametrize("n", [4, 6, 7, 9])
def test_z0_lp_certificates(rng, n):
    """Inner: every vertex is a feasible zero-moment force. Outer: every facet supports Z0."""
    p = random_platform(rng, n)
    failed = [int(rng.integers(n))] if n > 6 else []
    z0 = gtmr_core.zero_moment_polytope(p, failed)
    for v in z0.vertices:
        assert lp_feasible_force(p, failed, v)
    for a, b in zip(z0.A, z0.b):
        assert lp_support(p, failed, a) == pytest.approx(b, rel=1e-9, abs=1e-9)


def test_z0_hrep_and_vrep_agree(rng):
    p = random_platform(rng, 8)
    z0 = gtmr_core.zero_moment_polytope(p)
    assert z0.dimension == 3
    s = z0.vertices @ z0.A.T - z0.b
    assert s.max() < 1e-9
    # Each vertex lies on at least three facets; each facet polygon lies on its plane.
    assert ((np.abs(s) < 1e-9).sum(axis=1) >= 3).all()
    for k, f in enumerate(z0.facets):
        assert np.abs(z0.vertices[f] @ z0.A[k] - z0.b[k]).max() < 1e-9
    np.testing.assert_allclose(np.linalg.norm(z0.A, axis=1), 1.0, atol=1e-12)
    assert z0.contains(np.zeros(3))  # u = 0 always


def test_z0_edges_form_a_polyhedron(rng):
    z0 = gtmr_core.zero_moment_polytope(random_platform(rng, 9))
    assert z0.dimension == 3
    V, E, Fc = len(z0.vertices), len(z0.edges), len(z0.facets)
    assert V - E + Fc == 2  # Euler


@given(
    n=st.sampled_from([4, 6, 8]), alpha=st.floats(-85, 85), beta=st.floats(-85, 85), kappa=st.floats(0, 0.1)
)
def test_z0_inside_force_zonotope_and_thesis_inside_z0(n, alpha, beta, kappa):
    p = gtmr(n, alpha, beta, kappa=kappa)
    z0 = gtmr_core.zero_moment_polytope(p)
    zono = gtmr_core.zonotope3(gtmr_core.force_matrix(p) * p.u_max)
    vz = gtmr_core.zonotope_volume(gtmr_core.force_matrix(p) * p.u_max)
    assert z0.volume <= vz * (1 + 1e-12) + 1e-12
    if zono.dimension == 3:
        assert (z0.vertices @ zono.A.T - zono.b).max() <= 1e-9
    th = gtmr_core.zero_moment_polytope_thesis(p)
    assert th.dimension >= 0  # 1_n in Ker M for even n >= 4
    assert th.volume <= z0.volume * (1 + 1e-9) + 1e-12
    if z0.dimension >= 0:
        assert (th.vertices @ z0.A.T - z0.b).max() <= 1e-9


def test_thesis_approximation_needs_ones_in_kernel(rng):
    th = gtmr_core.zero_moment_polytope_thesis(random_platform(rng, 6))
    assert th.dimension == -1
    assert np.isnan(gtmr_core.analyze(random_platform(rng, 6), metrics=["z0_volume_thesis"]).z0_volume_thesis)


@given(
    points=st.lists(st.tuples(*[st.integers(-4, 4)] * 3), min_size=1, max_size=30),
    scale=st.sampled_from([1e-6, 1.0, 1e5]),
    flat=st.booleans(),
)
def test_hull_volume_alone_equals_the_hull_and_scipy(points, scale, flat):
    pts = np.array(points, float) * scale
    if flat:
        pts[:, 2] = 0.5 * pts[:, 0] - pts[:, 1]  # coplanar: volume 0
    v = gtmr_core.convex_hull_volume(pts)
    assert v == gtmr_core.convex_hull(pts).volume  # the same computation, bit for bit
    dim, _, ref = extreme_points(pts)
    assert v == pytest.approx(ref, rel=1e-12, abs=1e-12 * scale**3)
    if flat or dim < 3:
        assert v == 0.0


@given(
    n=st.sampled_from([4, 5, 6, 8]),
    alpha=st.floats(-90, 90),
    beta=st.floats(-90, 90),
    kappa=st.floats(0, 0.1),
)
def test_thesis_volume_alone_equals_the_thesis_polytope(n, alpha, beta, kappa):
    p = gtmr(n, alpha, beta, kappa=kappa)
    th = gtmr_core.zero_moment_polytope_thesis(p)
    v = gtmr_core.zero_moment_volume_thesis(p)
    metric = gtmr_core.analyze(p, metrics=["z0_volume_thesis"]).z0_volume_thesis  # the sweep's path
    if th.dimension < 0:
        assert np.isnan(v) and np.isnan(metric)
    else:
        # The volume alone may take the zonotope's closed form (docs/model.md 3.3).
        assert v == metric == gtmr_core.analyze(p).z0_volume_thesis
        assert v == pytest.approx(th.volume, rel=1e-12, abs=1e-12)


# What the degenerate cases are: Z0's dimension, and whether f_h e3 is in it.
DEGENERATE_DIMENSION = {
    "planar": 1,
    "alpha90": 2,
    "coincident": 1,
    "n1": 0,
    "n2": 1,
    "n3": 0,
    "all_failed": 0,
}
DEGENERATE_LEVEL_HOVER = {
    "planar": True,
    "alpha90": False,
    "coincident": True,
    "n1": False,
    "n2": False,
    "n3": False,
}


@pytest.mark.parametrize("case", ["planar", "alpha90", "coincident", "n1", "n2", "n3", "all_failed"])
def test_degenerate_platforms_do_not_crash(case):
    if case == "planar":
        p, failed = gtmr(6, 0, 0), []
    elif case == "alpha90":
        p, failed = gtmr(6, 90, 0), []
    elif case == "coincident":
        p, failed = gtmr_core.Platform(np.zeros((4, 3)), np.tile([0, 0, 1.0], (4, 1)), [1, -1, 1, -1]), []
    elif case == "all_failed":
        p, failed = gtmr(4, 10, 10), [0, 1, 2, 3]
    else:
        p, failed = gtmr(int(case[1]), 20, 10), []
    z0 = gtmr_core.zero_moment_polytope(p, failed)
    # The brute-force slice vertices decide Z0's dimension, volume and farthest force.
    pts = z0_points_bruteforce(p, failed)
    dim = int(np.linalg.matrix_rank(pts - pts[0], tol=1e-9)) if len(pts) > 1 else 0
    assert z0.dimension == DEGENERATE_DIMENSION[case] == dim
    assert z0.volume == (pytest.approx(ConvexHull(pts).volume, rel=1e-9) if dim == 3 else 0.0)
    assert z0.contains(np.zeros(3))
    if case != "all_failed":
        r = gtmr_core.analyze(p, failures=2)
        d = r.to_dict()
        for name in ("force_volume", "z0_volume", "hover_volume", "cap_volume", "max_force"):
            assert np.isfinite(d[name]), name
        assert np.isfinite(d["hover_margin"]) or d["hover_margin"] == -np.inf  # -inf: no widening helps
        assert r.z0_volume == z0.volume
        assert r.max_force == pytest.approx(np.linalg.norm(pts, axis=1).max(), rel=1e-9, abs=1e-15)
        # Level hover by scipy's LP for the largest level zero-moment force (not by the tilt
        # curve's NaN, which the core derives from the same test).
        top = max_level_force(p)
        assert abs(top - p.hover_force) > 1e-9 * p.hover_force  # no case sits on the boundary
        assert r.level_hover == (top > p.hover_force) == DEGENERATE_LEVEL_HOVER[case]
        assert np.isnan(r.tilt_max) == (top < p.hover_force)


def test_slice_image_fast_path_equals_the_hull(rng):
    """Where the slice is 3-dimensional, Z0 is built from the enumeration's incidences;
    it must agree with CGAL's hull of the same points (vertices, facets, volume)."""
    checked = 0
    for _ in range(120):
        n = int(rng.integers(6, 9))
        p = random_platform(rng, n)
        failed = sorted(rng.choice(n, size=int(rng.integers(0, 3)), replace=False).tolist())
        a = gtmr_core.zero_moment_polytope(p, failed)
        b = gtmr_core.convex_hull(gtmr_core.zero_moment_points(p, failed))
        assert a.dimension == b.dimension
        assert a.volume == pytest.approx(b.volume, rel=1e-10, abs=1e-14)
        assert len(a.vertices) == len(b.vertices) and len(a.facets) == len(b.facets)
        if a.dimension == 3:
            d = np.linalg.norm(a.vertices[:, None] - b.vertices[None], axis=2)
            assert d.min(axis=1).max() < 1e-9
            checked += 1
    assert checked > 50


def test_near_coplanar_hull_pieces_form_one_facet():
    """A hexarotor-like GTMR (n = 10, mm scale) whose hull has thin but well-shaped
    triangles within the tolerance of a big facet's plane: once they kept a separate,
    overlapping facet polygon, and the clipped volume was off by 5e-5 (relative)."""
    from fuzz_platforms import build
    from scipy.spatial import HalfspaceIntersection

    p = build("gtmr", 10, 837401358, 1e-4, 1e-2, True, 4.0)
    z0 = gtmr_core.zero_moment_polytope(p)
    V = np.asarray(z0.vertices)
    assert len(V) - len(z0.edges) + len(z0.facets) == 2  # Euler: a closed surface
    a, b = np.array([0.3, -0.2, 1.0]), 0.5 * p.hover_force
    H = np.vstack([np.c_[z0.A, -np.asarray(z0.b)], np.r_[a, -b]])
    ref = ConvexHull(HalfspaceIntersection(H, V[V @ a < b].mean(axis=0)).intersections).volume
    assert gtmr_core.clipped_volume(z0, a, b) == pytest.approx(ref, rel=1e-10)
    assert gtmr_core.clip(z0, a, b).volume == pytest.approx(ref, rel=1e-10)


@pytest.mark.parametrize(
    "spec,failed",
    [
        (("gtmr_extreme", 12, 406294427, 1.0, 1e4, False, 2.0), [2]),  # nearly coplanar facets at 2e-5 rad
        (("gtmr_extreme", 9, 3893875792, 0.01, 1.0, True, 2.0), [7]),  # a slab 4e-10 of its width thick
        (("gtmr_extreme", 10, 932501946, 0.01, 0.01, True, 2.0), [4, 9]),
    ],
)
def test_degenerate_hulls_have_consistent_facets(spec, failed):
    """Symmetric and nearly flat force sets: the facets close up (Euler's formula), every
    vertex satisfies every facet, and the volume is scipy's."""
    from fuzz_platforms import build

    p = build(*spec)
    z0 = gtmr_core.zero_moment_polytope(p, failed)
    V = np.asarray(z0.vertices)
    assert z0.dimension == 3
    assert len(V) - len(z0.edges) + len(z0.facets) == 2
    scale = np.abs(V).max()
    assert (V @ np.asarray(z0.A).T - np.asarray(z0.b)).max() <= 1e-9 * scale
    assert z0.volume == pytest.approx(ConvexHull(gtmr_core.zero_moment_points(p, failed)).volume, rel=1e-6)
