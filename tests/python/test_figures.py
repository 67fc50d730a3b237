"""`gtmr figures` and the heat maps: every entry of the figure index is drawn,
non-empty and listed in index.html with a caption that states its parameters;
the numbers captions quote agree with independent computations; heat maps come
in PNG, SVG and PDF and carry the level-hover boundary."""

from __future__ import annotations

import html
import itertools
import math
import re
from pathlib import Path

import gtmr_core
import matplotlib.image as mpimg
import numpy as np
import pytest
from click.testing import CliRunner
from conftest import force_moment, z0_points_bruteforce
from gtmr_core import plot, study
from gtmr_core.figures import FIGURES, SWEEPS, THESIS_KAPPA, caption_text, run_sweeps
from gtmr_core.io import open_dataset as open_grid
from gtmr_core.plot import HeatmapCanvas, layout, write_heatmaps
from scipy.spatial import ConvexHull

from gtmr_cli.main import cli


@pytest.fixture(scope="module")
def figure_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("figs") / "out"
    r = CliRunner().invoke(cli, ["figures", "--out", str(d), "--step", "10", "-q"])
    assert r.exit_code == 0, r.stderr
    return d


def test_every_figure_is_written_and_not_empty(figure_dir):
    for fig in FIGURES:
        path = figure_dir / f"{fig.name}.png"
        assert path.is_file(), fig.name
        img = mpimg.imread(path)
        assert img.shape[0] > 300 and img.shape[1] > 300
        # Not a blank canvas: plenty of distinct colours.
        assert len(np.unique(img.reshape(-1, img.shape[-1])[::31], axis=0)) > 50, fig.name


def test_every_thesis_heat_map_and_polytope_figure_is_covered():
    thesis = {f.thesis for f in FIGURES}
    for wanted in (
        "3.4a",
        "3.4b",
        "3.5a",
        "3.5b",
        "3.6a",
        "3.6b",
        "3.7",
        "3.8",
        "3.9a",
        "3.9b",
        "3.10",
        "3.11",
        "3.14",
        "3.15a",
        "3.15b",
        "3.15c",
        "3.16",
        "3.19",
    ):
        assert wanted in thesis
    assert len({f.name for f in FIGURES}) == len(FIGURES)


def test_index_lists_each_figure_with_caption_parameters_and_thesis_number(figure_dir):
    page = (figure_dir / "index.html").read_text()
    assert page.startswith("<!DOCTYPE html>")
    figures = re.findall(r"<figure id=\"([^\"]+)\">(.*?)</figure>", page, flags=re.DOTALL)
    assert [name for name, _ in figures] == [f.name for f in FIGURES]
    for (_name, body), fig in zip(figures, FIGURES):
        assert f'src="{fig.name}.png"' in body
        assert f"Thesis figure {fig.thesis}" in body
        assert html.escape(caption_text(fig)) in body and "{" not in caption_text(fig)
        # The parameters the figure's numbers come from.
        n = SWEEPS[fig.sweep].n if fig.kind == "heatmap" else fig.n
        assert f"n = {n}," in body and "c_f = u_max = 1" in body
        if fig.kind != "heatmap":
            assert f"alpha = {fig.alpha:g} deg, beta = {fig.beta:g} deg" in body
        if fig.uses_moment:
            assert "l = 1 m" in body and f"kappa = {fig.drag:g}" in body
        if fig.uses_hover_force:
            assert f"TWR = 2 (f_h = {n / 2:g})" in body


def test_what_a_figure_states_is_what_it_depends_on():
    """The force zonotope depends on neither l, kappa nor f_h: captions say so, the others state them."""
    p = gtmr_core.make_gtmr(6, math.radians(35), math.radians(10))
    q = gtmr_core.make_gtmr(
        6, math.radians(35), math.radians(10), arm_length=0.3, kappa=0.05, thrust_to_weight=4
    )
    assert gtmr_core.zonotope_volume(gtmr_core.force_matrix(p)) == gtmr_core.zonotope_volume(
        gtmr_core.force_matrix(q)
    )
    assert gtmr_core.zero_moment_polytope(p).volume != pytest.approx(gtmr_core.zero_moment_polytope(q).volume)
    for fig in FIGURES:
        zonotope_only = fig.metric == "force_volume" or (fig.kind == "polytope" and not fig.z0)
        assert fig.uses_moment == (not zonotope_only), fig.name
        assert ("independent of l" in fig.parameters(1.0)) == zonotope_only, fig.name


