"""Reports in the CLI's units: degrees for angles, None (JSON null) for NaN."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from typing import Any

import gtmr_core
import numpy as np

ANGLE_METRICS = {i.name for i in gtmr_core.metric_infos() if i.is_angle}


def cli_unit(name: str) -> str:
    """The unit a metric has on the command line and in files."""
    info = gtmr_core.metric_info(name)
    return "deg" if info.is_angle else info.unit


def to_cli(name: str, value: Any) -> Any:
    """A metric value in CLI units (degrees for angles); NaN becomes None."""
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    v = float(value) + 0.0  # no negative zero in output
    if math.isnan(v):
        return None
    return math.degrees(v) + 0.0 if name in ANGLE_METRICS else v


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


def matrix_lines(M: np.ndarray, indent: str = "    ") -> Iterable[str]:
    """Rows of a matrix, aligned."""
    for row in np.atleast_2d(M):
        yield indent + " ".join(f"{x:+10.6f}" for x in row)
