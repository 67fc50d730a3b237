"""Figures (matplotlib): each function returns a ``matplotlib.figure.Figure``, made without
pyplot (no global state, no GUI backend; Jupyter shows it, :func:`save` writes it).

* :func:`polytope` - the force zonotope and the zero-moment polytope Z0 in 3-D with the
  hover plane and sphere (thesis figures 3.4a, 3.6, 3.8, 3.9, 3.15, 3.16);
  :func:`polytope_panels` three such panels side by side. ``backend="plotly"`` gives an
  interactive ``plotly.graph_objects.Figure`` instead (optional group ``explore``), which
  :func:`save_html` writes as a self-contained page.
* :func:`tilt_curve` - the tilt curve delta_max(psi) as a polar plot (docs/model.md section 4.4).
* :func:`heatmap` - a sweep metric over (alpha, beta) with the level-hover boundary as a
  black contour (thesis figures 3.4b, 3.5b, 3.7, 3.10, 3.11, 3.14, 3.19), or curves when one
  dimension varies; :func:`write_heatmaps` draws one file per metric, fast.
* :func:`trajectory` - the four panels of thesis figures 4.3-4.15 of a simulation.

The level-hover boundary is the 0.5 contour of the ``level_hover`` flag when the sweep has
it; for an even-n GTMR without it, the closed form (3.9) cos(alpha) cos(beta) = f_h / (n c_f
u_max) (docs/model.md section 4.1) is drawn instead.
"""

from __future__ import annotations

import itertools
import math
import os
import signal
import sys
import textwrap
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure

import gtmr_core
from gtmr_core import _hold, _signals
from gtmr_core.io import StagedOutputs, check_output, staged_into

__all__ = [
    "BACKENDS",
    "FIGURE_SUFFIXES",
    "HTML_SUFFIXES",
    "HeatmapCanvas",
    "check_figure_output",
    "check_html_output",
    "comparison",
    "heatmap",
    "layout",
    "polytope",
    "polytope_panels",
    "save",
    "save_html",
    "tilt_curve",
    "trajectory",
    "write_heatmaps",
]

FIG_SIZE = (6.4, 5.0)  # heat maps and curves [in]
DPI = 110
BOUNDARY_COLOR = "black"
MAX_SERIES = 12  # lines per curve figure before a dimension gets files of its own
_TIGHT = "_gtmr_save_tight"  # figures whose saved image is cropped to what is drawn (3-D, polar)
# The HeatmapCanvas whose write_png encodes a figure: set on the figures of write_heatmaps
# only, which nobody else draws on (write_png renders only the artists a canvas changes).
_HEATMAP = "_gtmr_heatmap_canvas"
FIGURE_SUFFIXES = (".png", ".svg", ".pdf", ".jpg", ".jpeg")
HTML_SUFFIXES = (".html", ".htm")
BACKENDS = ("matplotlib", "plotly")


def check_figure_output(path: str | Path) -> Path:
    """Validate a figure path before any work: a known image type (PNG, SVG, PDF, JPEG) in an
    existing, writable directory. ValueError naming the path."""
    p = Path(path)
    if p.suffix.lower() not in FIGURE_SUFFIXES:
        raise ValueError(f"{p}: unknown image type '{p.suffix}'; expected .png, .svg, .pdf or .jpg")
    return check_output(p)


def check_html_output(path: str | Path) -> Path:
    """Validate the path of an interactive figure before any work: .html in an existing,
    writable directory. ValueError naming the path."""
    p = Path(path)
    if p.suffix.lower() not in HTML_SUFFIXES:
        raise ValueError(f"{p}: unknown page type '{p.suffix}'; expected .html")
    return check_output(p)


def save_html(
    fig: Any, path: str | Path, outputs: StagedOutputs | None = None, *, plotlyjs: bool | str = True
) -> Path:
    """Write an interactive (plotly) figure as an HTML page, atomically (staged in `outputs` if
    given). plotlyjs=True embeds plotly.js: the page works offline, alone; "directory" loads
    the plotly.min.js beside it (the caller writes that file once)."""
    from gtmr_core import _plotly

    out = Path(path)
    text = _plotly.html_text(fig, plotlyjs=plotlyjs, title=out.stem)
    with staged_into(outputs) as staged:
        staged.file(out).write_text(text, encoding="utf-8")
    return out


