"""``gtmr sweep``: every metric of the static analysis over the (alpha, beta) design space -
and over rotor counts, arm lengths, drag coefficients, thrust-to-weight ratios and failure
sets - on all local cores or on Dask. The options become a ``gtmr_core.study`` plan; this
module parses them, shows progress, writes the file and heat maps and prints the summary."""

from __future__ import annotations

import contextlib
import importlib
import math
import threading
import time
from pathlib import Path
from typing import Any

import click
import gtmr_core
from gtmr_core import io, study

from gtmr_cli.errors import UserError, interrupted_exit, naming
from gtmr_cli.options import POSITIVE, StrictIntRange, core_range, with_options
from gtmr_cli.outputs import dataset_output, output_directory
from gtmr_cli.progress import ProgressBar
from gtmr_cli.report_format import grid_text, peak_summary
from gtmr_cli.sweep_plan import SWEEP_MAX_ROTORS, build_plan

MAX_HEATMAPS = 2000
LIMITS = gtmr_core.sweep_option_limits()
PLATFORM_HELP = (
    "Platform file with the fixed parameters (a [gtmr] table: alpha/beta are swept; "
    "a fixed rotor geometry: only --twr/--failed)."
)
METRIC_HELP = f"Metric to evaluate (repeatable): {', '.join(gtmr_core.METRICS)}.  [default: every metric]"
FAILED_HELP = (
    "Rotors off, numbered from 1: none, 3, 1,4, any1 (every single failure), any2; "
    "repeat for a failure-set axis."
)
ALPHA_HELP = "Sideways tilt [deg]: START:STOP:STEP, X,Y,... or X.  [default: -90:90:1]"
ROTORS_HELP = f"GTMR rotor count (1..{SWEEP_MAX_ROTORS}); a list 4,6,8 or range 4:8:2 is an axis."
FORMAT_HELP = "Heat map file format.  [default: png]"
THREADS_HELP = "C++ threads per process (0: all cores; 1 per Dask task unless given)."
CHUNK_HELP = "Rows of the grid (all beta values of one alpha) per chunk; 0: about 2048 points."
PLAN_OPTIONS = (
    "platform_file",
    "rotors",
    "alpha",
    "beta",
    "arm",
    "kappa",
    "twr",
    "cf",
    "umax",
    "mass",
    "failed",
)


def _prewarm(modules: list) -> threading.Thread:
    """Import modules on a background thread while the C++ engine (which releases the GIL) runs;
    failures surface at the real import later."""

    def work() -> None:
        for m in modules:
            try:
                importlib.import_module(m)
            except Exception:  # noqa: BLE001 - only a warm-up (e.g. an optional group not installed)
                continue

    t = threading.Thread(target=work, name="gtmr-prewarm", daemon=True)
    t.start()
    return t


