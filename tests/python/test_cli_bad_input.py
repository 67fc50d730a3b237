"""The bad-input matrix: every command, every class of bad input.

Each case must exit with code 2, print exactly one line on stderr that names the
offending option, print no traceback, and leave the working directory exactly as it
was: no output file created, no existing output overwritten.
"""

from __future__ import annotations

import contextlib
import ctypes
import math
import re
import socket
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import gtmr_core
import pytest
from click.testing import CliRunner
from gtmr_core import io

from gtmr_cli.main import cli

GOOD_PLATFORM = "[gtmr]\nrotors = 6\nalpha = 30\nbeta = 0\narm_length = 1\n"
INPUT_FILES = {
    "good.toml": GOOD_PLATFORM,
    "broken.toml": "[gtmr]\nrotors = [\n",  # TOML syntax error
    "unknown_key.toml": GOOD_PLATFORM + "wingspan = 3\n",
    "missing_field.toml": "[gtmr]\nalpha = 30\n",  # no rotor count
    "bad_value.toml": "[gtmr]\nrotors = 6\nalpha = 'steep'\n",
    "px4_bad_direction.toml": (
        "[info]\nname = 'x'\n[rotor_default]\nCt = 1.0\nCm = 0.05\naxis = [0, 0, -1]\n"
        "[[rotors]]\nname = 'a'\nposition = [1, 0, 0]\ndirection = 'SIDEWAYS'\n"
    ),
    "bad_batch.toml": "[defaults]\nalpha = 20\n[[cases]]\nphi = 'left'\n",
    "big_batch.toml": "[defaults]\nrotors = 100000\n[[cases]]\nname = 'a'\n",
    "deep_batch.toml": "[[cases]]\nalpha = " + "[" * 100000 + "]" * 100000 + "\n",
    "separator_batch.toml": "[[cases]]\nrotors = '1_2'\n",  # int() reads 1_2 as 12
    "wide_digit_batch.toml": "[[cases]]\nalpha = '\uff13\uff10'\n",  # full-width 30
    "steep.toml": "[gtmr]\nrotors = 6\nalpha = 400\n",  # --alpha stops at 180
    "many_rotors.toml": "[gtmr]\nrotors = 100000\n",
    "rotors30.toml": "[gtmr]\nrotors = 30\n",  # more than a sweep's enumeration takes
    "int64_rotors.toml": "[gtmr]\nrotors = 9223372036854775807\n",
    "deep.toml": "[gtmr]\nrotors = 6\nalpha = " + "[" * 100000 + "]" * 100000 + "\n",
    "good_trajectory.csv": "time,x,y,z,phi,theta,psi\n0,0,0,0,0,0,0\n1,0.1,0,0,0,0,0\n",
    "no_psi_trajectory.csv": "time,x,y,z,phi,theta\n0,0,0,0,0,0\n1,0.1,0,0,0,0\n",
    "backwards_trajectory.csv": "time,x,y,z,phi,theta,psi\n1,0,0,0,0,0,0\n0,0.1,0,0,0,0,0\n",
    "steep_trajectory.csv": "time,x,y,z,phi,theta,psi\n0,0,0,0,0,0,0\n1,0,0,0,0,95,0\n",
    "path_batch.toml": "[[cases]]\npath = 'spiral'\n",
    "wind_batch.toml": "[[cases]]\nwind = [1, 2]\n",
}
ABOVE = gtmr_core.MAX_ROTORS + 1  # one rotor more than every analysis takes (docs/model.md 8.3)


def _ring(n: int, px4: bool) -> str:
    """A fixed rotor geometry of n rotors on a circle, in the gtmr or the PX4 file format."""
    rotors = []
    for i in range(n):
        a = 2 * math.pi * i / n
        if px4:
            spin = "CW" if i % 2 == 0 else "CCW"
            rotors.append(
                f"[[rotors]]\nname = 'r{i}'\nposition = [{math.cos(a)}, {math.sin(a)}, 0]\ndirection = '{spin}'\n"
            )
        else:
            spin = "cw" if i % 2 == 0 else "ccw"
            rotors.append(
                f"[[rotors]]\nposition = [{math.cos(a)}, {math.sin(a)}, 0]\naxis = [0, 0, 1]\nspin = '{spin}'\n"
            )
    head = "[info]\nkey = 'ring'\n[rotor_default]\naxis = [0, 0, -1]\nCt = 1.0\nCm = 0.05\n" if px4 else ""
    return head + "".join(rotors)


