"""Click parameter types (the plain-number types of gtmr_cli.numbers, core ranges), value
ranges (START:STOP:STEP, X,Y,... in plain ASCII decimals), the platform options shared by the commands, and the
checks of output paths (done before any work)."""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from typing import Any, Callable

import click
import gtmr_core
import numpy as np
from gtmr_core import io

from gtmr_cli.errors import UserError, fields_named, naming
from gtmr_cli.numbers import GRID_DECIMALS, MAX_VALUES, NUMBER, CheckedFloat, StrictIntRange


def core_range(limit: gtmr_core.OptionLimit) -> click.ParamType:
    """The click type of an option whose range the core's limit table defines (one source of
    option ranges: ``gtmr_core.NmpcOptions.limits()`` and the like), in the option's SI unit."""
    lo = None if math.isinf(limit.min) else limit.min
    hi = None if math.isinf(limit.max) else limit.max
    if limit.integer:
        return StrictIntRange(
            None if lo is None else int(lo),
            None if hi is None else int(hi),
            min_open=limit.min_open,
            max_open=limit.max_open,
        )
    return CheckedFloat(lo, hi, lo_open=limit.min_open, hi_open=limit.max_open)


def with_options(rows: Sequence[tuple[tuple[str, ...], dict]]) -> Callable:
    """A decorator adding click options from a table of (flags, keyword arguments) rows, in
    the order of the table (as stacked @click.option decorators would)."""

    def apply(func: Callable) -> Callable:
        for flags, kw in reversed(rows):
            func = click.option(*flags, **kw)(func)
        return func

    return apply


ANGLE = CheckedFloat(*io.GTMR_ANGLE_RANGE_DEG)  # the ranges of a platform file's [gtmr] table
ROTORS = StrictIntRange(1, gtmr_core.MAX_ROTORS)  # every analysis's limit (docs/model.md 8.3)
POSITIVE = CheckedFloat(0.0, None, lo_open=True)
NONNEGATIVE = CheckedFloat(0.0, None)
FINITE = CheckedFloat()


def platform_options(func: Callable) -> Callable:
    """The options that describe a platform: a GTMR by parameters or a file."""
    opts = [
        click.option(
            "--platform",
            "platform_file",
            type=click.Path(dir_okay=False),
            help="Platform file: gtmr TOML or PX4 multirotor geometry TOML.",
        ),
        click.option(
            "--rotors",
            "-n",
            type=ROTORS,
            default=None,
            help=f"GTMR rotor count n (1..{gtmr_core.MAX_ROTORS}).",
        ),
        click.option(
            "--alpha",
            type=ANGLE,
            default=0.0,
            show_default=True,
            help="Sideways tilt alpha [deg], alternating sign.",
        ),
        click.option(
            "--beta", type=ANGLE, default=0.0, show_default=True, help="Inward/outward tilt beta [deg]."
        ),
        click.option("--arm", type=NONNEGATIVE, default=1.0, show_default=True, help="Arm length l [m]."),
        click.option(
            "--cf",
            type=POSITIVE,
            default=1.0,
            show_default=True,
            help="Thrust coefficient c_f [N per unit input].",
        ),
        click.option(
            "--kappa",
            type=NONNEGATIVE,
            default=0.0,
            show_default=True,
            help="Drag coefficient kappa [N m per unit input] (kappa/c_f is the drag-to-thrust ratio [m]).",
        ),
        click.option(
            "--umax", type=POSITIVE, default=1.0, show_default=True, help="Input bound u_max [unit input]."
        ),
        click.option(
            "--twr",
            type=POSITIVE,
            default=None,
            help="Thrust-to-weight ratio: f_h = n c_f u_max / twr [default: 2].",
        ),
        click.option("--mass", type=POSITIVE, default=None, help="Mass [kg]: f_h = m g (instead of --twr)."),
    ]
    for opt in reversed(opts):
        func = opt(func)
    return func


def check_exclusive(platform_file: str | None, rotors: Any, twr: Any, mass: Any) -> None:
    """The conflicts of the shared platform options: --twr or --mass, --platform or --rotors."""
    if twr is not None and mass is not None:
        raise UserError("--twr and --mass are mutually exclusive; give one of them")
    if platform_file is not None and rotors is not None:
        raise UserError("--platform and --rotors are mutually exclusive; give one of them")


def platform_from_options(
    platform_file: str | None,
    rotors: int | None,
    alpha: float,
    beta: float,
    arm: float,
    cf: float,
    kappa: float,
    umax: float,
    twr: float | None,
    mass: float | None,
) -> gtmr_core.Platform:
    """The platform the shared options describe (angles in degrees): a file or a GTMR."""
    check_exclusive(platform_file, rotors, twr, mass)
    if platform_file is not None:
        with naming("--platform"):
            platform = io.load_platform(platform_file, mass=mass, thrust_to_weight=twr)
            gtmr_core.check_analysis_rotors(platform.n, platform_file)  # before any work
        return platform
    if rotors is None:
        raise UserError("missing --rotors N (or --platform FILE)")
    given = {"mass": mass} if mass is not None else {"thrust_to_weight": twr} if twr is not None else {}
    with fields_named():
        return gtmr_core.make_gtmr(
            rotors,
            math.radians(alpha),
            math.radians(beta),
            arm_length=arm,
            c_f=cf,
            kappa=kappa,
            u_max=umax,
            **given,
        )


