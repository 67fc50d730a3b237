"""A test hook: hold a command at a named point until it is signalled.

With ``GTMR_HOLD=<point>:<count>`` in the environment, the count-th pass through
``point(<point>)`` prints ``gtmr: holding at <point> <count>`` on stderr and waits there until
a signal ends the wait (SIGINT and SIGTERM raise as their handlers say, SIGKILL ends the
process). Tests interrupt commands at these points, so that a signal always lands mid-run
however fast the machine, and wait for the line (or the files written so far) instead of on
a timer. The points: ``chunk`` (a sweep chunk computed and stored), ``heatmap`` (a heat map
drawn), ``figure`` (a thesis figure drawn), ``case`` (a batch case flown).
"""

from __future__ import annotations

import os
import sys
import time

ENV = "GTMR_HOLD"
POINTS = ("chunk", "heatmap", "figure", "case")
_passes: dict = {}


def _target() -> tuple | None:
    text = os.environ.get(ENV, "").strip()
    if not text:
        return None
    name, _, count = text.partition(":")
    if name not in POINTS or not count.isdigit() or int(count) < 1:
        raise ValueError(
            f"{ENV}={text!r}: expected POINT:COUNT, POINT one of {', '.join(POINTS)}, COUNT >= 1"
        )
    return name, int(count)


def point(name: str) -> None:
    """One pass through point `name`: holds at the pass GTMR_HOLD names, else returns at once."""
    target = _target()
    if target is None or target[0] != name:
        return
    _passes[name] = _passes.get(name, 0) + 1
    if _passes[name] != target[1]:
        return
    sys.stderr.write(f"gtmr: holding at {name} {target[1]}\n")
    sys.stderr.flush()
    while True:
        time.sleep(0.05)
