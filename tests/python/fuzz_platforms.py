"""Platforms from the whole input space, and the checks every public function of
gtmr_core must pass on them (the invariants of docs/model.md). Shared by the bounded fuzz
profile in the test suite and the long run in benchmarks/fuzz_long.py."""

from __future__ import annotations

import math

import gtmr_core
import numpy as np
import pytest
from conftest import force_moment, rebuilt
from hover_reference import hover_margin_reference
from hypothesis import strategies as st
from scipy.optimize import linprog
from scipy.spatial import ConvexHull, QhullError

KINDS = ("gtmr", "gtmr_extreme", "random", "parallel", "coincident", "in_plane", "mixed")
SCALES = (1e-4, 1e-2, 1.0, 1e2, 1e4)


def build(
    kind: str, n: int, seed: int, scale: float, force_scale: float, bounds: bool, twr: float
) -> gtmr_core.Platform:
    """A valid platform of the given kind, deterministic in `seed`."""
    rng = np.random.default_rng(seed)
    if kind in ("gtmr", "gtmr_extreme"):
        if kind == "gtmr":
            a, b = rng.uniform(-90, 90, 2)
        else:
            a, b = rng.choice([-90.0, -89.999, 0.0, 89.999, 90.0], 2)
        return gtmr_core.make_gtmr(
            n,
            math.radians(a),
            math.radians(b),
            arm_length=scale,
            c_f=force_scale,
            kappa=force_scale * scale * rng.uniform(0, 0.05),
            u_max=rng.uniform(0.5, 2.0),
            thrust_to_weight=twr,
        )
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
    return gtmr_core.Platform(
        pos,
        axes,
        spins,
        c_f=force_scale * rng.uniform(0.5, 1.5, n),
        kappa=force_scale * scale * rng.uniform(0, 0.1, n),
        u_max=u_max,
        thrust_to_weight=twr,
    )


@st.composite
def platform_cases(draw, max_n: int = 16):
    """(platform, failed rotors) drawn over kinds, sizes, scales and bounds; small n more often."""
    small = st.integers(1, min(8, max_n))
    n = draw(st.one_of(small, small, st.integers(9, max_n)) if max_n > 8 else small)
    kind = draw(st.sampled_from(KINDS))
    p = build(
        kind,
        n,
        draw(st.integers(0, 2**32 - 1)),
        draw(st.sampled_from(SCALES)),
        draw(st.sampled_from(SCALES)),
        draw(st.booleans()),
        draw(st.sampled_from([1.01, 1.5, 2.0, 4.0, 20.0])),
    )
    failed = draw(st.lists(st.integers(0, n - 1), max_size=min(2, n - 1), unique=True))
    return p, sorted(failed)


def physical_scales(p: gtmr_core.Platform) -> tuple[float, float, float]:
    """(force, length, input) scales of docs/model.md 8.2: max c_f u_max [N],
    max(|p_i|, kappa_i / c_f,i) [m] (1 when all are 0), max u_max."""
    length = max(float(np.linalg.norm(p.positions, axis=1).max()), float(np.max(p.kappa / p.c_f)))
    return float(np.max(p.c_f * p.u_max)), length or 1.0, float(p.u_max.max())


def max_level_force(p: gtmr_core.Platform, failed: list[int]) -> float:
    """max s such that some u in [0, u_max] (0 for failed rotors) has M u = 0, F u = s e3 [N]
    (scipy's HiGHS LP, in units of the platform's scales: HiGHS's tolerances are absolute);
    -inf when only s < 0 or nothing is attainable."""
    force, length, scale = physical_scales(p)
    F, M = force_moment(p)
    F, M = F * scale / force, M * scale / (force * length)
    hi = np.where(np.isin(np.arange(p.n), failed), 0.0, p.u_max) / scale
    # Variables (u, s): maximise s subject to M u = 0, F_xy u = 0, F_z u - s = 0.
    A_eq = np.vstack([np.hstack([M, np.zeros((3, 1))]), np.hstack([F, -np.array([[0.0], [0.0], [1.0]])])])
    c = np.zeros(p.n + 1)
    c[-1] = -1.0
    res = linprog(
        c, A_eq=A_eq, b_eq=np.zeros(6), bounds=[(0.0, h) for h in hi] + [(None, None)], method="highs"
    )
    return -res.fun * force if res.status == 0 else -math.inf