INPUT_FILES.update(
    {
        "rotors_above_limit.toml": f"[gtmr]\nrotors = {ABOVE}\n",
        "ring_above_limit.toml": _ring(ABOVE, px4=False),
        "px4_ring_above_limit.toml": _ring(ABOVE, px4=True),
    }
)
BINARY = bytes(range(128, 256)) * 4  # not UTF-8: an unreadable "text" file
SENTINEL = b"an earlier result that must survive\n"

# Output files each command would write; they exist (with SENTINEL) before every case.
OUTPUTS = {
    "allocate": [],
    "analyze": [],
    "explore": [],
    "polytope": ["fig.png", "tilt.png"],
    "sweep": ["grid.nc"],
    "figures": ["figs/index.html"],
    "optimize": [],
    "simulate": ["run.csv", "run.png"],
    "symbolic": ["expr.txt"],
    "export": ["hexa.params"],
}
# A valid invocation of each command (fast, tiny), to which a case appends or in which
# it replaces the platform. Without "--rotors": PLATFORM is added unless the case gives a file.
BASE = {
    "allocate": ["allocate", "--alpha", "30", "--wrench", "0", "0", "3", "0", "0", "0"],
    "analyze": ["analyze", "--alpha", "30"],
    "explore": ["explore", "--alpha", "30", "--no-browser", "--port", "0"],
    "polytope": ["polytope", "--alpha", "30", "--out", "fig.png", "--tilt-out", "tilt.png"],
    "sweep": [
        "sweep",
        "--alpha",
        "0:30:30",
        "--beta",
        "0",
        "--metric",
        "rank_F",
        "--out",
        "grid.nc",
        "--plots",
        "plots",
        "-q",
    ],
    "figures": ["figures", "--out", "figs", "--only", "fig3_4a_hexa_zonotope", "-q"],
    "optimize": ["optimize", "--objective", "force_volume", "--step", "30"],
    "simulate": ["simulate", "--duration", "0.04", "--out", "run.csv", "--plot", "run.png", "-q"],
    "symbolic": ["symbolic", "--rotors", "4", "--what", "F", "--out", "expr.txt"],
    "export": ["export", "--alpha", "30", "--format", "px4-params", "--out", "hexa.params"],
}
BATCH_BASE = ["simulate", "--out", "run.csv", "-q"]  # a batch writes one row per case, no single plot
PLATFORM = ["--rotors", "6"]
PLATFORM_COMMANDS = ["allocate", "analyze", "explore", "polytope", "sweep", "optimize", "simulate", "export"]

