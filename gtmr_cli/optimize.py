"""``gtmr optimize``: the (alpha, beta) that maximises a metric under design
constraints - a coarse sweep on the C++ engine, then a local refinement with
scipy.optimize around the best feasible grid points.

Constraints (``--require``): ``hover`` (level hover, f_h e3 in Z0),
``hoverable`` (static hoverability), ``robust1``/``robust2`` (hoverable after
any one/two rotor failures), ``fully_actuated``; ``--min-tilt DEG`` asks for
tilt_omni >= DEG (hover tilted by DEG toward every azimuth). The refinement
treats infeasible points as a barrier, so the answer is always feasible; it is
reported with its value and the margin of every constraint.

The answer is printed to ANGLE_DECIMALS (4) decimals of a degree, so it is
chosen on that lattice: the refined point is rounded and, when the rounded
design violates a constraint, stepped into the feasible set by the fewest
lattice steps of 0.0001 deg (at most STEP_IN_LIMIT of them, 0.001 deg) - the
design printed is the design that satisfies the constraints. When the objective
still grows across a neighbouring infeasible lattice point, the optimum lies on
a constraint boundary: ``status`` is ``boundary`` for the closed constraints
(hover, --min-tilt: the maximiser lies on the boundary itself) and
``supremum_not_attained`` (``infimum_not_attained`` with --minimize) for the
strict ones (hoverable, robust1, robust2, fully_actuated are open conditions - a
hover margin > 0, a rank - so no feasible design reaches the supremum; the
report gives the value approached).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any

import click
import gtmr_core
import numpy as np
from scipy import optimize as sopt

from gtmr_cli.errors import UserError
from gtmr_cli.options import NONNEGATIVE, POSITIVE, CheckedFloat
from gtmr_cli.report_format import ANGLE_METRICS, cli_unit, dumps

# --require NAME -> the flag metric it needs
REQUIREMENTS = {"hover": "level_hover", "level_hover": "level_hover", "hoverable": "hoverable",
                "robust1": "robust1", "robust2": "robust2", "fully_actuated": "fully_actuated"}
# Flags that are strict inequalities (a hover margin > 0, rank W = 6): their feasible sets
# are open, so a supremum on their boundary is not attained.
OPEN_CONSTRAINTS = {"hoverable", "robust1", "robust2", "fully_actuated"}

ANGLE_DECIMALS = 4                       # the answer is printed (and chosen) to 1e-4 deg
ANGLE_QUANTUM = 10.0 ** -ANGLE_DECIMALS  # [deg], one lattice step
STEP_IN_LIMIT = 10                       # lattice steps searched into the feasible set (0.001 deg)


@dataclasses.dataclass
class Problem:
    """Maximise (or minimise) `objective` over alpha, beta [deg] in the given ranges."""

    base: dict                       # fixed GTMR parameters (gtmr_base keywords, SI)
    objective: str
    requires: list                   # flag metrics that must be 1
    min_tilt: float | None = None    # tilt_omni >= min_tilt [deg]
    alpha: tuple = (-90.0, 90.0)     # range [deg]; lo == hi fixes the angle
    beta: tuple = (-90.0, 90.0)
    minimize: bool = False
    failed: list = dataclasses.field(default_factory=list)

    @property
    def metrics(self) -> list:
        m = [self.objective, *self.requires]
        if self.min_tilt is not None:
            m.append("tilt_omni")
        return list(dict.fromkeys(m))

    def platform(self, alpha: float, beta: float) -> gtmr_core.Platform:
        b = {k: v for k, v in self.base.items() if k not in ("n", "alpha", "beta")}
        if b.get("mass") is None:
            b.pop("mass", None)
        if b.get("inertia") is None:
            b.pop("inertia", None)
        return gtmr_core.make_gtmr(self.base["n"], math.radians(alpha), math.radians(beta), **b)

    def evaluate(self, alpha: float, beta: float) -> dict:
        """Metric values at (alpha, beta) [deg], in CLI units (degrees for angles)."""
        r = gtmr_core.analyze(self.platform(alpha, beta), metrics=self.metrics, failures=0, tilt_samples=0,
                              certify=False, failed=self.failed or None)
        return {m: _cli(m, r.metric(m)) for m in self.metrics}

    def violated(self, values: dict) -> list:
        """Names of the constraints (flag metrics, ``min_tilt``) that `values` violate."""
        out = [m for m in self.requires if values[m] != 1.0]
        # No tolerance: the margin printed for a returned design is never negative.
        if self.min_tilt is not None and not values["tilt_omni"] >= self.min_tilt:
            out.append("min_tilt")
        return out

    def feasible(self, values: dict) -> bool:
        return not self.violated(values) and bool(np.isfinite(values[self.objective]))

    def score(self, values: dict) -> float:
        """The value to maximise (objective, or its negative with minimize)."""
        v = values[self.objective]
        return -v if self.minimize else v


def _cli(name: str, v: float) -> float:
    return math.degrees(v) if name in ANGLE_METRICS else float(v)


@dataclasses.dataclass
class Result:
    alpha: float
    beta: float
    value: float
    values: dict
    coarse: dict             # best grid point: alpha, beta, value
    margins: dict            # constraint -> (margin, unit, meaning)
    distance_to_infeasible: float | None  # [deg] to the nearest infeasible grid point
    evaluations: int
    ties: list               # other maximisers with the same value (symmetric designs)
    feasible_share: float
    status: str = "optimal"  # "optimal", "boundary", "supremum_not_attained" / "infimum_..." (see settle)
    active: list = dataclasses.field(default_factory=list)  # constraints the optimum presses against
    refined: dict = dataclasses.field(default_factory=dict)  # the refinement's point off the lattice


def coarse_grid(p: Problem, step: float, threads: int = 0):
    """Sweep the objective and constraint metrics over the ranges; returns (alpha, beta, values dict)."""
    from gtmr_cli.sweep import SweepPlan

    def axis(rng: tuple) -> np.ndarray:
        lo, hi = rng
        if hi - lo < 1e-12:
            return np.array([lo])
        count = math.floor((hi - lo) / step + 1e-9) + 1
        v = np.round(lo + step * np.arange(count), 10)
        return v if abs(v[-1] - hi) < 1e-9 else np.append(v, hi)

    a, b = axis(p.alpha), axis(p.beta)
    plan = SweepPlan(coords={"alpha": a.tolist(), "beta": b.tolist()}, metrics=p.metrics, base=p.base,
                     failed=list(p.failed))
    values = gtmr_core.sweep(plan.grid(), p.metrics, threads=threads)
    out = {m: np.array([_cli(m, x) for x in values[:, j]]).reshape(len(a), len(b)) for j, m in enumerate(p.metrics)}
    return a, b, out


def _feasible_mask(p: Problem, grid: dict) -> np.ndarray:
    mask = np.isfinite(grid[p.objective])
    for m in p.requires:
        mask &= grid[m] == 1.0
    if p.min_tilt is not None:
        mask &= grid["tilt_omni"] >= p.min_tilt
    return mask


def _starts(score: np.ndarray, mask: np.ndarray, count: int) -> list:
    """Indices of up to `count` feasible grid points: the best, then the best local maxima apart from it."""
    s = np.where(mask, score, -np.inf)
    order = np.argsort(-s, axis=None, kind="stable")
    picked: list = []
    for flat in order:
        if not np.isfinite(s.flat[flat]) or len(picked) >= count:
            break
        i, j = np.unravel_index(flat, s.shape)
        win = s[max(0, i - 1):i + 2, max(0, j - 1):j + 2]
        if s[i, j] < win.max():
            continue  # not a local maximum of the grid
        if all(abs(i - a) > 1 or abs(j - b) > 1 for a, b in picked):
            picked.append((int(i), int(j)))
    return picked


def refine(p: Problem, a0: float, b0: float, step: float) -> tuple:
    """Local maximisation in the box of +-step around (a0, b0), clipped to the ranges.

    One free angle: bounded Brent (minimize_scalar); two: Nelder-Mead with bounds.
    Infeasible points score -inf (a barrier), so the result is feasible.
    Returns (alpha, beta, values, evaluations).
    """
    evals = [0]
    cache: dict = {}

    def values_at(a: float, b: float) -> dict:
        key = (a, b)
        if key not in cache:
            evals[0] += 1
            cache[key] = p.evaluate(a, b)
        return cache[key]

    def neg(a: float, b: float) -> float:
        v = values_at(a, b)
        return -p.score(v) if p.feasible(v) else math.inf

    lo_a, hi_a = max(p.alpha[0], a0 - step), min(p.alpha[1], a0 + step)
    lo_b, hi_b = max(p.beta[0], b0 - step), min(p.beta[1], b0 + step)
    free_a, free_b = hi_a - lo_a > 1e-12, hi_b - lo_b > 1e-12
    best = (a0, b0)
    if free_a and free_b:
        res = sopt.minimize(lambda x: neg(x[0], x[1]), np.array([a0, b0]), method="Nelder-Mead",
                            bounds=[(lo_a, hi_a), (lo_b, hi_b)],
                            options={"xatol": 1e-7, "fatol": 1e-13, "maxiter": 2000,
                                     "initial_simplex": np.array([[a0, b0], [min(hi_a, a0 + step / 2), b0],
                                                                  [a0, min(hi_b, b0 + step / 2)]])})
        best = (float(res.x[0]), float(res.x[1]))
    elif free_a or free_b:
        lo, hi = (lo_a, hi_a) if free_a else (lo_b, hi_b)
        f = (lambda x: neg(x, b0)) if free_a else (lambda x: neg(a0, x))
        res = sopt.minimize_scalar(f, bounds=(lo, hi), method="bounded", options={"xatol": 1e-8})
        x = float(res.x)
        best = (x, b0) if free_a else (a0, x)
    # Never worse than the start (Nelder-Mead may stop on a barrier edge).
    if neg(*best) > neg(a0, b0):
        best = (a0, b0)
    return best[0], best[1], values_at(*best), evals[0]


def constraint_margins(p: Problem, alpha: float, beta: float, values: dict) -> dict:
    """How far the design is from violating each constraint, in the constraint's own units."""
    platform = p.platform(alpha, beta)
    if p.failed:
        platform = gtmr_core.without_rotors(platform, p.failed)
    out: dict = {}
    for req in p.requires:
        if req == "level_hover":
            z0 = gtmr_core.zero_moment_polytope(platform)
            top = float(np.max(z0.vertices[:, 2])) if len(z0.vertices) else 0.0
            out["hover"] = (top - platform.hover_force, "N", "largest zero-moment f_z minus f_h")
        elif req == "hoverable":
            out["hoverable"] = (gtmr_core.static_hover(platform).margin, "unit input",
                                "static hover margin t (t <= u_i <= u_max - t)")
        elif req in ("robust1", "robust2"):
            k = 1 if req == "robust1" else 2
            worst = min(gtmr_core.analyze_failure(platform, s).hover_margin
                        for s in gtmr_core.failure_sets(platform.n, k))
            out[req] = (worst, "unit input", f"smallest hover margin over every {k}-rotor failure")
        elif req == "fully_actuated":
            sv = np.linalg.svd(gtmr_core.wrench_matrix(platform), compute_uv=False)
            out["fully_actuated"] = (float(sv[5]) if len(sv) >= 6 else 0.0, "1",
                                     "sixth singular value of W (0: rank W < 6)")
    if p.min_tilt is not None:
        out["min_tilt"] = (values["tilt_omni"] - p.min_tilt, "deg", "tilt_omni minus --min-tilt")
    return out


