"""Allocation (docs/model.md section 2) and zonotope volumes (section 3) against
independent numpy/scipy computations and invariants."""

import itertools
import math

import gtmr_core
import numpy as np
import pytest
from conftest import force_moment, gtmr, random_platform
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial import ConvexHull
from scipy.spatial.transform import Rotation


def corner_hull_volume(G: np.ndarray) -> float:
    pts = np.array([G @ np.array(c) for c in itertools.product((0.0, 1.0), repeat=G.shape[1])])
    return ConvexHull(pts).volume


@pytest.mark.parametrize("n", range(3, 11))
def test_determinant_formula_equals_corner_hull(rng, n):
    for _ in range(3):
        p = random_platform(rng, n)
        G = gtmr_core.force_matrix(p) * p.u_max
        assert gtmr_core.zonotope_volume(G) == pytest.approx(corner_hull_volume(G), rel=1e-10)
        M = gtmr_core.moment_matrix(p) * p.u_max
        assert gtmr_core.zonotope_volume(M) == pytest.approx(corner_hull_volume(M), rel=1e-10)


def test_wrench_volume_six_dimensional(rng):
    # n = 6: a single 6x6 determinant; n = 7: sum of 7 minors equals the 6-D hull volume.
    p = random_platform(rng, 7)
    W = gtmr_core.wrench_matrix(p) * p.u_max
    pts = np.array([W @ np.array(c) for c in itertools.product((0.0, 1.0), repeat=7)])
    assert gtmr_core.zonotope_volume(W) == pytest.approx(ConvexHull(pts).volume, rel=1e-9)
    W6 = W[:, :6]
    assert gtmr_core.zonotope_volume(W6) == pytest.approx(abs(np.linalg.det(W6)), rel=1e-12)


def test_matrices_match_model(rng):
    for n in (1, 4, 7):
        p = random_platform(rng, n)
        F, M = force_moment(p)
        np.testing.assert_allclose(gtmr_core.force_matrix(p), F, atol=1e-14)
        np.testing.assert_allclose(gtmr_core.moment_matrix(p), M, atol=1e-14)
        np.testing.assert_allclose(gtmr_core.wrench_matrix(p), np.vstack([F, M]), atol=1e-14)


def test_gtmr_geometry_follows_the_thesis():
    a, b, n, arm = math.radians(30), math.radians(-12), 6, 0.4
    p = gtmr_core.make_gtmr(n, a, b, arm_length=arm)
    for i in range(1, n + 1):
        g = (i - 1) * 2 * math.pi / n
        Rz = Rotation.from_euler("z", g).as_matrix()
        z = (
            Rz
            @ Rotation.from_euler("y", b).as_matrix()
            @ Rotation.from_euler("x", (-1) ** i * a).as_matrix()
            @ [0, 0, 1]
        )
        np.testing.assert_allclose(p.axes[i - 1], z, atol=1e-15)
        np.testing.assert_allclose(p.positions[i - 1], Rz @ [arm, 0, 0], atol=1e-15)
        assert p.spins[i - 1] == (-1) ** (i + 1)


@given(
    n=st.sampled_from([4, 6, 8, 10, 12]),
    alpha=st.floats(-90, 90),
    beta=st.floats(-90, 90),
    arm=st.floats(0.01, 10),
    kappa=st.floats(0, 1),
)
def test_ones_in_kernel_of_M_for_even_gtmr(n, alpha, beta, arm, kappa):
    p = gtmr(n, alpha, beta, arm_length=arm, kappa=kappa)
    M = gtmr_core.moment_matrix(p)
    assert np.abs(M @ np.ones(n)).max() <= 1e-12 * max(1.0, np.abs(M).max() * n)


def test_ones_in_kernel_fails_for_the_birotor_with_drag():
    # n = 2 is the exception to thesis 3.3.1: the two drag moments s_i kappa z_i do not
    # cancel when beta tilts the axes apart (the in-plane parts need n/2 >= 2 rotors per spin).
    M = gtmr_core.moment_matrix(gtmr(2, 0, 20, kappa=0.1))
    np.testing.assert_allclose(M @ np.ones(2), [2 * 0.1 * math.sin(math.radians(20)), 0, 0], atol=1e-15)
    assert (
        np.abs(gtmr_core.moment_matrix(gtmr(2, 30, 20)) @ np.ones(2)).max() < 1e-15
    )  # without drag it holds


