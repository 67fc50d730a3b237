"""`gtmr figures` and the heat maps: every entry of the figure index is drawn,
non-empty and listed in index.html; heat maps come in PNG, SVG and PDF and
carry the level-hover boundary."""

from __future__ import annotations

import html
import re
from pathlib import Path

import matplotlib.image as mpimg
import numpy as np
import pytest
from click.testing import CliRunner

from gtmr_cli.figures import FIGURES
from gtmr_cli.grid_io import open_grid
from gtmr_cli.heatmaps import HeatmapCanvas, layout, plot_metric, write_heatmaps
from gtmr_cli.main import cli
from gtmr_cli.sweep import gtmr_plan, run_sweep, to_dataset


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
    for wanted in ("3.4a", "3.4b", "3.5a", "3.5b", "3.6a", "3.6b", "3.7", "3.8", "3.9a", "3.9b", "3.10", "3.11",
                   "3.14", "3.15a", "3.15b", "3.15c", "3.16", "3.19"):
        assert wanted in thesis
    assert len({f.name for f in FIGURES}) == len(FIGURES)


def test_index_lists_each_figure_with_caption_parameters_and_thesis_number(figure_dir):
    page = (figure_dir / "index.html").read_text()
    assert page.startswith("<!DOCTYPE html>")
    figures = re.findall(r"<figure id=\"([^\"]+)\">(.*?)</figure>", page, flags=re.DOTALL)
    assert [name for name, _ in figures] == [f.name for f in FIGURES]
    for (name, body), fig in zip(figures, FIGURES):
        assert f'src="{fig.name}.png"' in body
        assert f"Thesis figure {fig.thesis}" in body
        assert "n = " in body and "deg" in body  # the parameters
        assert html.escape(fig.caption) in body


def test_figures_rejects_bad_input(tmp_path):
    r = CliRunner().invoke(cli, ["figures", "--out", str(tmp_path / "a" / "b")])
    assert r.exit_code == 2 and "does not exist" in r.stderr
    r = CliRunner().invoke(cli, ["figures", "--out", str(tmp_path), "--only", "fig9_9"])
    assert r.exit_code == 2 and "unknown figure" in r.stderr
    assert list(tmp_path.iterdir()) == []


@pytest.fixture(scope="module")
def small_ds():
    plan = gtmr_plan(6, alpha=np.arange(-90, 91, 10.0), beta=np.arange(-90, 91, 10.0),
                     metrics=["force_volume", "level_hover", "tilt_max"])
    return to_dataset(plan, run_sweep(plan).values)


@pytest.mark.parametrize("fmt, magic", [("png", b"\x89PNG"), ("svg", b"<?xml"), ("pdf", b"%PDF")])
def test_heat_maps_in_every_format(tmp_path, small_ds, fmt, magic):
    paths = write_heatmaps(small_ds, tmp_path / "maps", fmt=fmt)
    assert [p.name for p in paths] == [f"force_volume.{fmt}", f"level_hover.{fmt}", f"tilt_max.{fmt}"]
    for p in paths:
        assert p.read_bytes().startswith(magic) and p.stat().st_size > 3000


def test_heat_map_draws_the_level_hover_boundary(tmp_path, small_ds):
    canvas = HeatmapCanvas(small_ds)
    try:
        assert canvas.has_boundary
        assert len(canvas.ax.collections) >= 1  # the contour
    finally:
        canvas.close()
    # Without level_hover in the file, the closed form (3.9) of the even-n GTMR is used.
    only_volume = small_ds[["force_volume"]]
    canvas = HeatmapCanvas(only_volume)
    try:
        assert canvas.has_boundary
    finally:
        canvas.close()


def test_a_fixed_angle_gives_a_curve(tmp_path):
    plan = gtmr_plan(6, alpha=np.arange(0, 91, 5.0), beta=[0.0], metrics=["force_volume", "level_hover"])
    ds = to_dataset(plan, run_sweep(plan).values)
    p = plot_metric(ds, "force_volume", tmp_path / "curve.png")
    assert p.stat().st_size > 3000


def test_fixed_geometry_sweep_draws_curves_per_failure(tmp_path):
    """A PX4 file (no alpha/beta): thrust-to-weight on x, one line per failure set."""
    px4 = Path(__file__).resolve().parents[2] / "examples" / "px4_hex_tilted.toml"
    out = tmp_path / "px4.nc"
    r = CliRunner().invoke(cli, ["sweep", "--platform", str(px4), "--twr", "1.5:3:0.5", "--failed", "none",
                                 "--failed", "any1", "--metric", "hover_margin", "--out", str(out), "-q"])
    assert r.exit_code == 0, r.stderr
    assert [p.name for p in (tmp_path / "px4_plots").iterdir()] == ["hover_margin.png"]
    assert layout(open_grid(out)) == ("curve", "thrust_to_weight", "failed", [])
