"""The metrics stay what they were: every metric of the registry on GTMR grids (n = 6 with
kappa = 0 and 0.01, n = 8 with kappa = 0.01; alpha, beta from -90 to 90 deg in 15-deg
steps) against tests/data/reference_grid_76ec426.csv.gz, computed by gtmr at commit
76ec426 - before the closed-form Z0, the early-ending robustness test and the wrench-slice
level-hover moments (docs/model.md 3.2, 5, 14.2). Counts and flags exactly, the rest
within 1e-12 of max(1, |value|): the faster constructions change rounding only."""

from __future__ import annotations

import csv
import gzip
import math
from pathlib import Path

import gtmr_core
import pytest

REFERENCE = Path(__file__).resolve().parents[1] / "data" / "reference_grid_76ec426.csv.gz"


def _rows() -> list[dict]:
    with gzip.open(REFERENCE, "rt", newline="") as f:
        return list(csv.DictReader(f))


ROWS = _rows()
METRICS = [name for name in ROWS[0] if name not in ("n", "alpha_deg", "beta_deg", "kappa")]


def test_the_reference_covers_every_metric_and_the_grids():
    assert METRICS == [m.name for m in gtmr_core.metric_infos()]
    assert len(ROWS) == 3 * 13 * 13
    assert {(r["n"], r["kappa"]) for r in ROWS} == {("6", "0"), ("6", "0.01"), ("8", "0.01")}


@pytest.mark.parametrize("n, kappa", [(6, 0.0), (6, 0.01), (8, 0.01)])
def test_every_metric_equals_the_reference(n, kappa):
    kinds = {m.name: m.kind for m in gtmr_core.metric_infos()}
    bad = []
    rows = [r for r in ROWS if int(r["n"]) == n and float(r["kappa"]) == kappa]
    for row in rows:
        a, b = int(row["alpha_deg"]), int(row["beta_deg"])
        # The angles as the reference's C++ made them: (deg * pi) / 180.
        p = gtmr_core.make_gtmr(n, a * math.pi / 180, b * math.pi / 180, kappa=kappa)
        r = gtmr_core.analyze(p, metrics=METRICS)
        for name in METRICS:
            ours, ref = r.metric(name), float(row[name])
            if name == "hover_effort" and math.isnan(ref) and row["level_hover"] == "1":
                # Defined wherever level hover holds since the QP on the rounding-widened box
                # (docs/model.md 14); the reference gave NaN where f_h e3 sat on Z0's boundary.
                same = math.isfinite(ours) and ours >= 1 / n - 1e-12
            elif math.isnan(ref) or math.isinf(ref) or kinds[name] in ("count", "flag"):
                same = ours == ref or (math.isnan(ours) and math.isnan(ref))
            else:
                same = abs(ours - ref) <= 1e-12 * max(1.0, abs(ref))
            if not same:
                bad.append(f"alpha={a} beta={b} {name}: {ours!r} != {ref!r}")
    assert not bad, "\n".join(bad[:20])
