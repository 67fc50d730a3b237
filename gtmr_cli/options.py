"""Click parameter types that reject NaN and out-of-range values with a message
naming the option, and the platform options shared by every command."""

from __future__ import annotations

import math
from typing import Any, Callable

import click


class CheckedFloat(click.ParamType):
    """A finite float in [lo, hi] (bounds optional, open or closed)."""

    name = "float"

    def __init__(self, lo: float | None = None, hi: float | None = None,
                 lo_open: bool = False, hi_open: bool = False, what: str = "a finite number"):
        self.lo, self.hi, self.lo_open, self.hi_open, self.what = lo, hi, lo_open, hi_open, what

    def describe(self) -> str:
        parts = []
        if self.lo is not None:
            parts.append(f"{'>' if self.lo_open else '>='} {self.lo:g}")
        if self.hi is not None:
            parts.append(f"{'<' if self.hi_open else '<='} {self.hi:g}")
        return "a finite number" + (" " + " and ".join(parts) if parts else "")

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        if isinstance(value, float) and math.isfinite(value):
            x = value
        else:
            try:
                x = float(value)
            except (TypeError, ValueError):
                self.fail(f"{value!r} is not a number; expected {self.describe()}", param, ctx)
        if not math.isfinite(x):
            self.fail(f"{value!r} is not finite; expected {self.describe()}", param, ctx)
        if self.lo is not None and (x < self.lo or (self.lo_open and x == self.lo)):
            self.fail(f"{x:g} is out of range; expected {self.describe()}", param, ctx)
        if self.hi is not None and (x > self.hi or (self.hi_open and x == self.hi)):
            self.fail(f"{x:g} is out of range; expected {self.describe()}", param, ctx)
        return x


ANGLE = CheckedFloat(-180.0, 180.0)
POSITIVE = CheckedFloat(0.0, None, lo_open=True)
NONNEGATIVE = CheckedFloat(0.0, None)
FINITE = CheckedFloat()


def platform_options(func: Callable) -> Callable:
    """The options that describe a platform: a GTMR by parameters or a file."""
    opts = [
        click.option("--platform", "platform_file", type=click.Path(dir_okay=False),
                     help="Platform file: gtmr TOML or PX4 multirotor geometry TOML."),
        click.option("--rotors", "-n", type=click.IntRange(1, 64), default=None,
                     help="GTMR rotor count n (1..64)."),
        click.option("--alpha", type=ANGLE, default=0.0, show_default=True,
                     help="Sideways tilt alpha [deg], alternating sign."),
        click.option("--beta", type=ANGLE, default=0.0, show_default=True,
                     help="Inward/outward tilt beta [deg]."),
        click.option("--arm", type=NONNEGATIVE, default=1.0, show_default=True, help="Arm length l [m]."),
        click.option("--cf", type=POSITIVE, default=1.0, show_default=True,
                     help="Thrust coefficient c_f [N per unit input]."),
        click.option("--kappa", type=NONNEGATIVE, default=0.0, show_default=True,
                     help="Drag coefficient kappa [N m per unit input] (kappa/c_f is the drag-to-thrust ratio [m])."),
        click.option("--umax", type=POSITIVE, default=1.0, show_default=True,
                     help="Input bound u_max [unit input]."),
        click.option("--twr", type=POSITIVE, default=None,
                     help="Thrust-to-weight ratio: f_h = n c_f u_max / twr [default: 2]."),
        click.option("--mass", type=POSITIVE, default=None, help="Mass [kg]: f_h = m g (instead of --twr)."),
    ]
    for opt in reversed(opts):
        func = opt(func)
    return func
