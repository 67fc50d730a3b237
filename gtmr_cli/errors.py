"""How user mistakes reach the terminal: one line on stderr, exit code 2."""

from __future__ import annotations

import sys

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
