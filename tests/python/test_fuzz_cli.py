"""Bounded, seeded fuzz profile of the command line (tests/python/fuzz_cli.py; the long run
is benchmarks/fuzz_long.py --cli N). Set GTMR_FUZZ_CLI_EXAMPLES to change the budget."""

from __future__ import annotations

import os
import random

import pytest
from fuzz_cli import check_invocation, prepare, random_arguments

EXAMPLES = int(os.environ.get("GTMR_FUZZ_CLI_EXAMPLES", "600"))
BLOCKS = 6


@pytest.mark.parametrize("block", range(BLOCKS))
def test_random_command_lines_end_in_one_line_or_reach_the_work(tmp_path, block):
    prepare(tmp_path)
    rng = random.Random(1000 + block)
    for _ in range(EXAMPLES // BLOCKS):
        check_invocation(random_arguments(rng), tmp_path)
