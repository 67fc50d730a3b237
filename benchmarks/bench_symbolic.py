"""Symbolic derivation time (the thesis's SymPy-or-SageMath question, section 3.3.1):
gtmr_core.symbolic, which computes on polynomials (sin and cos as variables, the rotor angles
as exact algebraic numbers, SymPy's DomainMatrix over a field of rational functions), against
the way the thesis scripted it - SymPy matrices of trigonometric expressions, trigsimp, then
Matrix.nullspace(simplify=True) and per-triple determinants - in the same process.

    python benchmarks/bench_symbolic.py                # n = 4, 6, 8, three repeats
    python benchmarks/bench_symbolic.py --repeat 5 --kappa

Reported per n: the median seconds of gtmr's echelon kernel basis of M and force-zonotope
volume, the direct SymPy derivation of both (one run), and the ratio. Without --kappa the drag is 0 (the baseline's kernel with
symbolic kappa takes minutes at n = 6); both results are checked to agree numerically first.
"""

from __future__ import annotations

import argparse
import itertools
import statistics
import sys
import time

import numpy as np
import sympy as sp
from gtmr_core import symbolic
from gtmr_core.symbolic import SYMBOLS


def thesis_style(n: int, kappa: object) -> tuple:
    """(echelon kernel basis, volume) the direct SymPy way."""
    a, b, arm, cf, um = (SYMBOLS[k] for k in ("alpha", "beta", "l", "c_f", "u_max"))
    F, M = sp.zeros(3, n), sp.zeros(3, n)
    for i in range(1, n + 1):
        g = 2 * sp.pi * (i - 1) / n
        rz = sp.Matrix([[sp.cos(g), -sp.sin(g), 0], [sp.sin(g), sp.cos(g), 0], [0, 0, 1]])
        s = (-1) ** (i + 1)
        z = rz * sp.Matrix([sp.sin(b) * sp.cos(a), s * sp.sin(a), sp.cos(b) * sp.cos(a)])
        p = rz * sp.Matrix([arm, 0, 0])
        F[:, i - 1] = cf * z
        M[:, i - 1] = cf * p.cross(z) + s * kappa * z
    M = M.applyfunc(sp.trigsimp)
    kernel = sp.Matrix.hstack(*M.nullspace(simplify=True))
    echelon = kernel.T.rref(simplify=True)[0].T
    volume = um**3 * sum(
        sp.Abs(sp.trigsimp(sp.Matrix.hstack(F[:, i], F[:, j], F[:, k]).det()))
        for i, j, k in itertools.combinations(range(n), 3)
    )
    return echelon, volume


def _timed(f, repeat: int) -> tuple:
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def _agree(x: object, y: object) -> bool:
    args = list(SYMBOLS.values())
    point = [0.4, 0.3, 0.7, 1.3, 0.02, 1.1]
    fx, fy = sp.lambdify(args, x, "numpy"), sp.lambdify(args, y, "numpy")
    return bool(np.allclose(np.array(fx(*point), dtype=float), np.array(fy(*point), dtype=float), rtol=1e-10))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--kappa", action="store_true", help="keep kappa symbolic (slow baseline)")
    args = ap.parse_args()
    kappa = SYMBOLS["kappa"] if args.kappa else 0
    values = {} if args.kappa else {"kappa": 0}
    print(f"{'n':>2} {'gtmr kernel':>12} {'gtmr volume':>12} {'SymPy both':>11} {'ratio':>6}")
    ok = True
    for n in (4, 6, 8):
        tk, kernel = _timed(lambda n=n: symbolic.kernel_basis(n, **values), args.repeat)
        tv, volume = _timed(lambda n=n: symbolic.force_volume(n, **values), args.repeat)
        tb, (kernel_b, volume_b) = _timed(lambda n=n: thesis_style(n, kappa), 1)
        ok = ok and _agree(kernel, kernel_b) and _agree(volume, volume_b)
        print(f"{n:>2} {tk:>11.3f}s {tv:>11.3f}s {tb:>10.3f}s {tb / (tk + tv):>5.1f}x")
    print("results agree" if ok else "RESULTS DIFFER")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
