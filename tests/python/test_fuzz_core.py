"""Bounded, seeded fuzz profile over the whole platform space (the long run is
benchmarks/fuzz_long.py). Set GTMR_FUZZ_EXAMPLES to change the budget."""

import math
import os

import gtmr_core
import numpy as np
import pytest
from conftest import force_moment
from fuzz_platforms import build, check_platform, check_relabel_and_rotation, platform_cases
from hypothesis import given, settings
from hypothesis import strategies as st

EXAMPLES = int(os.environ.get("GTMR_FUZZ_EXAMPLES", "1500"))


@settings(max_examples=EXAMPLES, deadline=None, derandomize=True)
@given(case=platform_cases())
def test_every_public_function_on_any_platform(case):
    check_platform(*case)


@pytest.mark.parametrize(
    "args, failed",
    [
        (("gtmr_extreme", 13, 3348068311, 1.0, 100.0, True, 4.0), [6]),
        (("gtmr_extreme", 9, 993949228, 1.0, 100.0, True, 1.01), [8]),
        (("gtmr_extreme", 14, 146701809, 0.01, 0.0001, False, 4.0), [2]),
        (("coincident", 11, 3922290134, 0.0001, 100.0, True, 20.0), []),
    ],
)
def test_platforms_the_long_fuzz_run_found(args, failed):
    """What `fuzz_long.py --count 20000 --seed 2222` found: Z0 1e-5 thin (GTMRs 0.001 deg off
    90 deg, where the wrench slice must leave Z0 to the enumeration, docs/model.md 3.2) and a
    sliver facet whose plane its vertices fix only to about 1e-9."""
    check_platform(build(*args), failed)


