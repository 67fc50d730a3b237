"""How user mistakes reach the terminal (one line on stderr, exit code 2) and how signals end a
command (SIGINT exit code 130, SIGTERM 143; docs/model.md section 11)."""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
from collections.abc import Iterator

import click

EXIT_USAGE = 2
EXIT_SIGINT = 128 + signal.SIGINT
EXIT_SIGTERM = 128 + signal.SIGTERM


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that every cleanup and every "interrupted" path runs."""


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated()


@contextlib.contextmanager
def terminate_raises() -> Iterator[None]:
    """SIGTERM raises Terminated inside the block (the previous handler is restored after it);
    only the main thread can install handlers, elsewhere the block runs unchanged."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous if previous is not None else signal.SIG_DFL)


def interrupted_exit(e: KeyboardInterrupt, detail: str = "") -> None:
    """Print ``gtmr: interrupted<detail>`` (``terminated`` for SIGTERM) and exit 130 or 143."""
    terminated = isinstance(e, Terminated)
    click.echo(f"gtmr: {'terminated' if terminated else 'interrupted'}{detail}", err=True)
    sys.exit(EXIT_SIGTERM if terminated else EXIT_SIGINT)


class UserError(click.ClickException):
    """A mistake in the user's input (file, option combination, value); exit code 2."""

    exit_code = EXIT_USAGE


def one_line(message: str) -> str:
    """Collapse a message to a single line."""
    return " ".join(str(message).split())


def fail(message: str) -> None:
    """Print ``gtmr: error: <message>`` on stderr and exit with code 2."""
    click.echo(f"gtmr: error: {one_line(message)}", err=True)
    sys.exit(EXIT_USAGE)


@contextlib.contextmanager
def naming(option: str) -> Iterator[None]:
    """Turn the library's ValueError about a value into a UserError naming the option it came
    from: ``--out x.txt: unknown extension ...``."""
    try:
        yield
    except ValueError as e:
        raise UserError(f"{option} {e}") from None


# The command-line options of the library's field names (GtmrSpec, Platform).
FIELD_OPTIONS = {
    "thrust_to_weight": "--twr",
    "mass": "--mass",
    "u_max": "--umax",
    "c_f": "--cf",
    "kappa": "--kappa",
    "arm_length": "--arm",
}


@contextlib.contextmanager
def fields_named() -> Iterator[None]:
    """Turn the library's ValueError about a field (``thrust_to_weight = 5e-324: expected ...``)
    into a UserError naming its option (``--twr 5e-324: expected ...``); others pass."""
    try:
        yield
    except ValueError as e:
        field, sep, rest = str(e).partition(" = ")
        if sep and field in FIELD_OPTIONS:
            raise UserError(f"{FIELD_OPTIONS[field]} {rest}") from None
        raise