# (case id, extra arguments, the option the message must name)
PLATFORM_CASES = [
    ("not_a_number", ["--alpha", "steep"], "--alpha"),
    ("nan", ["--beta", "nan"], "--beta"),
    ("infinite", ["--arm", "inf"], "--arm"),
    ("angle_out_of_range", ["--alpha", "200"], "--alpha"),
    ("negative_count", ["--rotors", "-3"], "--rotors"),
    ("zero_count", ["--rotors", "0"], "--rotors"),
    ("count_not_integer", ["--rotors", "6.5"], "--rotors"),
    ("negative_size", ["--arm", "-1"], "--arm"),
    ("negative_drag", ["--kappa", "-0.1"], "--kappa"),
    ("zero_input_bound", ["--umax", "0"], "--umax"),
    ("negative_mass", ["--mass", "-1"], "--mass"),
    ("zero_twr", ["--twr", "0"], "--twr"),
    ("missing_file", ["--platform", "nowhere.toml"], "--platform"),
    ("directory_as_file", ["--platform", "adir.toml"], "--platform"),
    ("binary_file", ["--platform", "binary.toml"], "--platform"),
    ("malformed_toml", ["--platform", "broken.toml"], "--platform"),
    ("unknown_key", ["--platform", "unknown_key.toml"], "--platform"),
    ("missing_field", ["--platform", "missing_field.toml"], "--platform"),
    ("bad_field_value", ["--platform", "bad_value.toml"], "--platform"),
    ("px4_unknown_direction", ["--platform", "px4_bad_direction.toml"], "--platform"),
    ("platform_and_rotors", ["--platform", "good.toml", "--rotors", "6"], "--platform"),
    ("unknown_option", ["--colour", "red"], "--colour"),
    ("angle_digit_separator", ["--alpha", "3_5"], "--alpha"),
    ("angle_full_width_digits", ["--beta", "\uff11\uff10"], "--beta"),
    ("angle_arabic_digits", ["--alpha", "\u0663\u0665"], "--alpha"),
    ("count_digit_separator", ["--rotors", "1_2"], "--rotors"),
    ("count_arabic_digits", ["--rotors", "\u0666"], "--rotors"),
    ("size_digit_separator", ["--arm", "1_0"], "--arm"),
    ("empty_angle", ["--alpha", ""], "--alpha"),
    ("empty_count", ["--rotors", ""], "--rotors"),
    ("file_angle_out_of_range", ["--platform", "steep.toml"], "--platform"),
    ("file_huge_rotor_count", ["--platform", "many_rotors.toml"], "--platform"),
    ("file_int64_rotor_count", ["--platform", "int64_rotors.toml"], "--platform"),
    ("file_nested_too_deeply", ["--platform", "deep.toml"], "--platform"),
    ("twr_overflows_mass", ["--twr", "5e-324"], "--twr"),
    ("count_above_rotor_limit", ["--rotors", str(ABOVE)], "--rotors"),
    ("file_count_above_rotor_limit", ["--platform", "rotors_above_limit.toml"], "--platform"),
]
# Fixed rotor geometries above the limit (gtmr and PX4 files); sweep: test_sweep_of_a_fixed_platform_...
FIXED_ABOVE_LIMIT = [
    ("fixed_file_above_rotor_limit", ["--platform", "ring_above_limit.toml"], "--platform"),
    ("px4_file_above_rotor_limit", ["--platform", "px4_ring_above_limit.toml"], "--platform"),
]
COMMAND_CASES = {
    "allocate": [
        ("wrench_too_short", ["--wrench", "1", "2"], "--wrench"),
        ("wrench_nan", ["--wrench", "0", "0", "nan", "0", "0", "0"], "--wrench"),
        ("wrench_not_a_number", ["--wrench", "0", "0", "up", "0", "0", "0"], "--wrench"),
        ("wrench_and_hover", ["--hover"], "--hover"),
        ("roll_without_hover", ["--roll", "10"], "--roll"),
        ("roll_nan", ["--roll", "nan"], "--roll"),
        ("pitch_out_of_range", ["--pitch", "500"], "--pitch"),
        ("failed_out_of_range", ["--failed", "7"], "--failed"),
        ("failed_any", ["--failed", "any1"], "--failed"),
        ("failed_every_rotor", ["--failed", "1,2,3,4,5,6"], "--failed"),
        ("twr_and_mass", ["--twr", "2", "--mass", "1"], "--twr"),
    ],
    "analyze": [
        ("failures_out_of_range", ["--failures", "3"], "--failures"),
        ("negative_samples", ["--tilt-samples", "-1"], "--tilt-samples"),
        ("twr_and_mass", ["--twr", "2", "--mass", "1"], "--twr"),
    ],
    "explore": [
        ("port_out_of_range", ["--port", "70000"], "--port"),
        ("negative_port", ["--port", "-1"], "--port"),
        ("port_not_a_number", ["--port", "http"], "--port"),
        ("host_a_name", ["--host", "example.com"], "--host"),
        ("host_not_an_address", ["--host", "1.2.3.999"], "--host"),
        ("empty_host", ["--host", ""], "--host"),
        ("twr_and_mass", ["--twr", "2", "--mass", "1"], "--twr"),
    ],
    "polytope": [
        ("unknown_image_type", ["--out", "fig.gif"], "--out"),
        ("unknown_page_type", ["--html", "fig.htmx"], "--html"),
        ("html_missing_directory", ["--html", "nowhere/fig.html"], "--html"),
        ("missing_directory", ["--out", "nowhere/fig.png"], "--out"),
        ("twr_and_mass", ["--twr", "2", "--mass", "1"], "--twr"),
    ],
    "sweep": [
        ("range_not_numbers", ["--beta", "a:b:c"], "--beta"),
        ("range_stop_out_of_range", ["--alpha", "0:200:10"], "--alpha"),
        ("range_zero_step", ["--alpha", "0:10:0"], "--alpha"),
        ("range_reversed", ["--alpha", "10:0:1"], "--alpha"),
        ("unknown_metric", ["--metric", "agility"], "--metric"),
        ("unknown_failure_set", ["--failed", "rotor7"], "--failed"),
        ("failed_rotor_beyond_n", ["--failed", "9"], "--failed"),
        ("unknown_format", ["--format", "gif"], "--format"),
        ("unknown_extension", ["--out", "grid.txt"], "--out"),
        ("missing_directory", ["--out", "nowhere/grid.nc"], "--out"),
        ("negative_workers", ["--workers", "-2"], "--workers"),
        ("negative_threads", ["--threads", "-1"], "--threads"),
        ("twr_and_mass", ["--twr", "2", "--mass", "1"], "--twr"),
        ("plots_is_a_file", ["--plots", "good.toml"], "--plots"),
        ("range_digit_separator", ["--beta", "0:1_0:5"], "--beta"),
        ("list_full_width_digits", ["--beta", "0,\uff11"], "--beta"),
        ("range_merged_by_rounding", ["--alpha", "0:1e-11:1e-12"], "--alpha"),
        ("range_subnormal_step", ["--alpha", "0:1:5e-324"], "--alpha"),
        ("empty_twr", ["--twr", ""], "--twr"),
        ("chunk_digit_separator", ["--chunk", "1_0"], "--chunk"),
        ("scheduler_other_transport", ["--scheduler", "inproc://x"], "--scheduler"),
        ("scheduler_without_port", ["--scheduler", "tcp://localhost"], "--scheduler"),
        ("scheduler_port_out_of_range", ["--scheduler", "tcp://127.0.0.1:99999"], "--scheduler"),
        ("rotors_beyond_enumeration", ["--rotors", "30"], "--rotors"),
        ("rotor_axis_beyond_enumeration", ["--rotors", "6,30"], "--rotors"),
        ("platform_beyond_enumeration", ["--platform", "rotors30.toml"], "--platform"),
    ],
    "optimize": [
        ("unknown_objective", ["--objective", "agility"], "--objective"),
        ("unknown_constraint", ["--require", "levitation"], "--require"),
        ("min_tilt_nan", ["--min-tilt", "nan"], "--min-tilt"),
        ("min_tilt_out_of_range", ["--min-tilt", "120"], "--min-tilt"),
        ("range_out_of_range", ["--alpha", "0:200"], "--alpha"),
        ("zero_step", ["--step", "0"], "--step"),
        ("twr_and_mass", ["--twr", "2", "--mass", "1"], "--twr"),
        ("range_subnormal_step", ["--alpha", "0:1:5e-324"], "--alpha"),
        ("empty_range", ["--beta", ""], "--beta"),
        ("step_digit_separator", ["--step", "1_0"], "--step"),
        ("rotors_beyond_enumeration", ["--rotors", "30"], "--rotors"),
        ("platform_beyond_enumeration", ["--platform", "rotors30.toml"], "--platform"),
    ],
    "simulate": [
        ("unknown_model", ["--model", "3"], "--model"),
        ("non_number_position", ["--pos", "a", "0", "0"], "--pos"),
        ("short_position", ["--pos", "1", "2"], "--pos"),
        ("zero_period", ["--dt", "0"], "--dt"),
        ("zero_horizon", ["--horizon", "0"], "--horizon"),
        ("negative_duration", ["--duration", "-1"], "--duration"),
        ("negative_noise", ["--noise", "-1"], "--noise"),
        ("eps_nan", ["--eps", "nan"], "--eps"),
        ("failed_rotor_beyond_n", ["--fail-rotor", "9"], "--fail-rotor"),
        ("failed_rotor_above_rotor_limit", ["--fail-rotor", str(ABOVE)], "--fail-rotor"),
        ("unknown_table_type", ["--out", "run.txt"], "--out"),
        ("unknown_image_type", ["--plot", "run.gif"], "--plot"),
        ("missing_directory", ["--out", "nowhere/run.csv"], "--out"),
        ("over_determined", ["--mass", "1", "--twr", "2", "--umax", "3"], "--umax"),
        ("plot_dir_without_batch", ["--plot-dir", "figs"], "--plot-dir"),
        ("missing_batch_file", ["--batch", "nowhere.toml"], "--batch"),
        ("malformed_batch_file", ["--batch", "broken.toml"], "--batch"),
        ("bad_batch_value", ["--batch", "bad_batch.toml"], "phi"),
        ("batch_count_digit_separator", ["--batch", "separator_batch.toml"], "rotors"),
        (
            "batch_default_beyond_range",
            ["--batch", "big_batch.toml"],
            "--batch big_batch.toml: [defaults]: rotors",
        ),
        ("batch_nested_too_deeply", ["--batch", "deep_batch.toml"], "--batch"),
        ("batch_angle_full_width_digits", ["--batch", "wide_digit_batch.toml"], "alpha"),
        ("seed_digit_separator", ["--seed", "1_2"], "--seed"),
        ("mass_beyond_force_scale", ["--mass", "1e300"], "--mass"),
        ("weight_whose_terminal_weight_overflows", ["--q-pos", "1e308"], "--q-pos"),
        # Moving references, the plant and the controller (docs/model.md 7.3-7.6).
        ("unknown_path", ["--path", "spiral"], "--path"),
        ("zero_radius", ["--path", "circle", "--radius", "0"], "--radius"),
        ("negative_period", ["--path", "circle", "--period", "-8"], "--period"),
        ("tilt_beyond_chart", ["--path", "circle", "--tilt", "90"], "--tilt"),
        ("missing_trajectory", ["--trajectory", "nowhere.csv"], "--trajectory nowhere.csv: No such file"),
        ("trajectory_without_psi", ["--trajectory", "no_psi_trajectory.csv"], "--trajectory"),
        ("trajectory_time_backwards", ["--trajectory", "backwards_trajectory.csv"], "--trajectory"),
        ("trajectory_beyond_chart", ["--trajectory", "steep_trajectory.csv"], "--trajectory"),
        ("trajectory_not_a_table", ["--trajectory", "good.toml"], "--trajectory"),
        ("trajectory_and_path", ["--trajectory", "good_trajectory.csv", "--path", "line"], "--trajectory"),
        ("mass_error_of_minus_100", ["--mass-error", "-100"], "--mass-error"),
        ("inertia_error_nan", ["--inertia-error", "nan"], "--inertia-error"),
        ("cf_error_not_a_number", ["--cf-error", "ten"], "--cf-error"),
        ("kappa_error_below_minus_100", ["--kappa-error", "-101"], "--kappa-error"),
        ("axis_error_beyond_90", ["--axis-error", "91"], "--axis-error"),
        ("negative_motor_tau", ["--motor-tau", "-0.03"], "--motor-tau"),
        ("negative_rate_limit", ["--rate-limit", "-1"], "--rate-limit"),
        ("short_wind", ["--wind", "1", "2"], "--wind"),
        ("infinite_wind", ["--wind", "inf", "0", "0"], "--wind"),
        ("negative_gust", ["--gust", "-1"], "--gust"),
        ("zero_gust_time", ["--gust-time", "0"], "--gust-time"),
        ("negative_drag", ["--drag", "-0.1"], "--drag"),
        ("negative_state_noise", ["--state-noise", "0", "-1", "0", "0"], "--state-noise"),
        ("negative_observer", ["--observer", "-1"], "--observer"),
        ("unknown_controller", ["--controller", "pid"], "--controller"),
        ("geometric_not_fully_actuated", ["--controller", "geometric", "--alpha", "0"], "--controller"),
        ("compare_with_controller", ["--compare", "--controller", "nmpc"], "--controller"),
        ("compare_with_out", ["--compare"], "--out"),
        ("batch_unknown_path", ["--batch", "path_batch.toml"], "path"),
        ("batch_short_wind", ["--batch", "wind_batch.toml"], "wind"),
    ],
    "figures": [
        ("step_not_a_number", ["--step", "fine"], "--step"),
        ("step_nan", ["--step", "nan"], "--step"),
        ("step_zero", ["--step", "0"], "--step"),
        ("unknown_figure", ["--only", "fig9_99"], "--only"),
        ("unknown_format", ["--format", "gif"], "--format"),
        ("negative_threads", ["--threads", "-1"], "--threads"),
        ("out_is_a_file", ["--out", "good.toml"], "--out"),
        ("unknown_option", ["--colour", "red"], "--colour"),
    ],
    "symbolic": [
        ("zero_count", ["--rotors", "0"], "--rotors"),
        ("count_above_limit", ["--rotors", "13"], "--rotors"),
        ("unknown_what", ["--what", "everything"], "--what"),
        ("unknown_format", ["--format", "tex"], "--format"),
        ("angle_nan", ["--alpha", "nan"], "--alpha"),
        ("negative_arm", ["--arm", "-1"], "--arm"),
        ("missing_directory", ["--out", "nowhere/expr.txt"], "--out"),
        ("thesis_without_closed_form", ["--rotors", "8", "--kappa", "0", "--what", "z0_thesis"], "--what"),
    ],
    "export": [
        ("unknown_format", ["--format", "gif"], "--format"),
        ("missing_directory", ["--out", "nowhere/hexa.params"], "--out"),
        ("out_is_a_directory", ["--out", "adir.toml"], "--out"),
        ("more_rotors_than_px4_takes", ["--rotors", "13"], "--format px4-params"),
        ("inertia_too_small_for_robot_links", ["--mass", "1000", "--format", "urdf"], "--format urdf"),
        ("name_with_space", ["--name", "my hexa"], "--name"),
        ("twr_and_mass", ["--twr", "2", "--mass", "1"], "--twr"),
    ],
}

