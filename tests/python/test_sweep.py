"""Design-space sweeps: the engine against independent numpy/scipy computations, the
thesis's peak counts, the files (NetCDF, CSV, zarr), the command line and its
errors, and interrupting and resuming a sweep."""

from __future__ import annotations

import itertools
import json
import math
import random
import re
import signal
import subprocess
import time
from pathlib import Path

import gtmr_core
import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner
from conftest import force_moment, start_gtmr, z0_points_bruteforce
from gtmr_core import study
from gtmr_core._hold import ENV as HOLD_ENV
from gtmr_core.io import open_dataset as open_grid
from scipy import ndimage
from scipy.spatial import ConvexHull
from test_hover_tilt import clipped_volume_scipy, margin_bruteforce, max_level_force, tilt_curve_numpy

from gtmr_cli.main import cli
from gtmr_cli.sweep import build_plan

ALL = list(gtmr_core.METRICS)


def run(*args: str):
    """Invoke `gtmr ARGS...` in-process; returns click's Result (exit_code, stdout, stderr)."""
    return CliRunner().invoke(cli, list(args))


def same(a: np.ndarray, b: np.ndarray) -> bool:
    """Bitwise-equal arrays, NaN equal to NaN."""
    return a.shape == b.shape and bool(np.all((a == b) | (np.isnan(a) & np.isnan(b))))


def analyze_point(n: int, alpha_deg: float, beta_deg: float, metrics=ALL, **kw) -> np.ndarray:
    p = gtmr_core.make_gtmr(n, math.radians(alpha_deg), math.radians(beta_deg), **kw)
    r = gtmr_core.analyze(p, metrics=metrics)
    return np.array([r.metric(m) for m in metrics])


# ---------------------------------------------------------------------------------------------
# Engine


def rank(A: np.ndarray) -> int:
    """Singular values above 1e-10 times the largest (numpy)."""
    sv = np.linalg.svd(A, compute_uv=False)
    return int(np.sum(sv > 1e-10 * sv.max())) if sv.size and sv.max() > 0 else 0


def zonotope_volume_numpy(G: np.ndarray) -> float:
    """Thesis (3.3)-(3.4), docs/model.md section 3.1: the sum over d-subsets of generators (columns) of |det|."""
    d = G.shape[0]
    return float(sum(abs(np.linalg.det(G[:, list(c)])) for c in itertools.combinations(range(G.shape[1]), d)))


def tilt_extremes_numpy(hull: ConvexHull, fh: float) -> tuple[float, float]:
    """(max, min) [rad] over psi of the numpy tilt curve: a grid of 20001 azimuths, refined
    to 3e-7 rad around every sampled local extreme within 1e-3 of the best."""
    psi = np.linspace(-math.pi, math.pi, 20001)
    d = tilt_curve_numpy(hull, fh, psi)
    step = psi[1] - psi[0]
    out = []
    for sign in (1.0, -1.0):
        v = sign * d
        peaks = np.flatnonzero((v >= np.roll(v, 1)) & (v >= np.roll(v, -1)) & (v >= v.max() - 1e-3))
        best = max(
            float((sign * tilt_curve_numpy(hull, fh, np.linspace(psi[i] - step, psi[i] + step, 2001))).max())
            for i in peaks
        )
        out.append(sign * best)
    return out[0], out[1]


