"""Closed forms of the GTMR model with SymPy (optional group ``symbolic``; docs/model.md
section 13): the allocation matrices F, M, W of section 1.2 and 2, the rank conditions, the
echelon kernel basis of M and the decoupling bases, the volume of the force zonotope
(section 3.1) and the thesis's inner approximation of the zero-moment volume (section 3.3).

Every function takes the rotor count n and any of the parameters ``alpha, beta`` [rad],
``l`` [m], ``c_f``, ``kappa``, ``u_max`` as numbers (SymPy numbers stay exact: pass
``sympy.pi / 6`` rather than 0.5236) - those not given stay the symbols of :data:`SYMBOLS`.

The linear algebra runs on polynomials: sin and cos of alpha and beta become the symbols
``s_a, c_a, s_b, c_b`` and the rotor angles exact algebraic numbers, so that kernels and
determinants are computed over a field of rational functions (SymPy's DomainMatrix) instead
of by trigonometric simplification - the thesis's SymPy-or-SageMath question
(benchmarks/bench_symbolic.py).
"""

from __future__ import annotations

import functools
import itertools
from collections.abc import Mapping
from typing import Any

from gtmr_core._deps import require

sp = require("sympy", "symbolic", "the symbolic model")

from sympy.polys.matrices import DomainMatrix  # noqa: E402 - after the dependency check

__all__ = [
    "SYMBOLS",
    "decoupling",
    "force_volume",
    "kernel_basis",
    "matrices",
    "perin_force_volume",
    "rank_conditions",
    "z0_volume_thesis",
]

alpha, beta = sp.symbols("alpha beta", real=True)
l = sp.Symbol("l", nonnegative=True)  # noqa: E741 - the thesis's name of the arm length
c_f, u_max = sp.symbols("c_f u_max", positive=True)
kappa = sp.Symbol("kappa", nonnegative=True)
SYMBOLS = {"alpha": alpha, "beta": beta, "l": l, "c_f": c_f, "kappa": kappa, "u_max": u_max}

# sin, cos of alpha and beta as polynomial variables (docstring); 1 = s^2 + c^2 is not used.
_s_a, _c_a, _s_b, _c_b = sp.symbols("s_a c_a s_b c_b", real=True)


def _trig_map(v: dict) -> dict:
    """The polynomial variables -> sin, cos of the angles (symbols or given numbers)."""
    a, b = v["alpha"], v["beta"]
    return {_s_a: sp.sin(a), _c_a: sp.cos(a), _s_b: sp.sin(b), _c_b: sp.cos(b)}


def _values(n: int, given: Mapping[str, Any]) -> dict:
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n = {n!r}: expected a rotor count >= 1")
    unknown = sorted(set(given) - set(SYMBOLS))
    if unknown:
        raise ValueError(f"{unknown[0]}: unknown parameter; expected {', '.join(SYMBOLS)}")
    out = dict(SYMBOLS)
    for name, v in given.items():
        if v is None:
            continue
        # A float as the rational it prints as (nsimplify would otherwise guess roots: 1.4142 -> sqrt(2)).
        x = sp.nsimplify(v, rational=True) if isinstance(v, float) else sp.sympify(v)
        if not (x.is_number and x.is_real and x.is_finite):
            raise ValueError(f"{name} = {v!r}: expected a finite real number")
        if name in ("c_f", "u_max") and not x.is_positive or name in ("l", "kappa") and x.is_negative:
            raise ValueError(
                f"{name} = {v!r}: expected a number {'> 0' if name in ('c_f', 'u_max') else '>= 0'}"
            )
        out[name] = x
    return out


def _trig_of(angle: Any, s: Any, c: Any) -> tuple:
    """(sin, cos) of an angle in the matrices: exact where SymPy evaluates them to radicals
    (0, pi/6, pi/4, ...: terms that vanish there vanish), else the polynomial variables, put
    back as sin(angle), cos(angle) at the end (a generic angle needs no relation between them,
    and an algebraic field of sin(7 pi/36) would be slow)."""
    if not isinstance(angle, sp.Symbol):
        sin, cos = sp.sin(angle), sp.cos(angle)
        if not (sin.has(sp.sin, sp.cos) or cos.has(sp.sin, sp.cos)):
            return sin, cos
    return s, c


