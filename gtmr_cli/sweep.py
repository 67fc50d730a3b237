"""``gtmr sweep``: every metric of the static analysis over the (alpha, beta) design space -
and over rotor counts, arm lengths, drag coefficients, thrust-to-weight ratios and failure
sets - on all local cores or on Dask. The options become a ``gtmr_core.study`` plan; this
module parses them, shows progress, writes the file and heat maps and prints the summary."""

from __future__ import annotations

import contextlib
import importlib
import math
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import click
import gtmr_core
import numpy as np
from gtmr_core import io, study

from gtmr_cli.errors import UserError, naming
from gtmr_cli.options import POSITIVE, core_range, dataset_output, parse_failed, parse_values, range_values
from gtmr_cli.progress import ProgressBar

MAX_HEATMAPS = 2000


def build_plan(*, platform_file: str | None, rotors: str | None, alpha: str | None, beta: str | None,
               arm: str | None, kappa: str | None, twr: str | None, cf: float | None, umax: float | None,
               mass: float | None, failed: Sequence[str], metrics: Sequence[str],
               chunk_rows: int = 0) -> study.SweepPlan:
    """The study plan the command-line options describe; UserError for any bad or conflicting input."""
    names = []
    for m in metrics:
        with naming("--metric"):
            names.append(study.resolve_metric(m))
    if twr is not None and mass is not None:
        raise UserError("--twr and --mass are mutually exclusive; give one of them")
    fixed: dict = {}
    if platform_file is not None:
        if rotors is not None:
            raise UserError("--platform and --rotors are mutually exclusive; give one of them")
        with naming("--platform"):
            table = io.gtmr_parameters(platform_file)  # validates the whole file
        name = Path(platform_file).stem
        if table is None:
            for opt, val in (("--alpha", alpha), ("--beta", beta), ("--arm", arm), ("--kappa", kappa),
                             ("--cf", cf), ("--umax", umax)):
                if val is not None:
                    raise UserError(f"{opt} needs a GTMR: {platform_file} gives a fixed rotor geometry "
                                    "([[rotors]] or PX4); only --twr, --mass and --failed vary it")
            with naming("--platform"):
                platform = io.load_platform(platform_file)
            return study.plan(platform=platform, mass=mass, metrics=names or None, chunk=chunk_rows, name=name,
                              thrust_to_weight=range_values(twr, "--twr", lo=0.0, lo_open=True),
                              failed=parse_failed(failed, platform.n))
        n: Any = table.pop("n")
        table.pop("alpha")
        table.pop("beta")
        fixed = table
        n_min = n
    else:
        if rotors is None:
            raise UserError("missing --rotors N (or --platform FILE)")
        n = range_values(rotors, "--rotors", lo=1, hi=64, integer=True)
        n_min = min(n) if isinstance(n, list) else n
        name = f"n{n}" if not isinstance(n, list) else f"n{min(n)}-{max(n)}"
    for key, value in (("c_f", cf), ("u_max", umax), ("mass", mass)):
        if value is not None:
            fixed[key] = float(value)
    for opt, text, key, lo_open in (("--arm", arm, "arm_length", False), ("--kappa", kappa, "kappa", False),
                                    ("--twr", twr, "thrust_to_weight", True)):
        if text is not None:
            fixed[key] = range_values(text, opt, lo=0.0, lo_open=lo_open)
    if "mass" in fixed and mass is not None:
        fixed.pop("thrust_to_weight", None)  # the command line overrides the file
    elif twr is not None:
        fixed.pop("mass", None)
    angles = [None if text is None else np.radians(parse_values(text, opt, lo=-180, hi=180, unit=" deg"))
              for opt, text in (("--alpha", alpha), ("--beta", beta))]
    return study.plan(n, *angles, names or None, failed=parse_failed(failed, n_min), chunk=chunk_rows, name=name,
                      **fixed)


def _coord_text(v: Any) -> str:
    return str(v) if isinstance(v, (str, np.str_)) else f"{float(v):g}"


def peak_summary(ds: Any) -> list:
    """Lines: where each metric peaks (first maximum), and the hoverable share of the grid."""
    dims = list(ds.sizes)
    width = max([len(n) for n in ds.data_vars] + [6])
    lines = [f"  {'metric':<{width}}  {'max':>12}  {'at ' + ', '.join(dims):<28}  unit"]
    for name, var in ds.data_vars.items():
        v = np.asarray(var.values, dtype=float)
        if gtmr_core.metric_info(name).kind == "flag":
            share = np.nanmean(v) * 100 if np.isfinite(v).any() else float("nan")
            lines.append(f"  {name:<{width}}  {share:>11.4g}%  {'(share of the grid with 1)':<28}  flag")
        elif not np.isfinite(v).any():
            lines.append(f"  {name:<{width}}  {'-':>12}  {'(undefined everywhere)':<28}  {var.attrs.get('units', '')}")
        else:
            idx = np.unravel_index(int(np.nanargmax(v)), v.shape)
            at = ", ".join(_coord_text(ds[d].values[i]) for d, i in zip(dims, idx))
            lines.append(f"  {name:<{width}}  {np.nanmax(v):>12.6g}  {at:<28}  {var.attrs.get('units', '')}")
    for flag, what in (("level_hover", "level hover"), ("hoverable", "statically hoverable")):
        if flag in ds:
            lines.append(f"{what}: {100 * float(np.mean(ds[flag].values)):.4g} % of the grid")
    return lines


