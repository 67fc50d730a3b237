"""The closed forms of gtmr_core.symbolic against the C++ core's numbers (1e-12 relative) at
random parameters for n = 4, 6, 8 (the kernel and the decoupling for n = 4, 6), against the
published beta = 0 volume, and the generated SymPy, Python and C text of ``gtmr symbolic``
against the expressions."""

from __future__ import annotations

import ctypes
import functools
import math
import random
import shutil
import subprocess

import gtmr_core
import numpy as np
import pytest
from click.testing import CliRunner

from gtmr_cli.main import cli

sp = pytest.importorskip("sympy")
from gtmr_core import symbolic  # noqa: E402 - needs sympy

NAMES = ("alpha", "beta", "l", "c_f", "kappa", "u_max")
ARGS = [symbolic.SYMBOLS[k] for k in NAMES]


def _points(seed: int, count: int = 3) -> list:
    rng = random.Random(seed)
    return [
        {
            "alpha": rng.uniform(-1.4, 1.4),
            "beta": rng.uniform(-1.4, 1.4),
            "l": rng.uniform(0.1, 2.0),
            "c_f": rng.uniform(0.5, 3.0),
            "kappa": rng.uniform(0.0, 0.3),
            "u_max": rng.uniform(0.5, 2.0),
        }
        for _ in range(count)
    ]


def _platform(n: int, x: dict) -> gtmr_core.Platform:
    return gtmr_core.make_gtmr(
        n, x["alpha"], x["beta"], arm_length=x["l"], c_f=x["c_f"], kappa=x["kappa"], u_max=x["u_max"]
    )


def _evaluate(expr, x: dict) -> np.ndarray:
    return np.array(sp.lambdify(ARGS, expr, "numpy")(*[x[k] for k in NAMES]), dtype=float)


def _close(a, b, rel: float = 1e-12) -> None:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = max(1.0, float(np.max(np.abs(b))) if b.size else 1.0)
    assert a.shape == b.shape and np.max(np.abs(a - b), initial=0.0) <= rel * scale, (a, b)


_DERIVED = {
    "matrices": symbolic.matrices,
    "volume": symbolic.force_volume,
    "kernel": symbolic.kernel_basis,
    "gram": symbolic.rank_conditions,
    "decoupling": symbolic.decoupling,
}


@functools.lru_cache(maxsize=None)
def _derived(n: int, what: str):
    """One closed form of n rotors, derived once for the whole module."""
    return _DERIVED[what](n)


# The echelon kernel basis of n = 8 takes about a minute (a reduced row-echelon form over
# Q(sqrt 2) with seven symbols); n = 4 and 6 run the same code.
KERNEL_ROTORS = [4, 6]


@pytest.mark.parametrize("n", [4, 6, 8])
def test_matrices_and_volume_equal_the_core(n):
    matrices, volume = _derived(n, "matrices"), _derived(n, "volume")
    for x in _points(n):
        p = _platform(n, x)
        _close(_evaluate(matrices["F"], x), gtmr_core.force_matrix(p))
        _close(_evaluate(matrices["M"], x), gtmr_core.moment_matrix(p))
        _close(_evaluate(matrices["W"], x), gtmr_core.wrench_matrix(p))
        generators = gtmr_core.force_matrix(p) * x["u_max"]
        _close(_evaluate(volume, x), gtmr_core.zonotope_volume(generators), 1e-12)


@pytest.mark.parametrize("n", [4, 6, 8])
def test_rank_conditions_are_the_gram_determinants(n):
    gram = _derived(n, "gram")
    # The reference, numpy's determinant of X X^T, loses digits with the conditioning of X (the
    # closed forms themselves meet the core at 1e-12 everywhere else in this file).
    for x in _points(n + 10):
        p = _platform(n, x)
        for name, X in (("F", gtmr_core.force_matrix(p)), ("M", gtmr_core.moment_matrix(p))):
            _close(_evaluate(gram[name], x), np.linalg.det(X @ X.T), 1e-10)
        if n >= 6:
            W = gtmr_core.wrench_matrix(p)
            _close(_evaluate(gram["W"], x), np.linalg.det(W @ W.T), 1e-9)