@click.command(
    epilog="""\b
Examples:
  gtmr sweep --rotors 6
  gtmr sweep --rotors 8 --metric force_volume --metric z0_volume --out octo.nc
  gtmr sweep --rotors 6 --alpha 0:90:0.5 --beta -30:30:0.5 --metric tilt_omni --plots figs/
  gtmr sweep --rotors 4,6,8 --twr 1.5:3:0.5 --metric hover_volume --out study.zarr --workers 4
  gtmr sweep --platform examples/hexa_tilted.toml --failed any1 --metric z0_volume --out fail.nc
  gtmr sweep --rotors 6 --scheduler tcp://10.0.0.5:8786 --out big.nc --resume
"""
)
@with_options(
    [
        (
            ("--rotors", "-n"),
            {"metavar": "N", "help": ROTORS_HELP},
        ),
        (("--platform", "platform_file"), {"type": click.Path(dir_okay=False), "help": PLATFORM_HELP}),
        (("--alpha",), {"metavar": "RANGE", "help": ALPHA_HELP}),
        (("--beta",), {"metavar": "RANGE", "help": "Inward/outward tilt [deg].  [default: -90:90:1]"}),
        (("--metric", "metrics"), {"multiple": True, "metavar": "NAME", "help": METRIC_HELP}),
        (("--arm",), {"metavar": "RANGE", "help": "Arm length [m] (value or range).  [default: 1]"}),
        (("--kappa",), {"metavar": "RANGE", "help": "Drag coefficient [N m per unit input].  [default: 0]"}),
        (("--twr",), {"metavar": "RANGE", "help": "Thrust-to-weight ratio (value or range).  [default: 2]"}),
        (("--cf",), {"type": POSITIVE, "help": "Thrust coefficient c_f.  [default: 1]"}),
        (("--umax",), {"type": POSITIVE, "help": "Input bound u_max.  [default: 1]"}),
        (("--mass",), {"type": POSITIVE, "help": "Mass [kg] (f_h = m g, instead of --twr)."}),
        (("--failed",), {"multiple": True, "metavar": "SET", "help": FAILED_HELP}),
        (("--out",), {"type": click.Path(), "help": "Output file: .nc (NetCDF, default), .csv or .zarr."}),
        (
            ("--plots",),
            {"type": click.Path(file_okay=False), "help": "Heat map directory.  [default: <out>_plots]"},
        ),
        (("--no-plots",), {"is_flag": True, "help": "Do not draw heat maps."}),
        (
            ("--format", "plot_format"),
            {"type": click.Choice(["png", "svg", "pdf"]), "default": "png", "help": FORMAT_HELP},
        ),
        (
            ("--workers",),
            {
                "type": StrictIntRange(1, study.MAX_LOCAL_WORKERS),
                "help": f"Local Dask cluster of N processes, 1..{study.MAX_LOCAL_WORKERS} (group dask).",
            },
        ),
        (("--scheduler",), {"metavar": "ADDRESS", "help": "Run on the Dask cluster at tcp://HOST:PORT."}),
        (("--threads",), {"type": core_range(LIMITS["threads"]), "default": 0, "help": THREADS_HELP}),
        (("--chunk", "chunk_rows"), {"type": StrictIntRange(0, 10**9), "default": 0, "help": CHUNK_HELP}),
        (("--resume",), {"is_flag": True, "help": "Keep the finished chunks of an interrupted run."}),
        (("--quiet", "-q"), {"is_flag": True, "help": "No progress bar and no summary."}),
    ]
)
def sweep(**o: Any) -> None:
    """Map metrics of the static analysis over a design-space grid.

    `gtmr sweep --rotors 6` evaluates every metric over alpha, beta in
    [-90, 90] deg (1 deg steps) for the normalised hexarotor of docs/model.md
    section 8.1 on all cores, writes gtmr_sweep_n6.nc and one heat map per
    metric, and prints where each metric peaks. Angles are in degrees in the
    file, flags 0/1, NaN where undefined; every variable records its units.
    """
    workers, scheduler, plots, no_plots = o["workers"], o["scheduler"], o["plots"], o["no_plots"]
    if workers is not None and scheduler is not None:
        raise UserError("--workers and --scheduler are mutually exclusive (--workers starts a local cluster)")
    if no_plots and plots is not None:
        raise UserError("--plots and --no-plots are mutually exclusive")
    plan = build_plan(**{k: o[k] for k in PLAN_OPTIONS}, metrics=o["metrics"], chunk_rows=o["chunk_rows"])
    out_path = dataset_output(o["out"]) if o["out"] is not None else Path(f"gtmr_sweep_{plan.name}.nc")
    fmt = io.dataset_format(out_path)
    plot_dir = None
    if not no_plots:
        default_dir = str(out_path.with_name(out_path.stem + "_plots"))
        plot_dir = output_directory(plots if plots is not None else default_dir, "--plots")
        if plot_dir.resolve() == out_path.resolve():
            raise UserError(f"--plots {plot_dir}: the same path as --out; give another directory")
    store = plan.store(out_path.with_name(out_path.name + ".partial"))
    with contextlib.ExitStack() as held:
        with naming("--out"):
            held.enter_context(store.locked())  # one sweep per output, from the check to the cleanup
        _run(plan, store, out_path, fmt, plot_dir, o)


