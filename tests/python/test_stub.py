"""The typing stub installed beside gtmr_core covers every public name, and every
public function and class has a docstring."""

import inspect
from pathlib import Path

import gtmr_core

STUB = Path(gtmr_core.__file__).with_name("gtmr_core.pyi")


def public_names():
    return sorted(n for n in dir(gtmr_core) if not n.startswith("_"))


def test_stub_is_installed_and_complete():
    assert STUB.exists(), STUB
    text = STUB.read_text()
    missing = [n for n in public_names() if f"def {n}(" not in text and f"class {n}" not in text and f"{n}:" not in text]
    assert not missing, f"names missing from gtmr_core.pyi (regenerate it): {missing}"


def test_public_callables_have_docstrings():
    undocumented = []
    for name in public_names():
        obj = getattr(gtmr_core, name)
        # pybind11 puts the signature first; a docstring must say more than that.
        lines = [ln for ln in (inspect.getdoc(obj) or "").splitlines() if ln.strip() and not ln.startswith(f"{name}(")]
        if callable(obj) and not lines:
            undocumented.append(name)
    assert not undocumented, undocumented