def vertex_count_is_well_posed(z0: gtmr_core.Polytope, rel: float = 1e-6) -> bool:
    """Whether every vertex of a solid Z0 stands out of the hull of the others by more than
    `rel` of the diameter (scipy's hull of the other vertices): near-degenerate designs
    (alpha or beta 1e-3 degrees from 90) have vertices within rounding of an edge or face,
    and their count is then not a property of the platform but of the rounding."""
    V = np.asarray(z0.vertices)
    if z0.dimension < 3 or len(V) < 5:
        return z0.dimension < 3 or len(V) == 4
    diam = float(np.ptp(V, axis=0).max())
    for k in range(len(V)):
        others = np.delete(V, k, axis=0)
        try:
            eq = ConvexHull(others).equations
        except QhullError:
            return False
        if (eq[:, :3] @ V[k] + eq[:, 3]).max() <= rel * diam:
            return False
    return True


def assert_same_polytope(z: gtmr_core.Polytope, ref: gtmr_core.Polytope, scale: float) -> None:
    """z and ref are one polytope: dimension, volume to 1e-12 relative, vertices as sets (to
    1e-10 of `scale`, the size of the force set [N]) and facet planes as sets (to 1e-9, more
    for a sliver facet, whose vertices fix its plane less well). Where ref's
    vertex count is not well-posed (vertices within rounding of an edge or a face, which the
    hull keeps), z's vertices are among ref's and ref's lie in z, within the same tolerance."""
    assert z.dimension == ref.dimension
    assert abs(z.volume - ref.volume) <= 1e-12 * ref.volume + 1e-14 * scale**3, (z.volume, ref.volume)
    V, R = np.asarray(z.vertices), np.asarray(ref.vertices)
    if z.dimension == 3 and len(V) != len(R) and not vertex_count_is_well_posed(ref):
        gap = np.abs(V[:, None, :] - R[None, :, :]).max(axis=2)
        assert gap.min(axis=1).max() <= 1e-10 * scale
        assert (R @ np.asarray(z.A).T - np.asarray(z.b)).max() <= 1e-10 * scale
        return
    assert len(V) == len(R), (len(V), len(R))
    if len(V):
        gap = np.abs(V[:, None, :] - R[None, :, :]).max(axis=2)
        assert gap.min(axis=1).max() <= 1e-10 * scale and gap.min(axis=0).max() <= 1e-10 * scale
    if z.dimension == 3:
        planes = np.hstack([np.asarray(z.A), np.asarray(z.b)[:, None] / scale])
        ref_planes = np.hstack([np.asarray(ref.A), np.asarray(ref.b)[:, None] / scale])
        assert len(planes) == len(ref_planes)
        # A plane through vertices known to 1e-12 of scale is known to 1e-12 scale / w, w the
        # facet's width: a sliver facet's plane is not well-posed to 1e-9.
        width = np.array([np.linalg.svd(V[f] - V[f].mean(axis=0), compute_uv=False)[1] for f in z.facets])
        tol = 1e-9 + 1e-12 * scale / np.maximum(width, 1e-300)
        gap = np.abs(planes[:, None, :] - ref_planes[None, :, :]).max(axis=2) - tol[:, None]
        assert gap.min(axis=1).max() <= 0.0 and gap.min(axis=0).max() <= 0.0


def _close(a: float, b: float, rel: float = 1e-7, scale: float = 0.0) -> bool:
    return abs(a - b) <= rel * max(abs(a), abs(b), scale) + 1e-300


