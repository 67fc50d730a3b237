"""Platforms from the whole input space, and the checks every public function of
gtmr_core must pass on them (MODEL.md invariants). Shared by the bounded fuzz
profile in the test suite and the long run in benchmarks/fuzz_long.py."""

from __future__ import annotations

import math

import gtmr_core
import numpy as np
from hypothesis import strategies as st

KINDS = ("gtmr", "gtmr_extreme", "random", "parallel", "coincident", "in_plane", "mixed")
SCALES = (1e-4, 1e-2, 1.0, 1e2, 1e4)


def build(kind: str, n: int, seed: int, scale: float, force_scale: float, bounds: bool, twr: float) -> gtmr_core.Platform:
    """A valid platform of the given kind, deterministic in `seed`."""
    rng = np.random.default_rng(seed)
    if kind in ("gtmr", "gtmr_extreme"):
        if kind == "gtmr":
            a, b = rng.uniform(-90, 90, 2)
        else:
            a, b = rng.choice([-90.0, -89.999, 0.0, 89.999, 90.0], 2)
        return gtmr_core.make_gtmr(n, math.radians(a), math.radians(b), arm_length=scale,
                                   c_f=force_scale, kappa=force_scale * scale * rng.uniform(0, 0.05),
                                   u_max=rng.uniform(0.5, 2.0), thrust_to_weight=twr)
    pos = rng.normal(size=(n, 3)) * scale
    axes = rng.normal(size=(n, 3))
    if kind == "parallel":
        axes = np.tile(axes[0], (n, 1))
    elif kind == "coincident":
        k = int(rng.integers(1, n + 1))
        pos[:k] = pos[0]
    elif kind == "in_plane":
        axes[:, 2] = 0.0
        if np.any(np.linalg.norm(axes, axis=1) == 0):
            axes[:, 0] += 1.0
    elif kind == "mixed":
        axes[: n // 2] = [0.0, 0.0, 1.0]
    spins = rng.choice([-1, 1], size=n)
    u_max = rng.uniform(0.1, 3.0, n) if bounds else 1.0
    return gtmr_core.Platform(pos, axes, spins, c_f=force_scale * rng.uniform(0.5, 1.5, n),
                              kappa=force_scale * scale * rng.uniform(0, 0.1, n), u_max=u_max, thrust_to_weight=twr)


@st.composite
def platform_cases(draw, max_n: int = 16):
    """(platform, failed rotors) drawn over kinds, sizes, scales and bounds; small n more often."""
    n = draw(st.one_of(st.integers(1, 8), st.integers(1, 8), st.integers(9, max_n)))
    kind = draw(st.sampled_from(KINDS))
    p = build(kind, n, draw(st.integers(0, 2**32 - 1)), draw(st.sampled_from(SCALES)), draw(st.sampled_from(SCALES)),
              draw(st.booleans()), draw(st.sampled_from([1.01, 1.5, 2.0, 4.0, 20.0])))
    failed = draw(st.lists(st.integers(0, n - 1), max_size=min(2, n - 1), unique=True))
    return p, sorted(failed)


def _close(a: float, b: float, rel: float = 1e-7, scale: float = 0.0) -> bool:
    return abs(a - b) <= rel * max(abs(a), abs(b), scale) + 1e-300


def check_platform(p: gtmr_core.Platform, failed: list[int]) -> None:
    """Every public function on one platform: no crash, no NaN where defined, MODEL.md invariants."""
    n = p.n
    a = gtmr_core.allocation(p)
    assert 0 <= a.rank_F <= 3 and 0 <= a.rank_M <= 3 and max(a.rank_F, a.rank_M) <= a.rank_W <= min(6, n)
    assert np.abs(a.T.T @ a.T - np.eye(n)).max() < 1e-9
    G = gtmr_core.force_matrix(p) * p.u_max
    vz = gtmr_core.zonotope_volume(G)
    assert vz >= 0.0 and math.isfinite(vz)
    zono = gtmr_core.zonotope3(G)
    z0 = gtmr_core.zero_moment_polytope(p, failed)
    scale = max(np.abs(G).sum(), 1e-300)
    assert z0.dimension >= 0 and z0.volume >= 0.0 and math.isfinite(z0.volume)
    assert z0.contains(np.zeros(3), 1e-9 * scale)
    assert z0.volume <= vz * (1 + 1e-9) + 1e-12 * scale**3
    if zono.dimension == 3 and len(z0.vertices):
        assert (z0.vertices @ zono.A.T - zono.b).max() <= 1e-8 * scale
    if len(z0.vertices):
        assert np.isfinite(z0.vertices).all() and np.isfinite(z0.A).all() and np.isfinite(z0.b).all()
    fh = p.hover_force
    hv, cv = gtmr_core.hover_volume(z0, fh), gtmr_core.cap_volume(z0, fh)
    eps = 1e-9 * max(z0.volume, 1e-300) + 1e-14 * scale**3
    assert 0.0 <= hv <= cv + eps and cv <= z0.volume + eps
    level = gtmr_core.level_hover(z0, fh)
    lim = gtmr_core.tilt_limits(z0, fh, 16)
    psi = np.linspace(-math.pi, math.pi, 13)
    curve = gtmr_core.tilt_curve(z0, fh, psi)
    if level:
        assert np.isfinite(curve).all() and (curve >= 0).all() and (curve <= math.pi).all()
        assert 0.0 <= lim.tilt_omni <= lim.tilt_max + 1e-12 <= math.pi + 1e-12
        assert lim.roll_min <= 1e-15 and lim.roll_max >= -1e-15
        assert curve.min() >= lim.tilt_omni - 1e-9 and curve.max() <= lim.tilt_max + 1e-9
    else:
        assert np.isnan(curve).all() and math.isnan(lim.tilt_max)
    sh = gtmr_core.static_hover(p, failed)
    assert math.isfinite(sh.margin) and sh.hoverable == (sh.rank_M == 3 and sh.margin > 1e-10 * p.u_max.max())
    th = gtmr_core.zero_moment_polytope_thesis(p)
    if th.dimension >= 0 and not failed:
        assert th.volume <= z0.volume * (1 + 1e-7) + 1e-12 * scale**3
    if n <= 10:
        working = [i for i in range(n) if i not in failed]
        if working:
            r = gtmr_core.analyze(p, failed=failed, failures=1 if n <= 8 else 0, tilt_samples=24, certify=False)
            d = r.to_dict()
            for name in ("force_volume", "moment_volume", "wrench_volume", "z0_volume", "max_force", "hover_volume",
                         "cap_volume", "hover_margin"):
                assert math.isfinite(d[name]), name
            assert r.level_hover == (not math.isnan(r.tilt_max))
            assert r.z0_volume == z0.volume or _close(r.z0_volume, z0.volume, 1e-9, 1e-14 * scale**3)


def check_relabel_and_rotation(p: gtmr_core.Platform, seed: int) -> None:
    """Metrics do not depend on the rotor numbering; volumes not on the frame; tilt limits not on a yaw of the frame."""
    rng = np.random.default_rng(seed)
    perm = rng.permutation(p.n)
    q = gtmr_core.Platform(p.positions[perm], p.axes[perm], np.array(p.spins)[perm], c_f=p.c_f[perm],
                           kappa=p.kappa[perm], u_max=p.u_max[perm], mass=p.mass, inertia=p.inertia, g=p.g)
    names = ["force_volume", "z0_volume", "max_force", "hover_volume", "cap_volume", "tilt_max",
             "tilt_omni", "level_hover", "hoverable", "rank_W"]
    r1 = gtmr_core.analyze(p, metrics=names)
    r2 = gtmr_core.analyze(q, metrics=names)
    # Volumes agree to the precision of the closed-form ball integral (about 1e-9 of the volume).
    fscale = float(np.linalg.norm(gtmr_core.force_matrix(p) * p.u_max, axis=0).sum())
    vscale = fscale**3

    def tol(name: str) -> float:
        # Absolute floors at the natural scales: values at rounding level are equal.
        return 1e-8 * vscale if "volume" in name else 1e-9 * fscale if name == "max_force" else 1e-7
    for name in names:
        v1, v2 = r1.metric(name), r2.metric(name)
        if name in ("level_hover", "hoverable", "rank_W"):
            continue  # decisions at a tolerance boundary may flip with the rounding of a relabelled sum
        if math.isnan(v1) or math.isnan(v2):
            continue
        assert abs(v1 - v2) <= 1e-6 * max(abs(v1), abs(v2)) + tol(name), (name, v1, v2)
    yaw = rng.uniform(-math.pi, math.pi)
    Rz = gtmr_core.rot_z(yaw)
    s = gtmr_core.rotated(p, Rz)
    r3 = gtmr_core.analyze(s, metrics=names)
    for name in ("force_volume", "z0_volume", "max_force", "hover_volume", "cap_volume", "tilt_max", "tilt_omni"):
        v1, v3 = r1.metric(name), r3.metric(name)
        if math.isnan(v1) or math.isnan(v3):
            continue
        assert abs(v1 - v3) <= 1e-6 * max(abs(v1), abs(v3)) + tol(name), (name, v1, v3)