MATRIX = [(cmd, *case) for cmd in PLATFORM_COMMANDS for case in PLATFORM_CASES]
MATRIX += [(cmd, *case) for cmd, cases in COMMAND_CASES.items() for case in cases]
MATRIX += [
    (cmd, *case)
    for cmd in ("allocate", "analyze", "explore", "polytope", "optimize", "simulate", "export")
    for case in FIXED_ABOVE_LIMIT
]


def _prepare(directory: Path) -> None:
    for name, text in INPUT_FILES.items():
        (directory / name).write_text(text)
    (directory / "binary.toml").write_bytes(BINARY)
    (directory / "adir.toml").mkdir()
    for outputs in OUTPUTS.values():
        for name in outputs:
            (directory / name).parent.mkdir(exist_ok=True)
            (directory / name).write_bytes(SENTINEL)


def _snapshot(directory: Path) -> dict:
    """Every path below `directory` with its contents (None for directories)."""
    return {
        str(p.relative_to(directory)): (None if p.is_dir() else p.read_bytes())
        for p in sorted(directory.rglob("*"))
    }


def _arguments(command: str, extra: list) -> list:
    if "--batch" in extra:
        return BATCH_BASE + extra
    base = BASE[command]
    if command in PLATFORM_COMMANDS and "--platform" not in extra:
        base = base[:1] + PLATFORM + base[1:]
    return base + extra