def _name(constraint: str) -> str:
    """The --require name of a flag metric (level_hover is --require hover)."""
    return "hover" if constraint == "level_hover" else constraint


def margins_hold(margins: dict) -> bool:
    """Every margin on the feasible side: > 0 for the strict constraints, >= 0 for the others."""
    return all(v > 0.0 if name in OPEN_CONSTRAINTS else v >= 0.0 for name, (v, _, _) in margins.items())


def _ranked(items: list, score: Callable[[Any], float], angles: Callable[[Any], tuple]) -> list:
    """`items` best first; designs whose scores tie (symmetric designs) put alpha >= 0, then beta >= 0,
    first so that the answer does not depend on the order of the search."""
    if not items:
        return []
    top = max(score(x) for x in items)
    tol = 1e-9 * max(1.0, abs(top))
    return sorted(items, key=lambda x: (score(x) < top - tol, angles(x)[0] < -1e-6, angles(x)[1] < -1e-6,
                                        -score(x)))


@dataclasses.dataclass
class Settled:
    """A design on the printed lattice that satisfies every constraint (see settle)."""

    alpha: float      # [deg], a multiple of ANGLE_QUANTUM unless the angle is fixed
    beta: float       # [deg]
    values: dict      # metric values there, CLI units
    margins: dict     # constraint -> (margin, unit, meaning), every one on the feasible side
    steps: int        # lattice steps from the rounded refined point (0: rounding kept it feasible)
    status: str       # "optimal", "boundary", "supremum_not_attained" ("infimum_..." with minimize)
    active: list      # constraints violated by a better neighbouring lattice point


