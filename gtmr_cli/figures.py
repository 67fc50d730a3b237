"""``gtmr figures``: regenerate every figure of thesis chapter 3 and an index.html
(gtmr_core.figures draws them)."""

from __future__ import annotations

import time

import click
import gtmr_core
from gtmr_core import figures as thesis

from gtmr_cli.errors import naming
from gtmr_cli.options import CheckedFloat, core_range
from gtmr_cli.outputs import output_directory
from gtmr_cli.progress import LabelledBars


@click.command(
    epilog="""\b
Examples:
  gtmr figures --out thesis_figures/
  gtmr figures --out figs/ --format svg --step 0.5
"""
)
@click.option(
    "--out",
    "out_dir",
    type=click.Path(file_okay=False),
    default="gtmr_figures",
    show_default=True,
    help="Directory for the figures and index.html (created if missing).",
)
@click.option(
    "--step",
    type=CheckedFloat(0.05, 30.0),
    default=1.0,
    show_default=True,
    help="Grid step of the heat maps [deg].",
)
@click.option(
    "--format",
    "fmt",
    type=click.Choice(["png", "svg", "pdf"]),
    default="png",
    show_default=True,
    help="Figure file format.",
)
@click.option("--only", multiple=True, metavar="NAME", help="Only this figure (file stem; repeatable).")
@click.option(
    "--threads",
    type=core_range(gtmr_core.sweep_option_limits()["threads"]),
    default=0,
    help="C++ threads (0: all cores).",
)
@click.option("--quiet", "-q", is_flag=True, help="No progress bars and no summary.")
def figures(out_dir, step, fmt, only, threads, quiet):
    """Regenerate every figure of thesis chapter 3 (heat maps and 3-D polytopes)
    and an index.html with one caption each, the parameters used and the
    thesis figure it reproduces."""
    d = output_directory(out_dir, "--out")
    with naming("--only"):
        thesis.select(only)
    t0 = time.perf_counter()
    bars = LabelledBars(quiet)
    try:
        written = thesis.write_figures(d, step=step, fmt=fmt, threads=threads, only=list(only), progress=bars)
    finally:
        bars.close()
    if not quiet:
        click.echo(f"wrote {len(written)} figures and {d / 'index.html'} in {time.perf_counter() - t0:.1f} s")
