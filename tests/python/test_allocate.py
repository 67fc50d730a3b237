"""Wrench allocation (docs/model.md section 14) against independent solvers written
differently: scipy's linprog (margin), clarabel (least-effort QP), scipy's lsq_linear (closest
attainable wrench), the facets of the 6-D wrench zonotope (feasibility) and Z0 (tilted hover)."""

from __future__ import annotations

import itertools
import json
import math

import clarabel
import gtmr_core
import numpy as np
import pytest
import scipy.optimize as sopt
import scipy.sparse as sp
from click.testing import CliRunner

from gtmr_cli.main import cli


def random_platform(rng: np.random.Generator, n: int) -> gtmr_core.Platform:
    """A platform with random positions, axes, spins and coefficients."""
    return gtmr_core.Platform(
        rng.normal(size=(n, 3)) * 0.3,
        rng.normal(size=(n, 3)) * 0.4 + np.array([0.0, 0.0, 1.0]),
        rng.choice([-1, 1], size=n),
        c_f=rng.uniform(0.5, 2.0, size=n),
        kappa=rng.uniform(0.0, 0.05, size=n),
        u_max=rng.uniform(0.5, 2.0, size=n),
    )


def wrench_matrix(p: gtmr_core.Platform, failed: list) -> np.ndarray:
    a = gtmr_core.allocation(p)
    W = np.vstack([a.F, a.M])
    W[:, failed] = 0.0
    return W


def bounds_of(p: gtmr_core.Platform, failed: list) -> np.ndarray:
    u_max = np.array(p.u_max, dtype=float)
    u_max[failed] = 0.0
    return u_max


def scipy_margin(W: np.ndarray, w: np.ndarray, u_max: np.ndarray) -> float:
    """max t s.t. W u = w, t <= u_i <= u_max,i - t (working), u_i = 0 (failed), t <= min u_max / 2."""
    n = len(u_max)
    work = u_max > 0
    rows, rhs = [], []
    for i in np.flatnonzero(work):
        e = np.zeros(n + 1)
        e[i], e[n] = -1.0, 1.0  # t - u_i <= 0
        rows.append(e.copy())
        rhs.append(0.0)
        e[i] = 1.0  # t + u_i <= u_max
        rows.append(e)
        rhs.append(u_max[i])
    bounds = [(0, 0) if not work[i] else (None, None) for i in range(n)] + [(None, u_max[work].min() / 2)]
    c = np.zeros(n + 1)
    c[n] = -1.0
    res = sopt.linprog(
        c, A_ub=np.array(rows), b_ub=rhs, A_eq=np.hstack([W, np.zeros((6, 1))]), b_eq=w, bounds=bounds
    )
    return -res.fun if res.status == 0 else -math.inf


def clarabel_least_effort(W: np.ndarray, w: np.ndarray, u_max: np.ndarray, R: np.ndarray, u_ref: np.ndarray):
    """min sum R_i (u_i - u_ref,i)^2 s.t. W u = w, 0 <= u <= u_max, by clarabel's interior point."""
    n = len(u_max)
    # Equalities only in the independent rows of W (clarabel wants no redundant ones).
    U, s, _ = np.linalg.svd(W)
    r = int((s > 1e-10 * s[0]).sum())
    E, e = U[:, :r].T @ W, U[:, :r].T @ w
    P = sp.csc_matrix(np.diag(2 * R))
    q = -2 * R * u_ref
    A = sp.csc_matrix(np.vstack([E, -np.eye(n), np.eye(n)]))
    b = np.concatenate([e, np.zeros(n), u_max])
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-12
    solver = clarabel.DefaultSolver(
        P, q, A, b, [clarabel.ZeroConeT(r), clarabel.NonnegativeConeT(2 * n)], settings
    )
    sol = solver.solve()
    return np.array(sol.x)


