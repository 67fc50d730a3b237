"""Units of files and of the command line (docs/model.md section 11).

The APIs use SI units and radians; files and the command line report angles in
degrees and keep every other unit. This module is the one place that says so:
sweeps, simulation series, batch tables, CLI tables and ``--json`` output read it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

import gtmr_core

ANGLE_UNIT = "deg"
ANGULAR_RATE_UNIT = "deg/s"
DEGREE_DECIMALS = 10  # coordinates in degrees are rounded to 1e-10 deg: radians(35) shows as 35


def metric_unit(name: str) -> str:
    """The unit of a metric in files and on the command line: ``deg`` for angles, else its SI unit."""
    info = gtmr_core.metric_info(name)
    return ANGLE_UNIT if info.is_angle else info.unit


def metric_value(name: str, value: Any) -> Any:
    """A metric value in file units (degrees for angles); NaN becomes None, flags stay bool,
    counts int."""
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    v = float(value) + 0.0  # no negative zero in output
    if math.isnan(v):
        return None
    return math.degrees(v) + 0.0 if gtmr_core.metric_info(name).is_angle else v


def degrees(radians: Any) -> np.ndarray:
    """Angles [rad] in degrees, rounded to 1e-10 deg so that typed values come back as typed."""
    return np.round(np.degrees(np.asarray(radians, dtype=float)), DEGREE_DECIMALS) + 0.0


def degree(radians: float) -> float:
    """One angle [rad] in degrees, rounded as :func:`degrees`."""
    return round(math.degrees(float(radians)), DEGREE_DECIMALS) + 0.0


def failed_label(rotors: Sequence[int]) -> str:
    """A failure set (0-based rotors) as files and the command line write it: ``none`` or the
    rotors numbered from 1, e.g. ``1,4``."""
    return ",".join(str(int(i) + 1) for i in rotors) if len(rotors) else "none"