def _run(plan: study.SweepPlan, store: Any, out_path: Path, fmt: str, plot_dir: Path | None, o: dict) -> None:
    """Run the sweep with its store locked, write the file and heat maps, print the summary."""
    workers, scheduler, threads = o["workers"], o["scheduler"], o["threads"]
    quiet, resume = o["quiet"], o["resume"]
    if resume:
        with naming("--resume"):
            store.check_resumable()
    elif store.exists() and not quiet:
        click.echo(
            f"gtmr: note: discarding the partial results in {store.directory} "
            "(rerun with --resume to continue an interrupted sweep)",
            err=True,
        )
    # xarray imports dask when it is installed (duck-array checks; writing NetCDF looks for a
    # dask.distributed scheduler), the largest part of the import time: import the writers and
    # matplotlib while the engine runs (a module of a missing optional group is skipped).
    warm = _prewarm(
        ["xarray", "dask.array", "dask.distributed", "netCDF4" if fmt == "NetCDF" else "zarr"]
        + (["gtmr_core.plot"] if plot_dir is not None else [])
    )
    with contextlib.ExitStack() as stack:
        client = None
        if workers is not None or scheduler is not None:
            with naming("--scheduler") if scheduler is not None else contextlib.nullcontext():
                client = stack.enter_context(study.dask_client(workers, scheduler, threads or 1))
        label = f"sweep {plan.name} ({' x '.join(map(str, plan.shape))})"
        bar = stack.enter_context(contextlib.closing(ProgressBar(plan.size, label, quiet)))
        try:
            run = plan.run(threads=threads, scheduler=client, store=store, resume=resume, progress=bar)
        except KeyboardInterrupt as e:
            bar.close()
            _interrupted(e, plan, store)
    if client is not None:
        run.backend += f" ({scheduler or 'local cluster'})"
    warm.join()
    ds = plan.dataset(run.values)
    t_write = time.perf_counter()
    figures: list = []
    # The file and the heat maps replace earlier ones together; until then the store stays,
    # so an interrupted drawing costs a --resume that computes nothing.
    try:
        with io.staged_outputs() as staged:
            io.write_dataset(out_path, ds, staged)
            t_write = time.perf_counter() - t_write
            if plot_dir is not None:
                figures = _heatmaps(ds, plot_dir, o["plot_format"], quiet, staged)
    except KeyboardInterrupt as e:
        _interrupted(e, plan, store)
    store.remove()
    if quiet:
        return
    rate = run.computed_points / run.seconds if run.seconds > 0 else math.inf
    metrics_text = f"{len(plan.metrics)} metric{'s' if len(plan.metrics) != 1 else ''}"
    click.echo(
        f"gtmr sweep {plan.name}: {plan.size} points ({grid_text(plan)}), {metrics_text}, "
        f"{run.seconds:.2f} s ({rate:.0f} points/s, {run.backend})"
        + (f", {run.resumed_chunks} of {run.chunks} chunks resumed" if run.resumed_chunks else "")
    )
    for line in peak_summary(ds):
        click.echo(line)
    click.echo(f"wrote {out_path} ({fmt}, {t_write:.2f} s)")
    if figures:
        from gtmr_core.plot import layout

        kind = "heat map" if layout(ds)[0] == "heatmap" else "figure"
        click.echo(f"wrote {len(figures)} {kind}{'s' if len(figures) != 1 else ''} to {plot_dir}/")


def _interrupted(e: KeyboardInterrupt, plan: study.SweepPlan, store: Any) -> None:
    """Say what an interrupted sweep kept and exit 130 (SIGINT) or 143 (SIGTERM)."""
    kept = len(store.finished(plan.chunks())) if store.exists() else 0
    if kept:
        interrupted_exit(
            e,
            f"; {kept} of {len(plan.chunks())} chunks kept in {store.directory} "
            "(rerun the same command with --resume to finish)",
        )
    interrupted_exit(e, " before any chunk was finished")


def _heatmaps(ds: Any, plot_dir: Path, plot_format: str, quiet: bool, staged: io.StagedOutputs) -> list:
    """The heat maps of a sweep (at most MAX_HEATMAPS) with a progress bar, staged."""
    from gtmr_core import plot

    count = len(plot.heatmap_jobs(ds))
    if count > MAX_HEATMAPS:
        click.echo(f"gtmr: note: {count} heat maps requested; drawing the first {MAX_HEATMAPS}", err=True)
    with contextlib.closing(ProgressBar(min(count, MAX_HEATMAPS), "heat maps", quiet or count <= 4)) as bar:
        return plot.write_heatmaps(
            ds, plot_dir, fmt=plot_format, max_files=MAX_HEATMAPS, progress=bar, outputs=staged
        )