def default_weights(p: gtmr_core.Platform) -> np.ndarray:
    length = gtmr_core.characteristic_length(p) or 1.0
    return np.array([1, 1, 1, length**-2, length**-2, length**-2])


def scipy_closest(W: np.ndarray, w: np.ndarray, u_max: np.ndarray, q: np.ndarray) -> np.ndarray:
    """The attainable wrench closest to w in sum q_k (w - W u)_k^2, by scipy's lsq_linear."""
    sq = np.sqrt(q)
    hi = np.where(u_max > 0, u_max, 1e-300)
    res = sopt.lsq_linear(
        sq[:, None] * W, sq * w, bounds=(np.zeros_like(u_max), hi), tol=1e-14, max_iter=10000
    )
    return W @ res.x


def zonotope_contains(W: np.ndarray, u_max: np.ndarray, w: np.ndarray) -> float:
    """Largest facet violation of w for the 6-D zonotope W U (rank 6): every facet normal is the
    null vector of 5 generators, the support of the zonotope sum_k max(0, a . g_k)."""
    G = W * u_max
    G = G[:, np.linalg.norm(G, axis=0) > 0]
    worst = -math.inf
    for S in itertools.combinations(range(G.shape[1]), 5):
        _, s, vt = np.linalg.svd(G[:, S].T)
        if s[-1] < 1e-9 * s[0]:
            continue
        a = vt[-1]
        for sign in (1.0, -1.0):
            d = sign * a @ G
            worst = max(worst, sign * a @ w - np.maximum(d, 0).sum())
    return worst


CASES = [(n, seed) for n in (6, 7, 8) for seed in range(6)]


@pytest.mark.parametrize(("n", "seed"), CASES)
def test_allocation_matches_independent_solvers(n, seed):
    rng = np.random.default_rng(1000 * n + seed)
    p = random_platform(rng, n)
    failed = [int(rng.integers(n))] if seed % 3 == 2 else []
    W, u_max = wrench_matrix(p, failed), bounds_of(p, failed)
    R = rng.uniform(0.5, 2.0, size=n)
    u_ref = rng.uniform(0.0, 1.0, size=n)
    for k in range(4):
        # Interior wrenches (an input in the box) and far ones.
        u0 = rng.uniform(0.1, 0.9, size=n) * u_max
        w = W @ u0 if k < 2 else W @ u0 + rng.normal(size=6) * 2.0
        r = gtmr_core.allocate(p, w, failed=failed, effort_weights=R, reference=u_ref)
        margin = scipy_margin(W, w, u_max)
        assert r.margin == pytest.approx(margin, abs=1e-7)
        assert (r.status != "infeasible") == (margin >= -1e-9)
        u = r.input
        assert np.all(u >= -1e-12) and np.all(u <= u_max + 1e-12) and np.all(u[failed] == 0)
        assert np.allclose(r.wrench, W @ u, atol=1e-12)
        assert np.allclose(r.residual, w - r.wrench, atol=1e-12)
        work = u_max > 0  # the effort counts the working rotors
        assert r.effort == pytest.approx(math.sqrt(np.sum((R * (u - u_ref) ** 2)[work])), rel=1e-12)
        if r.status != "infeasible":
            assert np.linalg.norm(r.residual) <= 1e-8 * max(1.0, np.linalg.norm(w))
            u_ref_solution = clarabel_least_effort(W, w, u_max, R, u_ref)
            u_ref_solution[failed] = 0.0
            assert np.allclose(u, u_ref_solution, atol=1e-6), (u, u_ref_solution)
            # Interior wrenches: one input exactly when W has no kernel on the working rotors.
            if k < 2:
                unique = np.linalg.matrix_rank(W) == n - len(failed)
                assert r.status == ("feasible_unique" if unique else "feasible")
        else:
            closest = scipy_closest(W, w, u_max, default_weights(p))
            assert np.allclose(r.wrench, closest, atol=1e-6), (r.wrench, closest)