def independent_metrics(p: gtmr_core.Platform, failed=(), margin: bool = False) -> dict[str, float]:
    """Metrics of docs/model.md section 10 computed in numpy/scipy (brute-force slice vertices, scipy hulls and
    LPs, the numpy tilt curve), none by the core; a metric is left out where the reference
    cannot decide it (f_h within rounding of the largest level force, tilt of a flat Z0)."""
    F, M = force_moment(p)
    working = [i for i in range(p.n) if i not in failed]
    W = np.vstack([F, M])[:, working]
    out = {
        "rank_F": rank(F[:, working]),
        "rank_M": rank(M[:, working]),
        "rank_W": rank(W),
        "force_volume": zonotope_volume_numpy((F * p.u_max)[:, working]),
        "moment_volume": zonotope_volume_numpy((M * p.u_max)[:, working]),
    }
    out["fully_actuated"] = float(out["rank_W"] == 6)
    out["wrench_volume"] = zonotope_volume_numpy(W * p.u_max[working]) if len(working) >= 6 else 0.0
    pts = z0_points_bruteforce(p, failed)
    dim = rank(pts - pts[0]) if len(pts) > 1 else 0
    hull = ConvexHull(pts) if dim == 3 else None
    out["z0_volume"] = hull.volume if hull else 0.0
    if hull:
        out["z0_vertices"] = float(len(hull.vertices))
    out["max_force"] = float(np.linalg.norm(pts, axis=1).max())
    fh, top = p.hover_force, max_level_force(p, failed)
    if abs(top - fh) > 1e-9 * fh:
        level = top > fh
        out["level_hover"] = float(level)
        tilt = ["tilt_max", "tilt_omni", "roll_min", "roll_max", "pitch_min", "pitch_max"]
        if not level:
            out.update(dict.fromkeys(tilt, math.nan))
            out["hover_volume"] = 0.0
        elif hull:
            out["hover_volume"] = clipped_volume_scipy(hull, fh)
            out["tilt_max"], out["tilt_omni"] = tilt_extremes_numpy(hull, fh)

            def curve(psi: float) -> float:
                return float(tilt_curve_numpy(hull, fh, np.array([psi]))[0])

            out["roll_max"], out["roll_min"] = curve(math.pi / 2), -curve(-math.pi / 2)
            out["pitch_max"], out["pitch_min"] = curve(math.pi), -curve(0.0)  # R = Ry(theta): psi = 180 deg
        elif dim == 1:  # a vertical segment: no tilt at all
            out.update(dict.fromkeys(tilt, 0.0))
            out["hover_volume"] = 0.0
    if margin:
        out["hover_margin"] = margin_bruteforce(p, failed)
        out["hoverable"] = float(out["rank_M"] == 3 and out["hover_margin"] > 1e-10 * p.u_max.max())
    return out


# Tolerances against the references: exact formulas and hulls to rounding; the tilt extremes
# to the refinement of tilt_extremes_numpy; the margin to its bisection.
TOLERANCE = {
    "force_volume": 1e-12,
    "moment_volume": 1e-12,
    "wrench_volume": 1e-12,
    "z0_volume": 1e-9,
    "max_force": 1e-12,
    "hover_volume": 1e-9,
    "tilt_max": 1e-6,
    "tilt_omni": 1e-6,
    "roll_min": 1e-9,
    "roll_max": 1e-9,
    "pitch_min": 1e-9,
    "pitch_max": 1e-9,
    "hover_margin": 1e-9,
}


def assert_metrics(values: dict[str, float], expected: dict[str, float], where: object) -> None:
    """Every expected metric in `values`: NaN for NaN, else within TOLERANCE (exact for counts and flags)."""
    for name, ref in expected.items():
        got = values[name]
        if math.isnan(ref):
            assert math.isnan(got), (where, name, got)
        else:
            tol = TOLERANCE.get(name, 0.0)
            assert got == pytest.approx(ref, rel=tol, abs=tol), (where, name, got, ref)


def test_small_sweep_against_independent_computations():
    """Every point of a 5 x 4 grid, all metrics the numpy/scipy references decide, on the row
    the grid order says."""
    alphas, betas = [-60.0, -10.0, 0.0, 35.0, 80.0], [-45.0, 0.0, 10.0, 70.0]
    grid = gtmr_core.SweepGrid([("alpha", np.radians(alphas)), ("beta", np.radians(betas))], n=6)
    values = gtmr_core.sweep(grid, threads=2)
    assert values.shape == (20, len(ALL))
    counts = dict.fromkeys(ALL, 0)
    for k, (a, b) in enumerate(itertools.product(alphas, betas)):
        p = gtmr_core.make_gtmr(6, math.radians(a), math.radians(b))
        expected = independent_metrics(p, margin=True)
        assert_metrics(dict(zip(ALL, values[k])), expected, (a, b))
        for name in expected:
            counts[name] += 1
    # What the references decided: the boundary point (alpha = -60, beta = 0, where
    # n cos(alpha) cos(beta) = f_h) and the flat Z0 of alpha = 0 drop out of some.
    assert min(counts[m] for m in ("rank_F", "force_volume", "z0_volume", "max_force")) == 20
    assert counts["level_hover"] == 19 and counts["tilt_omni"] == 19 and counts["hover_volume"] == 19
    assert counts["hover_margin"] == counts["hoverable"] == 20


