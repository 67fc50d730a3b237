"""`gtmr optimize`: known maximisers to 0.1 deg, constraints respected, margins reported."""

from __future__ import annotations

import json
import math

import gtmr_core
import pytest
from click.testing import CliRunner

from gtmr_cli.main import cli

MAGIC = math.degrees(math.atan(math.sqrt(2.0)))  # 54.7356 deg


def optimize(*args: str) -> dict:
    r = CliRunner().invoke(cli, ["optimize", *args, "--json"])
    assert r.exit_code == 0, r.stderr
    return json.loads(r.stdout)


def test_star_hexarotor_force_volume_peaks_at_atan_sqrt2():
    """beta = 0: vol Z = 12 sqrt(3) cos(alpha) sin(alpha)^2, maximal (= 8) at alpha = atan(sqrt 2)."""
    res = optimize("--rotors", "6", "--objective", "force_volume", "--beta", "0")
    assert res["alpha_deg"] == pytest.approx(MAGIC, abs=0.1)
    assert abs(res["alpha_deg"] - MAGIC) < 1e-4  # in fact far tighter than required
    assert res["beta_deg"] == 0.0
    assert res["value"] == pytest.approx(8.0, abs=1e-9)
    assert res["coarse"]["value"] < res["value"]
    assert [pytest.approx(-MAGIC, abs=1e-3), 0.0] in [list(t) for t in res["equivalent_optima_deg"]]


def test_same_answer_from_a_coarser_grid_and_a_range():
    res = optimize("--rotors", "6", "--objective", "force_volume", "--beta", "0", "--alpha", "10:80", "--step", "20")
    assert res["alpha_deg"] == pytest.approx(MAGIC, abs=0.1)


def test_text_report_names_value_and_margin():
    r = CliRunner().invoke(cli, ["optimize", "--rotors", "6", "--objective", "delta_omni", "--require", "hover",
                                 "--beta", "0"])
    assert r.exit_code == 0, r.stderr
    assert "maximum of tilt_omni" in r.stdout and "margin hover" in r.stdout and "deg" in r.stdout


def test_constraints_hold_at_the_optimum():
    res = optimize("--rotors", "6", "--objective", "hover_volume", "--require", "hoverable", "--min-tilt", "12",
                   "--step", "10")
    assert res["metrics"]["hoverable"] == 1.0 and res["metrics"]["tilt_omni"] >= 12.0
    assert res["margins"]["hoverable"]["value"] > 0 and res["margins"]["min_tilt"]["value"] >= 0
    p = gtmr_core.make_gtmr(6, math.radians(res["alpha_deg"]), math.radians(res["beta_deg"]))
    r = gtmr_core.analyze(p, metrics=["hover_volume", "tilt_omni", "hoverable"])
    assert r.hover_volume == pytest.approx(res["value"], abs=1e-12)
    assert math.degrees(r.tilt_omni) >= 12.0 and r.hoverable


def test_robust1_with_drag_and_its_margin():
    res = optimize("--rotors", "6", "--arm", "0.25", "--kappa", "0.016", "--twr", "3", "--objective", "z0_volume",
                   "--require", "robust1", "--step", "10")
    assert res["metrics"]["robust1"] == 1.0
    assert res["margins"]["robust1"]["value"] > 0


@pytest.mark.parametrize("args, message", [
    (["--rotors", "6", "--objective", "volume"], "--objective volume: unknown metric"),
    (["--rotors", "6", "--objective", "z0_volume", "--require", "flying"], "--require flying: unknown constraint"),
    (["--rotors", "6", "--objective", "z0_volume", "--require", "robust1"], "no design in the grid satisfies"),
    (["--objective", "z0_volume"], "missing --rotors"),
    (["--rotors", "6", "--objective", "z0_volume", "--alpha", "5:1"], "STOP 1 < START 5"),
])
def test_bad_input_is_one_line(args, message):
    r = CliRunner().invoke(cli, ["optimize", *args])
    assert r.exit_code == 2 and message in r.stderr and r.stderr.count("\n") == 1
