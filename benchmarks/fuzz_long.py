"""The long fuzz run (opt-in): platforms drawn from the whole space (rotor counts
1..16, random and degenerate geometries, tiny and huge scales, per-rotor bounds,
failed rotors), every public function of gtmr_core checked on each (no crash, no
exception but ValueError for invalid input, no NaN where defined, the invariants
of docs/model.md, relabelling and yaw invariance). The bounded profile of the same
checks runs in the test suite (tests/python/test_fuzz_core.py).

    python benchmarks/fuzz_long.py --count 100000 --seed 1
    python benchmarks/fuzz_long.py --cli 100000 --seed 1   # the command line instead

With ``--cli N`` it runs N random command lines (tests/python/fuzz_cli.py: random strings and
values past each option's range, the work itself blocked) and checks that each ends in
exit 0, a one-line error (2) or an interruption at the start of the work (130), with no
traceback and no file left. Prints the number of platforms checked, failures (with the arguments to
reproduce them) and the wall time.
"""

from __future__ import annotations

import argparse
import sys
import time
import traceback
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "python"))
from fuzz_platforms import KINDS, SCALES, build, check_platform, check_relabel_and_rotation


def fuzz_cli(count: int, seed: int) -> int:
    """N random command lines in a temporary directory; the number of failures."""
    import random
    import tempfile

    from fuzz_cli import check_invocation, prepare, random_arguments

    rng = random.Random(seed)
    failures = 0
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory() as d:
        prepare(Path(d))
        for i in range(count):
            try:
                check_invocation(random_arguments(rng), Path(d))
            except AssertionError as e:
                failures += 1
                print(f"FAIL {e}")
            if (i + 1) % 10_000 == 0:
                print(
                    f"{i + 1} command lines, {failures} failures, {time.perf_counter() - t0:.0f} s",
                    flush=True,
                )
    print(
        f"checked {count} command lines (seed {seed}) in {time.perf_counter() - t0:.0f} s: {failures} failures"
    )
    return failures


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=100_000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--max-rotors", type=int, default=16)
    ap.add_argument("--cli", type=int, default=None, metavar="N", help="fuzz N command lines instead")
    args = ap.parse_args()
    if args.cli is not None:
        return 1 if fuzz_cli(args.cli, args.seed) else 0
    rng = np.random.default_rng(args.seed)
    t0 = time.perf_counter()
    failures = 0
    kinds: dict[str, int] = {}
    for i in range(args.count):
        n = int(rng.integers(1, 9)) if rng.random() < 0.8 else int(rng.integers(9, args.max_rotors + 1))
        kind = str(rng.choice(KINDS))
        spec = (
            kind,
            n,
            int(rng.integers(2**32)),
            float(rng.choice(SCALES)),
            float(rng.choice(SCALES)),
            bool(rng.integers(2)),
            float(rng.choice([1.01, 1.5, 2.0, 4.0, 20.0])),
        )
        failed = (
            sorted(rng.choice(n, size=int(rng.integers(0, min(2, n - 1) + 1)), replace=False).tolist())
            if n > 1
            else []
        )
        kinds[kind] = kinds.get(kind, 0) + 1
        try:
            p = build(*spec)
            check_platform(p, failed)
            if n <= 10 and i % 10 == 0:
                check_relabel_and_rotation(p, i)
        except Exception as e:  # noqa: BLE001 - report and go on: the run counts every failure
            failures += 1
            where = traceback.extract_tb(e.__traceback__)[-1]
            print(
                f"FAIL build{spec} failed={failed}: {type(e).__name__} at line {where.lineno}: {where.line} {e}"
            )
        if (i + 1) % 10_000 == 0:
            print(f"{i + 1} platforms, {failures} failures, {time.perf_counter() - t0:.0f} s", flush=True)
    dt = time.perf_counter() - t0
    print(
        f"checked {args.count} platforms (seed {args.seed}, kinds {kinds}) in {dt:.0f} s: {failures} failures"
    )
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