@given(n=st.integers(1, 12), alpha=st.floats(-90, 90), beta=st.floats(-90, 90), kappa=st.floats(0, 0.2))
def test_decoupling(n, alpha, beta, kappa):
    p = gtmr(n, alpha, beta, kappa=kappa)
    a = gtmr_core.allocation(p)
    assert a.A.shape == (n, a.rank_M) and a.B.shape == (n, n - a.rank_M)
    assert np.abs(a.M @ a.B).max(initial=0.0) <= 1e-12
    np.testing.assert_allclose(a.T.T @ a.T, np.eye(n), atol=1e-12)  # orthogonal, so invertible
    assert abs(np.linalg.det(a.T)) == pytest.approx(1.0, abs=1e-10)
    assert a.rank_W == np.linalg.matrix_rank(a.W, tol=1e-10 * np.linalg.norm(a.W, 2))
    assert a.fully_actuated == (a.rank_W == 6)


def test_echelon_kernel_basis_like_sagemath():
    p = gtmr(6, 34, 10, arm_length=0.25, kappa=0.016)
    M = gtmr_core.moment_matrix(p)
    E = gtmr_core.echelon_kernel_basis(M)
    np.testing.assert_allclose(E[:3], np.eye(3), atol=1e-12)
    assert np.abs(M @ E).max() < 1e-12
    # Columns span Ker M: same span as the orthonormal basis.
    B = gtmr_core.kernel_basis(M)
    np.testing.assert_allclose(B @ B.T @ E, E, atol=1e-12)


@given(
    alpha=st.floats(-89, 89),
    beta=st.floats(-89, 89),
    kappa=st.floats(0, 0.5),
    angles=st.tuples(st.floats(-3.1, 3.1), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1)),
)
def test_volumes_invariant_under_rotation_and_independent_of_kappa(alpha, beta, kappa, angles):
    p = gtmr(6, alpha, beta, kappa=kappa)
    R = Rotation.from_euler("zyx", angles).as_matrix()
    q = gtmr_core.rotated(p, R)
    vf = gtmr_core.zonotope_volume(gtmr_core.force_matrix(p))
    assert gtmr_core.zonotope_volume(gtmr_core.force_matrix(q)) == pytest.approx(vf, rel=1e-9, abs=1e-12)
    assert gtmr_core.zonotope_volume(gtmr_core.force_matrix(gtmr(6, alpha, beta))) == pytest.approx(
        vf, rel=1e-12, abs=1e-14
    )
    vm = gtmr_core.zonotope_volume(gtmr_core.moment_matrix(p))
    assert gtmr_core.zonotope_volume(gtmr_core.moment_matrix(q)) == pytest.approx(vm, rel=1e-9, abs=1e-12)


def test_closed_form_zonotope_matches_hull(rng):
    for n in (3, 5, 8):
        p = random_platform(rng, n)
        G = gtmr_core.force_matrix(p) * p.u_max
        z = gtmr_core.zonotope3(G)
        pts = np.array([G @ np.array(c) for c in itertools.product((0.0, 1.0), repeat=n)])
        hull = ConvexHull(pts)
        assert len(z.vertices) == len(hull.vertices)
        assert np.all(pts @ z.A.T <= z.b + 1e-12)
        # Every closed-form vertex is a corner sum.
        d = np.linalg.norm(z.vertices[:, None, :] - pts[hull.vertices][None, :, :], axis=2)
        assert d.min(axis=1).max() < 1e-12


def test_degenerate_zonotopes():
    z = gtmr_core.zonotope3(gtmr_core.force_matrix(gtmr(6, 0, 0)))  # all parallel
    assert z.dimension == 1 and len(z.vertices) == 2
    assert gtmr_core.zonotope_volume(np.zeros((3, 4))) == 0.0
    planar = gtmr_core.zonotope3(np.array([[1.0, 0, 1], [0, 1, 1], [0, 0, 0]]))
    assert planar.dimension == 2 and len(planar.vertices) == 6
