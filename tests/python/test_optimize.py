"""`gtmr optimize`: known maximisers to 0.1 deg, constraints respected, margins reported, and
the design printed (angles to 0.0001 deg) satisfies its constraints when re-analysed."""

from __future__ import annotations

import json
import math
import re

import gtmr_core
import numpy as np
import pytest
from click.testing import CliRunner
from scipy.optimize import linprog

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
    res = optimize(
        "--rotors", "6", "--objective", "force_volume", "--beta", "0", "--alpha", "10:80", "--step", "20"
    )
    assert res["alpha_deg"] == pytest.approx(MAGIC, abs=0.1)


def test_text_report_names_value_and_margin():
    r = CliRunner().invoke(
        cli, ["optimize", "--rotors", "6", "--objective", "delta_omni", "--require", "hover", "--beta", "0"]
    )
    assert r.exit_code == 0, r.stderr
    assert "maximum of tilt_omni" in r.stdout and "margin hover" in r.stdout and "deg" in r.stdout


def test_constraints_hold_at_the_optimum():
    res = optimize(
        "--rotors",
        "6",
        "--objective",
        "hover_volume",
        "--require",
        "hoverable",
        "--min-tilt",
        "12",
        "--step",
        "10",
    )
    assert res["metrics"]["hoverable"] == 1.0 and res["metrics"]["tilt_omni"] >= 12.0
    assert res["margins"]["hoverable"]["value"] > 0 and res["margins"]["min_tilt"]["value"] >= 0
    p = gtmr_core.make_gtmr(6, math.radians(res["alpha_deg"]), math.radians(res["beta_deg"]))
    r = gtmr_core.analyze(p, metrics=["hover_volume", "tilt_omni", "hoverable"])
    assert r.hover_volume == pytest.approx(res["value"], abs=1e-12)
    assert math.degrees(r.tilt_omni) >= 12.0 and r.hoverable


def test_robust1_with_drag_and_its_margin():
    res = optimize(
        "--rotors",
        "6",
        "--arm",
        "0.25",
        "--kappa",
        "0.016",
        "--twr",
        "3",
        "--objective",
        "z0_volume",
        "--require",
        "robust1",
        "--step",
        "10",
    )
    assert res["metrics"]["robust1"] == 1.0
    assert res["margins"]["robust1"]["value"] > 0


@pytest.mark.parametrize(
    "args, message",
    [
        (["--rotors", "6", "--objective", "volume"], "--objective volume: unknown metric"),
        (
            ["--rotors", "6", "--objective", "z0_volume", "--require", "flying"],
            "--require flying: unknown constraint",
        ),
        (
            ["--rotors", "6", "--objective", "z0_volume", "--require", "robust1"],
            "no design in the grid satisfies",
        ),
        (["--objective", "z0_volume"], "missing --rotors"),
        (["--rotors", "6", "--objective", "z0_volume", "--alpha", "5:1"], "STOP 1 < START 5"),
    ],
)
def test_bad_input_is_one_line(args, message):
    r = CliRunner().invoke(cli, ["optimize", *args])
    assert r.exit_code == 2 and message in r.stderr and r.stderr.count("\n") == 1


# The README's example: the supremum of z0_volume lies at beta = 0, where robust1 fails.
README_ROBUST1 = [
    "--rotors",
    "6",
    "--arm",
    "0.25",
    "--kappa",
    "0.016",
    "--twr",
    "3",
    "--objective",
    "z0_volume",
    "--require",
    "robust1",
]


def slice_margin_bound(p: gtmr_core.Platform, failed: int) -> float:
    """Largest t with M u = 0, t <= u_i <= u_max - t for the working rotors and u_failed = 0, by
    scipy's LP: an upper bound of the static hover margin after that failure (it ignores the
    thrust condition), computed without gtmr_core's hover code."""
    n = p.n
    M = gtmr_core.moment_matrix(p)
    c = np.zeros(n + 1)
    c[-1] = -1.0  # maximise t
    rows, rhs = [], []
    for i in (i for i in range(n) if i != failed):
        lo, hi = np.zeros(n + 1), np.zeros(n + 1)
        lo[i], lo[-1] = -1.0, 1.0  # t - u_i <= 0
        hi[i], hi[-1] = 1.0, 1.0  # u_i + t <= u_max
        rows += [lo, hi]
        rhs += [0.0, p.u_max[i]]
    bounds = [(0.0, 0.0) if i == failed else (0.0, None) for i in range(n)] + [(None, None)]
    res = linprog(
        c,
        A_ub=np.array(rows),
        b_ub=rhs,
        A_eq=np.hstack([M, np.zeros((3, 1))]),
        b_eq=np.zeros(3),
        bounds=bounds,
        method="highs",
    )
    assert res.status == 0
    return float(res.x[-1])


def readme_platform(alpha_deg: float, beta_deg: float) -> gtmr_core.Platform:
    return gtmr_core.make_gtmr(
        6, math.radians(alpha_deg), math.radians(beta_deg), arm_length=0.25, kappa=0.016, thrust_to_weight=3
    )


