"""The options of ``gtmr sweep`` as a ``gtmr_core.study`` plan: values and ranges parsed,
conflicts refused with one line naming the options (docs/model.md section 11 for units)."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import gtmr_core
import numpy as np
from gtmr_core import io, study

from gtmr_cli.errors import UserError, fields_named, naming
from gtmr_cli.options import check_exclusive, parse_failed, parse_values, range_values

# The most rotors a sweep takes: every analysis's limit (docs/model.md 8.3).
SWEEP_MAX_ROTORS = gtmr_core.MAX_ROTORS


def build_plan(
    *,
    platform_file: str | None,
    rotors: str | None,
    alpha: str | None,
    beta: str | None,
    arm: str | None,
    kappa: str | None,
    twr: str | None,
    cf: float | None,
    umax: float | None,
    mass: float | None,
    failed: Sequence[str],
    metrics: Sequence[str],
    chunk_rows: int = 0,
) -> study.SweepPlan:
    """The study plan the command-line options describe; UserError for any bad or conflicting input."""
    names = []
    for m in metrics:
        with naming("--metric"):
            names.append(study.resolve_metric(m))
    check_exclusive(platform_file, rotors, twr, mass)
    fixed: dict = {}
    if platform_file is not None:
        with naming("--platform"):
            table = io.gtmr_parameters(platform_file)  # validates the whole file
        name = Path(platform_file).stem
        if table is None:
            for opt, val in (
                ("--alpha", alpha),
                ("--beta", beta),
                ("--arm", arm),
                ("--kappa", kappa),
                ("--cf", cf),
                ("--umax", umax),
            ):
                if val is not None:
                    raise UserError(
                        f"{opt} needs a GTMR: {platform_file} gives a fixed rotor geometry "
                        "([[rotors]] or PX4); only --twr, --mass and --failed vary it"
                    )
            with naming("--platform"):
                platform = io.load_platform(platform_file)
                gtmr_core.check_analysis_rotors(platform.n, platform_file)  # before the first write
            with fields_named():
                return study.plan(
                    platform=platform,
                    mass=mass,
                    metrics=names or None,
                    chunk=chunk_rows,
                    name=name,
                    thrust_to_weight=range_values(twr, "--twr", lo=0.0, lo_open=True),
                    failed=parse_failed(failed, platform.n),
                )
        n: Any = table.pop("n")  # within the limit: the file's [gtmr] rotors range is the core's
        table.pop("alpha")
        table.pop("beta")
        fixed = table
        n_min = n
    else:
        if rotors is None:
            raise UserError("missing --rotors N (or --platform FILE)")
        n = range_values(rotors, "--rotors", lo=1, hi=SWEEP_MAX_ROTORS, integer=True)
        n_min = min(n) if isinstance(n, list) else n
        name = f"n{n}" if not isinstance(n, list) else f"n{min(n)}-{max(n)}"
    for key, value in (("c_f", cf), ("u_max", umax), ("mass", mass)):
        if value is not None:
            fixed[key] = float(value)
    for opt, text, key, lo_open in (
        ("--arm", arm, "arm_length", False),
        ("--kappa", kappa, "kappa", False),
        ("--twr", twr, "thrust_to_weight", True),
    ):
        if text is not None:
            fixed[key] = range_values(text, opt, lo=0.0, lo_open=lo_open)
    if "mass" in fixed and mass is not None:
        fixed.pop("thrust_to_weight", None)  # the command line overrides the file
    elif twr is not None:
        fixed.pop("mass", None)
    angles = [
        None if text is None else np.radians(parse_values(text, opt, lo=-180, hi=180, unit=" deg"))
        for opt, text in (("--alpha", alpha), ("--beta", beta))
    ]
    with fields_named():
        return study.plan(
            n,
            *angles,
            names or None,
            failed=parse_failed(failed, n_min),
            chunk=chunk_rows,
            name=name,
            **fixed,
        )
