"""``gtmr polytope``: 3-D figures of the force zonotope and the zero-moment
polytope Z0 with the hover plane and sphere (thesis figures 3.4a, 3.6, 3.8,
3.9, 3.15, 3.16), and the tilt curve as a polar plot."""

from __future__ import annotations

import math
from pathlib import Path

import click
import gtmr_core
import numpy as np

from gtmr_cli.atomic import atomic_file, check_output_target
from gtmr_cli.errors import UserError
from gtmr_cli.options import platform_options
from gtmr_cli.platform_io import platform_from_options

FIGURE_SUFFIXES = {".png", ".svg", ".pdf"}


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def check_figure_path(path: str, option: str) -> Path:
    """A figure path with a supported extension (PNG, SVG, PDF)."""
    p = Path(path)
    if p.suffix.lower() not in FIGURE_SUFFIXES:
        raise UserError(f"{option} {path}: unsupported figure type; expected a .png, .svg or .pdf file")
    return check_output_target(p, option)


def force_zonotope(platform: gtmr_core.Platform) -> gtmr_core.Zonotope3:
    """The force zonotope F U in closed form."""
    return gtmr_core.zonotope3(gtmr_core.force_matrix(platform) * platform.u_max)


def _draw_solid(ax, vertices: np.ndarray, facets: list, color: str, alpha: float, label: str) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    if len(vertices) == 0:
        return
    polys = [vertices[f] for f in facets if len(f) >= 2]
    if polys:
        coll = Poly3DCollection(polys, facecolor=color, edgecolor="k", linewidths=0.4, alpha=alpha)
        ax.add_collection3d(coll)
    ax.scatter(*vertices.T, color=color, s=6, label=label)


def _draw_hover_plane(ax, fh: float, extent: float) -> None:
    from mpl_toolkits.mplot3d.art3d import Poly3DCollection

    e = extent
    square = np.array([[-e, -e, fh], [e, -e, fh], [e, e, fh], [-e, e, fh]])
    ax.add_collection3d(Poly3DCollection([square], facecolor="tab:orange", alpha=0.25, edgecolor="tab:orange"))


def _draw_hover_sphere(ax, z0: gtmr_core.Polytope, fh: float) -> None:
    """The part of the sphere |f| = f_h inside Z0: the forces that hold the platform up at some attitude."""
    theta, phi = np.meshgrid(np.linspace(0, math.pi, 61), np.linspace(-math.pi, math.pi, 121))
    x = fh * np.sin(theta) * np.cos(phi)
    y = fh * np.sin(theta) * np.sin(phi)
    z = fh * np.cos(theta)
    pts = np.stack([x, y, z], axis=-1)
    inside = np.all(pts @ np.asarray(z0.A).T <= np.asarray(z0.b) + 1e-9, axis=-1) if z0.dimension >= 0 else np.zeros_like(x, bool)
    z = np.where(inside, z, np.nan)
    ax.plot_surface(x, y, z, color="tab:green", alpha=0.55, linewidth=0)


def draw_polytopes(ax, platform: gtmr_core.Platform, *, zonotope: bool = True, z0: bool = True,
                   hover_plane: bool = False, hover_sphere: bool = False, title: str | None = None) -> None:
    """Draw the force zonotope and/or Z0 [N] on a 3-D axis, with optional hover plane and sphere cap."""
    zono = force_zonotope(platform)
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


def plot_polytopes(platform: gtmr_core.Platform, path: str | Path, *, zonotope: bool = True, z0: bool = True,
                   hover_plane: bool = False, hover_sphere: bool = False, title: str | None = None) -> None:
    """One 3-D panel (force zonotope and/or Z0, hover plane, sphere cap) saved to `path` (PNG/SVG/PDF)."""
    plt = _pyplot()
    fig = plt.figure(figsize=(5.5, 5))
    ax = fig.add_subplot(projection="3d")
    draw_polytopes(ax, platform, zonotope=zonotope, z0=z0, hover_plane=hover_plane, hover_sphere=hover_sphere,
                   title=title)
    ax.legend(loc="upper left", fontsize=7)
    with atomic_file(path) as tmp:
        fig.savefig(tmp, dpi=130, bbox_inches="tight")
    plt.close(fig)


