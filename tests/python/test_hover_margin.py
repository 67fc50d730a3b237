"""The static-hover margin (docs/model.md section 4.2) on irregular platforms, against the
independent reference of hover_reference.py, with the certificate checked on its own terms."""

from __future__ import annotations

import gtmr_core
import numpy as np
import pytest
from conftest import force_moment, random_platform, rebuilt
from hover_reference import hover_margin_reference, hover_margin_sides

PLATFORMS = 2000


def irregular_platform(rng: np.random.Generator) -> gtmr_core.Platform:
    """6-8 rotors at random positions, axes tilted up to 40 degrees toward random azimuths,
    random spins, per-rotor c_f, kappa and bounds, thrust-to-weight 1.5-8."""
    n = int(rng.integers(6, 9))
    positions = rng.uniform(-1.0, 1.0, (n, 3)) * [1.0, 1.0, 0.2]
    tilt, azimuth = np.radians(rng.uniform(0.0, 40.0, n)), rng.uniform(-np.pi, np.pi, n)
    axes = np.column_stack([np.sin(tilt) * np.cos(azimuth), np.sin(tilt) * np.sin(azimuth), np.cos(tilt)])
    return gtmr_core.Platform(
        positions,
        axes,
        rng.choice([-1, 1], n),
        c_f=rng.uniform(0.5, 1.5, n),
        kappa=rng.uniform(0.0, 0.1, n),
        u_max=rng.uniform(0.5, 2.0, n),
        thrust_to_weight=float(rng.uniform(1.5, 8.0)),
    )


def cases(count: int, seed: int):
    """(platform, failed) pairs: irregular platforms and perturbed stars, 0-2 failed rotors."""
    rng = np.random.default_rng(seed)
    for k in range(count):
        if k % 2:
            p = irregular_platform(rng)
        else:
            s = random_platform(rng, int(rng.integers(6, 9)))
            p = rebuilt(s, thrust_to_weight=float(rng.uniform(1.2, 10.0)))
        failed = sorted(rng.choice(p.n, int(rng.choice([0, 0, 1, 2])), replace=False).tolist())
        yield p, failed


def check_certificate(p: gtmr_core.Platform, failed: list[int], h) -> None:
    """A certified result's input holds the hover force at the margin (numpy, from the definition)."""
    F, M = force_moment(p)
    u_max = p.u_max.copy()
    u_max[failed] = 0.0
    work = u_max > 0
    u = np.asarray(h.input)
    scale = u_max.max()
    assert abs(h.lp_margin - h.margin) <= 1e-9 * scale
    assert np.abs(M @ u).max() <= 1e-9 * np.abs(M).max() * scale
    assert np.all(u[~work] == 0.0)
    assert np.all(u[work] >= h.margin - 1e-9 * scale) and np.all(
        u[work] <= u_max[work] - h.margin + 1e-9 * scale
    )
    assert np.linalg.norm(F @ u) == pytest.approx(p.hover_force, rel=1e-9)
    assert np.allclose(F @ u, p.hover_force * np.asarray(h.direction), atol=1e-9 * p.hover_force)


@pytest.mark.parametrize("seed", range(4))
def test_margin_equals_the_reference_on_irregular_platforms(seed: int) -> None:
    counts = {"positive": 0, "negative": 0, "unreachable": 0, "near_side": 0}
    for p, failed in cases(PLATFORMS // 4, 1000 + seed):
        h = gtmr_core.static_hover(p, failed, certify=True)
        t_far, t_near = hover_margin_sides(p, failed)
        ref = min(t_far, t_near)
        u_max = p.u_max.copy()
        u_max[failed] = 0.0
        if ref == -np.inf:  # no widening of the bounds reaches f_h: nothing to certify
            assert h.margin == -np.inf and not h.certified and len(h.input) == 0 and not h.hoverable
            counts["unreachable"] += 1
            continue
        assert h.margin == pytest.approx(ref, abs=1e-7 * u_max.max()), (p.n, failed)
        assert h.certified, (p.n, failed, h.margin, h.lp_margin)
        check_certificate(p, failed, h)
        counts["positive" if h.margin > 0 else "negative"] += 1
        counts["near_side"] += t_near < t_far - 1e-6  # limited by the nearest force
    # The seeds exercise every branch of the definition.
    assert counts["positive"] > 100 and counts["negative"] > 50 and counts["near_side"] > 10, counts


def test_margin_does_not_depend_on_rotor_labels() -> None:
    rng = np.random.default_rng(7)
    for p, failed in cases(300, 2000):
        perm = rng.permutation(p.n)
        q = rebuilt(p, perm)
        relabelled = sorted(int(np.flatnonzero(perm == i)[0]) for i in failed)
        a, b = gtmr_core.static_hover(p, failed), gtmr_core.static_hover(q, relabelled)
        assert (
            a.margin == pytest.approx(b.margin, abs=1e-9 * p.u_max.max()) or a.margin == b.margin == -np.inf
        )
        assert a.hoverable == b.hoverable


def test_issue_cases_limited_by_the_nearest_force() -> None:
    """High thrust-to-weight: the farthest force stays above f_h beyond the margin, so only
    the nearest force limits it (the case the first algorithm got wrong, seed 31 of the
    perturbed stars: 0.200463 instead of 0.200742)."""
    rng = np.random.default_rng(31)
    s = random_platform(rng, 6)
    p = gtmr_core.Platform(
        s.positions, s.axes, s.spins, c_f=s.c_f, kappa=s.kappa, u_max=s.u_max, thrust_to_weight=4
    )
    h = gtmr_core.static_hover(p, certify=True)
    assert h.certified
    assert h.margin == pytest.approx(hover_margin_reference(p), abs=1e-9)
    assert h.margin == pytest.approx(0.200742198780, abs=1e-9)


def test_margin_is_minus_infinity_when_no_widening_helps() -> None:
    """Three working rotors of a hexarotor: M u = 0 leaves only u = 0 (rank M = 3), so no
    widening of the bounds gives a zero-moment force; two working rotors likewise."""
    rng = np.random.default_rng(3)
    for failed in ([0, 2, 4], [1, 2, 3, 4]):
        p = irregular_platform(rng)
        failed = failed + list(range(6, p.n))  # three or two working rotors
        h = gtmr_core.static_hover(p, failed, certify=True)
        assert h.margin == hover_margin_reference(p, failed) == -np.inf
        assert not h.hoverable and not h.certified and len(h.input) == 0