def _polynomial_matrices(n: int, v: dict) -> tuple:
    """F, M (3 x n) of docs/model.md sections 1.2 and 2 in the polynomial variables."""
    sa, ca = _trig_of(v["alpha"], _s_a, _c_a)
    sb, cb = _trig_of(v["beta"], _s_b, _c_b)
    F, M = sp.zeros(3, n), sp.zeros(3, n)
    for i in range(1, n + 1):
        g = 2 * sp.pi * (i - 1) / n
        rz = sp.Matrix([[sp.cos(g), -sp.sin(g), 0], [sp.sin(g), sp.cos(g), 0], [0, 0, 1]])
        sign = (-1) ** (i + 1)  # alternating tilt; rotor 1 clockwise (spin +1)
        z = rz * sp.Matrix([sb * ca, sign * sa, cb * ca])
        p = rz * sp.Matrix([v["l"], 0, 0])
        F[:, i - 1] = v["c_f"] * z
        M[:, i - 1] = v["c_f"] * p.cross(z) + sign * v["kappa"] * z
    return F.applyfunc(sp.expand), M.applyfunc(sp.expand)


def _domain(*matrices: Any) -> Any:
    """The field the entries live in: rational functions over the rationals extended by the
    algebraic numbers of the rotor angles and of special given angles."""
    numbers = set()
    for m in matrices:
        for e in m:
            numbers |= {a for a in sp.preorder_traversal(e) if a.is_number and (a.is_Pow or a.is_Function)}
    algebraic = sorted((a for a in numbers if a.is_algebraic), key=sp.default_sort_key)
    field = sp.QQ.algebraic_field(*algebraic) if algebraic else sp.QQ
    free = sorted(set().union(*(m.free_symbols for m in matrices)), key=sp.default_sort_key)
    return field.frac_field(*free) if free else field


def _to_domain(m: Any, domain: Any) -> Any:
    return DomainMatrix.from_Matrix(m).convert_to(domain)


def _back(e: Any, v: dict) -> Any:
    """A polynomial-variable expression back in alpha, beta, factored."""
    return sp.factor(sp.sympify(e)).subs(_trig_map(v))


def matrices(n: int, **values: Any) -> dict:
    """{"F", "M", "W"}: force (3 x n), moment (3 x n) and wrench (6 x n) matrices per unit
    input, docs/model.md section 2 (physical units: F e_i = c_f z_i, M e_i = c_f p_i x z_i +
    s_i kappa z_i)."""
    v = _values(n, values)
    F, M = _polynomial_matrices(n, v)
    F, M = F.applyfunc(lambda e: _back(e, v)), M.applyfunc(lambda e: _back(e, v))
    return {"F": F, "M": M, "W": F.col_join(M)}


def rank_conditions(n: int, **values: Any) -> dict:
    """For F, M and W, the Gram determinant det(X X^T), factored: the rank is full (3, 3, 6)
    exactly where it is not zero (Cauchy-Binet: it is the sum of the squared maximal minors)."""
    v = _values(n, values)
    F, M = _polynomial_matrices(n, v)
    W = F.col_join(M)
    domain = _domain(F, M)
    out = {}
    for name, X in (("F", F), ("M", M), ("W", W)):
        if X.rows > X.cols:
            out[name] = sp.Integer(0)
            continue
        d = _to_domain(X, domain)
        out[name] = _back(domain.to_sympy(d.matmul(d.transpose()).det()), v)
    return out


def kernel_basis(n: int, **values: Any) -> Any:
    """The echelon kernel basis of M (n x (n - rank M)), as SageMath gives it and gtmr_core's
    echelon_kernel_basis does (docs/model.md section 2): the transposed reduced row-echelon
    form of a kernel basis, whose first rows are the identity in the generic case."""
    v = _values(n, values)
    return _kernel_basis(n, tuple(sorted(v.items()))).copy()  # a copy: the cached one stays intact


@functools.lru_cache(maxsize=32)
def _kernel_basis(n: int, items: tuple) -> Any:
    """kernel_basis of validated values (cached: decoupling and the thesis volume reuse it)."""
    v = dict(items)
    _, M = _polynomial_matrices(n, v)
    domain = _domain(M)
    kernel = _to_domain(M, domain).nullspace()  # rows span Ker M
    if kernel.shape[0] == 0:
        return sp.zeros(n, 0)
    echelon = kernel.rref()[0].transpose().to_Matrix()
    return echelon.applyfunc(lambda e: _back(e, v))