@pytest.mark.parametrize("seed", range(8))
def test_feasible_exactly_when_the_wrench_is_in_the_wrench_zonotope(seed):
    rng = np.random.default_rng(seed)
    n = 7
    p = random_platform(rng, n)
    W, u_max = wrench_matrix(p, []), bounds_of(p, [])
    assert np.linalg.matrix_rank(W) == 6
    allocator = gtmr_core.WrenchAllocator(p)
    for _ in range(20):
        w = W @ (u_max * rng.uniform(-0.2, 1.2, size=n))
        violation = zonotope_contains(W, u_max, w)
        if abs(violation) < 1e-6:
            continue  # too close to a facet to tell the two computations apart
        assert (allocator.allocate(w).status != "infeasible") == (violation < 0)


def test_tilted_hover_is_feasible_exactly_when_the_static_analysis_says_so():
    p = gtmr_core.make_gtmr(6, math.radians(35), math.radians(10), kappa=0.02)
    report = gtmr_core.analyze(p, failures=0)
    for roll, expected in [
        (report.roll_max - 1e-6, True),
        (report.roll_max + 1e-6, False),
        (report.roll_min + 1e-6, True),
        (report.roll_min - 1e-6, False),
    ]:
        r = gtmr_core.allocate(p, gtmr_core.hover_wrench(p, roll, 0.0))
        assert (r.status != "infeasible") is expected, (roll, r.status, r.margin)
    rng = np.random.default_rng(3)
    for _ in range(40):
        roll, pitch = rng.uniform(-0.5, 0.5, size=2)
        w = gtmr_core.hover_wrench(p, roll, pitch)
        violation = float(np.max(report.z0.A @ w[:3] - report.z0.b))
        if abs(violation) < 1e-7:
            continue
        assert (gtmr_core.allocate(p, w).status != "infeasible") == (violation < 0)


def test_hover_wrench_is_the_hover_force_along_the_tilted_body_axis():
    p = gtmr_core.make_gtmr(6, 0.3, 0.1)
    roll, pitch = 0.2, -0.3
    c, s = math.cos(roll), math.sin(roll)
    Rx = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    c, s = math.cos(pitch), math.sin(pitch)
    Ry = np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    w = gtmr_core.hover_wrench(p, roll, pitch)
    assert np.allclose(w[:3], gtmr_core.hover_force(p) * (Ry @ Rx).T @ [0, 0, 1], atol=1e-14)
    assert np.all(w[3:] == 0)


def test_unique_family_and_boundary():
    hexa = gtmr_core.make_gtmr(6, math.radians(35), math.radians(10))
    r = gtmr_core.allocate(hexa, gtmr_core.hover_wrench(hexa, 0.0, 0.0))
    assert r.status == "feasible_unique" and r.margin == pytest.approx(0.3801965, abs=1e-6)
    octo = gtmr_core.make_gtmr(8, math.radians(35), math.radians(10))
    r = gtmr_core.allocate(octo, gtmr_core.hover_wrench(octo, 0.0, 0.0))
    assert r.status == "feasible" and r.margin > 0
    # The zero wrench of the octorotor: u = 0 is the only input (every rotor at its lower bound).
    r = gtmr_core.allocate(octo, np.zeros(6))
    assert r.status == "feasible_unique" and r.margin == 0 and np.allclose(r.input, 0, atol=1e-12)
    # All rotors at full thrust: one input, on the boundary.
    u_max = bounds_of(octo, [])
    r = gtmr_core.allocate(octo, wrench_matrix(octo, []) @ u_max)
    assert r.status == "feasible_unique" and np.allclose(r.input, u_max, atol=1e-9)