def _grid_text(plan: study.SweepPlan) -> str:
    parts = []
    for d, v in plan.coords().items():
        if d in ("alpha", "beta") and len(v) > 2:
            step = v[1] - v[0]
            uniform = np.allclose(np.diff(v), step)
            parts.append(f"{d} {v[0]:g}..{v[-1]:g}" + (f" step {step:g}" if uniform else "") + " deg")
        else:
            parts.append(f"{d} {', '.join(_coord_text(x) for x in v)}")
    return "; ".join(parts)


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


@click.command(epilog="""\b
Examples:
  gtmr sweep --rotors 6
  gtmr sweep --rotors 8 --metric force_volume --metric z0_volume --out octo.nc
  gtmr sweep --rotors 6 --alpha 0:90:0.5 --beta -30:30:0.5 --metric tilt_omni --plots figs/
  gtmr sweep --rotors 4,6,8 --twr 1.5:3:0.5 --metric hover_volume --out study.zarr --workers 4
  gtmr sweep --platform examples/hexa_tilted.toml --failed any1 --metric z0_volume --out fail.nc
  gtmr sweep --rotors 6 --scheduler tcp://10.0.0.5:8786 --out big.nc --resume
""")
@click.option("--rotors", "-n", default=None, metavar="N",
              help="GTMR rotor count; a list 4,6,8 or range 4:8:2 makes it an axis.")
@click.option("--platform", "platform_file", type=click.Path(dir_okay=False), default=None,
              help="Platform file with the fixed parameters (a [gtmr] table: alpha/beta are swept; "
                   "a fixed rotor geometry: only --twr/--failed).")
@click.option("--alpha", default=None, metavar="RANGE",
              help="Sideways tilt [deg]: START:STOP:STEP, X,Y,... or X.  [default: -90:90:1]")
@click.option("--beta", default=None, metavar="RANGE", help="Inward/outward tilt [deg].  [default: -90:90:1]")
@click.option("--metric", "metrics", multiple=True, metavar="NAME",
              help=f"Metric to evaluate (repeatable): {', '.join(gtmr_core.METRICS)}.  [default: every metric]")
@click.option("--arm", default=None, metavar="RANGE", help="Arm length [m] (value or range).  [default: 1]")
@click.option("--kappa", default=None, metavar="RANGE",
              help="Drag coefficient kappa [N m per unit input] (value or range).  [default: 0]")
@click.option("--twr", default=None, metavar="RANGE", help="Thrust-to-weight ratio (value or range).  [default: 2]")
@click.option("--cf", type=POSITIVE, default=None, help="Thrust coefficient c_f.  [default: 1]")
@click.option("--umax", type=POSITIVE, default=None, help="Input bound u_max.  [default: 1]")
@click.option("--mass", type=POSITIVE, default=None, help="Mass [kg] (f_h = m g, instead of --twr).")
@click.option("--failed", multiple=True, metavar="SET",
              help="Rotors off, numbered from 1: none, 3, 1,4, any1 (every single failure), any2; "
                   "repeat for a failure-set axis.")
@click.option("--out", "out", type=click.Path(), default=None,
              help="Output file: .nc (NetCDF, default), .csv or .zarr.  [default: gtmr_sweep_<name>.nc]")
@click.option("--plots", type=click.Path(file_okay=False), default=None,
              help="Directory for the heat maps.  [default: <out>_plots]")
@click.option("--no-plots", is_flag=True, help="Do not draw heat maps.")
@click.option("--format", "plot_format", type=click.Choice(["png", "svg", "pdf"]), default="png",
              show_default=True, help="Heat map file format.")
@click.option("--workers", type=click.IntRange(1, 1024), default=None,
              help="Run on a local Dask cluster of N worker processes (optional group dask).")
@click.option("--scheduler", default=None, metavar="ADDRESS", help="Run on the Dask cluster at tcp://HOST:PORT.")
@click.option("--threads", type=core_range(gtmr_core.sweep_option_limits()["threads"]), default=0,
              help="C++ threads per process (0: all cores; 1 per Dask task unless given).")
@click.option("--chunk", "chunk_rows", type=click.IntRange(0, 10**9), default=0,
              help="Rows of the grid (all beta values of one alpha) per chunk; 0: about 2048 points.")
