"""The repository's style is checked, not hoped for: ruff lint and ruff format for Python,
clang-format (the committed .clang-format) for C++. The tools are pinned in the test extra of
pyproject.toml, so every machine formats alike; to fix a failure run

    ruff check --fix . && ruff format . && clang-format -i $(git ls-files '*.cpp' '*.hpp' '*.h')
"""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CXX_DIRS = ("cpp", "bindings", "tests")


def tool(name: str) -> str:
    """The executable installed beside this interpreter (the venv's pinned version)."""
    local = Path(sys.executable).with_name(name)
    found = str(local) if local.exists() else shutil.which(name)
    assert found, f"{name} is not installed: pip install '.[test]'"
    return found


def run(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=300)


def cxx_sources() -> list[str]:
    files = [p for d in CXX_DIRS for ext in ("*.cpp", "*.hpp", "*.h") for p in (ROOT / d).rglob(ext)]
    return sorted(str(p.relative_to(ROOT)) for p in files)


def test_ruff_lint_is_clean():
    done = run(tool("ruff"), "check", "--no-cache", ".")
    assert done.returncode == 0, done.stdout + done.stderr


def test_ruff_format_is_applied():
    done = run(tool("ruff"), "format", "--check", "--no-cache", ".")
    assert done.returncode == 0, done.stdout + done.stderr


def test_cxx_sources_follow_clang_format():
    sources = cxx_sources()
    assert len(sources) > 30  # the C++ core, bindings and tests were found
    done = run(tool("clang-format"), "--dry-run", "--Werror", "--style=file", *sources)
    assert done.returncode == 0, (done.stdout + done.stderr)[:4000]