def decoupling(n: int, **values: Any) -> dict:
    """{"A", "B", "T"} of docs/model.md section 2 in closed form: A (n x rank M) the rows of M
    that span its row space, transposed, B = kernel_basis, T = [A | B] - bases of the same
    subspaces as the core's orthonormal ones (not normalised: square roots of sums of trig
    terms would hide the structure), so that W T = [F A, F B; M A, 0]."""
    v = _values(n, values)
    _, M = _polynomial_matrices(n, v)
    domain = _domain(M)
    pivots = _to_domain(M.T, domain).rref()[1]  # the pivot columns of M^T: independent rows of M
    A = sp.Matrix.hstack(*[M[r, :].T for r in pivots]) if pivots else sp.zeros(n, 0)
    B = kernel_basis(n, **values)
    A = A.applyfunc(lambda e: _back(e, v))
    return {"A": A, "B": B, "T": sp.Matrix.hstack(A, B)}


def _distinct_determinants(n: int, v: dict) -> dict:
    """{det[f_i f_j f_k] (factored, polynomial variables): how many triples i < j < k have
    it or its negative}: the zonotope volume is u_max^3 sum count |det| (section 3.1)."""
    F, _ = _polynomial_matrices(n, v)
    counts: dict = {}
    for i, j, k in itertools.combinations(range(n), 3):
        d = sp.factor(sp.Matrix.hstack(F[:, i], F[:, j], F[:, k]).det())
        if d == 0:
            continue
        negated = sp.factor(-d)
        key = negated if negated in counts else d
        counts[key] = counts.get(key, 0) + 1
    return counts


def force_volume(n: int, *, first_quadrant: bool = False, **values: Any) -> Any:
    """vol F U = u_max^3 sum_{i<j<k} |det[f_i f_j f_k]| (docs/model.md section 3.1), the
    triples grouped by their determinant: a sum of count |det| terms, each absolute value a
    piecewise function whose pieces meet where that determinant changes sign. With
    `first_quadrant` alpha and beta are taken in [0, pi/2] (sines and cosines >= 0), which
    removes the absolute values of the factors whose sign that fixes."""
    v = _values(n, values)
    terms = _distinct_determinants(n, v)
    if first_quadrant:
        pos = {s: sp.Symbol(s.name, nonnegative=True) for s in (_s_a, _c_a, _s_b, _c_b)}
        total = sum(c * sp.Abs(d.subs(pos)) for d, c in terms.items())
        total = total.subs({p: s for s, p in pos.items()})
    else:
        total = sum(c * sp.Abs(d) for d, c in terms.items())
    return (v["u_max"] ** 3 * sp.sympify(total)).subs(_trig_map(v))


def perin_force_volume() -> Any:
    """The published hexarotor volume for beta = 0 (Perin et al. 2024, arXiv 2408.12294):
    12 sqrt(3) (c_f u_max)^3 cos(alpha) sin(alpha)^2, alpha in [0, pi/2]."""
    return 12 * sp.sqrt(3) * (c_f * u_max) ** 3 * sp.cos(alpha) * sp.sin(alpha) ** 2


def z0_volume_thesis(n: int, **values: Any) -> Any:
    """The thesis's inner approximation of vol Z0 (docs/model.md section 3.3) in closed form,
    where it has one: each echelon kernel column shifted by its minimum and scaled to the
    bound, and no subset sum above the bound (the columns' supports disjoint, as for the
    hexarotor without drag) - then the polytope is the zonotope of the columns mapped by F and
    its volume the sum of |det| over triples. ValueError where the procedure has to order
    symbolic entries or rescale subset sums (no closed form; give numbers)."""
    v = _values(n, values)
    E = kernel_basis(n, **values)
    if E.cols == 0:
        return sp.Integer(0)
    ones = sp.ones(n, 1)
    _, M = _polynomial_matrices(n, v)
    if not (M.subs(_trig_map(v)) * ones).applyfunc(sp.simplify).is_zero_matrix:
        raise ValueError(f"n = {n}: 1_n is not in Ker M, so the thesis approximation is undefined (NaN)")
    columns = []
    for j in range(E.cols):
        col = E[:, j]
        if not all(e.is_number for e in col):
            raise ValueError(
                "the thesis approximation orders the kernel entries, which are symbolic here; "
                "give kappa, alpha, beta, l as numbers (or kappa = 0)"
            )
        shifted = col - min(col) * ones
        top = max(shifted)
        if top == 0:
            continue
        columns.append(shifted * v["u_max"] / top)
    if any(sum((1 for c in columns if c[i] != 0)) > 1 for i in range(n)):
        raise ValueError("the thesis procedure rescales subset sums here: no closed form (use the core)")
    F = matrices(n, **values)["F"]
    gens = [F * c for c in columns]
    return sp.factor(
        sum(sp.Abs(sp.Matrix.hstack(*t).det()) for t in itertools.combinations(gens, 3))
        if len(gens) >= 3
        else 0
    )
