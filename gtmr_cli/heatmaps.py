"""Heat maps of sweep metrics over (alpha, beta) with the level-hover boundary
as a black contour (thesis figures 3.4b, 3.5b, 3.7, 3.10, 3.11, 3.14, 3.19).

The boundary is the 0.5 contour of the ``level_hover`` flag when the sweep has
it; for an even-n GTMR without it, the closed form (3.9) cos(alpha) cos(beta) =
f_h / (n c_f u_max) is drawn instead (1_n is then in Ker M). A grid with a
single alpha or beta value is drawn as a curve over the other angle.
Format by extension: PNG, SVG or PDF.
"""

from __future__ import annotations

import itertools
import textwrap
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

FIG_SIZE = (6.4, 5.0)
DPI = 110
BOUNDARY_COLOR = "black"


def pyplot():
    """matplotlib.pyplot on the non-interactive Agg backend."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def _uniform(v: np.ndarray) -> bool:
    return len(v) < 3 or bool(np.allclose(np.diff(v), v[1] - v[0], rtol=1e-6, atol=1e-9))


def _edges(v: np.ndarray) -> np.ndarray:
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[:-1] + v[1:]) / 2
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def hover_threshold(ds, sel: dict) -> float | None:
    """f_h / (n c_f u_max) of an even-n GTMR at a selection (None when (3.9) does not apply)."""
    def get(name: str) -> float | None:
        if name in sel:
            return float(sel[name])
        return float(ds.attrs[name]) if name in ds.attrs else None

    if "GTMR" not in str(ds.attrs.get("platform", "")) or "failed" in ds.dims:
        return None
    if str(ds.attrs.get("failed", "none")) != "none":
        return None
    n = get("rotors") if "rotors" in sel else get("n")
    cf, um = get("c_f"), get("u_max")
    if n is None or cf is None or um is None or int(n) % 2:
        return None
    twr = get("thrust_to_weight")
    if twr is not None:
        return 1.0 / twr
    mass, g = get("mass"), get("g")
    return None if mass is None or g is None else mass * g / (n * cf * um)


def _boundary_field(ds, sel: dict) -> np.ndarray | None:
    """A (beta, alpha) field whose 0.5 contour is the level-hover boundary, or None."""
    if ds.sizes.get("alpha", 1) < 2 or ds.sizes.get("beta", 1) < 2:
        return None
    if "level_hover" in ds:
        lh = (ds["level_hover"].sel(sel) if sel else ds["level_hover"]).transpose("beta", "alpha").values
        field = np.asarray(lh, dtype=float)
    else:
        t = hover_threshold(ds, sel)
        if t is None:
            return None
        A, B = np.meshgrid(np.radians(ds["alpha"].values.astype(float)), np.radians(ds["beta"].values.astype(float)))
        field = (np.cos(A) * np.cos(B) >= t).astype(float)
    if not (np.nanmin(field) < 0.5 < np.nanmax(field)):
        return None
    return field


def _limits(z: np.ma.MaskedArray) -> tuple:
    if z.count() == 0:
        return 0.0, 1.0
    lo, hi = float(z.min()), float(z.max())
    if hi - lo <= 1e-12 * max(1.0, abs(hi)):
        return lo - 0.5, hi + 0.5
    return lo, hi


class HeatmapCanvas:
    """One figure reused for every metric at a selection: the axes, the colour bar and the
    boundary contour are laid out once (fixed positions, no tight_layout), so each further
    heat map costs only the image update and the file encoding."""

    def __init__(self, ds, sel: dict | None = None, *, boundary: bool = True, cmap: str = "viridis"):
        plt = pyplot()
        self.ds, self.sel = ds, dict(sel or {})
        self.fig = plt.figure(figsize=FIG_SIZE, dpi=DPI)
        self.ax = self.fig.add_axes((0.11, 0.10, 0.67, 0.78))
        self.cax = self.fig.add_axes((0.81, 0.10, 0.03, 0.78))
        a, b = ds["alpha"].values.astype(float), ds["beta"].values.astype(float)
        cm = plt.get_cmap(cmap).with_extremes(bad="0.85")
        blank = np.ma.masked_all((len(b), len(a)))
        if _uniform(a) and _uniform(b):
            ea, eb = _edges(a), _edges(b)
            self.image = self.ax.imshow(blank, origin="lower", extent=(ea[0], ea[-1], eb[0], eb[-1]), aspect="auto",
                                        cmap=cm, interpolation="nearest")
        else:
            self.image = self.ax.pcolormesh(_edges(a), _edges(b), blank, cmap=cm, shading="flat")
        self.colorbar = self.fig.colorbar(self.image, cax=self.cax)
        field = _boundary_field(ds, self.sel) if boundary else None
        self.has_boundary = field is not None
        if field is not None:
            self.ax.contour(a, b, field, levels=[0.5], colors=BOUNDARY_COLOR, linewidths=1.3)
        self.ax.set_xlabel("alpha [deg]")
        self.ax.set_ylabel("beta [deg]")
        self.title = self.ax.set_title("", fontsize=9)

    def draw(self, name: str, path: str | Path, title: str | None = None) -> Path:
        var = self.ds[name].sel(self.sel) if self.sel else self.ds[name]
        z = np.ma.masked_invalid(np.asarray(var.transpose("beta", "alpha").values, dtype=float))
        self.image.set_array(z) if not hasattr(self.image, "set_data") else self.image.set_data(z)
        self.image.set_clim(*_limits(z))
        unit = self.ds[name].attrs.get("units", "")
        self.colorbar.set_label(f"{name} [{unit}]" if unit and unit != "1" else name)
        self.title.set_text(title if title is not None else default_title(self.ds, name, self.sel))
        out = Path(path)
        save(self.fig, out)
        return out

    def close(self) -> None:
        pyplot().close(self.fig)


def save(fig, path: Path) -> None:
    """savefig with fast PNG compression (the default zlib level dominates the time)."""
    if path.suffix.lower() == ".png":
        fig.savefig(path, pil_kwargs={"compress_level": 1})
    else:
        fig.savefig(path)


def default_title(ds, name: str, sel: dict) -> str:
    desc = ds[name].attrs.get("description", name)
    where = _selection_text(sel)
    head = ds.attrs.get("title", "")
    first = textwrap.shorten(f"{name}: {desc}", width=80, placeholder="...")
    return f"{first}\n{head}" + (f", {where}" if where else "")


def _selection_text(sel: dict) -> str:
    return ", ".join(f"{k} = {v}" for k, v in sel.items())


MAX_SERIES = 12  # lines per curve figure before a dimension gets files of its own


def layout(ds) -> tuple:
    """How a sweep dataset is drawn: ("heatmap", "alpha", "beta", outer dims) when both angles
    vary; ("curve", x, series dim or None, outer dims) when one dimension or more varies;
    ("none", None, None, []) for a single point. Dimensions of length 1 are fixed values."""
    varying = [d for d in ds.dims if ds.sizes[d] > 1]
    if "alpha" in varying and "beta" in varying:
        return "heatmap", "alpha", "beta", [d for d in varying if d not in ("alpha", "beta")]
    if not varying:
        return "none", None, None, []
    numeric = [d for d in varying if np.issubdtype(ds[d].dtype, np.number)]
    x = "alpha" if "alpha" in varying else "beta" if "beta" in varying else (numeric or varying)[-1]
    rest = [d for d in varying if d != x]
    small = [d for d in rest if ds.sizes[d] <= MAX_SERIES]
    series = small[-1] if small else None
    return "curve", x, series, [d for d in rest if d != series]


def _axis_label(ds, d: str) -> str:
    unit = ds[d].attrs.get("units", "")
    return f"{d} [{unit}]" if unit and unit != "1" else d


def plot_curve(ds, name: str, path: str | Path, sel: dict | None = None, *, title: str | None = None,
               boundary: bool = True) -> Path:
    """Metric `name` over its varying dimension (an angle first), one line per value of a
    second dimension; where the platform cannot hover level, shaded (single line only)."""
    plt = pyplot()
    sel = sel or {}
    _, x_dim, series, _ = layout(ds)
    fig = plt.figure(figsize=FIG_SIZE, dpi=DPI)
    ax = fig.add_axes((0.13, 0.11, 0.82, 0.77))
    try:
        var = ds[name].sel(sel) if sel else ds[name]
        xv = ds[x_dim].values
        numeric = np.issubdtype(np.asarray(xv).dtype, np.number)
        x = xv.astype(float) if numeric else np.arange(len(xv))
        lines = [(None, var)] if series is None else [(v, var.sel({series: v})) for v in ds[series].values]
        for k, (label, da) in enumerate(lines):
            y = np.asarray(da.squeeze().transpose(*[d for d in da.dims if ds.sizes.get(d, 1) > 1]).values,
                           dtype=float).ravel()
            ax.plot(x, y, color=f"C{k % 10}", marker="." if len(x) < 40 else None,
                    label=None if label is None else f"{series} = {label}")
        if series is None and boundary and "level_hover" in ds:
            lh = np.asarray((ds["level_hover"].sel(sel) if sel else ds["level_hover"]).values, dtype=float).ravel()
            if (lh < 0.5).any():
                ax.fill_between(x, 0, 1, where=lh < 0.5, color="0.85", transform=ax.get_xaxis_transform(),
                                label="no level hover")
        if series is not None or ax.get_legend_handles_labels()[0]:
            ax.legend(loc="best", fontsize=7)
        if not numeric:
            ax.set_xticks(x, [str(v) for v in xv])
        unit = ds[name].attrs.get("units", "")
        ax.set_xlabel(_axis_label(ds, x_dim))
        ax.set_ylabel(f"{name} [{unit}]" if unit and unit != "1" else name)
        ax.grid(True, alpha=0.3)
        fixed = {d: ds[d].values.item() for d in ("alpha", "beta") if d in ds.dims and ds.sizes[d] == 1}
        ax.set_title(title if title is not None else default_title(ds, name, {**sel, **fixed}), fontsize=9)
        out = Path(path)
        save(fig, out)
    finally:
        plt.close(fig)
    return out


def plot_metric(ds, name: str, path: str | Path, sel: dict | None = None, *, title: str | None = None,
                boundary: bool = True) -> Path:
    """One figure of metric `name`: a heat map over (alpha, beta) with the level-hover boundary,
    or curves when fewer dimensions vary."""
    if layout(ds)[0] == "heatmap":
        canvas = HeatmapCanvas(ds, sel, boundary=boundary)
        try:
            return canvas.draw(name, path, title)
        finally:
            canvas.close()
    return plot_curve(ds, name, path, sel, title=title, boundary=boundary)


def _outer_selections(ds) -> list:
    outer = layout(ds)[3]
    values = [ds[d].values.tolist() for d in outer]
    return [dict(zip(outer, combo)) for combo in itertools.product(*values)]


def _file_stem(name: str, sel: dict) -> str:
    parts = [name] + [f"{k}-{str(v).replace(',', '+')}" for k, v in sel.items()]
    return "__".join(parts)


class _Renderer:
    """Draws jobs (metric, selection) into files, keeping one canvas per selection."""

    def __init__(self, ds, directory: Path, fmt: str):
        self.ds, self.directory, self.fmt = ds, directory, fmt
        self.two_d = layout(ds)[0] == "heatmap"
        self.canvas: HeatmapCanvas | None = None

    def __call__(self, job: tuple) -> Path:
        from gtmr_cli.atomic import atomic_file

        name, sel = job
        target = self.directory / f"{_file_stem(name, sel)}.{self.fmt}"
        with atomic_file(target) as tmp:
            if self.two_d:
                if self.canvas is None or self.canvas.sel != sel:
                    self.close()
                    self.canvas = HeatmapCanvas(self.ds, sel)
                self.canvas.draw(name, tmp)
            else:
                plot_curve(self.ds, name, tmp, sel)
        return target

    def close(self) -> None:
        if self.canvas is not None:
            self.canvas.close()
            self.canvas = None


_WORKER: _Renderer | None = None  # per forked process


def _init_worker(renderer: _Renderer) -> None:
    global _WORKER
    _WORKER = renderer


def _render_in_worker(job: tuple) -> str:
    assert _WORKER is not None
    return str(_WORKER(job))


def _fork_pool(jobs: int):
    """A process pool sharing this process's memory (fork), or None where that is unsafe or
    pointless: one core, few jobs, no fork, or other threads alive (fork copies only one)."""
    import multiprocessing
    import os
    import threading

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    if cores < 2 or jobs < 8 or threading.active_count() > 1:
        return None
    if "fork" not in multiprocessing.get_all_start_methods():
        return None
    return multiprocessing.get_context("fork"), min(cores, 4)


def write_heatmaps(ds, directory: str | Path, *, fmt: str = "png", metrics: Sequence[str] | None = None,
                   quiet: bool = True, max_files: int = 2000, parallel: bool = True) -> list:
    """One figure per metric (and per combination of the other dimensions) in `directory`,
    each written atomically, on several processes when there are many; returns the paths."""
    d = Path(directory)
    d.mkdir(parents=True, exist_ok=True)
    names = list(metrics) if metrics is not None else list(ds.data_vars)
    if layout(ds)[0] == "none":
        return []  # a single point: nothing to draw
    jobs = [(n, s) for s in _outer_selections(ds) for n in names]
    if len(jobs) > max_files:
        import click

        click.echo(f"gtmr: note: {len(jobs)} heat maps requested; drawing the first {max_files}", err=True)
        jobs = jobs[:max_files]
    bar = None
    if not quiet and len(jobs) > 4:
        import sys

        import click

        bar = click.progressbar(length=len(jobs), label="heat maps", file=sys.stderr, show_pos=True, width=32)
        bar.__enter__()
    renderer = _Renderer(ds, d, fmt)
    pool = _fork_pool(len(jobs)) if parallel else None
    paths = []
    try:
        if pool is not None:
            import concurrent.futures

            ctx, workers = pool
            pyplot()  # import matplotlib once, before forking
            # Contiguous blocks keep each worker on one selection (one canvas).
            with concurrent.futures.ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_worker,
                                                        initargs=(renderer,)) as ex:
                for p in ex.map(_render_in_worker, jobs, chunksize=max(1, len(jobs) // (4 * workers))):
                    paths.append(Path(p))
                    if bar is not None:
                        bar.update(1)
        else:
            for job in jobs:
                paths.append(renderer(job))
                if bar is not None:
                    bar.update(1)
    finally:
        renderer.close()
        if bar is not None:
            bar.__exit__(None, None, None)
    return paths


def heatmap_figure(ds, name: str, path: str | Path, *, sel: dict | None = None, alpha_range: Any = None,
                   title: str | None = None, boundary: bool = True) -> Path:
    """A heat map of `name` restricted to an alpha range [deg] (thesis figures over alpha >= 0)."""
    if alpha_range is not None:
        lo, hi = alpha_range
        ds = ds.sel(alpha=slice(lo - 1e-9, hi + 1e-9))
    return plot_metric(ds, name, path, sel, title=title, boundary=boundary)

