"""Progress bars on stderr for the library's progress(done, total) callbacks."""

from __future__ import annotations

import sys
from typing import Any


class ProgressBar:
    """A click progress bar on stderr (nothing with quiet=True); update_to(done) moves it."""

    def __init__(self, total: int, label: str, quiet: bool = False, show_eta: bool = True):
        import click

        self.total, self.pos, self.quiet = total, 0, quiet
        self._bar = None
        if not quiet:
            self._bar = click.progressbar(
                length=total, label=label, file=sys.stderr, show_pos=True, show_eta=show_eta, width=32
            )
            self._bar.__enter__()

    def update_to(self, done: int, total: int | None = None) -> None:
        done = min(done, self.total)
        if self._bar is not None and done > self.pos:
            self._bar.update(done - self.pos)
        self.pos = max(self.pos, done)

    __call__ = update_to

    def close(self) -> None:
        if self._bar is not None:
            self._bar.__exit__(None, None, None)
            self._bar = None


class LabelledBars:
    """progress(label, done, total) for the library: one bar per label, each closed when the next
    label starts (or on close)."""

    def __init__(self, quiet: bool = False):
        self.quiet = quiet
        self.label: str | None = None
        self.bar: ProgressBar | None = None

    def __call__(self, label: str, done: int, total: int) -> Any:
        if label != self.label:
            self.close()
            self.label, self.bar = label, ProgressBar(total, label, self.quiet)
        assert self.bar is not None
        self.bar.update_to(done)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None
