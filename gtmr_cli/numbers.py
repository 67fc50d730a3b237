"""Plain numbers on the command line: click parameter types that read only plain ASCII
decimals (no digit separators such as 3_5, no full-width or Arabic digits, which float() and
int() accept) and reject NaN and out-of-range values with a message naming the option."""

from __future__ import annotations

import math
import re
from typing import Any

import click

MAX_VALUES = 1_000_000  # values per axis of a range
GRID_DECIMALS = 10  # range coordinates are rounded to this many decimals
# Plain ASCII decimals only: no digit separators (3_5), no full-width or Arabic digits.
NUMBER = r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
_SPECIAL = r"[-+]?(?:inf|infinity|nan)"
_INTEGER = r"[-+]?[0-9]+"


def plain_number(text: str, specials: bool = False) -> float | None:
    """The float of a plain ASCII decimal (``inf``/``nan`` too when ``specials``); None otherwise."""
    s = text.strip()
    if re.fullmatch(NUMBER, s, re.ASCII) or (specials and re.fullmatch(_SPECIAL, s, re.IGNORECASE)):
        return float(s)
    return None


class StrictIntRange(click.IntRange):
    """click.IntRange that reads only plain ASCII integers (int() also takes 1_2 and full-width digits)."""

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        if isinstance(value, str):
            if not value.strip():
                self.fail(f"empty value; expected {self._describe_range()}", param, ctx)
            if not re.fullmatch(_INTEGER, value.strip(), re.ASCII):
                self.fail(f"{value!r} is not a plain integer; expected {self._describe_range()}", param, ctx)
            value = int(value.strip())
        return super().convert(value, param, ctx)


class CheckedFloat(click.ParamType):
    """A finite float in [lo, hi] (bounds optional, open or closed)."""

    name = "float"

    def __init__(
        self,
        lo: float | None = None,
        hi: float | None = None,
        lo_open: bool = False,
        hi_open: bool = False,
        what: str = "a finite number",
    ):
        self.lo, self.hi, self.lo_open, self.hi_open, self.what = lo, hi, lo_open, hi_open, what

    def describe(self) -> str:
        parts = []
        if self.lo is not None:
            parts.append(f"{'>' if self.lo_open else '>='} {self.lo:g}")
        if self.hi is not None:
            parts.append(f"{'<' if self.hi_open else '<='} {self.hi:g}")
        return "a finite number" + (" " + " and ".join(parts) if parts else "")

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> float:
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            x = float(value) if isinstance(value, float) or abs(value) < 2**1023 else math.inf
        else:
            x = plain_number(value, specials=True) if isinstance(value, str) else None
            if isinstance(value, str) and not value.strip():
                self.fail(f"empty value; expected {self.describe()}", param, ctx)
            if x is None:
                self.fail(f"{value!r} is not a plain decimal number; expected {self.describe()}", param, ctx)
        if not math.isfinite(x):
            self.fail(f"{value!r} is not finite; expected {self.describe()}", param, ctx)
        if self.lo is not None and (x < self.lo or (self.lo_open and x == self.lo)):
            self.fail(f"{x:g} is out of range; expected {self.describe()}", param, ctx)
        if self.hi is not None and (x > self.hi or (self.hi_open and x == self.hi)):
            self.fail(f"{x:g} is out of range; expected {self.describe()}", param, ctx)
        return x