def test_sweep_over_rotors_kappa_twr_and_failures():
    """A 6-axis grid against the numpy/scipy references: Z0's volume and the tilt everywhere,
    the margin and robust1 at a few points (their brute force is slow)."""
    sets = [[], [0], [1, 3]]
    axes = [
        ("rotors", [4, 6]),
        ("kappa", [0.0, 0.05]),
        ("thrust_to_weight", [1.5, 3.0]),
        ("failed", [0, 1, 2]),
        ("alpha", np.radians([20.0, 40.0])),
        ("beta", np.radians([-5.0, 15.0])),
    ]
    metrics = ["z0_volume", "hover_margin", "tilt_omni", "robust1"]
    grid = gtmr_core.SweepGrid(axes, n=6, arm_length=0.5, failure_sets=sets)
    values = gtmr_core.sweep(grid, metrics, threads=3)
    assert grid.shape == (2, 2, 2, 3, 2, 2)
    with_margin = {
        (4, 0.05, 3.0, 0, 40.0, 15.0),
        (6, 0.05, 3.0, 0, 20.0, 15.0),
        (6, 0.05, 1.5, 0, 40.0, -5.0),
        (6, 0.05, 3.0, 1, 40.0, 15.0),
        (6, 0.05, 3.0, 2, 20.0, 15.0),
    }
    tilted, robust = 0, []
    points = itertools.product((4, 6), (0.0, 0.05), (1.5, 3.0), range(3), (20.0, 40.0), (-5.0, 15.0))
    for k, (n, kappa, twr, s, a, b) in enumerate(points):
        p = gtmr_core.make_gtmr(
            n, math.radians(a), math.radians(b), arm_length=0.5, kappa=kappa, thrust_to_weight=twr
        )
        ref = independent_metrics(p, sets[s], margin=(n, kappa, twr, s, a, b) in with_margin)
        expected = {m: ref[m] for m in ("z0_volume", "tilt_omni", "hover_margin") if m in ref}
        tilted += "tilt_omni" in expected and not math.isnan(expected["tilt_omni"])
        if "hover_margin" in ref:  # robust1: hoverable after any one more failure
            working = [j for j in range(n) if j not in sets[s]]
            single = [margin_bruteforce(p, [*sets[s], i]) for i in working]
            hoverable = [
                m > 1e-10 and rank(force_moment(p)[1][:, [j for j in working if j != i]]) == 3
                for i, m in zip(working, single)
            ]
            expected["robust1"] = float(all(hoverable))
            robust.append(expected["robust1"])
        assert_metrics(dict(zip(metrics, values[k])), expected, (n, kappa, twr, sets[s], a, b))
    assert tilted == 32  # the tilt reference decided a number (16 solid Z0, 16 vertical segments)
    assert sorted(robust) == [0.0, 0.0, 0.0, 0.0, 1.0]


def test_chunks_and_threads_give_identical_numbers():
    plan = study.plan(6, np.radians(np.arange(-90, 91, 20.0)), np.radians(np.arange(-90, 91, 30.0)), chunk=2)
    whole = gtmr_core.sweep(plan.grid, list(plan.metrics), threads=1)
    parts = np.vstack(
        [gtmr_core.sweep(plan.grid, list(plan.metrics), b, e, threads=2) for b, e in plan.chunks()]
    )
    assert len(plan.chunks()) == 5
    assert same(whole, parts)


def test_progress_callback_and_cancellation():
    grid = gtmr_core.SweepGrid([("alpha", np.radians(np.arange(0, 90, 2.0))), ("beta", [0.1, 0.2])], n=6)
    seen = []
    gtmr_core.sweep(grid, ["z0_volume"], progress=lambda d, t: seen.append((d, t)), progress_interval=0.001)
    assert seen[-1] == (grid.size, grid.size)
    assert all(a[0] <= b[0] for a, b in zip(seen, seen[1:]))

    class Stop(Exception):
        pass

    def stop(done, total):
        raise Stop

    with pytest.raises(Stop):
        gtmr_core.sweep(grid, ALL, progress=stop, progress_interval=0.001)
    # The engine is usable again right after (no worker left running).
    assert gtmr_core.sweep(grid, ["force_volume"], 0, 3).shape == (3, 1)


