"""The gtmr CLI: analyze and polytope output, JSON, and one-line errors (exit 2)."""

import itertools
import json
import math
from pathlib import Path

import gtmr_core
import numpy as np
import pytest
from click.testing import CliRunner
from conftest import force_moment, z0_points_bruteforce
from test_hover_tilt import margin_bruteforce

from gtmr_cli.main import cli

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def run(*args):
    return CliRunner().invoke(cli, list(args))


def test_analyze_prints_reference_volume():
    r = run("analyze", "--rotors", "6", "--alpha", "35", "--beta", "10")
    assert r.exit_code == 0, r.output
    assert "7.88563925331172" in r.output  # the force-zonotope volume (docs/model.md section 9)
    for section in ("Actuation", "Force sets", "Zero-moment force set Z0", "Hover", "Tilt", "Rotor failures"):
        assert section in r.output
    assert "20.1349" in r.output and "13.1431" in r.output


def test_analyze_json_values():
    r = run("analyze", "--rotors", "6", "--alpha", "35", "--beta", "10", "--json")
    assert r.exit_code == 0
    d = json.loads(r.stdout)
    m = d["metrics"]
    assert m["force_volume"] == pytest.approx(7.885639253311726, abs=1e-12)
    assert m["z0_volume"] == pytest.approx(5.516206, abs=5e-7)
    assert m["tilt_max"] == pytest.approx(20.1349, abs=5e-5)  # degrees on the command line
    assert d["units"]["tilt_max"] == "deg"
    assert m["robust2"] is None and m["robust1"] is False
    assert len(d["failures"]) == 6 and d["failures"][0]["failed"] == [1]
    assert len(d["tilt_curve"]["psi_deg"]) == 360
    assert len(d["matrices"]["F"]) == 3 and len(d["matrices"]["F"][0]) == 6


def test_analyze_issue_example_with_two_failures():
    """Every single and double failure in the JSON against the numpy brute force (margin,
    hoverability, farthest zero-moment force); robust1 and robust2 follow from them."""
    r = run(
        "analyze",
        "--rotors",
        "6",
        "--alpha",
        "33",
        "--beta",
        "2",
        "--arm",
        "0.25",
        "--kappa",
        "0.016",
        "--twr",
        "2",
        "--failures",
        "2",
        "--json",
    )
    assert r.exit_code == 0
    d = json.loads(r.stdout)
    sets = [[i] for i in range(6)] + [list(c) for c in itertools.combinations(range(6), 2)]
    assert [c["failed"] for c in d["failures"]] == [[i + 1 for i in s] for s in sets]  # 1-based on the CLI
    p = gtmr_core.make_gtmr(
        6, math.radians(33), math.radians(2), arm_length=0.25, kappa=0.016, thrust_to_weight=2
    )
    _, M = force_moment(p)
    hoverable = []
    for s, case in zip(sets, d["failures"]):
        margin = margin_bruteforce(p, s)
        working = [i for i in range(6) if i not in s]
        hoverable.append(bool(np.linalg.matrix_rank(M[:, working]) == 3 and margin > 1e-10))
        assert case["hover_margin"] == pytest.approx(margin, abs=1e-9), s
        assert case["hoverable"] is hoverable[-1], s
        farthest = np.linalg.norm(z0_points_bruteforce(p, s), axis=1).max()
        assert case["max_force"] == pytest.approx(farthest, rel=1e-9, abs=1e-12), s
    # Every single failure leaves it hoverable, of the pairs only the three opposite ones (1, 4), ...
    assert all(hoverable[:6]) and sum(hoverable[6:]) == 3
    assert d["metrics"]["robust1"] is True and d["metrics"]["robust2"] is False
    assert None not in d["metrics"].values()  # level hover: every metric defined


def test_analyze_platform_file_and_nan_as_null():
    r = run("analyze", "--platform", str(EXAMPLES / "px4_hex_tilted.toml"), "--json")
    assert r.exit_code == 0
    r = run("analyze", "--rotors", "6", "--alpha", "60", "--beta", "10", "--json")
    d = json.loads(r.stdout)
    assert d["metrics"]["level_hover"] is False and d["metrics"]["tilt_max"] is None


@pytest.mark.parametrize(
    "args,needle",
    [
        (["analyze"], "--rotors"),
        (["analyze", "--rotors", "0"], "--rotors"),
        (["analyze", "--rotors", "six"], "--rotors"),
        (["analyze", "--rotors", "6", "--alpha", "nan"], "--alpha"),
        (["analyze", "--rotors", "6", "--alpha", "200"], "--alpha"),
        (["analyze", "--rotors", "6", "--umax", "-1"], "--umax"),
        (["analyze", "--rotors", "6", "--mass", "0"], "--mass"),
        (["analyze", "--rotors", "6", "--twr", "2", "--mass", "1"], "--twr"),
        (["analyze", "--rotors", "6", "--platform", "x.toml"], "--platform"),
        (["analyze", "--platform", "/nonexistent/p.toml"], "no such file"),
        (["analyze", "--rotors", "6", "--failures", "3"], "--failures"),
        (["analyze", "--bogus"], "--bogus"),
        (["nosuchcommand"], "nosuchcommand"),
        (["polytope", "--rotors", "6", "--out", "fig.txt"], "--out"),
    ],
)
def test_bad_input_exits_2_with_one_line(args, needle):
    r = run(*args)
    assert r.exit_code == 2, r.output
    lines = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("gtmr: error:"), r.stderr
    assert needle in lines[0]
    assert "Traceback" not in r.output


def test_help_shows_examples():
    r = run("--help")
    assert r.exit_code == 0 and "Examples:" in r.output
    for cmd in ("analyze", "polytope"):
        h = run(cmd, "--help")
        assert h.exit_code == 0 and "Examples:" in h.output and f"gtmr {cmd}" in h.output


def test_polytope_writes_figures(tmp_path):
    out, polar = tmp_path / "fig.png", tmp_path / "polar.svg"
    r = run(
        "polytope",
        "--rotors",
        "6",
        "--alpha",
        "35",
        "--beta",
        "10",
        "--out",
        str(out),
        "--tilt-out",
        str(polar),
    )
    assert r.exit_code == 0, r.output
    assert out.stat().st_size > 20_000 and out.read_bytes()[:4] == b"\x89PNG"
    assert polar.read_text().lstrip().startswith("<?xml")
    assert not any(p.name.startswith(".") for p in tmp_path.iterdir())  # no temporary files left


def test_polytope_bad_input_writes_nothing(tmp_path):
    out = tmp_path / "fig.png"
    r = run("polytope", "--rotors", "6", "--alpha", "inf", "--out", str(out))
    assert r.exit_code == 2 and not out.exists()