def _lattice_ring(p: Problem, alpha: float, beta: float, r: int) -> list:
    """The lattice points at Chebyshev distance `r` steps from (alpha, beta) [deg], inside the
    ranges, moving only the free angles."""
    free_a, free_b = p.alpha[1] - p.alpha[0] > 1e-12, p.beta[1] - p.beta[0] > 1e-12
    alpha, beta = round(alpha, ANGLE_DECIMALS), round(beta, ANGLE_DECIMALS)  # the lattice point nearest
    di = range(-r, r + 1) if free_a else (0,)
    dj = range(-r, r + 1) if free_b else (0,)
    out = []
    for i in di:
        for j in dj:
            if max(abs(i), abs(j)) != r:
                continue
            a = round(alpha + i * ANGLE_QUANTUM, ANGLE_DECIMALS) if free_a else p.alpha[0]
            b = round(beta + j * ANGLE_QUANTUM, ANGLE_DECIMALS) if free_b else p.beta[0]
            if p.alpha[0] - 1e-12 <= a <= p.alpha[1] + 1e-12 and p.beta[0] - 1e-12 <= b <= p.beta[1] + 1e-12:
                out.append((a + 0.0, b + 0.0))  # + 0.0: no negative zero
    return out


def settle(p: Problem, alpha: float, beta: float) -> Settled | None:
    """The design to report for the refined point (alpha, beta) [deg]: the best design on the
    lattice of the printed precision (ANGLE_QUANTUM = 0.0001 deg) that satisfies every constraint,
    searched in rings of growing distance from the rounded point, at most STEP_IN_LIMIT steps
    (0.001 deg) into the feasible set; None when there is none that close.

    The reported design is then exactly the one printed: re-analysed at the printed angles it
    satisfies its constraints. Its status is ``optimal`` unless a neighbouring lattice point
    scores better but violates a constraint - then the optimum presses against that constraint:
    ``boundary`` for closed constraints, ``supremum_not_attained`` (``infimum_not_attained`` when
    minimising) when one of them is strict (OPEN_CONSTRAINTS): every feasible design can then be
    improved by moving closer to the boundary.
    """
    cache: dict = {}

    def values_at(a: float, b: float) -> dict:
        if (a, b) not in cache:
            cache[(a, b)] = p.evaluate(a, b)
        return cache[(a, b)]

    for r in range(STEP_IN_LIMIT + 1):
        ring = [(a, b, values_at(a, b)) for a, b in _lattice_ring(p, alpha, beta, r)]
        feasible = [x for x in ring if p.feasible(x[2])]
        for a, b, v in _ranked(feasible, lambda x: p.score(x[2]), lambda x: (x[0], x[1])):
            margins = constraint_margins(p, a, b, v)
            if margins_hold(margins):
                status, active = _boundary_status(p, a, b, v, values_at)
                return Settled(a, b, v, margins, r, status, active)
    return None


