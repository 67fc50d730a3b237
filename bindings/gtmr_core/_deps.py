"""Optional dependencies: the groups of ``pyproject.toml`` and the one-line message that names
the group a feature needs (``pip install "gtmr[dask]"``)."""

from __future__ import annotations

import importlib
import importlib.util
from types import ModuleType


class MissingDependencyError(ImportError):
    """A feature needs an optional dependency group that is not installed."""


def available(module: str) -> bool:
    """Whether `module` can be imported (without importing it)."""
    try:
        return importlib.util.find_spec(module) is not None
    except (ImportError, ValueError):
        return False


def require(module: str, group: str, feature: str) -> ModuleType:
    """Import `module`, or raise MissingDependencyError naming the optional group that provides it."""
    try:
        return importlib.import_module(module)
    except ImportError as e:
        raise MissingDependencyError(
            f"{feature} needs the optional dependency group '{group}' ({e.name or module} is not installed): "
            f'pip install "gtmr[{group}]"'
        ) from None