def test_grid_validation_raises_value_error():
    with pytest.raises(ValueError, match="sweep axis 'gamma'"):
        gtmr_core.SweepGrid([("gamma", [1.0])])
    with pytest.raises(ValueError, match="rotors = 2.5"):
        gtmr_core.SweepGrid([("rotors", [2.5])])
    with pytest.raises(ValueError, match="metric 'volume'"):
        gtmr_core.sweep(gtmr_core.SweepGrid([("alpha", [0.1])]), ["volume"])


@pytest.mark.parametrize("n", [6, 8])
def test_force_volume_map_has_one_maximum_per_rotor(n):
    """Thesis 3.2: over [-90, 90]^2 the hexarotor's volume map has 6 peaks, the octorotor's 8."""
    deg = np.arange(-90.0, 91.0)
    grid = gtmr_core.SweepGrid([("alpha", np.radians(deg)), ("beta", np.radians(deg))], n=n)
    v = gtmr_core.sweep(grid, ["force_volume"])[:, 0].reshape(181, 181)
    local_max = (v == ndimage.maximum_filter(v, size=3, mode="constant", cval=-np.inf)) & (v > 0)
    peaks = np.argwhere(local_max)
    assert len(peaks) == n
    # They sit on a ring, n-fold symmetric: all equally high.
    heights = v[local_max]
    assert np.ptp(heights) < 1e-3 * heights.max()


# ---------------------------------------------------------------------------------------------
# Files


@pytest.fixture(scope="module")
def small_nc(tmp_path_factory):
    """A small every-metric sweep written by the command line."""
    d = tmp_path_factory.mktemp("sweep")
    out = d / "hexa.nc"
    r = run(
        "sweep",
        "--rotors",
        "6",
        "--alpha",
        "-60:60:5",
        "--beta",
        "-30:30:10",
        "--out",
        str(out),
        "--no-plots",
    )
    assert r.exit_code == 0, r.output + r.stderr
    return out, r


def test_netcdf_has_degrees_units_and_descriptions(small_nc):
    out, _ = small_nc
    ds = xr.open_dataset(out)
    assert list(ds.dims) == ["alpha", "beta"]
    assert ds.alpha.attrs["units"] == "deg" and ds.beta.attrs["units"] == "deg"
    assert ds.alpha.values[0] == -60 and ds.alpha.values[-1] == 60 and len(ds.alpha) == 25
    assert set(ds.data_vars) == set(ALL)
    for name in ALL:
        info = gtmr_core.metric_info(name)
        assert ds[name].attrs["units"] == ("deg" if info.is_angle else info.unit)
        assert ds[name].attrs["description"] == info.description
    for key, value in {
        "n": 6,
        "arm_length": 1.0,
        "kappa": 0.0,
        "c_f": 1.0,
        "u_max": 1.0,
        "thrust_to_weight": 2.0,
        "failed": "none",
    }.items():
        assert ds.attrs[key] == value
    assert ds.attrs["gtmr_version"] == gtmr_core.__version__ and "docs/model.md" in ds.attrs["conventions"]
    # docs/model.md section 9 at alpha = 35, beta = 10 (angles in degrees in the file).
    p = ds.sel(alpha=35.0, beta=10.0)
    assert float(p.z0_volume) == pytest.approx(5.516206, abs=1e-6)
    assert float(p.tilt_max) == pytest.approx(20.1349, abs=1e-4)
    assert float(p.tilt_omni) == pytest.approx(13.1431, abs=1e-4)
    assert float(p.roll_min) == pytest.approx(-19.5705, abs=1e-4)
    # Flags are 0/1 integers; tilt is NaN without level hover.
    for flag in ("level_hover", "hoverable", "fully_actuated", "robust1", "robust2"):
        assert ds[flag].dtype == np.int8 and set(np.unique(ds[flag].values)) <= {0, 1}
    # Level hover by thesis (3.9)-(3.10), n cos(alpha) cos(beta) >= f_h = 3, away from the
    # boundary (alpha = +-60, beta = 0), and NaN tilt exactly where it fails.
    top = 6 * np.cos(np.radians(ds.alpha.values))[:, None] * np.cos(np.radians(ds.beta.values))[None, :]
    decided = np.abs(top - 3.0) > 1e-9
    no_hover = top < 3.0
    assert (no_hover & decided).sum() == 16 and (~no_hover & decided).sum() == 175 - 16 - 2
    assert np.array_equal(ds.level_hover.values[decided] == 0, no_hover[decided])
    assert np.isnan(ds.tilt_max.values[no_hover & decided]).all()
    assert not np.isnan(ds.tilt_max.values[~no_hover & decided]).any()