def test_sweeps_are_run_with_the_parameters_the_captions_state():
    datasets = run_sweeps(45.0, set(SWEEPS))
    for key, spec in SWEEPS.items():
        attrs = datasets[key].attrs
        assert (attrs["n"], attrs["kappa"], attrs["arm_length"], attrs["thrust_to_weight"]) == (
            spec.n,
            spec.kappa,
            1.0,
            2.0,
        )


def test_figures_rejects_bad_input(tmp_path):
    r = CliRunner().invoke(cli, ["figures", "--out", str(tmp_path / "a" / "b")])
    assert r.exit_code == 2 and "does not exist" in r.stderr
    r = CliRunner().invoke(cli, ["figures", "--out", str(tmp_path), "--only", "fig9_9"])
    assert r.exit_code == 2 and "unknown figure" in r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def small_ds():
    deg = np.radians(np.arange(-90, 91, 10.0))
    return study.sweep(6, deg, deg, ["force_volume", "level_hover", "tilt_max"])


@pytest.mark.parametrize("fmt, magic", [("png", b"\x89PNG"), ("svg", b"<?xml"), ("pdf", b"%PDF")])
def test_heat_maps_in_every_format(tmp_path, small_ds, fmt, magic):
    paths = write_heatmaps(small_ds, tmp_path / "maps", fmt=fmt)
    assert [p.name for p in paths] == [f"force_volume.{fmt}", f"level_hover.{fmt}", f"tilt_max.{fmt}"]
    for p in paths:
        assert p.read_bytes().startswith(magic) and p.stat().st_size > 3000


def test_heat_map_draws_the_level_hover_boundary(tmp_path, small_ds):
    canvas = HeatmapCanvas(small_ds)
    assert canvas.has_boundary
    assert len(canvas.ax.collections) >= 1  # the contour
    # Without level_hover in the file, the closed form (3.9) of the even-n GTMR is used.
    only_volume = small_ds[["force_volume"]]
    assert HeatmapCanvas(only_volume).has_boundary


def test_heat_map_png_rendering_equals_matplotlib_savefig(tmp_path, small_ds):
    """write_png renders the static parts once and redraws the rest: every pixel of every
    map, the first and the later ones, is that of matplotlib's own savefig."""
    fast = HeatmapCanvas(small_ds)
    # A title of one's own replaces the sweep's line, a static part: rendered again.
    for name, title in [
        ("force_volume", None),
        ("level_hover", None),
        ("tilt_max", "mine"),
        ("force_volume", None),
    ]:
        fast.draw(name, title)
        fast.write_png(tmp_path / "fast.png")
        reference = HeatmapCanvas(small_ds).draw(name, title)
        reference.savefig(tmp_path / "reference.png", format="png")
        a, b = mpimg.imread(tmp_path / "fast.png"), mpimg.imread(tmp_path / "reference.png")
        # The fast path writes RGB, savefig RGBA: the figure is opaque.
        assert a.shape == b.shape[:2] + (3,) and np.all(b[..., 3] == 1.0), name
        assert np.array_equal(a, b[..., :3]), name


def test_a_fixed_angle_gives_a_curve(tmp_path):
    ds = study.sweep(6, np.radians(np.arange(0, 91, 5.0)), [0.0], ["force_volume", "level_hover"])
    p = plot.save(plot.heatmap(ds, "force_volume"), tmp_path / "curve.png")
    assert p.stat().st_size > 3000


def test_fixed_geometry_sweep_draws_curves_per_failure(tmp_path):
    """A PX4 file (no alpha/beta): thrust-to-weight on x, one line per failure set."""
    px4 = Path(__file__).resolve().parents[2] / "examples" / "px4_hex_tilted.toml"
    out = tmp_path / "px4.nc"
    r = CliRunner().invoke(
        cli,
        [
            "sweep",
            "--platform",
            str(px4),
            "--twr",
            "1.5:3:0.5",
            "--failed",
            "none",
            "--failed",
            "any1",
            "--metric",
            "hover_margin",
            "--out",
            str(out),
            "-q",
        ],
    )
    assert r.exit_code == 0, r.stderr
    assert [p.name for p in (tmp_path / "px4_plots").iterdir()] == ["hover_margin.png"]
    assert layout(open_grid(out)) == ("curve", "thrust_to_weight", "failed", [])


# Independent computations (numpy and scipy, docs/model.md section 3) for the numbers of figure 3.6.


def zonotope_volume(F: np.ndarray) -> float:
    """(3.3)-(3.4): the sum of |det| over every 3-subset of generators (u_max = 1)."""
    return sum(abs(np.linalg.det(F[:, list(c)])) for c in itertools.combinations(range(F.shape[1]), 3))