def test_readme_robust1_design_is_feasible_as_printed():
    r = CliRunner().invoke(cli, ["optimize", *README_ROBUST1])
    assert r.exit_code == 0, r.stderr
    m = re.search(r"alpha = (-?\d+\.\d{4}) deg, beta = (-?\d+\.\d{4}) deg", r.stdout)
    assert m, r.stdout
    alpha, beta = float(m.group(1)), float(m.group(2))
    value = float(re.search(r"z0_volume = (\S+) N\^3", r.stdout).group(1))
    # Re-analysed at the printed angles (the full default analysis, exact-LP certification on).
    p = readme_platform(alpha, beta)
    report = gtmr_core.analyze(p)
    assert report.robust1
    margins = [gtmr_core.analyze_failure(p, s).hover_margin for s in gtmr_core.failure_sets(6, 1)]
    assert min(margins) > 0
    assert all(slice_margin_bound(p, f) >= min(margins) - 1e-9 for f in range(6))
    assert min(slice_margin_bound(p, f) for f in range(6)) > 1e-8  # a real interior, not LP noise
    assert report.z0_volume == pytest.approx(value, rel=1e-9)  # the value printed is this design's
    # Before the fix the command printed beta = 0.0000: that design is not robust to one failure,
    # by gtmr_core and by the independent LP (no interior zero-moment input after any failure).
    assert abs(beta) < 0.001
    at_zero = readme_platform(alpha, 0.0)
    assert not gtmr_core.analyze(at_zero).robust1
    assert max(slice_margin_bound(at_zero, f) for f in range(6)) < 1e-9
    assert "supremum not attained" in r.stdout and "robust1" in r.stdout


def test_readme_robust1_reports_the_supremum_it_does_not_attain():
    res = optimize(*README_ROBUST1)
    assert res["status"] == "supremum_not_attained" and res["active_constraints"] == ["robust1"]
    assert res["angle_resolution_deg"] == 1e-4
    assert round(res["alpha_deg"], 4) == res["alpha_deg"] and round(res["beta_deg"], 4) == res["beta_deg"]
    assert 0 < abs(res["beta_deg"]) <= 1e-3  # stepped at most 0.001 deg into the feasible set
    assert res["margins"]["robust1"]["value"] > 0
    # The refined point off the lattice is feasible and better; both are below the value at
    # beta = 0 (the star hexarotor's zonotope, vol Z = 8 at alpha = atan(sqrt 2), docs/model.md section 9).
    assert res["value"] < res["refined"]["value"] <= 8.0 + 1e-9
    assert res["refined"]["value"] == pytest.approx(8.0, abs=1e-6)


def test_closed_constraint_optimum_is_on_its_boundary():
    """beta = 0, TWR 1.3: level hover needs 6 cos(alpha) >= 6 / 1.3 (thesis (3.9)-(3.10), docs/model.md section 4.1), and
    z0_volume grows with alpha up to atan(sqrt 2): the maximiser is alpha = acos(1 / 1.3), and the
    design printed is the largest 0.0001 deg step below it."""
    res = optimize(
        "--rotors", "6", "--objective", "z0_volume", "--require", "hover", "--twr", "1.3", "--beta", "0"
    )
    edge = math.degrees(math.acos(1 / 1.3))
    assert res["status"] == "boundary" and res["active_constraints"] == ["hover"]
    assert res["alpha_deg"] == math.floor(edge * 1e4) / 1e4
    assert res["margins"]["hover"]["value"] >= 0
    assert 6 * math.cos(math.radians(res["alpha_deg"])) >= 6 / 1.3  # hovers, by the closed form


@pytest.mark.parametrize(
    "args",
    [
        ["--objective", "force_volume", "--beta", "0"],
        ["--objective", "hover_volume", "--require", "hoverable", "--min-tilt", "10"],
        ["--objective", "force_volume", "--min-tilt", "10"],
        ["--objective", "hover_margin", "--minimize", "--require", "hoverable", "--beta", "0"],
    ],
)
def test_every_printed_design_satisfies_its_constraints(args):
    res = optimize("--rotors", "6", *args)
    a, b = res["alpha_deg"], res["beta_deg"]
    assert float(f"{a:.4f}") == a and float(f"{b:.4f}") == b  # what is printed is what was checked
    r = gtmr_core.analyze(gtmr_core.make_gtmr(6, math.radians(a), math.radians(b)))
    if "--require" in args:
        assert getattr(r, args[args.index("--require") + 1])
    if "--min-tilt" in args:
        assert math.degrees(r.tilt_omni) >= float(args[args.index("--min-tilt") + 1])
    assert all(m["value"] >= 0 for m in res["margins"].values())
    assert res["status"] in ("optimal", "boundary", "supremum_not_attained", "infimum_not_attained")
    for x, y in res["equivalent_optima_deg"]:
        assert float(f"{x:.4f}") == x and float(f"{y:.4f}") == y