def _write_figure(fig: Figure, file: Path, suffix: str) -> None:
    """Encode `fig` into `file` in the format of `suffix` (PNG with fast compression: the
    default zlib level dominates the time of a heat map; a heat map's PNG from its canvas,
    HeatmapCanvas.write_png)."""
    canvas = getattr(fig, _HEATMAP, None)
    if canvas is not None and suffix.lower() == ".png":
        canvas.write_png(file)
        return
    kwargs: dict = {"bbox_inches": "tight"} if getattr(fig, _TIGHT, False) else {}
    if suffix.lower() == ".png":
        kwargs["pil_kwargs"] = {"compress_level": 1}
    fig.savefig(file, format=suffix.lower().lstrip(".") or None, **kwargs)


def save(fig: Figure, path: str | Path, outputs: StagedOutputs | None = None) -> Path:
    """Write a figure atomically in the format of the path's extension; with `outputs` it is
    staged there (replaced at its commit) instead of at once."""
    out = Path(path)
    with staged_into(outputs) as staged:
        _write_figure(fig, staged.file(out), out.suffix)
    return out


# ---------------------------------------------------------------------------------------------
# Force sets in 3-D


def _draw_solid(ax: Any, vertices: np.ndarray, facets: list, color: str, alpha: float, label: str) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if len(vertices) == 0:
        return
    polys = [vertices[f] for f in facets if len(f) >= 2]
    if polys:
        ax.add_collection3d(
            Poly3DCollection(polys, facecolor=color, edgecolor="k", linewidths=0.4, alpha=alpha)
        )
    ax.scatter(*vertices.T, color=color, s=6, label=label)


def _draw_hover_plane(ax: Any, fh: float, extent: float) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    e = extent
    square = np.array([[-e, -e, fh], [e, -e, fh], [e, e, fh], [-e, e, fh]])
    ax.add_collection3d(
        Poly3DCollection([square], facecolor="tab:orange", alpha=0.25, edgecolor="tab:orange")
    )


def _draw_hover_sphere(ax: Any, z0: gtmr_core.Polytope, fh: float) -> None:
    """The part of the sphere |f| = f_h inside Z0: the forces that hold the platform up at some attitude."""
    theta, phi = np.meshgrid(np.linspace(0, math.pi, 61), np.linspace(-math.pi, math.pi, 121))
    x = fh * np.sin(theta) * np.cos(phi)
    y = fh * np.sin(theta) * np.sin(phi)
    z = fh * np.cos(theta)
    pts = np.stack([x, y, z], axis=-1)
    inside = (
        np.all(pts @ np.asarray(z0.A).T <= np.asarray(z0.b) + 1e-9, axis=-1)
        if z0.dimension >= 0
        else np.zeros_like(x, bool)
    )
    ax.plot_surface(x, y, np.where(inside, z, np.nan), color="tab:green", alpha=0.55, linewidth=0)


def draw_polytopes(
    ax: Any,
    platform: gtmr_core.Platform,
    *,
    zonotope: bool = True,
    z0: bool = True,
    hover_plane: bool = False,
    hover_sphere: bool = False,
    title: str | None = None,
) -> None:
    """Draw the force zonotope F U and/or Z0 [N] on a 3-D axis, with optional hover plane and sphere cap."""
    zono = gtmr_core.zonotope3(gtmr_core.force_matrix(platform) * platform.u_max)
    fh = platform.hover_force
    zp = gtmr_core.zero_moment_polytope(platform)
    pts = [np.zeros((1, 3))]
    if zonotope:
        _draw_solid(ax, zono.vertices, zono.facets, "tab:blue", 0.12 if z0 else 0.3, "force zonotope F U")
        pts.append(zono.vertices)
    if z0:
        _draw_solid(ax, zp.vertices, zp.facets, "tab:red", 0.35, "zero-moment set Z0")
        pts.append(zp.vertices)
    allpts = np.vstack(pts)
    extent = max(float(np.abs(allpts[:, :2]).max()), fh) * 1.05
    if hover_plane:
        _draw_hover_plane(ax, fh, extent)
    if hover_sphere:
        _draw_hover_sphere(ax, zp, fh)
    lo, hi = allpts.min(axis=0), allpts.max(axis=0)
    if hover_plane or hover_sphere:
        hi[2] = max(hi[2], fh)
    center, half = (lo + hi) / 2, max(float((hi - lo).max()) / 2, 1e-9) * 1.05
    ax.set_xlim(center[0] - half, center[0] + half)
    ax.set_ylim(center[1] - half, center[1] + half)
    ax.set_zlim(center[2] - half, center[2] + half)
    ax.set_xlabel("f_x [N]")
    ax.set_ylabel("f_y [N]")
    ax.set_zlabel("f_z [N]")
    if title:
        ax.set_title(title, fontsize=9)


