"""Shared fixtures and independent reference implementations for the tests.

The reference implementations here are written independently of the C++ core
(numpy/scipy only) so that the tests compare two computations, not one.
"""

from __future__ import annotations

import itertools
import math
import os
import subprocess
import sys
from pathlib import Path

import gtmr_core
import numpy as np
import pytest
from hypothesis import HealthCheck, settings

settings.register_profile(
    "ci", max_examples=40, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)
settings.register_profile("long", max_examples=2000, deadline=None)
settings.load_profile(os.environ.get("GTMR_HYPOTHESIS_PROFILE", "ci"))


def gtmr(n: int, alpha_deg: float, beta_deg: float, **kw) -> gtmr_core.Platform:
    """A GTMR with angles in degrees."""
    return gtmr_core.make_gtmr(n, math.radians(alpha_deg), math.radians(beta_deg), **kw)


def random_platform(
    rng: np.random.Generator, n: int, kappa: bool = True, bounds: bool = True
) -> gtmr_core.Platform:
    """A random platform: a perturbed star (rotors roughly on a circle, axes tilted up to
    about 45 degrees in random directions, alternating spins), so that Z0 is usually solid."""
    gamma = 2 * np.pi * np.arange(n) / n + rng.normal(scale=0.3, size=n)
    radius = rng.uniform(0.6, 1.4, n)
    positions = np.column_stack(
        [radius * np.cos(gamma), radius * np.sin(gamma), rng.normal(scale=0.1, size=n)]
    )
    axes = rng.normal(size=(n, 3)) * [0.6, 0.6, 0.0] + [0.0, 0.0, 1.0]
    spins = np.where(np.arange(n) % 2 == 0, 1, -1)
    return gtmr_core.Platform(
        positions,
        axes,
        spins,
        c_f=rng.uniform(0.5, 1.5, n),
        kappa=rng.uniform(0.0, 0.1, n) if kappa else 0.0,
        u_max=rng.uniform(0.5, 2.0, n) if bounds else 1.0,
    )


def rebuilt(p: gtmr_core.Platform, order=None, **body) -> gtmr_core.Platform:
    """The platform rebuilt from its arrays, rotors in `order` (default as they are); `body`
    replaces mass or thrust_to_weight, inertia, g (default: p's mass, inertia and g)."""
    i = np.arange(p.n) if order is None else np.asarray(order)
    if "thrust_to_weight" not in body:
        body.setdefault("mass", p.mass)
    body.setdefault("inertia", p.inertia)
    body.setdefault("g", p.g)
    return gtmr_core.Platform(
        p.positions[i],
        p.axes[i],
        np.array(p.spins)[i],
        c_f=p.c_f[i],
        kappa=p.kappa[i],
        u_max=p.u_max[i],
        **body,
    )


def force_moment(p: gtmr_core.Platform) -> tuple[np.ndarray, np.ndarray]:
    """F and M from docs/model.md section 2, computed directly in numpy."""
    z = p.axes / np.linalg.norm(p.axes, axis=1)[:, None]
    F = (p.c_f[:, None] * z).T
    M = (p.c_f[:, None] * np.cross(p.positions, z) + (np.array(p.spins) * p.kappa)[:, None] * z).T
    return F, M


def slice_vertices(M: np.ndarray, lo: np.ndarray, hi: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    """Brute force: every basic solution of {lo <= u <= hi, M u = 0} (rows: vertices, with repeats)."""
    n = M.shape[1]
    free = [i for i in range(n) if hi[i] > lo[i]]
    fixed = np.where(hi > lo, 0.0, lo)
    Mf = M[:, free]
    rhs = -M @ fixed
    U, s, Vt = np.linalg.svd(Mf) if Mf.size else (None, np.zeros(0), None)
    r = int(np.sum(s > 1e-10 * s[0])) if s.size and s[0] > 0 else 0
    N = Vt[:r] if r else np.zeros((0, len(free)))
    c = (U[:, :r].T @ rhs) / s[:r] if r else np.zeros(0)
    out = []
    for basis in itertools.combinations(range(len(free)), r):
        NB = N[:, basis]
        if r and abs(np.linalg.det(NB)) < 1e-9:
            continue
        rest = [j for j in range(len(free)) if j not in basis]
        for bits in itertools.product((0, 1), repeat=len(rest)):
            u = fixed.copy()
            for j, b in zip(rest, bits):
                u[free[j]] = hi[free[j]] if b else lo[free[j]]
            uN = np.array([u[free[j]] for j in rest])
            uB = np.linalg.solve(NB, c - N[:, rest] @ uN) if r else np.zeros(0)
            ok = all(lo[free[j]] - tol <= x <= hi[free[j]] + tol for j, x in zip(basis, uB))
            if ok:
                for j, x in zip(basis, uB):
                    u[free[j]] = x
                out.append(u)
    return np.array(out)


def z0_points_bruteforce(p: gtmr_core.Platform, failed=()) -> np.ndarray:
    """Forces of the slice vertices, by brute force in numpy."""
    F, M = force_moment(p)
    hi = p.u_max.copy()
    hi[list(failed)] = 0.0
    V = slice_vertices(M, np.zeros(p.n), hi)
    return V @ F.T


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)


def start_gtmr(args: list, cwd: Path, **env: str) -> subprocess.Popen:
    """`gtmr ARGS` in a subprocess (this interpreter, text pipes), with extra environment variables."""
    return subprocess.Popen(
        [sys.executable, "-m", "gtmr_cli", *args],
        cwd=cwd,
        env={**os.environ, **env},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
