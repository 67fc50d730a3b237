"""Text and JSON in the CLI's units (docs/model.md section 11: degrees for angles, null for NaN)."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from typing import Any

import numpy as np
from gtmr_core.units import metric_unit as cli_unit
from gtmr_core.units import metric_value as to_cli

__all__ = ["cli_unit", "dumps", "fmt", "fmt_vec", "jsonable", "matrix_lines", "to_cli"]


def jsonable(obj: Any) -> Any:
    """Plain JSON values: arrays to lists, NaN and inf to None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    return obj


def dumps(obj: Any) -> str:
    """Strict JSON (no NaN) with arrays as lists."""
    return json.dumps(jsonable(obj), indent=2, allow_nan=False)


def fmt(value: Any, digits: int = 6) -> str:
    """A value for text tables: yes/no, integers, '-' for missing, floats to `digits` significant digits."""
    if value is None:
        return "-"
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    v = float(value) + 0.0
    if math.isnan(v):
        return "-"
    return f"{v:.{digits}g}"


def fmt_vec(v: Any) -> str:
    """A vector as [a, b, c] to 4 significant digits."""
    return "[" + ", ".join(fmt(float(x), 4) for x in np.asarray(v, dtype=float)) + "]"


def matrix_lines(M: np.ndarray, indent: str = "    ") -> Iterable[str]:
    """Rows of a matrix, aligned."""
    for row in np.atleast_2d(M):
        yield indent + " ".join(f"{x:+10.6f}" for x in row)