def check_platform(p: gtmr_core.Platform, failed: list[int]) -> None:
    """Every public function on one platform: no crash, no NaN where defined, the invariants of docs/model.md."""
    n = p.n
    gtmr_core.check_analysis_rotors(n)  # every analysis below takes it (docs/model.md 8.3)
    a = gtmr_core.allocation(p)
    assert 0 <= a.rank_F <= 3 and 0 <= a.rank_M <= 3 and max(a.rank_F, a.rank_M) <= a.rank_W <= min(6, n)
    assert np.abs(a.T.T @ a.T - np.eye(n)).max() < 1e-9
    G = gtmr_core.force_matrix(p) * p.u_max
    vz = gtmr_core.zonotope_volume(G)
    assert vz >= 0.0 and math.isfinite(vz)
    zono = gtmr_core.zonotope3(G)
    z0 = gtmr_core.zero_moment_polytope(p, failed)
    scale = max(np.abs(G).sum(), 1e-300)
    assert_same_polytope(z0, gtmr_core.zero_moment_polytope_enumerated(p, failed), scale)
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
    # Level hover against scipy: the largest zero-moment force along e3, away from the boundary.
    f_level = max_level_force(p, failed)
    if abs(f_level - fh) > 1e-7 * scale:
        assert level == (f_level > fh), (level, f_level, fh)
    # Wrench allocation of the level-hover wrench (docs/model.md 14): inputs within the bounds,
    # attainable exactly where level hover is (the exact LP decides; away from the boundary).
    w = gtmr_core.hover_wrench(p, 0.0, 0.0)
    assert np.array_equal(w[[0, 1, 3, 4, 5]], np.zeros(5)) and w[2] == pytest.approx(fh, rel=1e-12)
    res = gtmr_core.allocate(p, w, failed=failed)
    u, hi = np.asarray(res.input), np.where(np.isin(np.arange(n), failed), 0.0, p.u_max)
    assert res.status in ("feasible_unique", "feasible", "infeasible") and np.isfinite(res.wrench).all()
    assert (u >= -1e-9 * hi.max()).all() and (u <= hi + 1e-9 * hi.max()).all()
    if abs(f_level - fh) > 1e-6 * scale:
        assert (res.status != "infeasible") == (f_level > fh), (res.status, f_level, fh)
    assert gtmr_core.characteristic_length(p) == pytest.approx(
        max(float(np.linalg.norm(p.positions, axis=1).max()), float(np.max(p.kappa / p.c_f))), rel=1e-12
    )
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
    # Finite, or -inf when no widening of the bounds helps (docs/model.md 4.2).
    assert (math.isfinite(sh.margin) or sh.margin == -math.inf) and sh.hoverable == (
        sh.rank_M == 3 and sh.margin > 1e-10 * p.u_max.max()
    )
    if n <= 8:  # the reference enumerates every basic solution
        ref = hover_margin_reference(p, failed)
        umax = np.where(np.isin(np.arange(n), failed), 0.0, p.u_max).max()
        assert sh.margin == ref or abs(sh.margin - ref) <= 1e-7 * max(umax, abs(ref)), (sh.margin, ref)
    th = gtmr_core.zero_moment_polytope_thesis(p)
    if th.dimension >= 0 and not failed:
        assert th.volume <= z0.volume * (1 + 1e-7) + 1e-12 * scale**3
    vt = gtmr_core.zero_moment_volume_thesis(p)
    # The volume alone may take the zonotope's closed form (docs/model.md 3.3).
    assert (math.isnan(vt) and th.dimension < 0) or abs(vt - th.volume) <= 1e-12 * max(th.volume, scale**3)
    check_geometry(p, failed, z0, fh, level, scale)
    if n <= 10:
        working = [i for i in range(n) if i not in failed]
        if working:
            r = gtmr_core.analyze(
                p, failed=failed, failures=1 if n <= 8 else 0, tilt_samples=24, certify=False
            )
            d = r.to_dict()
            for name in (
                "force_volume",
                "moment_volume",
                "wrench_volume",
                "z0_volume",
                "max_force",
                "hover_volume",
                "cap_volume",
            ):
                assert math.isfinite(d[name]), name
            # The report computes on the platform without the failed rotors: rounding differs.
            assert r.hover_margin == sh.margin or abs(r.hover_margin - sh.margin) <= 1e-9 * max(
                p.u_max.max(), abs(sh.margin)
            )
            assert r.level_hover == level
            assert r.z0_volume == z0.volume or _close(r.z0_volume, z0.volume, 1e-9, 1e-14 * scale**3)