@pytest.mark.parametrize("n", KERNEL_ROTORS)
def test_kernel_basis_is_the_cores_echelon_basis_and_in_the_kernel(n):
    E = _derived(n, "kernel")
    M = _derived(n, "matrices")["M"]
    assert (M * E).applyfunc(lambda e: sp.simplify(sp.expand_trig(e))).is_zero_matrix
    for x in _points(n + 20):
        core = gtmr_core.echelon_kernel_basis(gtmr_core.moment_matrix(_platform(n, x)))
        _close(_evaluate(E, x), core, 1e-12)


@pytest.mark.parametrize("n", KERNEL_ROTORS)
def test_decoupling_spans_the_cores_subspaces(n):
    A, B, T = (_derived(n, "decoupling")[k] for k in ("A", "B", "T"))
    assert T.shape == (n, n) and A.cols + B.cols == n
    for x in _points(n + 30):
        core = gtmr_core.allocation(_platform(n, x))
        a, b = _evaluate(A, x), _evaluate(B, x)
        _close(a @ np.linalg.pinv(a), np.asarray(core.A) @ np.asarray(core.A).T, 1e-12)
        _close(b @ np.linalg.pinv(b), np.asarray(core.B) @ np.asarray(core.B).T, 1e-12)


def test_perin_beta_zero_volume_is_recovered():
    v = symbolic.force_volume(6, beta=0, first_quadrant=True)
    assert sp.simplify(v - symbolic.perin_force_volume()) == 0
    # Without the quadrant, the absolute value is kept where cos(alpha) changes sign.
    general = symbolic.force_volume(6, beta=0)
    x = {"alpha": 2.0, "beta": 0.0, "l": 1.0, "c_f": 1.0, "kappa": 0.0, "u_max": 1.0}
    assert _evaluate(general, x) == pytest.approx(12 * math.sqrt(3) * abs(math.cos(2.0)) * math.sin(2.0) ** 2)


@pytest.mark.parametrize("n", [4, 6])
def test_thesis_approximation_equals_the_core_without_drag(n):
    v = symbolic.z0_volume_thesis(n, kappa=0)
    for x in _points(n + 40):
        x["kappa"] = 0.0
        _close(_evaluate(v, x), gtmr_core.zero_moment_volume_thesis(_platform(n, x)), 1e-12)


def test_thesis_approximation_refuses_what_has_no_closed_form():
    with pytest.raises(ValueError, match="symbolic"):
        symbolic.z0_volume_thesis(6)  # the kernel's entries depend on kappa
    with pytest.raises(ValueError, match="rescales"):
        symbolic.z0_volume_thesis(8, kappa=0)  # overlapping columns: subset sums rescaled


@pytest.mark.parametrize(
    "bad", [{"n": 0}, {"n": 6, "c_f": -1}, {"n": 6, "alpha": sp.oo}, {"n": 6, "nope": 1}]
)
def test_bad_parameters_raise_value_error(bad):
    n = bad.pop("n")
    with pytest.raises(ValueError):
        symbolic.matrices(n, **bad)


def _cli(*args: str):
    return CliRunner().invoke(cli, ["symbolic", *args])


def test_sympy_output_reads_back():
    r = _cli("--rotors", "6", "--what", "F")
    assert r.exit_code == 0, r.stderr
    back = sp.sympify(r.stdout.strip().splitlines()[-1], locals=symbolic.SYMBOLS | {"Matrix": sp.Matrix})
    assert (back - symbolic.matrices(6)["F"]).applyfunc(sp.simplify).is_zero_matrix