def _must_not_serve(*args: object, **kwargs: object) -> None:
    raise AssertionError("a bad input reached the explorer's server")


@pytest.mark.parametrize(
    ("command", "case", "extra", "option"), MATRIX, ids=[f"{m[0]}-{m[1]}" for m in MATRIX]
)
def test_bad_input_exits_2_with_one_line_naming_the_option(
    tmp_path, monkeypatch, command, case, extra, option
):
    monkeypatch.chdir(tmp_path)
    _prepare(tmp_path)
    if command == "explore":  # an input that passed would serve until stopped: fail instead
        from gtmr_core import explore

        monkeypatch.setattr(explore, "serve", _must_not_serve)
    before = _snapshot(tmp_path)
    r = CliRunner().invoke(cli, _arguments(command, extra))
    assert r.exit_code == 2, (r.exit_code, r.stdout, r.stderr)
    assert r.stderr.startswith("gtmr: error: ") and r.stderr.count("\n") == 1, r.stderr
    assert option in r.stderr, r.stderr
    assert "Traceback" not in r.stderr + r.stdout
    assert r.stdout == ""
    assert _snapshot(tmp_path) == before, "a bad input created or changed a file"


@pytest.mark.parametrize("name", ["ring_above_limit.toml", "px4_ring_above_limit.toml"])
def test_sweep_of_a_fixed_platform_above_the_rotor_limit_is_refused_before_the_first_write(
    tmp_path, monkeypatch, name
):
    monkeypatch.chdir(tmp_path)
    _prepare(tmp_path)
    before = _snapshot(tmp_path)
    r = CliRunner().invoke(cli, ["sweep", "--platform", name, "--out", "grid.nc", "-q"])
    assert r.exit_code == 2, (r.exit_code, r.stdout, r.stderr)
    assert r.stderr == (
        f"gtmr: error: --platform {name} with {ABOVE} rotors: "
        f"expected {gtmr_core.analysis_rotor_limit().expected}\n"
    )
    assert _snapshot(tmp_path) == before, "no grid.nc, no grid.nc.partial"