def _boundary_status(p: Problem, alpha: float, beta: float, values: dict,
                     values_at: Callable[[float, float], dict]) -> tuple:
    """(status, active constraints) of a settled design: the constraints violated by a neighbouring
    lattice point whose score is higher (by more than rounding noise, 1e-12 relative)."""
    score = p.score(values)
    noise = 1e-12 * max(1.0, abs(score))
    active: set = set()
    for a, b in _lattice_ring(p, alpha, beta, 1):
        v = values_at(a, b)
        if p.score(v) > score + noise:  # NaN (objective undefined) never compares greater
            active.update(p.violated(v))
    names = sorted(_name(c) for c in active)
    if not names:
        return "optimal", names
    if active & OPEN_CONSTRAINTS:
        return ("infimum" if p.minimize else "supremum") + "_not_attained", names
    return "boundary", names


def solve(p: Problem, *, step: float = 5.0, starts: int = 4, threads: int = 0) -> Result:
    """Coarse sweep, then refinement from the best feasible grid maxima; UserError when nothing is feasible."""
    a, b, grid = coarse_grid(p, step, threads)
    score = -grid[p.objective] if p.minimize else grid[p.objective]
    mask = _feasible_mask(p, grid)
    if not mask.any():
        raise UserError(f"no design in the grid satisfies the constraints ({_constraint_text(p)}); "
                        "relax them or widen --alpha/--beta")
    results = []
    total = 0
    for i, j in _starts(score, mask, starts):
        ra, rb, vals, n = refine(p, float(a[i]), float(b[j]), step)
        total += n
        results.append((p.score(vals), ra, rb, vals))
    results = _ranked(results, lambda r: r[0], lambda r: (r[1], r[2]))
    # The first refined point that has a feasible design on the printed lattice near it.
    for k, (best_score, ra, rb, vals) in enumerate(results):
        best = settle(p, ra, rb)
        if best is not None:
            break
    else:
        raise UserError(f"no design printed to {ANGLE_QUANTUM:g} deg satisfies the constraints "
                        f"({_constraint_text(p)}) near the optimum found: the feasible set there is thinner "
                        "than that; narrow --alpha/--beta or relax the constraints")
    tol = 1e-9 * max(1.0, abs(best_score))
    ties = []
    for s, x, y, _ in results[k + 1:]:
        if abs(s - best_score) <= tol and (abs(x - ra) > 1e-3 or abs(y - rb) > 1e-3):
            tie = settle(p, x, y)
            if tie is not None:
                ties.append((tie.alpha, tie.beta))
    flat = int(np.argmax(np.where(mask, score, -np.inf)))
    ci, cj = np.unravel_index(flat, score.shape)
    infeasible = np.argwhere(~mask)
    dist = None
    if len(infeasible):
        d = np.hypot(a[infeasible[:, 0]] - best.alpha, b[infeasible[:, 1]] - best.beta)
        dist = float(d.min())
    return Result(alpha=best.alpha, beta=best.beta, value=best.values[p.objective], values=best.values,
                  coarse={"alpha": float(a[ci]), "beta": float(b[cj]), "value": float(grid[p.objective][ci, cj])},
                  margins=best.margins, distance_to_infeasible=dist, evaluations=total, ties=ties,
                  feasible_share=float(mask.mean()), status=best.status, active=best.active,
                  refined={"alpha": ra, "beta": rb, "value": vals[p.objective],
                           "distance_deg": math.hypot(ra - best.alpha, rb - best.beta),
                           "lattice_steps": best.steps})