def test_file_values_equal_point_calls_in_cli_units(small_nc):
    out, _ = small_nc
    ds = xr.open_dataset(out)
    for a, b in [(-55.0, -30.0), (0.0, 0.0), (35.0, 10.0), (60.0, 20.0)]:
        expected = analyze_point(6, a, b)
        got = np.array([float(ds[m].sel(alpha=a, beta=b)) for m in ALL])
        conv = np.array(
            [math.degrees(x) if gtmr_core.metric_info(m).is_angle else x for m, x in zip(ALL, expected)]
        )
        assert np.allclose(got, conv, rtol=0, atol=1e-12, equal_nan=True), (a, b)


def test_summary_reports_peaks_and_hoverable_share(small_nc):
    _, r = small_nc
    assert "175 points" in r.stdout
    assert "z0_volume" in r.output and "level hover:" in r.output and "statically hoverable:" in r.output
    assert "wrote" in r.output


@pytest.mark.parametrize("suffix", [".csv", ".zarr"])
def test_csv_and_zarr_hold_the_same_grid(tmp_path, suffix):
    args = [
        "sweep",
        "--rotors",
        "6",
        "--alpha",
        "0:60:30",
        "--beta",
        "-10:10:10",
        "--metric",
        "z0_volume",
        "--metric",
        "tilt_max",
        "--metric",
        "level_hover",
        "--no-plots",
        "-q",
    ]
    assert run(*args, "--out", str(tmp_path / "a.nc")).exit_code == 0
    r = run(*args, "--out", str(tmp_path / f"a{suffix}"))
    assert r.exit_code == 0, r.stderr
    ref = open_grid(tmp_path / "a.nc")
    if suffix == ".zarr":
        other = open_grid(tmp_path / "a.zarr")
        xr.testing.assert_identical(ref, other)
        return
    text = (tmp_path / "a.csv").read_text().splitlines()
    assert text[0].startswith("# gtmr sweep")
    assert any(line.startswith("# units: alpha=deg, beta=deg, z0_volume=N^3, tilt_max=deg") for line in text)
    rows = [line for line in text if not line.startswith("#")]
    assert rows[0] == "alpha,beta,z0_volume,tilt_max,level_hover"
    data = np.genfromtxt(rows[1:], delimiter=",")
    assert data.shape == (9, 5)
    assert np.allclose(data[:, 2], ref.z0_volume.values.ravel(), rtol=0, atol=0)
    assert np.allclose(data[:, 3], ref.tilt_max.values.ravel(), rtol=0, atol=0, equal_nan=True)


def test_swept_parameters_become_dimensions(tmp_path):
    out = tmp_path / "study.nc"
    r = run(
        "sweep",
        "--rotors",
        "4,6",
        "--twr",
        "2:3:1",
        "--failed",
        "none",
        "--failed",
        "1",
        "--alpha",
        "30",
        "--beta",
        "0,10",
        "--metric",
        "delta_omni",
        "--out",
        str(out),
        "--no-plots",
        "-q",
    )
    assert r.exit_code == 0, r.stderr
    ds = xr.open_dataset(out)
    assert dict(ds.sizes) == {"rotors": 2, "thrust_to_weight": 2, "failed": 2, "alpha": 1, "beta": 2}
    assert list(ds.data_vars) == [
        "tilt_omni"
    ]  # the alias is stored under the registry's name (docs/model.md section 10)
    assert list(ds.failed.values) == ["none", "1"]
    for failed, rotors in (("none", None), ("1", [0])):
        v = float(ds.tilt_omni.sel(rotors=6, thrust_to_weight=3.0, failed=failed, alpha=30.0, beta=10.0))
        p = gtmr_core.make_gtmr(6, math.radians(30), math.radians(10), thrust_to_weight=3.0)
        expected = math.degrees(gtmr_core.analyze(p, metrics=["tilt_omni"], failed=rotors).tilt_omni)
        assert same(np.array([v]), np.array([expected]))
    assert float(ds.tilt_omni.sel(rotors=6, thrust_to_weight=3.0, failed="none", alpha=30.0, beta=10.0)) > 5


