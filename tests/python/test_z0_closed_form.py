"""The wrench-slice construction of Z0 (docs/model.md 3.2) against the enumeration it
replaced and against scipy: GTMRs of 6 to 12 rotors over (alpha, beta), random platforms,
failures, and the degenerate platforms where it must hand over to the enumeration."""

from __future__ import annotations

import math

import gtmr_core
import numpy as np
import pytest
from fuzz_platforms import KINDS, assert_same_polytope, build
from scipy.spatial import ConvexHull


def force_scale(p: gtmr_core.Platform) -> float:
    """The size of the force zonotope [N]: sum of c_f u_max."""
    return float(np.sum(p.c_f * p.u_max))


def facet_planes_from_generators(p: gtmr_core.Platform, failed: list[int]) -> np.ndarray:
    """Every candidate half-space of Z0 from the 5-subsets of the wrench generators, written
    from docs/model.md 3.2 with numpy's SVD (not the core's QR): rows (a, b) with |a| = 1."""
    W = np.vstack([gtmr_core.force_matrix(p), gtmr_core.moment_matrix(p)])
    working = [i for i in range(p.n) if i not in failed]
    G = W[:, working] * p.u_max[working]
    rows = []
    from itertools import combinations

    for C in combinations(range(G.shape[1]), 5):
        u, s, vt = np.linalg.svd(G[:, C], full_matrices=True)
        if s[-1] <= 1e-9 * s[0]:
            continue
        nu = u[:, 5]
        if np.linalg.norm(nu[:3]) <= 1e-12:
            continue
        for side in (1.0, -1.0):
            h = np.maximum(0.0, side * nu @ G).sum()
            rows.append(np.r_[side * nu[:3], h] / np.linalg.norm(nu[:3]))
    return np.array(rows)


CASES = [(n, a, b) for n in (6, 7, 8, 10, 12) for a, b in ((35.0, 10.0), (-20.0, 45.0), (60.0, -5.0))]


@pytest.mark.parametrize("n,alpha,beta", CASES)
def test_gtmr_matches_the_enumeration_and_the_generator_planes(n: int, alpha: float, beta: float) -> None:
    p = gtmr_core.make_gtmr(n, math.radians(alpha), math.radians(beta), kappa=0.013)
    scale = force_scale(p)
    z = gtmr_core.zero_moment_polytope(p)
    assert_same_polytope(z, gtmr_core.zero_moment_polytope_enumerated(p), scale)
    # Every facet is one of the generator planes, every generator plane holds Z0 (scipy's hull
    # of the vertices checks the volume once more).
    planes = facet_planes_from_generators(p, [])
    V = np.asarray(z.vertices)
    assert (V @ planes[:, :3].T - planes[:, 3]).max() <= 1e-9 * scale
    for a, b in zip(np.asarray(z.A), np.asarray(z.b)):
        close = (np.abs(planes[:, :3] - a).max(axis=1) <= 1e-9) & (np.abs(planes[:, 3] - b) <= 1e-9 * scale)
        assert close.any()
    assert z.volume == pytest.approx(ConvexHull(V).volume, rel=1e-10)


def test_the_volume_comes_from_the_merged_vertices() -> None:
    # A 14-rotor GTMR of the long fuzz run (seed 3131): facet areas from each facet's own
    # clipped corners put the volume 7e-12 off the enumeration (docs/model.md 3.2).
    p = build("gtmr", 14, 570513611, 0.01, 100.0, False, 1.01)
    assert_same_polytope(
        gtmr_core.zero_moment_polytope(p), gtmr_core.zero_moment_polytope_enumerated(p), force_scale(p)
    )


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("n", [6, 7, 9, 11])
def test_any_platform_and_failure_matches_the_enumeration(kind: str, n: int) -> None:
    for seed in range(4):
        p = build(kind, n, seed, 1.0, 1.0, seed % 2 == 0, 2.0)
        for failed in ([], [seed % n], [0, n - 1]):
            scale = force_scale(p)
            assert_same_polytope(
                gtmr_core.zero_moment_polytope(p, failed),
                gtmr_core.zero_moment_polytope_enumerated(p, failed),
                scale,
            )


def test_degenerate_platforms_keep_the_exact_answer() -> None:
    # Vertical rotors (rank W = 4), beta = 90 deg (in-plane axes), a 12-rotor GTMR whose
    # opposite rotors share their moment directions, and a flat slice (alpha = 0, no drag).
    cases = [
        gtmr_core.make_gtmr(8, 0.0, 0.0, kappa=0.01),
        gtmr_core.make_gtmr(6, math.radians(30.0), math.radians(90.0), kappa=0.01),
        gtmr_core.make_gtmr(12, math.radians(30.0), 0.0, kappa=0.0),
        gtmr_core.make_gtmr(6, 0.0, 0.0, kappa=0.0),
    ]
    for p in cases:
        z, ref = gtmr_core.zero_moment_polytope(p), gtmr_core.zero_moment_polytope_enumerated(p)
        assert_same_polytope(z, ref, force_scale(p))