def thesis_volume(F: np.ndarray, B: np.ndarray) -> float:
    """The thesis's polytope (3.3.2): the hull of F w_S over the 8 subset sums of B's columns,
    each scaled so its largest component is at most u_max = 1."""
    points = []
    for S in itertools.product((0.0, 1.0), repeat=3):
        w = B @ np.array(S)
        points.append(F @ (w / max(1.0, w.max())))
    return ConvexHull(np.array(points)).volume


def auto_basis(M: np.ndarray) -> np.ndarray:
    """(3.6) -> (3.8): the echelon kernel basis [I; -M2^-1 M1] of M = [M1 M2], each column shifted by
    its minimum times 1_n (1_n is in Ker M) and scaled to a largest entry of 1."""
    B = np.vstack([np.eye(3), -np.linalg.solve(M[:, 3:], M[:, :3])])
    B = B - B.min(axis=0)
    return B / B.max(axis=0)


def ratios(kappa: float) -> tuple:
    p = gtmr_core.make_gtmr(6, math.radians(34), math.radians(10), kappa=kappa)
    F, M = force_moment(p)
    vol_z = zonotope_volume(F)
    return ConvexHull(z0_points_bruteforce(p)).volume / vol_z, thesis_volume(F, auto_basis(M)) / vol_z, F


def test_thesis_drag_reproduces_the_thesis_kernel_basis():
    """THESIS_KAPPA is the kappa / l at which the echelon basis is the thesis's (3.6) to its digits."""
    p = gtmr_core.make_gtmr(6, math.radians(34), math.radians(10), kappa=THESIS_KAPPA)
    _, M = force_moment(p)
    B = np.vstack([np.eye(3), -np.linalg.solve(M[:, 3:], M[:, :3])])
    thesis = np.array([[1, 0.01728, -0.01728], [0.01698, 1, -0.01728], [0.01698, -0.01698, 1]])
    assert np.abs(B[3:] - thesis).max() < 5e-4  # 1.00029 printed as 1; the small entries to 5 decimals
    assert np.round(B[3:][np.abs(thesis) < 0.5], 5).tolist() == thesis[np.abs(thesis) < 0.5].tolist()


def test_fig_3_6b_caption_numbers():
    caption = caption_text(next(f for f in FIGURES if f.thesis == "3.6b"))
    exact, approx, F = ratios(THESIS_KAPPA)
    exact_no_drag, approx_no_drag, _ = ratios(0.0)
    assert f"vol Z0 / vol Z = {exact:.4f} exactly" in caption
    assert f"gives {approx:.4f}" in caption and approx < exact
    assert (
        f"the ratio is {exact_no_drag:.4f}" in caption and f"{exact_no_drag:.4f}" == "0.6916"
    )  # docs/model.md section 9
    assert approx_no_drag == pytest.approx(exact_no_drag, abs=1e-12)  # "exact without drag"
    # The thesis's 66 %: its hand-made basis (3.7), as printed, at the thesis's drag.
    e = 0.01698
    manual = np.array([[1, 0, e], [0, 1, e], [0, e, 1], [1, e, 0], [e, 1, 0], [e, 0, 1]])
    assert round(100 * thesis_volume(F, manual) / zonotope_volume(F)) == 66 and "66 %" in caption


@pytest.mark.parametrize("alpha, beta", [(35, 10), (-50, 30), (10, 40), (80, -60)])
def test_without_drag_the_thesis_approximation_of_the_hexarotor_is_exact(alpha, beta):
    """Why figures 3.6 and 3.7 use the thesis's drag: at kappa = 0 the maps would be equal."""
    p = gtmr_core.make_gtmr(6, math.radians(alpha), math.radians(beta))
    F, M = force_moment(p)
    exact = ConvexHull(z0_points_bruteforce(p)).volume
    assert thesis_volume(F, auto_basis(M)) == pytest.approx(exact, rel=1e-9)
    q = gtmr_core.make_gtmr(6, math.radians(alpha), math.radians(beta), kappa=THESIS_KAPPA)
    Fq, Mq = force_moment(q)
    assert thesis_volume(Fq, auto_basis(Mq)) < ConvexHull(z0_points_bruteforce(q)).volume * (1 - 1e-3)


def test_fig_3_9_captions_hover_claims():
    """3.9a hovers, 3.9b does not: level hover of the even-n GTMR is 6 cos(alpha) cos(beta) >= f_h = 3."""
    for fig, hovers in (("3.9a", True), ("3.9b", False)):
        f = next(x for x in FIGURES if x.thesis == fig)
        assert (6 * math.cos(math.radians(f.alpha)) * math.cos(math.radians(f.beta)) >= 3) == hovers
        assert ("level hover possible" in f.caption) == hovers
