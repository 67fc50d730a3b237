"""Near-degenerate inputs give results continuous in the inputs: generators within
1e-12 of coplanar, a hover force within 1e-12 of the largest zero-moment force."""

import math

import gtmr_core
import numpy as np
import pytest
from conftest import gtmr


def tilted_out_of_plane(eps: float) -> gtmr_core.Platform:
    """A hexarotor whose thrust axes lie eps [rad] off the rotor plane (alpha = 90 deg - eps)."""
    return gtmr_core.make_gtmr(6, math.pi / 2 - eps, math.radians(10), kappa=0.01)


@pytest.mark.parametrize("name", ["force_volume", "z0_volume", "hover_volume", "cap_volume"])
def test_volumes_vanish_continuously_near_coplanar_generators(name):
    ref_eps = 1e-4
    ref = gtmr_core.analyze(tilted_out_of_plane(ref_eps), metrics=[name]).metric(name)
    for eps in (1e-6, 1e-9, 1e-12, 0.0):
        v = gtmr_core.analyze(tilted_out_of_plane(eps), metrics=[name]).metric(name)
        assert math.isfinite(v) and v >= 0.0
        # The volumes grow linearly with the tilt out of the plane (or vanish faster).
        assert v <= 2.0 * ref * eps / ref_eps + 1e-12


def test_max_force_is_continuous_near_coplanar_generators():
    values = [
        gtmr_core.analyze(tilted_out_of_plane(e), metrics=["max_force"]).max_force
        for e in (1e-4, 1e-8, 1e-12, 0.0)
    ]
    assert max(values) - min(values) < 1e-3 * max(values)


def with_hover_force(fh: float) -> gtmr_core.Platform:
    return gtmr(6, 35, 10, mass=fh / 9.81)


def test_hover_force_at_the_largest_zero_moment_force():
    top = gtmr_core.analyze(
        gtmr(6, 35, 10), metrics=["max_force"]
    ).max_force  # attained on the z axis (u = 1)
    below = gtmr_core.analyze(with_hover_force(top * (1 - 1e-12)), failures=0, certify=False)
    at = gtmr_core.analyze(with_hover_force(top), failures=0, certify=False)
    above = gtmr_core.analyze(with_hover_force(top * (1 + 1e-12)), failures=0, certify=False)
    near = gtmr_core.analyze(with_hover_force(top * (1 - 1e-6)), failures=0, certify=False)
    for r in (below, at, above):
        # Volumes and the margin go to zero with the distance to the top, without jumps.
        assert 0.0 <= r.hover_volume <= near.hover_volume and 0.0 <= r.cap_volume <= near.cap_volume + 1e-15
        assert abs(r.hover_margin) <= abs(near.hover_margin) + 1e-9
    # Within the geometry tolerance (1e-10 of the size) the top still counts as reachable.
    assert below.level_hover and at.level_hover and above.level_hover
    # The tilt limit shrinks like the square root of the distance to the top.
    for r in (below, at, above):
        assert 0.0 <= r.tilt_max <= near.tilt_max * 1e-2
    beyond = gtmr_core.analyze(with_hover_force(top * (1 + 1e-8)), failures=0, certify=False)
    assert not beyond.level_hover and math.isnan(beyond.tilt_max) and beyond.hover_volume == 0.0


@pytest.mark.parametrize("scale", [1e-6, 1e6])
def test_results_scale_exactly_with_the_platform(scale):
    """Scaling c_f (forces) by s scales forces by s and volumes by s^3; angles are unchanged."""
    base = gtmr_core.analyze(gtmr(6, 35, 10), failures=0)
    big = gtmr_core.analyze(gtmr(6, 35, 10, c_f=scale), failures=0)
    assert big.max_force == pytest.approx(base.max_force * scale, rel=1e-12)
    for name in ("force_volume", "z0_volume", "hover_volume", "cap_volume"):
        assert big.metric(name) == pytest.approx(base.metric(name) * scale**3, rel=1e-9)
    for name in ("tilt_max", "tilt_omni", "roll_min", "roll_max"):
        assert big.metric(name) == pytest.approx(base.metric(name), abs=1e-10)


def test_near_coplanar_rotor_columns_keep_ranks_stable():
    """Axes perturbed by 1e-13 from parallel: the rank decision is that of the parallel case."""
    axes = np.tile([0.0, 0.0, 1.0], (6, 1))
    pos = np.column_stack([np.cos(np.arange(6) * np.pi / 3), np.sin(np.arange(6) * np.pi / 3), np.zeros(6)])
    p0 = gtmr_core.Platform(pos, axes, [1, -1, 1, -1, 1, -1], kappa=0.02)
    p1 = gtmr_core.Platform(
        pos, axes + 1e-13 * np.random.default_rng(0).normal(size=(6, 3)), [1, -1, 1, -1, 1, -1], kappa=0.02
    )
    r0, r1 = gtmr_core.analyze(p0, failures=1), gtmr_core.analyze(p1, failures=1)
    assert (r0.rank_F, r0.rank_M, r0.rank_W) == (r1.rank_F, r1.rank_M, r1.rank_W) == (1, 3, 4)
    assert r0.z0_volume == r1.z0_volume == 0.0
    assert r0.robust1 == r1.robust1 is False
    assert r0.hover_margin == pytest.approx(r1.hover_margin, abs=1e-9)