def test_every_command_is_in_the_matrix():
    from gtmr_cli.main import COMMANDS

    assert set(COMMANDS) == set(BASE) == set(OUTPUTS)
    assert {m[0] for m in MATRIX} == set(COMMANDS)


class _CapHeader(ctypes.Structure):
    _fields_ = [("version", ctypes.c_uint32), ("pid", ctypes.c_int)]


class _CapData(ctypes.Structure):
    _fields_ = [
        ("effective", ctypes.c_uint32),
        ("permitted", ctypes.c_uint32),
        ("inheritable", ctypes.c_uint32),
    ]


@contextlib.contextmanager
def _file_modes_enforced() -> Iterator[None]:
    """Root (as in CI) reads any file through CAP_DAC_OVERRIDE / CAP_DAC_READ_SEARCH: lower
    both in this thread's effective set (Linux capset) for the block, then restore them."""
    libc = ctypes.CDLL(None, use_errno=True)
    header = _CapHeader(0x20080522, 0)  # _LINUX_CAPABILITY_VERSION_3, this thread
    data = (_CapData * 2)()
    if libc.capget(ctypes.byref(header), data) != 0:
        raise OSError(ctypes.get_errno(), "capget")
    saved = data[0].effective
    data[0].effective &= ~((1 << 1) | (1 << 2))
    if libc.capset(ctypes.byref(header), data) != 0:
        raise OSError(ctypes.get_errno(), "capset")
    try:
        yield
    finally:
        data[0].effective = saved
        if libc.capset(ctypes.byref(header), data) != 0:
            raise OSError(ctypes.get_errno(), "capset (restore)")