def polytope(
    platform: gtmr_core.Platform,
    *,
    zonotope: bool = True,
    z0: bool = True,
    hover_plane: bool = False,
    hover_sphere: bool = False,
    title: str | None = None,
    backend: str = "matplotlib",
) -> Any:
    """One 3-D panel: the force zonotope and/or Z0 [N], optionally the hover plane f_z = f_h
    and the part of the sphere |f| = f_h inside Z0. backend "matplotlib" (a Figure) or
    "plotly" (an interactive plotly Figure: turn, zoom, the force of the vertex under the mouse)."""
    if backend not in BACKENDS:
        raise ValueError(f"backend {backend!r}: expected one of {', '.join(BACKENDS)}")
    layers = {"zonotope": zonotope, "z0": z0, "hover_plane": hover_plane, "hover_sphere": hover_sphere}
    if backend == "plotly":
        from gtmr_core import _plotly

        return _plotly.plotly_figure(_plotly.polytope_figure(platform, **layers, title=title))
    import mpl_toolkits.mplot3d  # noqa: F401 - registers the 3-D projection

    fig = Figure(figsize=(5.5, 5), dpi=130)
    setattr(fig, _TIGHT, True)
    ax = fig.add_subplot(projection="3d")
    draw_polytopes(ax, platform, **layers, title=title)
    ax.legend(loc="upper left", fontsize=7)
    return fig


def polytope_panels(platform: gtmr_core.Platform, title: str = "") -> Figure:
    """Three panels: zonotope with Z0 (thesis 3.6b), Z0 with the hover plane (3.8), Z0 with the
    sphere cap (3.16) - what ``gtmr polytope`` draws."""
    import mpl_toolkits.mplot3d  # noqa: F401 - registers the 3-D projection

    fig = Figure(figsize=(15, 5), dpi=110)
    setattr(fig, _TIGHT, True)
    panels = [
        {"zonotope": True, "z0": True, "title": "force zonotope F U and zero-moment set Z0"},
        {"zonotope": False, "z0": True, "hover_plane": True, "title": "Z0 and the hover plane f_z = f_h"},
        {"zonotope": False, "z0": True, "hover_sphere": True, "title": "Z0 and the hover sphere |f| = f_h"},
    ]
    for k, kw in enumerate(panels):
        ax = fig.add_subplot(1, 3, k + 1, projection="3d")
        draw_polytopes(ax, platform, **kw)
        if k == 0:
            ax.legend(loc="upper left", fontsize=7)
    if title:
        fig.suptitle(title)
    return fig


def tilt_curve(platform: gtmr_core.Platform, *, title: str | None = None, samples: int = 720) -> Figure:
    """The tilt curve delta_max(psi) [deg] as a polar plot, with tilt_max and tilt_omni marked."""
    z0 = gtmr_core.zero_moment_polytope(platform)
    fh = platform.hover_force
    psi = np.linspace(-math.pi, math.pi, samples + 1)
    delta = np.degrees(gtmr_core.tilt_curve(z0, fh, psi))
    lim = gtmr_core.tilt_limits(z0, fh)
    fig = Figure(figsize=(5.5, 5.5), dpi=130)
    setattr(fig, _TIGHT, True)
    ax = fig.add_subplot(projection="polar")
    head = (title + "\n") if title else ""
    if np.all(np.isnan(delta)):
        ax.set_title(head + "no level hover: no tilted hover", fontsize=9)
        return fig
    ax.plot(psi, delta, color="tab:red", label="delta_max(psi)")
    ax.fill(psi, delta, color="tab:red", alpha=0.15)
    ax.plot(
        [lim.tilt_max_azimuth],
        [math.degrees(lim.tilt_max)],
        "o",
        color="k",
        label=f"tilt_max {math.degrees(lim.tilt_max):.4g} deg",
    )
    ax.plot(
        np.linspace(-math.pi, math.pi, 361),
        np.full(361, math.degrees(lim.tilt_omni)),
        "--",
        color="tab:blue",
        label=f"tilt_omni {math.degrees(lim.tilt_omni):.4g} deg",
    )
    ax.set_title(head + "hover tilt toward azimuth psi [deg]", fontsize=9)
    ax.legend(loc="lower left", bbox_to_anchor=(-0.1, -0.15), fontsize=7)
    return fig


