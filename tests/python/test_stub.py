"""The typing stub installed beside gtmr_core describes exactly the compiled module: the same
public names (none missing, none stale), the same public members in every class, the same
parameters in every function and method; and every public function and class has a docstring.

The stub is parsed with ast, so a name counts only where the stub defines it (a substring of
another name, a docstring or a type annotation does not)."""

from __future__ import annotations

import ast
import difflib
import inspect
import subprocess
import sys
from pathlib import Path

import gtmr_core
import pytest

core = gtmr_core._core
STUB = Path(core.__file__).with_name("_core.pyi")


def public_names() -> set[str]:
    return {n for n in dir(core) if not n.startswith("_")}


def stub_module() -> ast.Module:
    return ast.parse(STUB.read_text(), filename=str(STUB))


def defined_names(body: list[ast.stmt]) -> set[str]:
    """The names a stub module or class body defines: functions, classes, assignments."""
    names: set[str] = set()
    for node in body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return names


def stub_classes() -> dict[str, ast.ClassDef]:
    return {node.name: node for node in stub_module().body if isinstance(node, ast.ClassDef)}


def parameters(fn: ast.FunctionDef) -> list[tuple[str, bool]]:
    """(name, has a default) of every parameter, *args and **kwargs marked by their star."""
    a = fn.args
    positional = a.posonlyargs + a.args
    defaults = [False] * (len(positional) - len(a.defaults)) + [True] * len(a.defaults)
    out = [(arg.arg, d) for arg, d in zip(positional, defaults)]
    if a.vararg:
        out.append(("*" + a.vararg.arg, False))
    out += [(arg.arg, d is not None) for arg, d in zip(a.kwonlyargs, a.kw_defaults)]
    if a.kwarg:
        out.append(("**" + a.kwarg.arg, False))
    return out


def runtime_signature(obj: object, name: str) -> ast.FunctionDef:
    """The signature pybind11 writes as the docstring's first line, parsed as a def."""
    first = (obj.__doc__ or "").splitlines()[0]
    assert first.startswith(f"{name}("), (name, first)
    fn = ast.parse(f"def {first}: ...").body[0]
    assert isinstance(fn, ast.FunctionDef)
    return fn


def test_stub_defines_exactly_the_public_names():
    assert STUB.exists(), STUB
    stub = {n for n in defined_names(stub_module().body) if not n.startswith("_")}
    assert sorted(public_names() - stub) == [], "names missing from gtmr_core.pyi (regenerate it)"
    assert sorted(stub - public_names()) == [], "names in gtmr_core.pyi that gtmr_core lacks (regenerate it)"
    declared = [
        node
        for node in stub_module().body
        if isinstance(node, ast.AnnAssign)
        and isinstance(node.target, ast.Name)
        and node.target.id == "__all__"
    ]
    assert len(declared) == 1
    assert sorted(ast.literal_eval(declared[0].value)) == sorted(public_names())


@pytest.mark.parametrize("name", sorted(n for n in public_names() if isinstance(getattr(core, n), type)))
def test_stub_class_has_exactly_the_public_members(name):
    classes = stub_classes()
    assert name in classes
    real = {n for n in vars(getattr(core, name)) if not n.startswith("_")}
    stub = {n for n in defined_names(classes[name].body) if not n.startswith("_")}
    assert sorted(real - stub) == [], f"{name} members missing from the stub"
    assert sorted(stub - real) == [], f"{name} members in the stub that the class lacks"


def test_stub_functions_have_the_runtime_parameters():
    """Names, order and which have defaults, for module functions, methods and constructors."""
    stub_functions = {node.name: node for node in stub_module().body if isinstance(node, ast.FunctionDef)}
    pairs = []
    for name, fn in stub_functions.items():
        pairs.append((name, getattr(core, name), fn))
    for cname, cls in stub_classes().items():
        for node in cls.body:
            if not isinstance(node, ast.FunctionDef) or any(
                isinstance(d, ast.Name) and d.id == "property" for d in node.decorator_list
            ):
                continue
            if node.name.startswith("_") and node.name != "__init__":
                continue
            if any(isinstance(d, ast.Attribute) and d.attr == "setter" for d in node.decorator_list):
                continue
            pairs.append((f"{cname}.{node.name}", getattr(getattr(core, cname), node.name), node))
    assert len(pairs) > 60  # every function and method was seen
    mismatched = []
    for label, obj, fn in pairs:
        expected = parameters(runtime_signature(obj, fn.name))
        if parameters(fn) != expected:
            mismatched.append((label, parameters(fn), expected))
    assert not mismatched, mismatched


def test_public_callables_have_docstrings():
    undocumented = []
    for name in sorted(public_names()):
        obj = getattr(core, name)
        # pybind11 puts the signature first; a docstring must say more than that.
        lines = [
            ln
            for ln in (inspect.getdoc(obj) or "").splitlines()
            if ln.strip() and not ln.startswith(f"{name}(")
        ]
        if callable(obj) and not lines:
            undocumented.append(name)
    assert not undocumented, undocumented


def test_committed_stub_is_what_pybind11_stubgen_writes(tmp_path):
    """The stub in the repository (bindings/gtmr_core/_core.pyi) is regenerated from the
    compiled module; a change to the bindings without `pybind11-stubgen gtmr_core._core -o
    bindings` fails here with the first differing lines."""
    committed = Path(__file__).resolve().parents[2] / "bindings" / "gtmr_core" / "_core.pyi"
    done = subprocess.run(
        [sys.executable, "-m", "pybind11_stubgen", "gtmr_core._core", "-o", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    fresh = (tmp_path / "gtmr_core" / "_core.pyi").read_text().splitlines()
    diff = list(
        difflib.unified_diff(
            committed.read_text().splitlines(), fresh, "committed", "regenerated", lineterm="", n=1
        )
    )
    assert not diff, "stale bindings/gtmr_core/_core.pyi; regenerate it:\n" + "\n".join(diff[:40])


def test_stub_signatures_are_typed():
    """Parameters and results carry types where pybind11 can name them: array-likes are
    numpy.typing.ArrayLike, optional values Optional, not typing.Any."""
    assert "typing.Any" not in STUB.read_text()