def _readable(path: Path) -> bool:
    try:
        path.open("rb").close()
    except OSError:
        return False
    return True


@pytest.mark.parametrize("command", PLATFORM_COMMANDS)
def test_unreadable_platform_file(tmp_path, monkeypatch, command):
    """A file without read permission, unreadable even for root (CI runs as root)."""
    monkeypatch.chdir(tmp_path)
    _prepare(tmp_path)
    locked = tmp_path / "locked.toml"
    locked.write_text(GOOD_PLATFORM)
    locked.chmod(0)
    before = _snapshot_except(tmp_path, locked)
    with contextlib.ExitStack() as stack:
        if _readable(locked):
            if not sys.platform.startswith("linux"):
                pytest.skip("a privileged user reads files without permission; capabilities are Linux only")
            stack.enter_context(_file_modes_enforced())
        assert not _readable(locked)  # the premise: the CLI meets a file it cannot open
        r = CliRunner().invoke(cli, _arguments(command, ["--platform", "locked.toml"]))
    assert r.exit_code == 2, (r.exit_code, r.stdout, r.stderr)
    assert r.stderr.startswith("gtmr: error: ") and r.stderr.count("\n") == 1, r.stderr
    assert "--platform" in r.stderr and "locked.toml" in r.stderr, r.stderr
    assert re.search(r"not readable|permission denied", r.stderr, re.IGNORECASE), r.stderr
    assert r.stdout == "" and "Traceback" not in r.stderr
    assert _snapshot_except(tmp_path, locked) == before