def plot_polytope_panels(platform: gtmr_core.Platform, path: str | Path, title: str = "") -> None:
    """Three panels: zonotope with Z0 (3.6b), Z0 with the hover plane (3.8), Z0 with the sphere cap (3.16)."""
    plt = _pyplot()
    fig = plt.figure(figsize=(15, 5))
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
    with atomic_file(path) as tmp:
        fig.savefig(tmp, dpi=110, bbox_inches="tight")
    plt.close(fig)


def plot_tilt_polar(platform: gtmr_core.Platform, path: str | Path, *, title: str | None = None,
                    samples: int = 720) -> None:
    """The tilt curve delta_max(psi) [deg] as a polar plot, with tilt_max and tilt_omni marked."""
    plt = _pyplot()
    z0 = gtmr_core.zero_moment_polytope(platform)
    fh = platform.hover_force
    psi = np.linspace(-math.pi, math.pi, samples + 1)
    delta = np.degrees(gtmr_core.tilt_curve(z0, fh, psi))
    lim = gtmr_core.tilt_limits(z0, fh)
    fig = plt.figure(figsize=(5.5, 5.5))
    ax = fig.add_subplot(projection="polar")
    if np.all(np.isnan(delta)):
        ax.set_title((title + "\n" if title else "") + "no level hover: no tilted hover", fontsize=9)
    else:
        ax.plot(psi, delta, color="tab:red", label="delta_max(psi)")
        ax.fill(psi, delta, color="tab:red", alpha=0.15)
        ax.plot([lim.tilt_max_azimuth], [math.degrees(lim.tilt_max)], "o", color="k",
                label=f"tilt_max {math.degrees(lim.tilt_max):.4g} deg")
        ax.plot(np.linspace(-math.pi, math.pi, 361), np.full(361, math.degrees(lim.tilt_omni)), "--", color="tab:blue",
                label=f"tilt_omni {math.degrees(lim.tilt_omni):.4g} deg")
        ax.set_title((title + "\n" if title else "") + "hover tilt toward azimuth psi [deg]", fontsize=9)
        ax.legend(loc="lower left", bbox_to_anchor=(-0.1, -0.15), fontsize=7)
    with atomic_file(path) as tmp:
        fig.savefig(tmp, dpi=130, bbox_inches="tight")
    plt.close(fig)


@click.command(epilog="""\b
Examples:
  gtmr polytope --rotors 6 --alpha 35 --beta 10 --out fig.png
  gtmr polytope --rotors 6 --alpha 35 --beta 10 --out fig.svg --tilt-out polar.png
  gtmr polytope --platform examples/hexa_tilted.toml --out hexa.pdf
""")
@platform_options
@click.option("--out", type=str, default="polytope.png", show_default=True,
              help="3-D figure (PNG, SVG or PDF): zonotope with Z0, Z0 with the hover plane, Z0 with the sphere cap.")
@click.option("--tilt-out", type=str, default=None, help="Polar plot of the tilt curve (PNG, SVG or PDF).")
def polytope(platform_file, rotors, alpha, beta, arm, cf, kappa, umax, twr, mass, out, tilt_out):
    """Draw the force zonotope and the zero-moment polytope Z0 in 3-D with the
    hover plane and the hover sphere cap; optionally the tilt curve."""
    out_path = check_figure_path(out, "--out")
    tilt_path = check_figure_path(tilt_out, "--tilt-out") if tilt_out else None
    platform = platform_from_options(platform_file, rotors, alpha, beta, arm, cf, kappa, umax, twr, mass)
    title = f"{platform.n} rotors" + (f", alpha = {alpha:g} deg, beta = {beta:g} deg" if platform_file is None else "")
    plot_polytope_panels(platform, out_path, title=title)
    click.echo(f"wrote {out_path}")
    if tilt_path:
        plot_tilt_polar(platform, tilt_path, title=title)
        click.echo(f"wrote {tilt_path}")