def status_text(res: Result, objective: str, unit: str, minimize: bool = False) -> str:
    """One line on whether the optimum is attained (Result.status), for people."""
    if res.status == "optimal":
        return "status: optimal (no constraint active at the printed precision)"
    where = ", ".join(res.active)
    steps = res.refined.get("lattice_steps", 0)
    inside = (f"this is the best design on the {ANGLE_QUANTUM:g} deg grid"
              + (f" (stepped {steps * ANGLE_QUANTUM:g} deg into the feasible set)" if steps else ""))
    if res.status == "boundary":
        return f"status: on the boundary of {where}, where the optimum lies; {inside}"
    bound = "infimum <=" if minimize else "supremum >="
    return (f"status: {res.status.split('_')[0]} not attained - {objective} improves toward the boundary of "
            f"{where} (a strict condition); {inside}; {bound} {res.refined['value']:.10g} {unit}")


def _constraint_text(p: Problem) -> str:
    parts = [f"{m} = 1" for m in p.requires]
    if p.min_tilt is not None:
        parts.append(f"tilt_omni >= {p.min_tilt:g} deg")
    return ", ".join(parts) if parts else "none"


def _range(text: str | None, option: str) -> tuple:
    from gtmr_cli.sweep import parse_values

    if text is None:
        return (-90.0, 90.0)
    s = text.strip()
    if s.count(":") == 1:  # LO:HI
        s = s + ":1"
    v = parse_values(s, option, lo=-180, hi=180, unit=" deg")
    return (float(v.min()), float(v.max()))