@pytest.mark.parametrize(
    ("extra", "option"),
    [
        (["simulate", "--batch", "good_batch.toml", "--series-dir", "ro"], "--series-dir ro"),
        (["simulate", "--batch", "good_batch.toml", "--series-dir", "ro/new"], "--series-dir ro/new"),
        (["simulate", "--batch", "good_batch.toml", "--plot-dir", "ro"], "--plot-dir ro"),
        (["simulate", "--batch", "good_batch.toml", "--out", "ro/rows.csv"], "--out ro/rows.csv"),
        (["simulate", "--duration", "0.04", "--out", "ro/run.csv"], "--out ro/run.csv"),
        (["simulate", "--duration", "0.04", "--plot", "ro/run.png"], "--plot ro/run.png"),
        (
            ["sweep", "--rotors", "2", "--alpha", "0", "--beta", "0", "--out", "s.nc", "--plots", "ro"],
            "--plots ro",
        ),
        (
            ["sweep", "--rotors", "2", "--alpha", "0", "--beta", "0", "--out", "s.nc", "--plots", "ro/p"],
            "--plots ro/p",
        ),
        (["figures", "--out", "ro", "--only", "fig3_4a_hexa_zonotope"], "--out ro"),
        (["polytope", "--rotors", "6", "--out", "a.png", "--tilt-out", "ro/t.png"], "--tilt-out ro/t.png"),
    ],
)
def test_read_only_output_directory_is_named_by_its_option(tmp_path, monkeypatch, extra, option):
    """A directory without write permission, checked before any work (CI runs as root: the
    check must try, not read permission bits)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "good_batch.toml").write_text("[[cases]]\nalpha = 20\nduration = 0.04\n")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    before = _snapshot(tmp_path)
    with contextlib.ExitStack() as stack:
        if io.writable(ro):
            if not sys.platform.startswith("linux"):
                pytest.skip("a privileged user writes anywhere; capabilities are Linux only")
            stack.enter_context(_file_modes_enforced())
        assert not io.writable(ro)  # the premise
        r = CliRunner().invoke(cli, [*extra, "-q"] if extra[0] != "polytope" else extra)
    assert r.exit_code == 2, (r.exit_code, r.stdout, r.stderr)
    assert r.stderr.startswith(f"gtmr: error: {option}: ") and r.stderr.count("\n") == 1, r.stderr
    assert "not writable" in r.stderr and r.stdout == "" and "Traceback" not in r.stderr
    assert _snapshot(tmp_path) == before


@pytest.mark.skipif(not hasattr(socket, "AF_UNIX"), reason="needs Unix-domain sockets")
def test_platform_file_that_is_a_socket(tmp_path, monkeypatch):
    """open() fails on a Unix-domain socket for every user, root included (ENXIO)."""
    monkeypatch.chdir(tmp_path)
    _prepare(tmp_path)
    with socket.socket(socket.AF_UNIX) as sock:
        sock.bind("socket.toml")  # relative: socket paths are limited to about 100 bytes
        before = _snapshot_except(tmp_path, tmp_path / "socket.toml")
        r = CliRunner().invoke(cli, _arguments("analyze", ["--platform", "socket.toml"]))
        assert _snapshot_except(tmp_path, tmp_path / "socket.toml") == before
    assert r.exit_code == 2, (r.exit_code, r.stdout, r.stderr)
    assert r.stderr.startswith("gtmr: error: ") and r.stderr.count("\n") == 1, r.stderr
    assert r.stdout == "" and "Traceback" not in r.stderr
    assert "--platform" in r.stderr and "socket.toml" in r.stderr, r.stderr


def _snapshot_except(directory: Path, special: Path) -> dict:
    """_snapshot without the one file that cannot be read."""
    return {
        str(p.relative_to(directory)): (None if p.is_dir() else p.read_bytes())
        for p in sorted(directory.rglob("*"))
        if p != special
    }


@pytest.mark.parametrize(
    ("command", "extra", "option"),
    [
        ("analyze", ["--platform", "binary.toml"], "--platform"),
        ("polytope", ["--rotors", "6", "--alpha", "nan", "--out", "fig.png"], "--alpha"),
        ("sweep", ["--rotors", "6", "--metric", "agility", "--out", "grid.nc"], "--metric"),
        ("figures", ["--out", "figs", "--only", "fig9_99"], "--only"),
        ("optimize", ["--rotors", "6", "--objective", "agility"], "--objective"),
        ("simulate", ["--rotors", "0"], "--rotors"),
        ("simulate", ["--q-pos", "1e308"], "--q-pos"),  # no RuntimeWarning (overflow) first
    ],
)
def test_console_script_prints_one_line_and_no_traceback(tmp_path, command, extra, option):
    """The installed entry point, in a real process (the way users meet it)."""
    _prepare(tmp_path)
    before = _snapshot(tmp_path)
    r = subprocess.run(
        [sys.executable, "-m", "gtmr_cli", command, *extra],
        cwd=tmp_path,
        capture_output=True,
        check=False,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2, r.stderr
    assert r.stderr.startswith("gtmr: error: ") and r.stderr.count("\n") == 1, r.stderr
    assert option in r.stderr and "Traceback" not in r.stderr
    assert _snapshot(tmp_path) == before
