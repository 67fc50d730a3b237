"""How user mistakes reach the terminal: one line on stderr, exit code 2."""

from __future__ import annotations

import contextlib
import sys
from collections.abc import Iterator

import click

EXIT_USAGE = 2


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