@click.option("--resume", is_flag=True, help="Keep the finished chunks of an interrupted run of the same sweep.")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar and no summary.")
def sweep(rotors, platform_file, alpha, beta, metrics, arm, kappa, twr, cf, umax, mass, failed, out, plots,
          no_plots, plot_format, workers, scheduler, threads, chunk_rows, resume, quiet):
    """Map metrics of the static analysis over a design-space grid.

    `gtmr sweep --rotors 6` evaluates every metric over alpha, beta in
    [-90, 90] deg (1 deg steps) for the normalised hexarotor of docs/model.md
    section 8.1 on all cores, writes gtmr_sweep_n6.nc and one heat map per
    metric, and prints where each metric peaks. Angles are in degrees in the
    file, flags 0/1, NaN where undefined; every variable records its units.
    """
    if workers is not None and scheduler is not None:
        raise UserError("--workers and --scheduler are mutually exclusive (--workers starts a local cluster)")
    if no_plots and plots is not None:
        raise UserError("--plots and --no-plots are mutually exclusive")
    plan = build_plan(platform_file=platform_file, rotors=rotors, alpha=alpha, beta=beta, arm=arm, kappa=kappa,
                      twr=twr, cf=cf, umax=umax, mass=mass, failed=failed, metrics=metrics, chunk_rows=chunk_rows)
    out_path = dataset_output(out) if out is not None else Path(f"gtmr_sweep_{plan.name}.nc")
    fmt = io.dataset_format(out_path)
    plot_dir = None
    if not no_plots:
        plot_dir = Path(plots) if plots is not None else out_path.with_name(out_path.stem + "_plots")
        parent = plot_dir.parent if str(plot_dir.parent) else Path(".")
        if not parent.is_dir():
            raise UserError(f"--plots {plot_dir}: directory {parent} does not exist")
        if plot_dir.exists() and not plot_dir.is_dir():
            raise UserError(f"--plots {plot_dir}: exists and is not a directory")
    store = plan.store(out_path.with_name(out_path.name + ".partial"))
    if resume:
        with naming("--resume"):
            store.check_resumable()
    elif store.exists() and not quiet:
        click.echo(f"gtmr: note: discarding the partial results in {store.directory} "
                   "(rerun with --resume to continue an interrupted sweep)", err=True)
    # xarray imports dask when it is installed (duck-array checks; writing NetCDF looks for a
    # dask.distributed scheduler), the largest part of the import time: import the writers and
    # matplotlib while the engine runs (a module of a missing optional group is skipped).
    warm = _prewarm(["xarray", "dask.array", "dask.distributed", "netCDF4" if fmt == "NetCDF" else "zarr"]
                    + (["gtmr_core.plot"] if plot_dir is not None else []))
    with contextlib.ExitStack() as stack:
        client = None
        if workers is not None or scheduler is not None:
            with naming("--scheduler") if scheduler is not None else contextlib.nullcontext():
                client = stack.enter_context(study.dask_client(workers, scheduler, threads or 1))
        label = f"sweep {plan.name} ({' x '.join(map(str, plan.shape))})"
        bar = stack.enter_context(contextlib.closing(ProgressBar(plan.size, label, quiet)))
        try:
            run = plan.run(threads=threads, scheduler=client, store=store, resume=resume, progress=bar)
        except KeyboardInterrupt:
            bar.close()
            kept = len(store.finished(plan.chunks())) if store.exists() else 0
            click.echo(f"gtmr: interrupted; {kept} of {len(plan.chunks())} chunks kept in {store.directory} "
                       "(rerun the same command with --resume to finish)", err=True)
            sys.exit(130)
    if client is not None:
        run.backend += f" ({scheduler or 'local cluster'})"
    warm.join()
    ds = plan.dataset(run.values)
    t_write = time.perf_counter()
    io.write_dataset(out_path, ds)
    store.remove()
    t_write = time.perf_counter() - t_write
    figures: list = []
    if plot_dir is not None:
        figures = _heatmaps(ds, plot_dir, plot_format, quiet)
    if quiet:
        return
    rate = run.computed_points / run.seconds if run.seconds > 0 else math.inf
    metrics_text = f"{len(plan.metrics)} metric{'s' if len(plan.metrics) != 1 else ''}"
    click.echo(f"gtmr sweep {plan.name}: {plan.size} points ({_grid_text(plan)}), {metrics_text}, "
               f"{run.seconds:.2f} s ({rate:.0f} points/s, {run.backend})"
               + (f", {run.resumed_chunks} of {run.chunks} chunks resumed" if run.resumed_chunks else ""))
    for line in peak_summary(ds):
        click.echo(line)
    click.echo(f"wrote {out_path} ({fmt}, {t_write:.2f} s)")
    if figures:
        from gtmr_core.plot import layout

        kind = "heat map" if layout(ds)[0] == "heatmap" else "figure"
        click.echo(f"wrote {len(figures)} {kind}{'s' if len(figures) != 1 else ''} to {plot_dir}/")


def _heatmaps(ds: Any, plot_dir: Path, plot_format: str, quiet: bool) -> list:
    """The heat maps of a sweep (at most MAX_HEATMAPS) with a progress bar."""
    from gtmr_core import plot

    count = len(plot.heatmap_jobs(ds))
    if count > MAX_HEATMAPS:
        click.echo(f"gtmr: note: {count} heat maps requested; drawing the first {MAX_HEATMAPS}", err=True)
    with contextlib.closing(ProgressBar(min(count, MAX_HEATMAPS), "heat maps", quiet or count <= 4)) as bar:
        return plot.write_heatmaps(ds, plot_dir, fmt=plot_format, max_files=MAX_HEATMAPS, progress=bar)
