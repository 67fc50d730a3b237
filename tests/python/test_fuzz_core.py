"""Bounded, seeded fuzz profile over the whole platform space (the long run is
benchmarks/fuzz_long.py). Set GTMR_FUZZ_EXAMPLES to change the budget."""

import math
import os

import gtmr_core
import numpy as np
import pytest
from fuzz_platforms import check_platform, check_relabel_and_rotation, platform_cases
from hypothesis import given, settings
from hypothesis import strategies as st

EXAMPLES = int(os.environ.get("GTMR_FUZZ_EXAMPLES", "1500"))


@settings(max_examples=EXAMPLES, deadline=None, derandomize=True)
@given(case=platform_cases())
def test_every_public_function_on_any_platform(case):
    check_platform(*case)


@settings(max_examples=max(EXAMPLES // 5, 50), deadline=None, derandomize=True)
@given(case=platform_cases(max_n=10), seed=st.integers(0, 2**31))
def test_relabelling_and_yaw_invariance(case, seed):
    p, _ = case
    check_relabel_and_rotation(p, seed)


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
    {"positions": [[0, 0, 0]], "axes": [[0, 0, 1]], "spins": [1], "inertia": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]},
    {"positions": [[0, 0, 0]], "axes": [[0, 0, 1]], "spins": [1], "inertia": [[1, 1, 0], [0, 1, 0], [0, 0, 1]]},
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


@pytest.mark.parametrize("call", [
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
])
def test_invalid_calls_raise_value_error(call):
    with pytest.raises(ValueError):
        call()