# ---------------------------------------------------------------------------------------------
# Sweep datasets


def _uniform(v: np.ndarray) -> bool:
    return len(v) < 3 or bool(np.allclose(np.diff(v), v[1] - v[0], rtol=1e-6, atol=1e-9))


def _edges(v: np.ndarray) -> np.ndarray:
    if len(v) == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5])
    mid = (v[:-1] + v[1:]) / 2
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def hover_threshold(ds: Any, sel: dict) -> float | None:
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


def _boundary_field(ds: Any, sel: dict) -> np.ndarray | None:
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
        A, B = np.meshgrid(
            np.radians(ds["alpha"].values.astype(float)), np.radians(ds["beta"].values.astype(float))
        )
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


def _selection_text(sel: dict) -> str:
    return ", ".join(f"{k} = {v}" for k, v in sel.items())


def _title_lines(ds: Any, name: str, sel: dict) -> tuple:
    """('metric: description', the sweep's title with the selection)."""
    desc = ds[name].attrs.get("description", name)
    where = _selection_text(sel)
    head = ds.attrs.get("title", "")
    first = textwrap.shorten(f"{name}: {desc}", width=80, placeholder="...")
    return first, head + (f", {where}" if where else "")


def default_title(ds: Any, name: str, sel: dict) -> str:
    """'metric: description' and the sweep's title (with the selection)."""
    return "\n".join(_title_lines(ds, name, sel))


