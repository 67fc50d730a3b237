"""An independent reference for the static-hover margin (docs/model.md section 4.2).

The margin is the largest t such that some u with t <= u_i <= u_max,i - t (working rotors),
u_i = 0 (failed rotors) and M u = 0 has |F u| = f_h. The shrunk slice S(t) decreases with t
and is convex, so a force of norm f_h exists in F S(t) exactly when
min |F u| <= f_h <= max |F u| over S(t). This module decides the two sides by other means
than the C++ core (which solves one quadratic per basic solution and runs regula falsi on
CGAL QPs):

* t_far = sup{t : max |F u| over S(t) >= f_h}: bisection on t, the maximum taken over every
  basic solution of S(t) (numpy, all bases and bound patterns at once);
* t_near = sup{t : min |F u| over S(t) <= f_h}: one second-order cone program,
  max t s.t. M u = 0, t <= u <= u_max - t, |F u| <= f_h (Clarabel, interior point).

The margin is min(t_far, t_near), or -inf when no widening of the bounds reaches f_h.
"""

from __future__ import annotations

import itertools

import clarabel
import numpy as np
from conftest import force_moment
from scipy import sparse

RANK_TOL = 1e-10  # singular values below this (in units of the platform's scales) are rounding


def rank_split(A: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(U_r, row-space rows V_r^T, kernel rows) of A, rank decided at RANK_TOL of max(|A|, 1)."""
    U, s, vt = np.linalg.svd(A)
    rank = int(np.sum(s > RANK_TOL * max(s[0] if s.size else 0.0, 1.0)))
    return U[:, :rank], vt[:rank], vt[rank:]


class SliceVertices:
    """Every basic solution of S(t) = {u : t <= u <= u_max - t, N u = 0} as u0 + t u1.

    A basic solution fixes the nonbasic inputs at a bound (t or u_max - t, both affine in t)
    and solves N_B u_B = -N_N u_N, so each is affine in t; feasibility is tested per t.
    """

    def __init__(self, N: np.ndarray, u_max: np.ndarray) -> None:
        n = N.shape[1]
        rank = N.shape[0]
        u0, u1 = [], []
        for basis in itertools.combinations(range(n), rank):
            rest = [j for j in range(n) if j not in basis]
            NB = N[:, basis]
            if rank and abs(np.linalg.det(NB)) < 1e-9:
                continue
            K = np.linalg.solve(NB, N[:, rest]) if rank else np.zeros((0, len(rest)))
            upper = np.array(list(itertools.product((0.0, 1.0), repeat=len(rest))), dtype=float).reshape(
                2 ** len(rest), len(rest)
            )
            # u_N = t at the lower bound, u_max - t at the upper one.
            n0 = upper * u_max[rest]
            n1 = 1.0 - 2.0 * upper
            a0 = np.zeros((len(upper), n))
            a1 = np.zeros((len(upper), n))
            a0[:, rest], a1[:, rest] = n0, n1
            a0[:, list(basis)], a1[:, list(basis)] = -n0 @ K.T, -n1 @ K.T
            u0.append(a0)
            u1.append(a1)
        self.u0 = np.vstack(u0)
        self.u1 = np.vstack(u1)
        self.u_max = u_max

    def at(self, t: float) -> np.ndarray:
        """The vertices of S(t) (rows, with repeats) [unit input]."""
        u = self.u0 + t * self.u1
        tol = 1e-12 * self.u_max.max()
        ok = np.all((u >= t - tol) & (u <= self.u_max - t + tol), axis=1)
        return u[ok]


def nearest_side(F: np.ndarray, N: np.ndarray, u_max: np.ndarray, fh: float) -> float:
    """t_near: max t s.t. N u = 0, t <= u <= u_max - t, |F u| <= f_h, as a cone program."""
    n = F.shape[1]
    rank = N.shape[0]
    eye, ones = np.eye(n), np.ones((n, 1))
    A = np.vstack(
        [
            np.hstack([N, np.zeros((rank, 1))]),  # zero cone: N u = 0
            np.hstack([-eye, ones]),  # u - t >= 0
            np.hstack([eye, ones]),  # u_max - u - t >= 0
            np.zeros((1, n + 1)),  # second-order cone: (f_h, -F u)
            np.hstack([F, np.zeros((3, 1))]),
        ]
    )
    b = np.concatenate([np.zeros(rank), np.zeros(n), u_max, [fh], np.zeros(3)])
    q = np.zeros(n + 1)
    q[-1] = -1.0
    cones = [clarabel.ZeroConeT(rank), clarabel.NonnegativeConeT(2 * n), clarabel.SecondOrderConeT(4)]
    if rank == 0:
        cones = cones[1:]
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    settings.tol_gap_abs = settings.tol_gap_rel = settings.tol_feas = 1e-11
    solver = clarabel.DefaultSolver(
        sparse.csc_matrix((n + 1, n + 1)), q, sparse.csc_matrix(A), b, cones, settings
    )
    sol = solver.solve()
    assert str(sol.status) in ("Solved", "AlmostSolved"), sol.status
    return float(sol.x[-1])


def hover_margin_sides(platform, failed=()) -> tuple[float, float]:
    """(t_far, t_near) of `platform` with the rotors `failed` (0-based) off [unit input];
    (-inf, inf) when no widening of the bounds gives a zero-moment force of norm f_h."""
    F, M = force_moment(platform)
    u_max = np.asarray(platform.u_max, dtype=float).copy()
    # In units of the platform's scales (docs/model.md 8.2): forces max c_f u_max, lengths
    # max(|p|, kappa / c_f), inputs max u_max; ranks below RANK_TOL there are rounding.
    force = float(np.max(platform.c_f * u_max))
    length = (
        float(max(np.linalg.norm(platform.positions, axis=1).max(), np.max(platform.kappa / platform.c_f)))
        or 1.0
    )
    scale = float(u_max.max())
    F, M, u_max = F * scale / force, M * scale / (force * length), u_max / scale
    fh = platform.hover_force / force
    u_max[list(failed)] = 0.0
    work = u_max > 0
    F, M, u_max = F[:, work], M[:, work], u_max[work]  # a failed rotor contributes nothing
    if not work.any():
        return -np.inf, np.inf
    _, N, kernel = rank_split(M)
    Q = rank_split(F @ kernel.T)[0]  # the span of every zero-moment force
    if Q.shape[1] == 0:
        return -np.inf, np.inf
    F = Q @ (Q.T @ F)
    slice_ = SliceVertices(N, u_max)
    t_lo, t_hi = -u_max.max(), 0.5 * u_max.min()

    def reaches(t: float) -> bool:
        v = slice_.at(t)
        return len(v) > 0 and np.linalg.norm(v @ F.T, axis=1).max() >= fh

    for _ in range(64):  # S(t) grows like |t| below 0: widen until f_h is reached
        if reaches(t_lo):
            break
        t_lo *= 2.0
    else:
        return -np.inf, np.inf
    if reaches(t_hi):
        t_far = t_hi
    else:
        a, b = t_lo, t_hi
        for _ in range(80):
            mid = 0.5 * (a + b)
            a, b = (mid, b) if reaches(mid) else (a, mid)
        t_far = a
    # u = 0 lies in S(t) for t <= 0, so the nearest force only limits positive margins.
    return t_far * scale, (nearest_side(F, N, u_max, fh) * scale if t_far > 0.0 else np.inf)


def hover_margin_reference(platform, failed=()) -> float:
    """The static-hover margin of `platform` with the rotors `failed` (0-based) off [unit input]."""
    return min(hover_margin_sides(platform, failed))