def parse_values(
    text: str,
    option: str,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    integer: bool = False,
    unit: str = "",
) -> np.ndarray:
    """Values of an option: ``X``, ``START:STOP:STEP`` (STOP included when on the grid) or ``X,Y,...``.

    Raises UserError naming the option and the accepted form or range.
    """
    s = text.strip()
    form = "X, START:STOP:STEP or X,Y,..."
    ends: list = []  # a range's START and STOP, checked first so that errors name what was typed
    if not s:
        raise UserError(f"{option} '': empty value; expected {form}")
    if re.fullmatch(rf"\s*{NUMBER}\s*(:\s*{NUMBER}\s*){{2}}", s, re.ASCII):
        start, stop, step = (float(x) for x in s.split(":"))
        if not step > 0:
            raise UserError(f"{option} {text}: step {step:g} must be > 0")
        if stop < start:
            raise UserError(f"{option} {text}: STOP {stop:g} < START {start:g}; expected START <= STOP")
        spans = (stop - start) / step  # inf for a tiny step: no float-to-int conversion of it
        if not spans < MAX_VALUES:
            raise UserError(
                f"{option} {text}: more than {MAX_VALUES} values; expected at most {MAX_VALUES} per axis"
            )
        count = math.floor(spans + 1e-9) + 1
        # Rounded so that 0.1-degree steps give clean coordinates (and identical ones every run).
        values = np.round(start + step * np.arange(count), GRID_DECIMALS)
        if len(np.unique(values)) != count:
            raise UserError(
                f"{option} {text}: step {step:g} gives repeated coordinates (grid values are rounded to "
                f"{GRID_DECIMALS} decimals); expected a step that gives distinct values"
            )
        ends = [start, stop]
    elif re.fullmatch(rf"\s*{NUMBER}\s*(,\s*{NUMBER}\s*)*", s, re.ASCII):
        values = np.array([float(x) for x in s.split(",")])
        if len(set(values.tolist())) != len(values):
            raise UserError(f"{option} {text}: repeated value; expected distinct values")
    else:
        raise UserError(f"{option} {text!r}: expected {form}")
    if not np.all(np.isfinite(values)):
        raise UserError(f"{option} {text}: expected finite numbers")
    rng = []
    if lo is not None:
        rng.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        rng.append(f"<= {hi:g}")
    for v in [*ends, *values]:
        if (lo is not None and (v < lo or (lo_open and v == lo))) or (hi is not None and v > hi):
            raise UserError(
                f"{option} {text}: {v:g}{unit} is out of range; expected values {' and '.join(rng)}"
            )
    for v in values:
        if integer and v != math.floor(v):
            raise UserError(f"{option} {text}: {v:g} is not an integer")
    return values.astype(int) if integer else values


def parse_failed(specs: Sequence[str], n_min: int) -> Any:
    """The ``failed`` keyword of study.plan from ``--failed`` values (``none``, ``3``, ``1,4``
    numbered from 1, ``any1``, ``any2``): None, one 0-based set, or a list (an axis)."""
    items: list = []
    for spec in specs:
        s = spec.strip().lower()
        if s == "none":
            item: Any = []
        elif re.fullmatch(r"any[12]", s):
            if int(s[3]) >= n_min:
                raise UserError(f"--failed {spec}: needs more than {s[3]} rotors (the grid has n = {n_min})")
            item = s
        elif re.fullmatch(r"\d+(\s*,\s*\d+)*", s):
            idx = [int(x) for x in s.split(",")]
            bad = [i for i in idx if not 1 <= i <= n_min]
            if bad:
                raise UserError(f"--failed {spec}: rotor {bad[0]} out of range; expected rotors 1..{n_min}")
            if len(set(idx)) != len(idx):
                raise UserError(f"--failed {spec}: repeated rotor; expected distinct rotors")
            if len(idx) >= n_min:
                raise UserError(f"--failed {spec}: every rotor off; expected at least one working rotor")
            item = sorted(i - 1 for i in idx)
        else:
            raise UserError(
                f"--failed {spec!r}: expected none, a rotor list like 1 or 1,4 (numbered from 1), "
                "any1 or any2"
            )
        if item not in items:
            items.append(item)
    if not items:
        return None
    return items[0] if len(items) == 1 and isinstance(items[0], list) else items


def range_values(text: str | None, option: str, **limits: Any) -> Any:
    """None, one value (fixed) or a list (an axis) of a range option."""
    if text is None:
        return None
    v = parse_values(text, option, **limits)
    return v[0].item() if len(v) == 1 else v.tolist()