@settings(max_examples=max(EXAMPLES // 5, 50), deadline=None, derandomize=True)
@given(case=platform_cases(max_n=10), seed=st.integers(0, 2**31))
def test_relabelling_and_yaw_invariance(case, seed):
    p, _ = case
    check_relabel_and_rotation(p, seed)


@settings(max_examples=max(EXAMPLES // 10, 30), deadline=None, derandomize=True)
@given(case=platform_cases(max_n=8))
def test_nmpc_and_sweep_on_any_platform(case):
    """The controller and the sweep engine on the same platforms: no crash, finite
    inputs within their bounds, finite states, and the sweep equal to point calls."""
    p, _ = case
    u_max = np.asarray(p.u_max)
    solver = gtmr_core.NmpcSolver(p)
    x0 = np.zeros(12)
    solver.initialize(x0)
    step = solver.feedback(x0)
    # ok needs HPIPM's success, or its iteration or step limit within the accepted residual
    # (and a finite solution, which the report does not show).
    accepted = step.status == 0 or (
        step.status in (1, 2) and step.qp_residual <= solver.options.qp_accept_residual
    )
    assert accepted or not step.ok, (step.status, step.qp_residual)
    assert step.status_name == gtmr_core.qp_status_name(step.status)
    u = solver.input()
    assert np.isfinite(u).all() and (u >= -1e-9 * u_max).all() and (u <= u_max * (1 + 1e-9)).all()
    # Where the least-norm hover input is an admissible equilibrium, starting in hover at the
    # reference costs nothing: the controller keeps exactly that input.
    u_h = solver.hover_input()
    F, M = force_moment(p)
    w_h = np.r_[0.0, 0.0, p.mass * p.g, 0.0, 0.0, 0.0]
    if (
        np.abs(np.vstack([F, M]) @ u_h - w_h).max() <= 1e-9 * p.mass * p.g
        and (u_h >= 0).all()
        and (u_h <= u_max).all()
    ):
        assert step.ok
        np.testing.assert_allclose(u, u_h, rtol=0, atol=1e-5 * u_max.max())  # HPIPM's tolerance
    result = gtmr_core.simulate(p, gtmr_core.SimulationOptions(duration=0.06))
    assert np.isfinite(result.states).all() and np.isfinite(result.inputs).all()
    assert np.isfinite(result.final_state).all()
    grid = gtmr_core.SweepGrid([("thrust_to_weight", [1.5, 3.0])], platform=p)
    values = gtmr_core.sweep(grid, ["z0_volume", "hover_margin", "tilt_max"], threads=1)
    for row, twr in zip(values, (1.5, 3.0)):
        # Rebuilt from arrays (axes normalised again): equal up to rounding.
        q = gtmr_core.Platform(
            p.positions,
            p.axes,
            p.spins,
            c_f=p.c_f,
            kappa=p.kappa,
            u_max=p.u_max,
            mass=gtmr_core.max_total_thrust(p) / (twr * p.g),
            inertia=p.inertia,
            g=p.g,
        )
        r = gtmr_core.analyze(q, metrics=["z0_volume", "hover_margin", "tilt_max"])
        expected = np.array([r.z0_volume, r.hover_margin, r.tilt_max])
        assert np.array_equal(np.isnan(row), np.isnan(expected))
        assert np.array_equal(np.isinf(row), np.isinf(expected)) and np.all(
            row[np.isinf(row)] == expected[np.isinf(row)]
        )
        ok = np.isfinite(row)
        assert np.allclose(
            row[ok], expected[ok], rtol=1e-7, atol=1e-9 * np.abs(expected[ok]).max(initial=1e-300)
        )


# Public names of gtmr_core the fuzz profile does not call on platforms: pure functions of
# numbers (tested against their definitions elsewhere), constants, types and the generated
# model's raw entry points (tests/python/test_nmpc_model.py).
NOT_PLATFORM_FUNCTIONS = {
    "rot_x",
    "rot_y",
    "euler_rate_matrix",
    "euler_rates",
    "attitude_error",
    "metric_infos",
    "generated_model_step",
    "generated_state_derivative",
    "gtmr_spec_limits",
    "report_option_limits",
    "sweep_option_limits",  # option tables, no platform
    "allocation_option_limits",
    "analysis_rotor_limit",
    "physical_gtmr_spec",
    "path_reference",  # moving references (docs/model.md 7.3), no platform
    "moving_reference",
    "reference_rows",
}


def test_the_fuzz_profile_calls_every_public_function():
    from pathlib import Path

    here = Path(__file__).parent
    source = (here / "fuzz_platforms.py").read_text() + Path(__file__).read_text()
    public = [
        n
        for n in dir(gtmr_core)
        if not n.startswith("_")
        and callable(getattr(gtmr_core, n))
        and not isinstance(getattr(gtmr_core, n), type)
    ]
    missing = [n for n in public if f"gtmr_core.{n}(" not in source and n not in NOT_PLATFORM_FUNCTIONS]
    assert not missing, f"public functions the fuzz profile never calls: {missing}"


BAD_ARRAYS = [
    {"positions": [[0, 0, math.nan]], "axes": [[0, 0, 1]], "spins": [1]},
    {"positions": [[0, 0, 0]], "axes": [[0, 0, 0]], "spins": [1]},
    {"positions": [[0, 0, 0]], "axes": [[0, 0, math.inf]], "spins": [1]},
    {"positions": [[0, 0, 0]], "axes": [[0, 0, 1]], "spins": [0]},
    {"positions": [[0, 0, 0]], "axes": [[0, 0, 1]], "spins": [1], "u_max": 0.0},
    {"positions": [[0, 0, 0]], "axes": [[0, 0, 1]], "spins": [1], "c_f": -1.0},
    {"positions": [[0, 0, 0]], "axes": [[0, 0, 1]], "spins": [1], "kappa": -0.1},
    {"positions": [[0, 0, 0]], "axes": [[0, 0, 1]], "spins": [1], "mass": 0.0},
    {"positions": [[0, 0, 0]], "axes": [[0, 0, 1]], "spins": [1], "mass": math.nan},
    {"positions": [[0, 0, 0]], "axes": [[0, 0, 1]], "spins": [1], "g": -9.81},
    {
        "positions": [[0, 0, 0]],
        "axes": [[0, 0, 1]],
        "spins": [1],
        "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, -1]],
    },
    {
        "positions": [[0, 0, 0]],
        "axes": [[0, 0, 1]],
        "spins": [1],
        "inertia": [[1, 1, 0], [0, 1, 0], [0, 0, 1]],
    },
    {"positions": [[0, 0, 0]], "axes": [[0, 0, 1]], "spins": [1], "thrust_to_weight": 0.0},
    {"positions": np.zeros((0, 3)), "axes": np.zeros((0, 3)), "spins": []},
    {"positions": [[0, 0]], "axes": [[0, 0, 1]], "spins": [1]},
    {"positions": "abc", "axes": [[0, 0, 1]], "spins": [1]},
]


@pytest.mark.parametrize("kw", BAD_ARRAYS)
def test_invalid_platforms_raise_value_error(kw):
    kw = dict(kw)
    with pytest.raises(ValueError):
        gtmr_core.Platform(kw.pop("positions"), kw.pop("axes"), kw.pop("spins"), **kw)


@pytest.mark.parametrize(
    "call",
    [
        lambda: gtmr_core.make_gtmr(0, 0.1, 0.1),
        lambda: gtmr_core.make_gtmr(6, math.nan, 0.1),
        lambda: gtmr_core.make_gtmr(6, 0.1, 0.1, arm_length=-1),
        lambda: gtmr_core.make_gtmr(6, 0.1, 0.1, mass=math.nan),
        lambda: gtmr_core.zero_moment_polytope(gtmr_core.make_gtmr(4, 0.1, 0.1), [4]),
        lambda: gtmr_core.zero_moment_polytope(gtmr_core.make_gtmr(4, 0.1, 0.1), [-1]),
        lambda: gtmr_core.analyze(gtmr_core.make_gtmr(4, 0.1, 0.1), failures=3),
        lambda: gtmr_core.analyze(gtmr_core.make_gtmr(4, 0.1, 0.1), failed=[0, 1, 2, 3]),
        lambda: gtmr_core.analyze(gtmr_core.make_gtmr(4, 0.1, 0.1), tilt_grid=2),
        lambda: gtmr_core.convex_hull([[0, 0, math.nan]]),
        lambda: gtmr_core.zonotope3(np.zeros((2, 3))),
        lambda: gtmr_core.failure_sets(3, 4),
        lambda: gtmr_core.metric_info("nope"),
    ],
)
def test_invalid_calls_raise_value_error(call):
    with pytest.raises(ValueError):
        call()