def test_python_output_evaluates_the_expressions():
    r = _cli("--rotors", "4", "--what", "all", "--format", "python")
    assert r.exit_code == 0, r.stderr
    module: dict = {}
    exec(compile(r.stdout, "generated.py", "exec"), module)  # noqa: S102 - our own generated code
    x = _points(99)[0]
    values = [x[k] for k in NAMES]
    _close(module["F"](*values), _evaluate(symbolic.matrices(4)["F"], x))
    _close(module["force_volume"](*values), _evaluate(symbolic.force_volume(4), x))
    _close(module["kernel"](*values), _evaluate(symbolic.kernel_basis(4), x))


@pytest.mark.skipif(shutil.which("cc") is None, reason="needs a C compiler")
def test_c_output_evaluates_the_expressions(tmp_path):
    out = tmp_path / "gtmr_sym.c"
    r = _cli("--rotors", "6", "--what", "volume", "--format", "c", "--out", str(out))
    r2 = _cli("--rotors", "6", "--what", "M", "--format", "c", "--out", str(tmp_path / "m.c"))
    assert r.exit_code == 0 and r2.exit_code == 0, (r.stderr, r2.stderr)
    lib = tmp_path / "libsym.so"
    subprocess.run(["cc", "-shared", "-fPIC", "-O1", "-o", lib, out, tmp_path / "m.c", "-lm"], check=True)
    so = ctypes.CDLL(str(lib))
    x = _points(98)[0]
    args = [ctypes.c_double(x[k]) for k in NAMES]
    so.gtmr_force_volume.restype = ctypes.c_double
    _close(so.gtmr_force_volume(*args), _evaluate(symbolic.force_volume(6), x))
    buf = (ctypes.c_double * 18)()
    so.gtmr_M(*args, buf)
    _close(np.array(buf[:]).reshape(3, 6), _evaluate(symbolic.matrices(6)["M"], x))


def test_latex_volume_is_perins_formula_with_beta_zero():
    r = _cli("--rotors", "6", "--what", "volume", "--beta", "0", "--first-quadrant", "--format", "latex")
    assert r.exit_code == 0, r.stderr
    assert r.stdout.strip() == (
        r"force_volume = 12 \sqrt{3} c_{f}^{3} u_{max}^{3} \sin^{2}{\left(\alpha \right)} "
        r"\cos{\left(\alpha \right)}"
    )


@pytest.mark.parametrize("args", [["--rotors", "0"], ["--rotors", "6", "--what", "nope"], ["--rotors", "13"]])
def test_bad_input_exits_2_with_one_line(args):
    r = _cli(*args)
    assert r.exit_code == 2 and r.stderr.startswith("gtmr: error: ") and r.stderr.count("\n") == 1


def test_readme_shows_what_the_command_prints():
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text()
    shown = readme.split("gtmr symbolic --rotors 6 --what volume --format latex\n```", 1)[1]
    shown = shown.split("```text\n", 1)[1].split("```", 1)[0]
    r = _cli("--rotors", "6", "--what", "volume", "--format", "latex")
    assert r.exit_code == 0 and r.stdout == shown


@pytest.mark.parametrize(
    "given",
    [
        {"alpha": 0.5, "beta": 0.2, "l": 0.3, "kappa": 0.01},  # generic numbers: sin(1/2), ...
        {"alpha": 0.0, "beta": 0.2, "l": 0.3, "kappa": 0.01},  # a special angle: exact zeros
        {"alpha": float(np.pi / 6), "beta": 0.0, "l": 1.0, "kappa": 0.0},
    ],
)
def test_given_numbers_agree_with_the_core(given):
    x = {**given, "c_f": 1.0, "u_max": 1.0}
    kernel = symbolic.kernel_basis(6, **given, c_f=1)
    core = gtmr_core.echelon_kernel_basis(gtmr_core.moment_matrix(_platform(6, x)))
    _close(np.array(kernel.evalf(), dtype=float), core, 1e-12)
    volume = symbolic.force_volume(6, **given, c_f=1, u_max=1)
    _close(float(volume), gtmr_core.zonotope_volume(gtmr_core.force_matrix(_platform(6, x))), 1e-12)