def test_wrench_outside_the_image_has_margin_minus_infinity():
    planar = gtmr_core.make_gtmr(6, 0.0, 0.0)  # every thrust along z: no sideways force
    r = gtmr_core.allocate(planar, [1.0, 0, 3.0, 0, 0, 0])
    assert r.status == "infeasible" and r.margin == -math.inf
    assert r.wrench[0] == pytest.approx(0.0, abs=1e-12) and r.wrench[2] == pytest.approx(3.0, abs=1e-8)


def test_the_fast_path_and_the_allocator_agree_with_allocate():
    rng = np.random.default_rng(7)
    p = random_platform(rng, 8)
    fast = gtmr_core.WrenchAllocator(p, margin=False)
    exact = gtmr_core.WrenchAllocator(p)
    W, u_max = wrench_matrix(p, []), bounds_of(p, [])
    for _ in range(10):
        w = W @ (u_max * rng.uniform(0.05, 0.95, size=8))
        a, b, c = fast.allocate(w), exact.allocate(w), gtmr_core.allocate(p, w)
        assert a.status == b.status == c.status == "feasible"
        assert math.isnan(a.margin) and b.margin == c.margin
        assert np.allclose(a.input, b.input, atol=1e-9) and np.array_equal(b.input, c.input)
    far = W @ u_max * 3
    assert fast.allocate(far).status == exact.allocate(far).status == "infeasible"


def test_bad_input_names_the_value():
    p = gtmr_core.make_gtmr(6, 0.5, 0.1)
    with pytest.raises(ValueError, match="wrench"):
        gtmr_core.allocate(p, [0, 0, 1])
    with pytest.raises(ValueError, match="wrench tz = nan"):
        gtmr_core.allocate(p, [0, 0, 1, 0, 0, math.nan])
    with pytest.raises(ValueError, match=r"effort_weights\[2\] = 0: expected"):
        gtmr_core.allocate(p, np.zeros(6), effort_weights=[1, 1, 0, 1, 1, 1])
    with pytest.raises(ValueError, match="wrench_weights"):
        gtmr_core.allocate(p, np.zeros(6), wrench_weights=[1, 1, 1])
    with pytest.raises(ValueError, match="failed"):
        gtmr_core.allocate(p, np.zeros(6), failed=[6])
    with pytest.raises(ValueError, match="every rotor"):
        gtmr_core.allocate(p, np.zeros(6), failed=range(6))
    with pytest.raises(ValueError, match=r"roll = nan: expected a finite angle \[rad\]"):
        gtmr_core.hover_wrench(p, math.nan, 0.0)
    with pytest.raises(ValueError, match=r"pitch = -inf: expected a finite angle \[rad\]"):
        gtmr_core.hover_wrench(p, 0.0, -math.inf)


def test_cli_allocate_text_and_json():
    args = ["allocate", "--rotors", "6", "--alpha", "35", "--beta", "10", "--hover", "--roll", "10"]
    r = CliRunner().invoke(cli, args)
    assert r.exit_code == 0, r.output
    assert "status = feasible" in r.output and "u6 = " in r.output
    r = CliRunner().invoke(cli, [*args, "--json"])
    d = json.loads(r.output)
    p = gtmr_core.make_gtmr(6, math.radians(35), math.radians(10))
    expected = gtmr_core.allocate(p, gtmr_core.hover_wrench(p, math.radians(10), 0.0))
    assert d["status"] == expected.status and np.allclose(d["input"], expected.input)
    assert d["margin"] == pytest.approx(expected.margin)
    r = CliRunner().invoke(
        cli,
        ["allocate", "--rotors", "6", "--alpha", "35", "--wrench", "0", "0", "30", "0", "0", "0", "--json"],
    )
    d = json.loads(r.output)
    assert d["status"] == "infeasible" and d["margin"] < 0 and d["residual_norm"] > 0
    r = CliRunner().invoke(
        cli, ["allocate", "--rotors", "6", "--alpha", "35", "--hover", "--failed", "1", "--json"]
    )
    d = json.loads(r.output)
    assert d["input"][0] == 0 and d["failed"] == [1]