def test_platform_file_gives_the_fixed_parameters(tmp_path):
    f = tmp_path / "hexa.toml"
    f.write_text(
        "[platform]\nthrust_to_weight = 3\n[gtmr]\nrotors = 6\nalpha = 33\nbeta = 2\n"
        "arm_length = 0.25\nkappa = 0.016\n"
    )
    out = tmp_path / "f.nc"
    r = run(
        "sweep",
        "--platform",
        str(f),
        "--alpha",
        "30:40:10",
        "--beta",
        "0",
        "--metric",
        "robust1",
        "--out",
        str(out),
        "--no-plots",
        "-q",
    )
    assert r.exit_code == 0, r.stderr
    ds = xr.open_dataset(out)
    assert (
        ds.attrs["arm_length"] == 0.25 and ds.attrs["kappa"] == 0.016 and ds.attrs["thrust_to_weight"] == 3.0
    )
    p = gtmr_core.make_gtmr(6, math.radians(40), 0.0, arm_length=0.25, kappa=0.016, thrust_to_weight=3.0)
    assert int(ds.robust1.sel(alpha=40.0, beta=0.0)) == int(gtmr_core.analyze(p, metrics=["robust1"]).robust1)


def test_default_plan_is_the_readme_job():
    plan = build_plan(
        platform_file=None,
        rotors="6",
        alpha=None,
        beta=None,
        arm=None,
        kappa=None,
        twr=None,
        cf=None,
        umax=None,
        mass=None,
        failed=(),
        metrics=(),
    )
    assert plan.shape == (181, 181) and list(plan.metrics) == ALL
    assert plan.coords()["alpha"][0] == -90 and plan.coords()["alpha"][-1] == 90
    base = plan.grid.to_dict()["base"]
    assert base["thrust_to_weight"] == 2 and base["arm_length"] == 1 and base["kappa"] == 0