@click.command(epilog="""\b
Examples:
  gtmr optimize --rotors 6 --objective force_volume --beta 0
  gtmr optimize --rotors 6 --objective tilt_omni --require hover
  gtmr optimize --rotors 6 --objective hover_volume --require hoverable --min-tilt 10
  gtmr optimize --rotors 6 --arm 0.25 --kappa 0.016 --objective z0_volume --require robust1 --json
""")
@click.option("--rotors", "-n", type=click.IntRange(1, 64), default=None, help="GTMR rotor count.")
@click.option("--platform", "platform_file", type=click.Path(dir_okay=False), default=None,
              help="gtmr platform file with a [gtmr] table giving the fixed parameters.")
@click.option("--objective", required=True, metavar="NAME",
              help="Metric to maximise (MODEL.md section 10; delta_omni/delta_max are tilt_omni/tilt_max).")
@click.option("--minimize", is_flag=True, help="Minimise the objective instead.")
@click.option("--require", "requires", multiple=True, metavar="NAME",
              help="Constraint (repeatable): hover (level hover), hoverable, robust1, robust2, fully_actuated.")
@click.option("--min-tilt", type=CheckedFloat(0.0, 90.0), default=None, metavar="DEG",
              help="Require tilt_omni >= DEG: hover tilted by DEG toward every azimuth.")
@click.option("--alpha", default=None, metavar="RANGE", help="Search range LO:HI or a fixed value [deg].  "
              "[default: -90:90]")
@click.option("--beta", default=None, metavar="RANGE", help="Search range LO:HI or a fixed value [deg].  "
              "[default: -90:90]")
@click.option("--step", type=CheckedFloat(0.1, 30.0), default=5.0, show_default=True,
              help="Coarse grid step [deg]; the refinement searches +-step around the best grid points.")
