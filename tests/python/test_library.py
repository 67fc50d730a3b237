"""gtmr_core is the library under the commands: ``gtmr_core.study.sweep`` gives the Dataset
``gtmr sweep`` writes, ``optimize(...).to_dict()`` is what ``gtmr optimize --json`` prints,
every plot function returns a matplotlib Figure drawn from the numbers it is given,
platforms survive ``save_platform`` -> ``load_platform`` bit for bit, no library module
imports click, and a missing optional dependency group is named in one line."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import gtmr_core
import matplotlib
import numpy as np
import pytest
import xarray as xr
from click.testing import CliRunner
from gtmr_core import io, plot, simulation, study
from gtmr_core.io import load_platform, save_platform, write_dataset
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.figure import Figure

from gtmr_cli.main import cli

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"


def gtmr(*args: str) -> str:
    r = CliRunner().invoke(cli, [str(a) for a in args])
    assert r.exit_code == 0, r.stderr
    return r.stdout


# ---------------------------------------------------------------------------------------------
# study.sweep is gtmr sweep


def deg(text: str) -> np.ndarray:
    """START:STOP:STEP [deg] as radians (the values the command line parses)."""
    a, b, s = (float(x) for x in text.split(":"))
    return np.radians(np.round(a + s * np.arange(math.floor((b - a) / s + 1e-9) + 1), 10))


SWEEP_CASES = {
    "default_metrics": (
        ["--rotors", "6", "--alpha", "-90:90:15", "--beta", "-90:90:30"],
        dict(n=6, alpha=deg("-90:90:15"), beta=deg("-90:90:30")),
    ),
    "failure_axis_and_drag": (
        [
            "--rotors",
            "6",
            "--alpha",
            "0:60:20",
            "--beta",
            "-20:20:20",
            "--kappa",
            "0.02",
            "--failed",
            "none",
            "--failed",
            "1",
            "--metric",
            "z0_volume",
            "--metric",
            "hover_margin",
            "--metric",
            "delta_omni",
        ],
        dict(
            n=6,
            alpha=deg("0:60:20"),
            beta=deg("-20:20:20"),
            kappa=0.02,
            failed=[[], [0]],
            metrics=["z0_volume", "hover_margin", "delta_omni"],
        ),
    ),
    "rotors_and_twr_axes": (
        [
            "--rotors",
            "4,6",
            "--twr",
            "1.5,2.5",
            "--alpha",
            "-30:30:30",
            "--beta",
            "0:30:30",
            "--arm",
            "0.25",
            "--metric",
            "level_hover",
            "--metric",
            "tilt_max",
        ],
        dict(
            n=[4, 6],
            thrust_to_weight=[1.5, 2.5],
            alpha=deg("-30:30:30"),
            beta=deg("0:30:30"),
            arm_length=0.25,
            metrics=["level_hover", "tilt_max"],
        ),
    ),
    "mass_and_fixed_failure": (
        [
            "--rotors",
            "8",
            "--mass",
            "0.3",
            "--alpha",
            "10,20",
            "--beta",
            "5",
            "--failed",
            "2,5",
            "--metric",
            "hoverable",
            "--metric",
            "z0_vertices",
        ],
        dict(
            n=8,
            mass=0.3,
            alpha=np.radians([10.0, 20.0]),
            beta=math.radians(5.0),
            failed=[1, 4],
            metrics=["hoverable", "z0_vertices"],
        ),
    ),
}


@pytest.mark.parametrize("case", sorted(SWEEP_CASES))
def test_library_sweep_is_the_file_of_gtmr_sweep(tmp_path, case):
    args, keywords = SWEEP_CASES[case]
    out = tmp_path / "s.nc"
    gtmr("sweep", *args, "--out", out, "--no-plots", "-q")
    ds = study.sweep(**keywords)
    xr.testing.assert_identical(io.open_dataset(out), ds)
    # Real numbers, not only the same ones: a point against the core's analysis.
    point = {d: ds[d].values[-1] for d in ds.dims}
    for name in ds.data_vars:
        v = float(ds[name].sel(point))
        assert np.isfinite(v) or gtmr_core.metric_info(name).kind in ("real", "angle"), name


def test_library_sweep_values_are_point_by_point_analyses():
    ds = study.sweep(
        6, np.radians([35.0, -50.0]), np.radians([10.0, 30.0]), ["z0_volume", "tilt_max", "hoverable"]
    )
    assert ds["z0_volume"].sel(alpha=35.0, beta=10.0) == pytest.approx(5.516206, abs=1e-6)  # docs/model.md
    for a in (35.0, -50.0):
        for b in (10.0, 30.0):
            r = gtmr_core.analyze(gtmr_core.make_gtmr(6, math.radians(a), math.radians(b)))
            p = ds.sel(alpha=a, beta=b)
            assert float(p.z0_volume) == r.z0_volume
            assert int(p.hoverable) == int(r.hoverable) and p.hoverable.dtype == np.int8
            assert (np.isnan(float(p.tilt_max)) and np.isnan(r.tilt_max)) or float(
                p.tilt_max
            ) == math.degrees(r.tilt_max)
    assert ds["tilt_max"].attrs["units"] == "deg" and ds.alpha.attrs["units"] == "deg"


def test_fixed_platform_sweep_is_the_file_of_gtmr_sweep(tmp_path):
    px4 = EXAMPLES / "px4_hex_tilted.toml"
    out = tmp_path / "px4.nc"
    gtmr(
        "sweep",
        "--platform",
        px4,
        "--twr",
        "1.5:3:0.5",
        "--failed",
        "none",
        "--failed",
        "any1",
        "--metric",
        "hover_margin",
        "--out",
        out,
        "--no-plots",
        "-q",
    )
    ds = study.sweep(
        platform=load_platform(px4),
        thrust_to_weight=[1.5, 2.0, 2.5, 3.0],
        failed=["none", "any1"],
        metrics=["hover_margin"],
    )
    xr.testing.assert_identical(io.open_dataset(out), ds)
    assert list(ds.failed.values) == ["none", "1", "2", "3", "4", "5", "6"]


def test_stored_sweep_resumes_only_the_missing_chunks(tmp_path):
    keywords = dict(
        n=6, alpha=deg("-90:90:10"), beta=deg("-90:90:30"), metrics=["z0_volume", "level_hover"], chunk=2
    )
    whole = study.sweep(**keywords)
    store = tmp_path / "store"
    calls: list = []
    first = study.sweep(**keywords, store=store, progress=lambda d, t: calls.append((d, t)))
    xr.testing.assert_identical(first, whole)
    chunks = sorted(store.glob("chunk_*.npy"))
    assert len(chunks) == 10 and calls[-1] == (19 * 7, 19 * 7)
    for f in chunks[3:6]:  # as if the run had been killed before these three were stored
        f.unlink()
    calls.clear()
    resumed = study.sweep(**keywords, store=store, resume=True, progress=lambda d, t: calls.append((d, t)))
    xr.testing.assert_identical(resumed, whole)
    assert calls[0] == (19 * 7 - 3 * 2 * 7, 19 * 7)  # 7 chunks came from the store


def test_a_store_of_another_sweep_is_not_resumed(tmp_path):
    study.sweep(6, deg("0:20:10"), [0.0], ["z0_volume"], store=tmp_path / "s")
    with pytest.raises(ValueError, match="different sweep"):
        study.sweep(6, deg("0:30:10"), [0.0], ["z0_volume"], store=tmp_path / "s", resume=True)


def test_a_thrust_to_weight_ratio_that_overflows_the_mass_is_named():
    for make in (
        lambda: gtmr_core.make_gtmr(6, 0.0, 0.0, thrust_to_weight=5e-324),
        lambda: gtmr_core.Platform([[1, 0, 0]], [[0, 0, 1]], [1], thrust_to_weight=5e-324),
    ):
        with pytest.raises(ValueError, match=r"^thrust_to_weight = 5e-324: expected .*finite"):
            make()


@pytest.mark.parametrize(
    "bad, match",
    [
        (dict(metrics=["nope"]), "unknown metric"),
        (dict(mass=1.0, thrust_to_weight=2.0), "mutually exclusive"),
        (dict(failed=[0, 0]), "repeated rotor"),
        (dict(failed="any3"), "expected 'none'"),
        (dict(backend="spark"), "expected 'local' or 'dask'"),
        (dict(backend="local", workers=2), "need backend='dask'"),
    ],
)
def test_bad_sweep_keywords_raise_value_error(bad, match):
    with pytest.raises(ValueError, match=match):
        study.sweep(6, [0.0], [0.0], **{"metrics": ["z0_volume"], **bad})


# ---------------------------------------------------------------------------------------------
# study.optimize is gtmr optimize


OPTIMIZE_CASES = [
    (
        ["--rotors", "6", "--objective", "tilt_omni", "--require", "hover"],
        dict(objective="tilt_omni", require=["hover"]),
    ),
    (
        ["--rotors", "6", "--objective", "force_volume", "--beta", "0"],
        dict(objective="force_volume", beta=0.0),
    ),
    (
        [
            "--rotors",
            "6",
            "--arm",
            "0.25",
            "--kappa",
            "0.016",
            "--objective",
            "hover_volume",
            "--require",
            "hoverable",
            "--min-tilt",
            "10",
            "--step",
            "10",
        ],
        dict(
            objective="hover_volume",
            require=["hoverable"],
            min_tilt=math.radians(10),
            step=math.radians(10),
            arm_length=0.25,
            kappa=0.016,
        ),
    ),
]


@pytest.mark.parametrize("args, keywords", OPTIMIZE_CASES)
def test_optimize_to_dict_is_what_gtmr_optimize_json_prints(args, keywords):
    printed = json.loads(gtmr("optimize", *args, "--json"))
    res = study.optimize(**keywords)
    assert res.to_dict() == printed
    assert res.alpha == pytest.approx(math.radians(printed["alpha_deg"]), abs=1e-15)
    assert res.beta == pytest.approx(math.radians(printed["beta_deg"]), abs=1e-15)
    # The optimum is the design it says: the objective there, from the core.
    fixed = {k: v for k, v in keywords.items() if k in ("arm_length", "kappa")}
    platform = res.platform()  # with the problem's fixed parameters
    assert platform.positions[0, 0] == fixed.get("arm_length", 1.0)
    r = gtmr_core.analyze(platform)
    v = r.metric(res.objective)
    assert res.value == pytest.approx(
        math.degrees(v) if gtmr_core.metric_info(res.objective).kind == "angle" else v, rel=1e-12
    )
    for name, margin in res.margins.items():
        assert margin.value >= 0, name
    for a, b in res.equivalent:
        other = gtmr_core.analyze(gtmr_core.make_gtmr(6, a, b, **fixed)).metric(res.objective)
        assert other == pytest.approx(v, rel=1e-9)


def test_optimize_of_the_hexarotor_tilt():
    res = study.optimize("tilt_omni", 6, require=["hover"])
    assert res.alpha_deg == pytest.approx(38.1727, abs=1e-4) and res.beta == 0.0
    assert res.value == pytest.approx(13.6546, abs=1e-4) and res.unit == "deg"
    assert res.equivalent_deg == [(-38.1727, 0.0)]


# ---------------------------------------------------------------------------------------------
# Plots return figures of the numbers they are given


@pytest.fixture(scope="module")
def hexa():
    return gtmr_core.make_gtmr(6, math.radians(35), math.radians(10))


def test_polytope_draws_both_sets(hexa):
    fig = plot.polytope(hexa, hover_plane=True)
    assert isinstance(fig, Figure)
    assert fig.axes[0].get_legend_handles_labels()[1][:2] == ["force zonotope F U", "zero-moment set Z0"]
    assert (
        isinstance(plot.polytope_panels(hexa, "hexa"), Figure) and len(plot.polytope_panels(hexa).axes) == 3
    )


def test_tilt_curve_draws_the_core_tilt_curve(hexa):
    fig = plot.tilt_curve(hexa)
    assert isinstance(fig, Figure)
    line = fig.axes[0].lines[0]
    psi, delta = (np.asarray(x, dtype=float) for x in line.get_data())
    z0 = gtmr_core.zero_moment_polytope(hexa)
    assert np.allclose(delta, np.degrees(gtmr_core.tilt_curve(z0, hexa.hover_force, psi)))
    assert np.nanmax(delta) == pytest.approx(
        math.degrees(gtmr_core.tilt_limits(z0, hexa.hover_force).tilt_max), abs=0.05
    )  # 20.13 deg, sampled every 0.5 deg


def test_heatmap_shows_the_dataset():
    ds = study.sweep(6, deg("-90:90:10"), deg("-90:90:15"), ["force_volume", "level_hover"])
    fig = plot.heatmap(ds, "force_volume")
    assert isinstance(fig, Figure)
    # The cells are the dataset's values coloured over the colour bar's range.
    z = ds.force_volume.transpose("beta", "alpha").values
    lo, hi = fig.axes[1].get_ylim()
    assert (lo, hi) == (z.min(), z.max())
    cells = np.asarray(fig.axes[0].images[0].get_array())
    assert np.array_equal(cells, matplotlib.colormaps["viridis"]((z - lo) / (hi - lo), bytes=True))
    curve = plot.heatmap(ds.sel(beta=[0.0]), "force_volume")
    assert isinstance(curve, Figure)
    _, y = curve.axes[0].lines[0].get_data()
    assert np.array_equal(y, ds.force_volume.sel(beta=0.0).values)
    with pytest.raises(ValueError, match="not a variable"):
        plot.heatmap(ds, "tilt_max")


def test_trajectory_draws_the_simulation(tmp_path):
    run = simulation.run_case({"duration": 0.2, "phi": -5.0, "alpha": 33.0, "beta": 2.0})
    fig = plot.trajectory(run.result, platform=run.platform, options=run.options)
    assert isinstance(fig, Figure) and len(fig.axes) == 4
    t, x = fig.axes[1].lines[0].get_data()
    assert np.array_equal(t, np.asarray(run.result.time)) and np.array_equal(
        x, np.asarray(run.result.states)[:, 0]
    )
    assert plot.save(fig, tmp_path / "t.png").read_bytes().startswith(b"\x89PNG")


# ---------------------------------------------------------------------------------------------
# Platform files round trip


def same_platform(p: gtmr_core.Platform, q: gtmr_core.Platform) -> bool:
    """Every field equal, floats bit for bit (Platform has no ==): the state (axes as given)
    and what the API shows (unit axes)."""
    fields = ("positions", "axes", "spins", "c_f", "kappa", "u_max", "mass", "inertia", "g")
    return all(
        np.array_equal(np.asarray(a), np.asarray(b)) for a, b in zip(p.__getstate__(), q.__getstate__())
    ) and all(np.array_equal(np.asarray(getattr(p, f)), np.asarray(getattr(q, f))) for f in fields)


# Lengths the core accepts (docs/model.md section 8.2: 0 or 1e-30..1e30 m), so no values near 1e-38.
finite = st.floats(-5.0, 5.0, allow_nan=False).map(lambda x: 0.0 if abs(x) < 1e-6 else x)
positive = st.floats(1e-3, 1e3, allow_nan=False)


@st.composite
def platforms(draw):
    n = draw(st.integers(1, 8))
    positions = np.array(draw(st.lists(st.tuples(finite, finite, finite), min_size=n, max_size=n)))
    axes = np.array(
        draw(
            st.lists(
                st.tuples(finite, finite, finite).filter(lambda v: np.linalg.norm(v) > 0.1),
                min_size=n,
                max_size=n,
            )
        )
    )
    spins = draw(st.lists(st.sampled_from([1, -1]), min_size=n, max_size=n))

    def per_rotor(s):
        return np.array(draw(st.lists(s, min_size=n, max_size=n)))

    d = np.array(draw(st.tuples(positive, positive, positive)))
    return gtmr_core.Platform(
        positions,
        axes,
        spins,
        c_f=per_rotor(positive),
        kappa=per_rotor(st.floats(0, 1).map(lambda x: 0.0 if x < 1e-6 else x)),
        u_max=per_rotor(positive),
        mass=draw(positive),
        inertia=np.diag(d),
        g=draw(st.floats(1.0, 20.0)),
    )


@settings(max_examples=60, deadline=None)
@given(p=platforms())
def test_saved_platforms_load_back_equal(tmp_path_factory, p):
    path = tmp_path_factory.mktemp("rt") / "p.toml"
    assert same_platform(load_platform(save_platform(path, p)), p)


@pytest.mark.parametrize(
    "source", ["hexa_tilted.toml", "hexa_explicit.toml", "px4_hex_tilted.toml", "px4_hex_x.toml"]
)
def test_example_platforms_round_trip(tmp_path, source):
    p = load_platform(EXAMPLES / source)
    q = load_platform(save_platform(tmp_path / "p.toml", p, name=source))
    assert same_platform(p, q)
    a, b = gtmr_core.analyze(p), gtmr_core.analyze(q)
    assert np.array_equal(
        [a.metric(m) for m in gtmr_core.METRICS], [b.metric(m) for m in gtmr_core.METRICS], equal_nan=True
    )


# ---------------------------------------------------------------------------------------------
# One writer, one units line


def test_every_csv_has_the_one_units_line(tmp_path):
    ds = study.sweep(6, deg("0:20:10"), [0.0], ["z0_volume", "tilt_max", "level_hover"])
    write_dataset(tmp_path / "s.csv", ds)
    run = simulation.run_case({"duration": 0.1})
    write_dataset(tmp_path / "t.csv", simulation.series(run.result))
    write_dataset(
        tmp_path / "b.csv",
        simulation.batch_table([simulation.batch_row(run.case, run.platform, run.options, run.result)]),
    )
    for name, wanted in (
        ("s", {"alpha=deg", "z0_volume=N^3", "tilt_max=deg", "level_hover=1"}),
        ("t", {"time=s", "phi=deg", "wx=deg/s", "solve_time=ms"}),
        ("b", {"alpha=deg", "solve_time_median_ms=ms", "reached=1"}),
    ):
        lines = (tmp_path / f"{name}.csv").read_text().splitlines()
        units = [x for x in lines if x.startswith("# units: ")]
        assert len(units) == 1, name
        assert wanted <= set(units[0][len("# units: ") :].split(", ")), name
    rows = [x for x in (tmp_path / "s.csv").read_text().splitlines() if not x.startswith("#")]
    assert rows[0] == "alpha,beta,z0_volume,tilt_max,level_hover" and rows[1].endswith(",1")  # flags 0/1


# ---------------------------------------------------------------------------------------------
# Layers


LIBRARY = [
    "gtmr_core",
    "gtmr_core.study",
    "gtmr_core.plot",
    "gtmr_core.io",
    "gtmr_core.simulation",
    "gtmr_core.figures",
    "gtmr_core.units",
]


@pytest.mark.parametrize("module", LIBRARY)
def test_the_library_does_not_import_click(module):
    code = f"import {module}, sys; assert 'click' not in sys.modules, 'click imported'"
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False)
    assert r.returncode == 0, r.stderr


def test_command_modules_are_thin():
    for f in sorted((ROOT / "gtmr_cli").glob("*.py")):
        assert len(f.read_text().splitlines()) <= 300, f.name


def test_a_missing_optional_group_is_named(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "distributed", None)
    monkeypatch.setitem(sys.modules, "zarr", None)
    with pytest.raises(gtmr_core.MissingDependencyError, match=r'pip install "gtmr\[dask\]"'):
        study.sweep(6, [0.0], [0.0], ["z0_volume"], workers=1)
    with pytest.raises(gtmr_core.MissingDependencyError, match=r'pip install "gtmr\[zarr\]"'):
        write_dataset(tmp_path / "x.zarr", study.sweep(6, [0.0], [0.0], ["z0_volume"]))
    for args, group in (
        (["sweep", "--rotors", "6", "--alpha", "0", "--beta", "0", "--workers", "1"], "dask"),
        (["sweep", "--rotors", "6", "--alpha", "0", "--beta", "0", "--out", "x.zarr"], "zarr"),
    ):
        r = CliRunner().invoke(cli, [*args, "--no-plots", "-q"])
        assert r.exit_code == 2, r.output
        assert r.stderr.count("\n") == 1 and f'pip install "gtmr[{group}]"' in r.stderr
    assert not (tmp_path / "x.zarr").exists()


def _imports(path: Path, package: str) -> set:
    """The gtmr_core/gtmr_cli modules a file imports (anywhere in it)."""
    import ast

    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            out.add(node.module)
            out |= {f"{node.module}.{a.name}" for a in node.names}
    return {m for m in out if m.split(".")[0] in ("gtmr_core", "gtmr_cli")}


def test_no_import_cycles_and_the_library_never_imports_the_commands():
    files = {f"gtmr_cli.{f.stem}": f for f in (ROOT / "gtmr_cli").glob("*.py")}
    files |= {f"gtmr_core.{f.stem}": f for f in (ROOT / "bindings" / "gtmr_core").glob("*.py")}
    files = {m.removesuffix(".__init__"): f for m, f in files.items()}
    graph = {m: {d for d in _imports(f, m) if d in files and d != m} for m, f in files.items()}
    for m, deps in graph.items():
        if m.startswith("gtmr_core"):
            assert not any(d.startswith("gtmr_cli") for d in deps), m
    # The package itself (gtmr_core/__init__) is below every submodule: drop those edges into it.
    graph = {m: {d for d in deps if d not in ("gtmr_core", "gtmr_cli")} for m, deps in graph.items()}
    state: dict = {}

    def visit(m: str, path: list) -> None:
        state[m] = "open"
        for d in graph[m]:
            assert state.get(d) != "open", " -> ".join([*path, m, d])
            if d not in state:
                visit(d, [*path, m])
        state[m] = "done"

    for m in graph:
        if m not in state:
            visit(m, [])


def hiding(modules: tuple) -> str:
    """A script that runs gtmr as if the top-level `modules` were not installed."""
    return f"""\