def test_default_output_names_and_heat_maps(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = run(
        "sweep",
        "--rotors",
        "6",
        "--alpha",
        "-90:90:30",
        "--beta",
        "-90:90:45",
        "--metric",
        "force_volume",
        "--metric",
        "level_hover",
    )
    assert r.exit_code == 0, r.stderr
    assert Path("gtmr_sweep_n6.nc").is_file()
    pngs = sorted(Path("gtmr_sweep_n6_plots").glob("*.png"))
    assert [p.name for p in pngs] == ["force_volume.png", "level_hover.png"]
    assert all(p.stat().st_size > 5000 for p in pngs)
    assert "gtmr_sweep_n6.nc" in r.output and "gtmr_sweep_n6_plots" in r.output
    assert not list(tmp_path.glob("*.partial")) and not list(tmp_path.glob(".*tmp*"))


@pytest.mark.parametrize(
    "args, message",
    [
        (["--alpha", "0:90"], "--alpha '0:90': expected X, START:STOP:STEP"),
        (["--alpha", "0:90:0"], "step 0 must be > 0"),
        (["--beta", "10:0:1"], "STOP 0 < START 10"),
        (["--alpha", "nan"], "--alpha"),
        (["--metric", "volume"], "--metric volume: unknown metric"),
        (["--out", "x.txt"], "unknown extension '.txt'"),
        (["--out", "missing/x.nc"], "does not exist"),
        (["--twr", "2", "--mass", "1"], "--twr and --mass are mutually exclusive"),
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:1"], "mutually exclusive"),
        (["--scheduler", "localhost"], "expected an address tcp://HOST:PORT"),
        (["--failed", "9"], "rotor 9 out of range; expected rotors 1..6"),
        (["--failed", "1,2,3,4,5,6"], "every rotor off"),
        (["--arm", "-1"], "--arm -1: -1 is out of range"),
        (["--plots", "d", "--no-plots"], "--plots and --no-plots are mutually exclusive"),
    ],
)
def test_bad_input_exits_2_with_one_line_and_writes_nothing(tmp_path, monkeypatch, args, message):
    monkeypatch.chdir(tmp_path)
    r = run("sweep", "--rotors", "6", *args)
    assert r.exit_code == 2
    assert r.stderr.startswith("gtmr: error: ") and r.stderr.count("\n") == 1
    assert message in r.stderr
    assert "Traceback" not in r.stderr and r.stdout == ""
    assert list(tmp_path.iterdir()) == []


def test_missing_rotors_and_conflicting_platform(tmp_path):
    r = run("sweep")
    assert r.exit_code == 2 and "missing --rotors" in r.stderr
    r = run("sweep", "--platform", str(tmp_path / "nowhere.toml"))
    assert r.exit_code == 2 and "nowhere.toml: no such file" in r.stderr
    f = tmp_path / "p.toml"
    f.write_text("[gtmr]\nrotors = 6\n")
    r = run("sweep", "--platform", str(f), "--rotors", "6")
    assert r.exit_code == 2 and "mutually exclusive" in r.stderr


def test_failed_write_leaves_no_file_and_keeps_the_old_one(tmp_path, monkeypatch):
    out = tmp_path / "a.nc"
    out.write_bytes(b"old contents")

    def broken(self, *a, **k):
        Path(a[0]).write_bytes(b"half")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", broken)
    r = run(
        "sweep",
        "--rotors",
        "6",
        "--alpha",
        "0",
        "--beta",
        "0",
        "--metric",
        "rank_F",
        "--out",
        str(out),
        "--no-plots",
        "-q",
    )
    assert r.exit_code == 2 and "No space left on device" in r.stderr
    assert out.read_bytes() == b"old contents"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.nc", "a.nc.partial"]  # the chunks survive


# ---------------------------------------------------------------------------------------------
# Interrupt and resume (a real process, Ctrl-C and kill -9)

SLOW = [
    "sweep",
    "--rotors",
    "6",
    "--alpha",
    "-90:90:2",
    "--beta",
    "-90:90:4",
    "--chunk",
    "1",
    "--threads",
    "1",
    "--no-plots",
    "-q",
]


def _start(args: list, cwd: Path, hold: int) -> subprocess.Popen:
    """`gtmr ARGS` in a process that waits at the boundary after `hold` chunks until it is
    signalled (gtmr_core._hold): it cannot finish first, however fast the machine."""
    return start_gtmr(args, cwd, PYTHONUNBUFFERED="1", **{HOLD_ENV: f"chunk:{hold}"})


def _wait_for_chunks(partial: Path, count: int, proc: subprocess.Popen, timeout: float = 60.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if partial.is_dir() and len(list(partial.glob("chunk_*.npy"))) >= count:
            return
        if proc.poll() is not None:
            raise AssertionError(f"sweep ended early: {proc.stderr.read()}")
        time.sleep(0.01)
    raise AssertionError("no chunk written in time")


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The uninterrupted sweep's file, written by the command in-process."""
    out = tmp_path_factory.mktemp("reference") / "r.nc"
    r = run(*SLOW, "--out", str(out))
    assert r.exit_code == 0, r.stderr
    return out


# SIGINT once; SIGKILL at seeded random moments: after a random number of chunks plus a
# random delay, so the kill lands anywhere in a chunk's computation or write - within the
# next two chunks, since the process holds after them until the signal arrives.
KILLS = [(signal.SIGINT, 0), (signal.SIGKILL, 1), (signal.SIGKILL, 2), (signal.SIGKILL, 3)]


@pytest.mark.parametrize(("sig", "seed"), KILLS, ids=[f"{signal.Signals(s).name}-{k}" for s, k in KILLS])
def test_interrupted_sweep_resumes_to_the_uninterrupted_file(tmp_path, reference, sig, seed):
    rng = random.Random(seed)
    out = tmp_path / "r.nc"
    partial = tmp_path / "r.nc.partial"
    count = rng.randint(1, 40)
    proc = _start([*SLOW, "--out", str(out)], tmp_path, hold=count + 2)
    try:
        _wait_for_chunks(partial, count, proc)
        time.sleep(rng.uniform(0.0, 0.02))
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    if sig == signal.SIGINT:
        assert proc.returncode == 130
        assert "interrupted" in err and "--resume" in err and "Traceback" not in err
    else:
        assert proc.returncode == -signal.SIGKILL
    done = len(list(partial.glob("chunk_*.npy")))
    assert count <= done <= count + 2 < 91, "the signal must land mid-way"
    assert not out.exists()
    assert not [p for p in tmp_path.iterdir() if p.name not in ("r.nc.partial",)], (
        "a half-written file was left"
    )
    r = run(*SLOW, "--out", str(out), "--resume")
    assert r.exit_code == 0, r.stderr
    assert not partial.exists()
    assert out.read_bytes() == reference.read_bytes()  # the same file, byte for byte
    xr.testing.assert_identical(open_grid(out), open_grid(reference))


def test_two_sweeps_into_one_output_do_not_mix(tmp_path, reference):
    """A second sweep onto the output of a running one is refused while the first holds the
    store's lock (naming its process), and cannot resume from the first's chunks later."""
    out = tmp_path / "r.nc"
    partial = tmp_path / "r.nc.partial"
    first = _start([*SLOW, "--out", str(out)], tmp_path, hold=3)
    try:
        _wait_for_chunks(partial, 3, first)  # holding at the chunk boundary, lock held
        chunks_before = sorted(p.name for p in partial.glob("chunk_*.npy"))
        other = [*SLOW, "--metric", "rank_F", "--out", str(out)]
        for args in (other, [*SLOW, "--out", str(out)], [*SLOW, "--out", str(out), "--resume"]):
            r = run(*args)
            assert r.exit_code == 2, r.stderr
            assert len(r.stderr.strip().splitlines()) == 1 and "Traceback" not in r.stderr
            assert "--out" in r.stderr and f"running sweep (gtmr pid {first.pid})" in r.stderr
        assert sorted(p.name for p in partial.glob("chunk_*.npy")) == chunks_before  # untouched
        first.send_signal(signal.SIGINT)
        first.communicate(timeout=60)
    finally:
        first.kill()
    assert first.returncode == 130
    r = run(*SLOW, "--metric", "rank_F", "--out", str(out), "--resume")  # another plan's chunks
    assert r.exit_code == 2 and "different sweep" in r.stderr
    r = run(*SLOW, "--out", str(out), "--resume")  # the first sweep's own chunks
    assert r.exit_code == 0, r.stderr
    assert out.read_bytes() == reference.read_bytes()


def test_stored_chunks_carry_the_sweep_fingerprint(tmp_path):
    """Chunks are named by their sweep: a store of another plan never reads them, even when
    plan.json is overwritten to look like its own."""
    a = study.plan(6, np.radians([0.0, 10.0]), np.radians([0.0]), ["rank_F"])
    b = study.plan(6, np.radians([0.0, 10.0]), np.radians([0.0]), ["z0_volume"])
    assert a.fingerprint() != b.fingerprint()
    mine = a.store(tmp_path / "s")
    with mine.locked():
        mine.start(resume=False)
        mine.save(0, np.ones((2, 1)))
    assert set(mine.finished(a.chunks())) == {0}
    theirs = b.store(tmp_path / "s")
    (tmp_path / "s" / "plan.json").write_text(json.dumps({"fingerprint": b.fingerprint()}))
    assert theirs.finished(b.chunks()) == {}
    with mine.locked(), pytest.raises(ValueError, match="in use by a running sweep"):
        with theirs.locked():  # another holder, as a second process would be
            pass


def test_resume_refuses_chunks_of_another_sweep(tmp_path):
    out = tmp_path / "x.nc"
    partial = tmp_path / "x.nc.partial"
    partial.mkdir()
    (partial / "plan.json").write_text('{"fingerprint": "something else"}')
    r = run(
        "sweep", "--rotors", "6", "--alpha", "0", "--beta", "0", "--out", str(out), "--resume", "--no-plots"
    )
    assert r.exit_code == 2 and "different sweep" in r.stderr
    assert not out.exists()


@pytest.mark.parametrize(
    ("axis", "values", "message"),
    [
        ("arm_length", [1.0, 1e-200, 2.0], "length scale"),
        ("kappa", [0.0, 1e40, 0.01], "length scale"),
        ("alpha", [0.0, math.nan, 0.1], "alpha = nan"),
        ("beta", [0.0, math.inf], "beta = inf"),
        ("kappa", [0.0, -1e-3], "kappa = -0.001"),
    ],
)
def test_a_bad_value_anywhere_on_an_axis_is_refused_before_any_point(axis, values, message):
    """Validating the grid checks every value against the generator's table and builds the
    axis's extremes (the scales are monotone), instead of one GTMR per value."""
    axes = {"alpha": [0.0], "beta": [0.0], axis: values}
    calls = []
    with pytest.raises(ValueError, match=re.escape(message)):
        gtmr_core.sweep(gtmr_core.SweepGrid(axes, n=6), ["rank_F"], progress=lambda d, t: calls.append(d))
    assert calls == []