@click.option("--arm", type=POSITIVE, default=None, help="Arm length [m].  [default: 1]")
@click.option("--kappa", type=NONNEGATIVE, default=None, help="Drag coefficient.  [default: 0]")
@click.option("--twr", type=POSITIVE, default=None, help="Thrust-to-weight ratio.  [default: 2]")
@click.option("--mass", type=POSITIVE, default=None, help="Mass [kg] (instead of --twr).")
@click.option("--cf", type=POSITIVE, default=None, help="Thrust coefficient.  [default: 1]")
@click.option("--umax", type=POSITIVE, default=None, help="Input bound.  [default: 1]")
@click.option("--threads", type=click.IntRange(0, 1024), default=0, help="C++ threads (0: all cores).")
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def optimize(rotors, platform_file, objective, minimize, requires, min_tilt, alpha, beta, step, arm, kappa, twr,
             mass, cf, umax, threads, as_json):
    """Find the (alpha, beta) that maximises a metric under constraints.

    The angles are printed to 0.0001 deg and the design printed satisfies every
    constraint (stepped up to 0.001 deg into the feasible set if rounding left it);
    the status line says whether the optimum is interior, on the boundary of a
    constraint, or a supremum that no feasible design attains (strict constraints
    such as robust1)."""
    from gtmr_cli.sweep import gtmr_base, resolve_metric

    try:
        obj = resolve_metric(objective)
    except UserError as e:
        raise UserError(str(e.message).replace("--metric", "--objective")) from None
    flags = []
    for r in requires:
        if r not in REQUIREMENTS:
            raise UserError(f"--require {r}: unknown constraint; expected one of {', '.join(REQUIREMENTS)}")
        flags.append(REQUIREMENTS[r])
    if twr is not None and mass is not None:
        raise UserError("--twr and --mass are mutually exclusive; give one of them")
    if platform_file is not None:
        if rotors is not None:
            raise UserError("--platform and --rotors are mutually exclusive; give one of them")
        from gtmr_cli.platform_io import load_platform_and_gtmr

        table = load_platform_and_gtmr(platform_file)[1]
        if table is None:
            raise UserError(f"--platform {platform_file}: optimize varies alpha and beta, so it needs a "
                            "[gtmr] table; this file gives a fixed rotor geometry")
        base = gtmr_base(**table)
    elif rotors is None:
        raise UserError("missing --rotors N (or --platform FILE)")
    else:
        base = gtmr_base(rotors)
    for key, val in (("arm_length", arm), ("kappa", kappa), ("c_f", cf), ("u_max", umax)):
        if val is not None:
            base[key] = float(val)
    if twr is not None:
        base["thrust_to_weight"], base["mass"] = float(twr), None
    if mass is not None:
        base["mass"] = float(mass)
    p = Problem(base=base, objective=obj, requires=list(dict.fromkeys(flags)), min_tilt=min_tilt,
                alpha=_range(alpha, "--alpha"), beta=_range(beta, "--beta"), minimize=minimize)
    p.platform(0.5 * sum(p.alpha), 0.5 * sum(p.beta))  # ValueError for bad parameters before the sweep
    res = solve(p, step=step, threads=threads)
    unit = cli_unit(obj)
    if as_json:
        click.echo(dumps({
            "objective": obj, "sense": "min" if minimize else "max", "unit": unit,
            "alpha_deg": res.alpha, "beta_deg": res.beta, "value": res.value, "metrics": res.values,
            "constraints": _constraint_text(p),
            "margins": {k: {"value": v, "unit": u, "meaning": m} for k, (v, u, m) in res.margins.items()},
            "distance_to_infeasible_deg": res.distance_to_infeasible, "coarse": res.coarse,
            "equivalent_optima_deg": res.ties, "feasible_share": res.feasible_share,
            "evaluations": res.evaluations, "status": res.status, "active_constraints": res.active,
            "angle_resolution_deg": ANGLE_QUANTUM, "refined": res.refined}))
        return
    click.echo(f"{'minimum' if minimize else 'maximum'} of {obj} for n = {base['n']}, constraints: {_constraint_text(p)}")
    click.echo(f"  alpha = {res.alpha:.4f} deg, beta = {res.beta:.4f} deg")
    click.echo(f"  {obj} = {res.value:.10g} {unit}   (best grid point {res.coarse['value']:.6g} at "
               f"alpha = {res.coarse['alpha']:g}, beta = {res.coarse['beta']:g}; {res.evaluations} refinement "
               "evaluations)")
    click.echo("  " + status_text(res, obj, unit, minimize))
    for name, (v, u, meaning) in res.margins.items():
        click.echo(f"  margin {name}: {v:.6g} {u} ({meaning})")
    if res.distance_to_infeasible is not None and (p.requires or p.min_tilt is not None):
        click.echo(f"  nearest infeasible grid point: {res.distance_to_infeasible:.3g} deg away "
                   f"({100 * res.feasible_share:.3g} % of the grid is feasible)")
    for x, y in res.ties:
        click.echo(f"  equivalent optimum: alpha = {x:.4f} deg, beta = {y:.4f} deg")