def check_geometry(
    p: gtmr_core.Platform, failed: list[int], z0: gtmr_core.Polytope, fh: float, level: bool, scale: float
) -> None:
    """The remaining platform-level functions: matrices and bases, points and hulls, clipping,
    radial and ball functions, the hover LP, failures, dynamics."""
    n = p.n
    F, M, W = gtmr_core.force_matrix(p), gtmr_core.moment_matrix(p), gtmr_core.wrench_matrix(p)
    assert np.array_equal(W, np.vstack([F, M])) and np.isfinite(W).all()
    rank = gtmr_core.numerical_rank(M)
    K, R, E = gtmr_core.kernel_basis(M), gtmr_core.row_space_basis(M), gtmr_core.echelon_kernel_basis(M)
    assert R.shape == (n, rank) and K.shape == (n, n - rank) and E.shape == (n, n - rank)
    mscale = max(np.abs(M).max(), 1e-300)
    assert (
        np.abs(M @ K).max(initial=0.0) <= 1e-8 * mscale
        and np.abs(M @ E).max(initial=0.0) <= 1e-7 * mscale * n
    )
    gtmr_core.validate(p)
    assert gtmr_core.hover_force(p) == pytest.approx(p.mass * p.g, rel=1e-15) and fh == gtmr_core.hover_force(
        p
    )
    assert gtmr_core.max_total_thrust(p) == pytest.approx(float(np.sum(p.c_f * p.u_max)), rel=1e-12)
    pts = gtmr_core.zero_moment_points(p, failed)
    assert np.isfinite(pts).all() and gtmr_core.convex_hull_volume(pts) == gtmr_core.convex_hull(pts).volume
    d = np.array([0.3, -0.2, 1.0])
    if z0.dimension == 3:
        V = np.asarray(z0.vertices)
        assert len(V) - len(z0.edges) + len(z0.facets) == 2  # a closed, consistent surface (Euler)
        h = gtmr_core.radial_function(z0, d)
        assert math.isfinite(h) and h >= 0.0
        b = 0.5 * fh
        cut = gtmr_core.clip(z0, d, b)
        cv = gtmr_core.clipped_volume(z0, d, b)
        assert 0.0 <= cv <= z0.volume * (1 + 1e-9) + 1e-12 * scale**3
        # clip() hulls the cut vertices, so a cut part flat within the geometry tolerance
        # (1e-10 of its diameter) has volume 0 there: allow that much.
        diam = float(np.ptp(z0.vertices, axis=0).max())
        assert abs(cut.volume - cv) <= 1e-6 * cv + 1e-9 * diam**3
        bv = gtmr_core.ball_intersection_volume(z0, fh)
        assert 0.0 <= bv <= z0.volume * (1 + 1e-9) + 1e-12 * scale**3
    if level:
        t = gtmr_core.tilt_limit(z0, fh, 0.7)
        assert math.isfinite(t) and 0.0 <= t <= math.pi
        body = np.array([math.sin(t / 2), 0.0, math.cos(t / 2)])
        eta = gtmr_core.hover_attitude(body, 0.2)
        R_att = gtmr_core.euler_rotation(eta)  # R^T e3 is the hover force's body direction
        assert abs(eta[2] - 0.2) < 1e-12 and np.abs(R_att.T @ [0.0, 0.0, 1.0] - body).max() < 1e-9
    t_lp, u_lp = gtmr_core.hover_lp(p, failed, np.array([0.0, 0.0, fh]))
    umax = p.u_max.max()
    if t_lp is not None:  # exact LP: u in the box (up to -t), zero moment, the hover force
        # Zero moment and the force up to the rank tolerance of the platform's scales (the LP
        # imposes them in the rank-decided subspaces), for inputs as large as the LP's.
        force, length, _ = physical_scales(p)
        size = max(float(np.abs(u_lp).max()), umax) / umax
        assert np.isfinite(u_lp).all() and np.abs(M @ u_lp).max() <= 1e-8 * force * length * size * n
        assert np.abs(F @ u_lp - [0.0, 0.0, fh]).max() <= 1e-8 * max(fh, force * size) * n
    if z0.dimension == 3:  # away from the boundary, the polytope and the exact LP agree
        f = np.array([0.0, 0.0, fh])
        if z0.contains(f, -1e-8 * scale):
            assert level and t_lp is not None and t_lp >= -1e-12 * umax
        elif not z0.contains(f, 1e-8 * scale):
            assert not level and (t_lp is None or t_lp < 0.0)
    working = [i for i in range(n) if i not in failed]
    if working and n <= 8:
        fc = gtmr_core.analyze_failure(p, failed, 16)
        assert math.isfinite(fc.max_force) and fc.hoverable == gtmr_core.static_hover(p, failed).hoverable
        reduced = gtmr_core.without_rotors(p, failed)
        assert reduced.n == len(working)
        if n <= 6:
            assert gtmr_core.robust_to_failures(p, 1) in (True, False)
            assert all(len(s) == 1 for s in gtmr_core.failure_sets(n, 1))
    x = np.zeros(12)
    x[2], x[6] = 1.0, 0.1
    w = np.concatenate([np.array([0.0, 0.0, fh]), np.zeros(3)])
    dx = gtmr_core.state_derivative(p, x, w)
    assert np.isfinite(dx).all() and abs(dx[8]) < 1e-9 * max(
        p.g, 1.0
    )  # m g balanced by f_h in level attitude
    assert np.isfinite(gtmr_core.rk4_step(p, x, w, 0.01)).all()
    # The plant of docs/model.md 7.4 keeps the platform's size and scales its mass exactly.
    q = gtmr_core.plant_platform(p, gtmr_core.PlantOptions(mass_error=10.0, axis_error=0.01), 1)
    assert q.n == p.n and abs(q.mass - 1.1 * p.mass) <= 1e-12 * p.mass