import importlib.machinery as m, runpy, sys
class Hidden(m.PathFinder):  # as if only `pip install .` had run: the extras are not found
    @classmethod
    def find_spec(cls, name, path=None, target=None):
        if name.split(".")[0] in {modules!r}:
            return None
        return m.PathFinder.find_spec(name, path, target)
sys.meta_path = [Hidden if f is m.PathFinder else f for f in sys.meta_path]
sys.argv = ["gtmr", *sys.argv[1:]]
runpy.run_module("gtmr_cli", run_name="__main__")
"""


BLOCK_EXTRAS = hiding(("dask", "distributed", "zarr"))


def test_the_main_job_needs_no_optional_group(tmp_path):
    """Without dask and zarr the default sweep (small here) writes its NetCDF file and heat maps;
    what needs a group says which."""
    (tmp_path / "noextras.py").write_text(BLOCK_EXTRAS)

    def gtmr_without_extras(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(
            [sys.executable, "noextras.py", *args],
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=300,
            check=False,
        )

    r = gtmr_without_extras("sweep", "--rotors", "6", "--alpha", "-90:90:30", "--beta", "-90:90:30")
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "gtmr_sweep_n6.nc").is_file() and len(
        list((tmp_path / "gtmr_sweep_n6_plots").iterdir())
    ) == len(gtmr_core.METRICS)
    xr.testing.assert_identical(
        io.open_dataset(tmp_path / "gtmr_sweep_n6.nc"), study.sweep(6, deg("-90:90:30"), deg("-90:90:30"))
    )
    for args, group in ((["--workers", "2"], "dask"), (["--out", "x.zarr"], "zarr")):
        r = gtmr_without_extras("sweep", "--rotors", "6", "--alpha", "0", "--beta", "0", "--no-plots", *args)
        assert r.returncode == 2 and r.stderr.count("\n") == 1, r.stderr
        assert (
            f"optional dependency group '{group}'" in r.stderr and f'pip install "gtmr[{group}]"' in r.stderr
        )