class HeatmapCanvas:
    """One figure reused for every metric at a selection: the axes, the colour bar and the
    boundary contour are laid out once (fixed positions, no tight layout), so each further
    heat map costs only the image update and the file encoding; as PNG (write_png) the
    static parts are even rendered only once. The cells are coloured here and drawn as an
    RGBA image (the same pixels as a colour-mapped image, in less than half the time); the
    colour bar follows a separate scalar mappable."""

    def __init__(self, ds: Any, sel: dict | None = None, *, boundary: bool = True, cmap: str = "viridis"):
        import matplotlib
        from matplotlib.cm import ScalarMappable

        self.ds, self.sel = ds, dict(sel or {})
        self.fig = Figure(figsize=FIG_SIZE, dpi=DPI)
        self.ax = self.fig.add_axes((0.11, 0.10, 0.67, 0.78))
        self.cax = self.fig.add_axes((0.81, 0.10, 0.03, 0.78))
        a, b = ds["alpha"].values.astype(float), ds["beta"].values.astype(float)
        self.scale = ScalarMappable(cmap=matplotlib.colormaps[cmap].with_extremes(bad="0.85"))
        blank = self.scale.to_rgba(np.ma.masked_all((len(b), len(a))), bytes=True)
        if _uniform(a) and _uniform(b):
            ea, eb = _edges(a), _edges(b)
            self.image = self.ax.imshow(
                blank,
                origin="lower",
                extent=(ea[0], ea[-1], eb[0], eb[-1]),
                aspect="auto",
                interpolation="nearest",
            )
        else:
            self.image = self.ax.pcolormesh(_edges(a), _edges(b), blank, shading="flat")
        # The colour bar: a fixed gradient (static, in axes coordinates) on an axes whose
        # y limits are the metric's range, so a new metric moves only the ticks (a
        # matplotlib colorbar rebuilds its mesh on every change of limits).
        self.cax.imshow(
            np.linspace(0.0, 1.0, 256)[:, None],
            cmap=self.scale.cmap,
            origin="lower",
            extent=(0.0, 1.0, 0.0, 1.0),
            transform=self.cax.transAxes,
            aspect="auto",
            interpolation="nearest",
        )
        self.cax.set_autoscale_on(False)
        self.cax.xaxis.set_visible(False)
        self.cax.yaxis.tick_right()
        self.cax.yaxis.set_label_position("right")
        field = _boundary_field(ds, self.sel) if boundary else None
        self.has_boundary = field is not None
        if field is not None:
            self.ax.contour(a, b, field, levels=[0.5], colors=BOUNDARY_COLOR, linewidths=1.3)
        self.ax.set_xlabel("alpha [deg]")
        self.ax.set_ylabel("beta [deg]")
        # The title's second line (the sweep's) is the same on every map of the canvas: it is
        # the axes title, rendered with the static parts; the metric's line is a text one
        # line above it, drawn per map - together the look of a two-line title.
        self.heading = self.ax.set_title("", fontsize=9)
        line = 11.15  # [pt]: where matplotlib puts the first line of a two-line 9 pt title
        self.title = self.ax.annotate(
            "",
            (0.5, 1.0),
            xycoords="axes fraction",
            xytext=(0, matplotlib.rcParams["axes.titlepad"] + line),
            textcoords="offset points",
            ha="center",
            va="baseline",
            fontsize=9,
        )
        self._background: Any = None  # the rendered static parts (write_png)

    def draw(self, name: str, title: str | None = None) -> Figure:
        """Show metric `name` (a variable of the dataset); returns the figure."""
        var = self.ds[name].sel(self.sel) if self.sel else self.ds[name]
        z = np.ma.masked_invalid(np.asarray(var.transpose("beta", "alpha").values, dtype=float))
        lo, hi = _limits(z)
        self.scale.set_clim(lo, hi)
        self.cax.set_ylim(lo, hi)
        rgba = self.scale.to_rgba(z, bytes=True)
        self.image.set_array(rgba) if not hasattr(self.image, "set_data") else self.image.set_data(rgba)
        unit = self.ds[name].attrs.get("units", "")
        self.cax.set_ylabel(f"{name} [{unit}]" if unit and unit != "1" else name)
        first, heading = _title_lines(self.ds, name, self.sel) if title is None else ("", title)
        self.title.set_text(first)
        if heading != self.heading.get_text():
            self.heading.set_text(heading)
            self._background = None  # a static part changed
        return self.fig

    def write_png(self, file: Path) -> None:
        """Encode the map last drawn as PNG (fast compression). The frame, ticks and axis
        labels are rendered once per canvas and restored for each map; only the image, the
        boundary over it, the frame lines it covers, the title and the colour bar (whose
        ticks follow the metric) are drawn again - most of a heat map's time is tick text."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from PIL import Image

        changing = [self.image, *self.ax.collections, self.title, self.cax.yaxis]
        if self._background is None:
            agg = FigureCanvasAgg(self.fig)
            hidden = [*changing, *self.ax.spines.values()]
            for artist in hidden:
                artist.set_visible(False)
            agg.draw()
            self._background = agg.copy_from_bbox(self.fig.bbox)
            for artist in hidden:
                artist.set_visible(True)
        agg = self.fig.canvas
        agg.restore_region(self._background)
        for artist in [*changing[:-1], *self.ax.spines.values()]:
            self.ax.draw_artist(artist)
        self.cax.draw_artist(self.cax.yaxis)
        width, height = agg.get_width_height()
        # The figure is opaque: RGB encodes in three quarters of the time of RGBA.
        image = Image.frombuffer("RGBA", (width, height), agg.buffer_rgba(), "raw", "RGBA", 0, 1)
        image.convert("RGB").save(file, format="png", compress_level=1, dpi=(DPI, DPI))


def layout(ds: Any) -> tuple:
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


def _axis_label(ds: Any, d: str) -> str:
    unit = ds[d].attrs.get("units", "")
    return f"{d} [{unit}]" if unit and unit != "1" else d


def _curve(ds: Any, name: str, sel: dict, *, title: str | None, boundary: bool) -> Figure:
    """Metric `name` over its varying dimension (an angle first), one line per value of a
    second dimension; where the platform cannot hover level, shaded (single line only)."""
    _, x_dim, series, _ = layout(ds)
    fig = Figure(figsize=FIG_SIZE, dpi=DPI)
    ax = fig.add_axes((0.13, 0.11, 0.82, 0.77))
    var = ds[name].sel(sel) if sel else ds[name]
    xv = ds[x_dim].values
    numeric = np.issubdtype(np.asarray(xv).dtype, np.number)
    x = xv.astype(float) if numeric else np.arange(len(xv))
    lines = [(None, var)] if series is None else [(v, var.sel({series: v})) for v in ds[series].values]
    for k, (label, da) in enumerate(lines):
        y = np.asarray(
            da.squeeze().transpose(*[d for d in da.dims if ds.sizes.get(d, 1) > 1]).values, dtype=float
        ).ravel()
        ax.plot(
            x,
            y,
            color=f"C{k % 10}",
            marker="." if len(x) < 40 else None,
            label=None if label is None else f"{series} = {label}",
        )
    if series is None and boundary and "level_hover" in ds:
        lh = np.asarray(
            (ds["level_hover"].sel(sel) if sel else ds["level_hover"]).values, dtype=float
        ).ravel()
        if (lh < 0.5).any():
            ax.fill_between(
                x,
                0,
                1,
                where=lh < 0.5,
                color="0.85",
                transform=ax.get_xaxis_transform(),
                label="no level hover",
            )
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
    return fig


def heatmap(
    ds: Any,
    metric: str,
    *,
    sel: dict | None = None,
    alpha_range: tuple | None = None,
    title: str | None = None,
    boundary: bool = True,
) -> Figure:
    """A sweep metric over (alpha, beta) [deg] with the level-hover boundary as a black contour,
    or curves over the varying dimension when only one of the angles varies.

    ds: a sweep Dataset (gtmr_core.study.sweep or a file of gtmr sweep). sel: values of the
    other dimensions, e.g. {"rotors": 6}. alpha_range: (lo, hi) [deg] to show part of the grid."""
    if metric not in ds.data_vars:
        raise ValueError(
            f"{metric}: not a variable of the dataset; expected one of {', '.join(ds.data_vars)}"
        )
    if alpha_range is not None:
        lo, hi = alpha_range
        ds = ds.sel(alpha=slice(lo - 1e-9, hi + 1e-9))
    kind = layout(ds)[0]
    if kind == "none":
        raise ValueError("the dataset holds a single point: nothing to draw")
    if kind == "heatmap":
        return HeatmapCanvas(ds, sel, boundary=boundary).draw(metric, title)
    return _curve(ds, metric, dict(sel or {}), title=title, boundary=boundary)


def _outer_selections(ds: Any) -> list:
    outer = layout(ds)[3]
    values = [ds[d].values.tolist() for d in outer]
    return [dict(zip(outer, combo)) for combo in itertools.product(*values)]


def _file_stem(name: str, sel: dict) -> str:
    return "__".join([name] + [f"{k}-{str(v).replace(',', '+')}" for k, v in sel.items()])


def heatmap_jobs(ds: Any, metrics: Sequence[str] | None = None) -> list:
    """(metric, selection) of every figure write_heatmaps draws: one per metric and per
    combination of the dimensions that are neither drawn nor a line series."""
    names = list(metrics) if metrics is not None else list(ds.data_vars)
    if layout(ds)[0] == "none":
        return []
    return [(n, s) for s in _outer_selections(ds) for n in names]


class _Renderer:
    """Draws jobs ((metric, selection), file) into their files, keeping one canvas per selection."""

    def __init__(self, ds: Any, fmt: str):
        self.ds, self.suffix = ds, f".{fmt}"
        self.two_d = layout(ds)[0] == "heatmap"
        self.canvas: HeatmapCanvas | None = None

    def __call__(self, task: tuple) -> None:
        (name, sel), file = task
        if self.two_d:
            if self.canvas is None or self.canvas.sel != sel:
                self.canvas = HeatmapCanvas(self.ds, sel)
                setattr(self.canvas.fig, _HEATMAP, self.canvas)
            fig = self.canvas.draw(name)
        else:
            fig = _curve(self.ds, name, sel, title=None, boundary=True)
        _write_figure(fig, file, self.suffix)


_WORKER: _Renderer | None = None  # per forked process


def _init_worker(renderer: _Renderer, parent: int) -> None:
    """A forked worker: Ctrl-C (sent to the whole process group) is the parent's to handle,
    SIGTERM (Pool.terminate) ends it at once - the parent owns the temporary files - and it
    dies with the parent, even a killed one (Linux)."""
    global _WORKER
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    if sys.platform.startswith("linux"):
        import ctypes

        pr_set_pdeathsig = 1
        ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, int(signal.SIGKILL), 0, 0, 0)
    if os.getppid() != parent:  # the parent died before prctl took effect
        os._exit(1)
    _WORKER = renderer


def _render_in_worker(task: tuple) -> None:
    assert _WORKER is not None
    _WORKER(task)


def _fork_pool(jobs: int) -> tuple | None:
    """A process pool sharing this process's memory (fork), or None where that is unsafe or
    pointless: one core, few jobs, no fork, or other threads alive (fork copies only one)."""
    import multiprocessing
    import threading

    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    if cores < 2 or jobs < 8 or threading.active_count() > 1:
        return None
    if "fork" not in multiprocessing.get_all_start_methods():
        return None
    return multiprocessing.get_context("fork"), min(cores, 4)


def _render_all(renderer: _Renderer, tasks: list, parallel: bool, done: Callable[[], None]) -> None:
    """Render every task, on forked workers when there are many; an exception or a signal
    stops the workers before it propagates."""
    setup = _fork_pool(len(tasks)) if parallel else None
    if setup is None:
        for task in tasks:
            renderer(task)
            done()
        return
    ctx, workers = setup
    pool = None
    try:
        with _signals.held():  # a signal during the fork would be lost in an at-fork hook
            pool = ctx.Pool(workers, initializer=_init_worker, initargs=(renderer, os.getpid()))
        # Contiguous blocks keep each worker on one selection (one canvas).
        for _ in pool.imap(_render_in_worker, tasks, chunksize=max(1, len(tasks) // (4 * workers))):
            done()
        pool.close()
    except BaseException:
        if pool is not None:
            pool.terminate()
        raise
    finally:
        if pool is not None:
            pool.join()


def write_heatmaps(
    ds: Any,
    directory: str | Path,
    *,
    fmt: str = "png",
    metrics: Sequence[str] | None = None,
    max_files: int = 2000,
    parallel: bool = True,
    progress: Callable[[int, int], Any] | None = None,
    outputs: StagedOutputs | None = None,
) -> list:
    """One figure per metric (and per combination of the other dimensions) in `directory`
    (created if missing), on several processes when there are many; at most `max_files` (the
    first ones of heatmap_jobs). progress(done, total) after each. The files replace earlier
    ones together when all are drawn (staged in `outputs` if given, to be committed with the
    caller's other outputs); an error or a signal leaves none and no temporary file.
    Returns the paths."""
    if fmt not in ("png", "svg", "pdf"):
        raise ValueError(f"format {fmt!r}: expected png, svg or pdf")
    d = Path(directory)
    jobs = heatmap_jobs(ds, metrics)[:max_files]
    paths = [d / f"{_file_stem(name, sel)}.{fmt}" for name, sel in jobs]
    finished = [0]

    def done() -> None:
        finished[0] += 1
        if progress is not None:
            progress(finished[0], len(jobs))
        _hold.point("heatmap")

    with staged_into(outputs) as staged:
        staged.mkdir(d)
        tasks = [(job, staged.file(path)) for job, path in zip(jobs, paths)]
        _render_all(_Renderer(ds, fmt), tasks, parallel, done)
    return paths


# ---------------------------------------------------------------------------------------------
# Simulations


def trajectory(
    result: gtmr_core.SimulationResult,
    *,
    platform: gtmr_core.Platform | None = None,
    options: gtmr_core.SimulationOptions | None = None,
    title: str | None = None,
) -> Figure:
    """The four panels of thesis figures 4.3-4.15: the 3-D path [m], positions [m], Euler
    angles [deg] and inputs over time [s]. With `options` the references are drawn (else the
    summary's attitude reference; a moving reference, docs/model.md 7.3, as dotted curves),
    with `platform` the input bound u_max."""
    import mpl_toolkits.mplot3d  # noqa: F401 - registers the 3-D projection

    t = np.asarray(result.time)
    X = np.asarray(result.states)
    U = np.asarray(result.inputs)
    if options is not None and gtmr_core.moving_reference(options):
        return comparison({options.controller: result}, platform=platform, title=title)
    pos_ref = None if options is None else np.asarray(options.position_reference, dtype=float)
    att_ref = np.degrees(
        options.attitude_reference if options is not None else result.summary.attitude_reference
    )
    fig = Figure(figsize=(11, 8), dpi=120)
    ax = fig.add_subplot(2, 2, 1, projection="3d")
    ax.plot(X[:, 0], X[:, 1], X[:, 2], lw=1.5)
    ax.scatter(*X[0, :3], color="k", s=15, label="start")
    if pos_ref is not None:
        ax.scatter(*pos_ref, color="r", marker="x", s=40, label="reference")
    # At least 0.1 m per axis, so that rounding-level motion does not fill the box.
    for setter, col in ((ax.set_xlim, 0), (ax.set_ylim, 1), (ax.set_zlim, 2)):
        ends = [X[:, col].min(), X[:, col].max()] + ([pos_ref[col]] if pos_ref is not None else [])
        lo, hi = min(ends), max(ends)
        mid, half = 0.5 * (lo + hi), max(0.5 * (hi - lo), 0.05) * 1.05
        setter(mid - half, mid + half)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title("(a) 3-D position trajectory")
    ax.legend(loc="upper left", fontsize=8)
    panels = [
        (2, "(b) position", X[:, :3], ["x", "y", "z"], "[m]", pos_ref),
        (3, "(c) angles", np.degrees(X[:, 3:6]), ["phi", "theta", "psi"], "[deg]", att_ref),
    ]
    for idx, name, data, labels, unit, ref in panels:
        a = fig.add_subplot(2, 2, idx)
        for i, lab in enumerate(labels):
            (line,) = a.plot(t, data[:, i], label=lab)
            if ref is not None:
                a.axhline(ref[i], color=line.get_color(), ls=":", lw=0.8)
        a.set_xlabel("t [s]")
        a.set_ylabel(unit)
        a.set_title(name)
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    a = fig.add_subplot(2, 2, 4)
    for i in range(U.shape[1]):
        a.plot(t, U[:, i], label=f"u{i + 1}", lw=1)
    if platform is not None:
        a.axhline(float(np.max(platform.u_max)), color="k", ls="--", lw=0.8, label="u_max")
    a.set_xlabel("t [s]")
    a.set_ylabel("[unit input]")
    a.set_title("(d) inputs")
    a.legend(fontsize=7, ncol=2)
    a.grid(alpha=0.3)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def comparison(
    results: Mapping[str, gtmr_core.SimulationResult],
    *,
    platform: gtmr_core.Platform | None = None,
    title: str | None = None,
) -> Figure:
    """Runs along the same reference side by side (``gtmr simulate --compare``, or one run along
    a moving reference): (a) the paths in the horizontal plane [m] with the reference dotted,
    (b) the position error |p - p_ref| [m] and (c) the attitude error [deg] over time [s]
    (docs/model.md 7.7), (d) the summed input sum_i u_i [unit input] (with `platform`, its
    bound sum u_max)."""
    fig = Figure(figsize=(11, 8), dpi=120)
    axes = [fig.add_subplot(2, 2, i) for i in range(1, 5)]
    first = next(iter(results.values()))
    ref = np.asarray(first.reference)
    if len(ref):
        axes[0].plot(ref[:, 0], ref[:, 1], "k:", lw=1.2, label="reference")
    for name, r in results.items():
        t, X, R = np.asarray(r.time), np.asarray(r.states), np.asarray(r.reference)
        (line,) = axes[0].plot(X[:, 0], X[:, 1], lw=1.3, label=name)
        c = line.get_color()
        axes[1].plot(t, np.linalg.norm(X[:, :3] - R[:, :3], axis=1), color=c, label=name)
        att = [gtmr_core.attitude_error(x, e) for x, e in zip(X[:, 3:6], R[:, 3:6])]
        axes[2].plot(t, np.degrees(att), color=c, label=name)
        axes[3].plot(t, np.asarray(r.inputs).sum(axis=1), color=c, lw=1, label=name)
    if platform is not None:
        axes[3].axhline(float(np.sum(platform.u_max)), color="k", ls="--", lw=0.8, label="sum u_max")
    axes[0].set_aspect("equal", adjustable="datalim")
    for a, (name, xlabel, ylabel) in zip(
        axes,
        (
            ("(a) horizontal path", "x [m]", "y [m]"),
            ("(b) position error |p - p_ref|", "t [s]", "[m]"),
            ("(c) attitude error", "t [s]", "[deg]"),
            ("(d) summed input", "t [s]", "[unit input]"),
        ),
    ):
        a.set_title(name)
        a.set_xlabel(xlabel)
        a.set_ylabel(ylabel)
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig
