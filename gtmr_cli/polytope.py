"""``gtmr polytope``: 3-D figures of the force zonotope and the zero-moment polytope Z0 with
the hover plane and sphere (thesis figures 3.4a, 3.6, 3.8, 3.9, 3.15, 3.16), and the tilt
curve as a polar plot (gtmr_core.plot)."""

from __future__ import annotations

import os

import click
from gtmr_core import io

from gtmr_cli.errors import UserError
from gtmr_cli.options import platform_from_options, platform_options
from gtmr_cli.outputs import figure_output


@click.command(
    epilog="""\b
Examples:
  gtmr polytope --rotors 6 --alpha 35 --beta 10 --out fig.png
  gtmr polytope --rotors 6 --alpha 35 --beta 10 --out fig.svg --tilt-out polar.png
  gtmr polytope --platform examples/hexa_tilted.toml --out hexa.pdf
"""
)
@platform_options
@click.option(
    "--out",
    type=str,
    default="polytope.png",
    show_default=True,
    help="3-D figure (PNG, SVG, PDF or JPEG): zonotope with Z0, Z0 with the hover plane, Z0 with the "
    "sphere cap.",
)
@click.option(
    "--tilt-out", type=str, default=None, help="Polar plot of the tilt curve (PNG, SVG, PDF or JPEG)."
)
def polytope(platform_file, rotors, alpha, beta, arm, cf, kappa, umax, twr, mass, out, tilt_out):
    """Draw the force zonotope and the zero-moment polytope Z0 in 3-D with the
    hover plane and the hover sphere cap; optionally the tilt curve."""
    out_path = figure_output(out, "--out")
    tilt_path = figure_output(tilt_out, "--tilt-out") if tilt_out else None
    if tilt_path is not None and os.path.realpath(tilt_path) == os.path.realpath(out_path):
        raise UserError(f"--tilt-out {tilt_out}: the same file as --out; give another name")
    platform = platform_from_options(platform_file, rotors, alpha, beta, arm, cf, kappa, umax, twr, mass)
    from gtmr_core import plot

    title = f"{platform.n} rotors" + (
        f", alpha = {alpha:g} deg, beta = {beta:g} deg" if platform_file is None else ""
    )
    with io.staged_outputs() as staged:  # both figures or neither
        plot.save(plot.polytope_panels(platform, title=title), out_path, staged)
        if tilt_path:
            plot.save(plot.tilt_curve(platform, title=title), tilt_path, staged)
    click.echo(f"wrote {out_path}")
    if tilt_path:
        click.echo(f"wrote {tilt_path}")