def check_relabel_and_rotation(p: gtmr_core.Platform, seed: int) -> None:
    """Metrics do not depend on the rotor numbering; volumes not on the frame; tilt limits not on a yaw of the frame."""
    rng = np.random.default_rng(seed)
    perm = rng.permutation(p.n)
    q = rebuilt(p, perm)
    # Every metric but the thesis's approximation, whose echelon kernel basis (thesis (3.6))
    # is defined by the rotor order.
    names = [m for m in gtmr_core.METRICS if m != "z0_volume_thesis"]
    r1 = gtmr_core.analyze(p, metrics=names)
    r2 = gtmr_core.analyze(q, metrics=names)
    # Volumes agree to the precision of the closed-form ball integral (about 1e-9 of the volume).
    fscale = float(np.linalg.norm(gtmr_core.force_matrix(p) * p.u_max, axis=0).sum())
    lscale = max(float(np.linalg.norm(p.positions, axis=1).max()), float((p.kappa / p.c_f).max()), 1e-300)
    vscale = {
        "force_volume": fscale**3,
        "moment_volume": (fscale * lscale) ** 3,
        "wrench_volume": fscale**6 * lscale**3,
    }

    def tol(name: str) -> float:
        # Absolute floors at the natural scales: values at rounding level are equal.
        if "volume" in name:
            return 1e-8 * vscale.get(name, fscale**3)
        if name == "max_force":
            return 1e-9 * fscale
        if name == "hover_margin":
            return 1e-9 * p.u_max.max()
        return 1e-7

    for name in names:
        v1, v2 = r1.metric(name), r2.metric(name)
        if math.isnan(v1) or math.isnan(v2):  # undefined (tilt without level hover) on both or neither
            assert math.isnan(v1) and math.isnan(v2), (name, v1, v2)
            continue
        if (
            name == "z0_vertices"
            and v1 != v2
            and not (
                vertex_count_is_well_posed(gtmr_core.zero_moment_polytope(p))
                and vertex_count_is_well_posed(gtmr_core.zero_moment_polytope(q))
            )
        ):
            continue
        if gtmr_core.metric_info(name).kind in ("count", "flag") or v1 == v2:  # equal
            assert v1 == v2, (name, v1, v2)
            continue
        assert abs(v1 - v2) <= 1e-6 * max(abs(v1), abs(v2)) + tol(name), (name, v1, v2)
    yaw = rng.uniform(-math.pi, math.pi)
    Rz = gtmr_core.rot_z(yaw)
    s = gtmr_core.rotated(p, Rz)
    r3 = gtmr_core.analyze(s, metrics=names)
    for name in (
        "force_volume",
        "z0_volume",
        "max_force",
        "hover_volume",
        "cap_volume",
        "tilt_max",
        "tilt_omni",
    ):
        v1, v3 = r1.metric(name), r3.metric(name)
        if math.isnan(v1) or math.isnan(v3):
            assert math.isnan(v1) and math.isnan(v3), (name, v1, v3)
            continue
        assert abs(v1 - v3) <= 1e-6 * max(abs(v1), abs(v3)) + tol(name), (name, v1, v3)
