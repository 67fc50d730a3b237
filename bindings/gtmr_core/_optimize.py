"""Optimisation of a GTMR design: the (alpha, beta) that maximises (or minimises) a metric
under design constraints - a coarse sweep on the C++ engine, then a local refinement with
scipy.optimize around the best feasible grid points (gtmr_core.study.optimize).

Constraints (``require``): ``hover`` (level hover, f_h e3 in Z0, docs/model.md section
4.1), ``hoverable`` (static hoverability, 4.2), ``robust1``/``robust2`` (hoverable after any
one/two rotor failures, 5), ``fully_actuated``; ``min_tilt`` asks for tilt_omni >= min_tilt
(hover tilted that far toward every azimuth, 4.4). The refinement treats infeasible points
as a barrier, so the answer is always feasible; it comes with its value and the margin of
every constraint.

The search runs in degrees, and the answer is chosen on the lattice of ANGLE_DECIMALS (4)
decimals of a degree, the precision ``gtmr optimize`` prints: the refined point is rounded
and, when the rounded design violates a constraint, stepped into the feasible set by the
fewest lattice steps of 0.0001 deg (at most STEP_IN_LIMIT of them, 0.001 deg) - the design
reported is a design that satisfies the constraints. When the objective still grows across
a neighbouring infeasible lattice point, the optimum lies on a constraint boundary:
``status`` is ``boundary`` for the closed constraints (hover, min_tilt: the maximiser lies on
the boundary itself) and ``supremum_not_attained`` (``infimum_not_attained`` when minimising)
for the strict ones (hoverable, robust1, robust2, fully_actuated are open conditions - a
hover margin > 0, a rank - so no feasible design reaches the supremum; the result gives the
value approached).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from typing import Any, NamedTuple

import numpy as np

import gtmr_core
from gtmr_core import units

# require name -> the flag metric it needs
REQUIREMENTS = {
    "hover": "level_hover",
    "level_hover": "level_hover",
    "hoverable": "hoverable",
    "robust1": "robust1",
    "robust2": "robust2",
    "fully_actuated": "fully_actuated",
}
# Flags that are strict inequalities (a hover margin > 0, rank W = 6): their feasible sets
# are open, so a supremum on their boundary is not attained.
OPEN_CONSTRAINTS = {"hoverable", "robust1", "robust2", "fully_actuated"}

ANGLE_DECIMALS = 4  # the answer is chosen (and printed) to 1e-4 deg
ANGLE_QUANTUM = 10.0**-ANGLE_DECIMALS  # [deg], one lattice step
STEP_IN_LIMIT = 10  # lattice steps searched into the feasible set (0.001 deg)
FIXED_KEYWORDS = ("arm_length", "c_f", "kappa", "u_max", "mass", "thrust_to_weight", "inertia", "g")


class Margin(NamedTuple):
    """How far a design is from violating a constraint, in the constraint's own unit."""

    value: float
    unit: str
    meaning: str


def requirement(name: str) -> str:
    """The flag metric of a constraint name; ValueError listing the known ones."""
    if name not in REQUIREMENTS:
        raise ValueError(f"{name}: unknown constraint; expected one of {', '.join(REQUIREMENTS)}")
    return REQUIREMENTS[name]


@dataclasses.dataclass
class Problem:
    """Maximise (or minimise) `objective` over alpha, beta [deg] in the given ranges."""

    n: int
    fixed: dict  # make_gtmr keywords given (SI); the core's defaults for the rest
    objective: str
    requires: list  # flag metrics that must be 1
    min_tilt: float | None = None  # tilt_omni >= min_tilt [deg]
    alpha: tuple = (-90.0, 90.0)  # range [deg]; lo == hi fixes the angle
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
        return gtmr_core.make_gtmr(self.n, math.radians(alpha), math.radians(beta), **self.fixed)

    def evaluate(self, alpha: float, beta: float) -> dict:
        """Metric values at (alpha, beta) [deg], in file units (degrees for angles)."""
        r = gtmr_core.analyze(
            self.platform(alpha, beta),
            metrics=self.metrics,
            failures=0,
            tilt_samples=0,
            certify=False,
            failed=self.failed or None,
        )
        return {m: _file_units(m, r.metric(m)) for m in self.metrics}

    def violated(self, values: dict) -> list:
        """Names of the constraints (flag metrics, ``min_tilt``) that `values` violate."""
        out = [m for m in self.requires if values[m] != 1.0]
        # No tolerance: the margin reported for a returned design is never negative.
        if self.min_tilt is not None and not values["tilt_omni"] >= self.min_tilt:
            out.append("min_tilt")
        return out

    def feasible(self, values: dict) -> bool:
        return not self.violated(values) and bool(np.isfinite(values[self.objective]))

    def score(self, values: dict) -> float:
        """The value to maximise (objective, or its negative with minimize)."""
        v = values[self.objective]
        return -v if self.minimize else v

    def constraint_text(self) -> str:
        parts = [f"{m} = 1" for m in self.requires]
        if self.min_tilt is not None:
            parts.append(f"tilt_omni >= {self.min_tilt:g} deg")
        return ", ".join(parts) if parts else "none"


def _file_units(name: str, v: float) -> float:
    return math.degrees(v) if gtmr_core.metric_info(name).is_angle else float(v)


def coarse_grid(p: Problem, step: float, threads: int = 0) -> tuple:
    """Sweep the objective and constraint metrics over the ranges at `step` [deg]; returns
    (alpha, beta [deg], {metric: values (alpha, beta) in file units})."""

    def axis(rng: tuple) -> np.ndarray:
        lo, hi = rng
        if hi - lo < 1e-12:
            return np.array([lo])
        count = math.floor((hi - lo) / step + 1e-9) + 1
        v = np.round(lo + step * np.arange(count), 10)
        return v if abs(v[-1] - hi) < 1e-9 else np.append(v, hi)

    a, b = axis(p.alpha), axis(p.beta)
    grid = gtmr_core.SweepGrid(
        [("alpha", np.radians(a)), ("beta", np.radians(b))], n=p.n, **p.fixed, failed=list(p.failed) or None
    )
    values = gtmr_core.sweep(grid, p.metrics, threads=threads)
    out = {
        m: np.array([_file_units(m, x) for x in values[:, j]]).reshape(len(a), len(b))
        for j, m in enumerate(p.metrics)
    }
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
        win = s[max(0, i - 1) : i + 2, max(0, j - 1) : j + 2]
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
    from scipy import optimize as sopt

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
        res = sopt.minimize(
            lambda x: neg(x[0], x[1]),
            np.array([a0, b0]),
            method="Nelder-Mead",
            bounds=[(lo_a, hi_a), (lo_b, hi_b)],
            options={
                "xatol": 1e-7,
                "fatol": 1e-13,
                "maxiter": 2000,
                "initial_simplex": np.array(
                    [[a0, b0], [min(hi_a, a0 + step / 2), b0], [a0, min(hi_b, b0 + step / 2)]]
                ),
            },
        )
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
            out["hover"] = Margin(top - platform.hover_force, "N", "largest zero-moment f_z minus f_h")
        elif req == "hoverable":
            out["hoverable"] = Margin(
                gtmr_core.static_hover(platform).margin,
                "unit input",
                "static hover margin t (t <= u_i <= u_max - t)",
            )
        elif req in ("robust1", "robust2"):
            k = 1 if req == "robust1" else 2
            worst = min(
                gtmr_core.analyze_failure(platform, s).hover_margin
                for s in gtmr_core.failure_sets(platform.n, k)
            )
            out[req] = Margin(worst, "unit input", f"smallest hover margin over every {k}-rotor failure")
        elif req == "fully_actuated":
            sv = np.linalg.svd(gtmr_core.wrench_matrix(platform), compute_uv=False)
            out["fully_actuated"] = Margin(
                float(sv[5]) if len(sv) >= 6 else 0.0, "1", "sixth singular value of W (0: rank W < 6)"
            )
    if p.min_tilt is not None:
        out["min_tilt"] = Margin(values["tilt_omni"] - p.min_tilt, "deg", "tilt_omni minus min_tilt")
    return out


def _name(constraint: str) -> str:
    """The constraint name of a flag metric (level_hover is 'hover')."""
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
    return sorted(
        items, key=lambda x: (score(x) < top - tol, angles(x)[0] < -1e-6, angles(x)[1] < -1e-6, -score(x))
    )


@dataclasses.dataclass
class Settled:
    """A design on the printed lattice that satisfies every constraint (see settle)."""

    alpha: float  # [deg], a multiple of ANGLE_QUANTUM unless the angle is fixed
    beta: float  # [deg]
    values: dict  # metric values there, CLI units
    margins: dict  # constraint -> (margin, unit, meaning), every one on the feasible side
    steps: int  # lattice steps from the rounded refined point (0: rounding kept it feasible)
    status: str  # "optimal", "boundary", "supremum_not_attained" ("infimum_..." with minimize)
    active: list  # constraints violated by a better neighbouring lattice point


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


def _boundary_status(
    p: Problem, alpha: float, beta: float, values: dict, values_at: Callable[[float, float], dict]
) -> tuple:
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


def solve(p: Problem, *, step: float = 5.0, starts: int = 4, threads: int = 0) -> OptimizeResult:
    """Coarse sweep at `step` [deg], then refinement from the best feasible grid maxima;
    ValueError when nothing is feasible."""
    a, b, grid = coarse_grid(p, step, threads)
    score = -grid[p.objective] if p.minimize else grid[p.objective]
    mask = _feasible_mask(p, grid)
    if not mask.any():
        raise ValueError(
            f"no design in the grid satisfies the constraints ({p.constraint_text()}); "
            "relax them or widen the alpha/beta ranges"
        )
    results = []
    total = 0
    for i, j in _starts(score, mask, starts):
        ra, rb, vals, n = refine(p, float(a[i]), float(b[j]), step)
        total += n
        results.append((p.score(vals), ra, rb, vals))
    results = _ranked(results, lambda r: r[0], lambda r: (r[1], r[2]))
    # The first refined point that has a feasible design on the reported lattice near it.
    for k, (best_score, ra, rb, _) in enumerate(results):  # noqa: B007 (read after the break)
        best = settle(p, ra, rb)
        if best is not None:
            break
    else:
        raise ValueError(
            f"no design on the {ANGLE_QUANTUM:g} deg lattice satisfies the constraints "
            f"({p.constraint_text()}) near the optimum found: the feasible set there is thinner "
            "than that; narrow the alpha/beta ranges or relax the constraints"
        )
    tol = 1e-9 * max(1.0, abs(best_score))
    ties = []
    for s, x, y, _ in results[k + 1 :]:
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
    return OptimizeResult(
        objective=p.objective,
        minimize=p.minimize,
        n=p.n,
        constraints=p.constraint_text(),
        alpha_deg=best.alpha,
        beta_deg=best.beta,
        value=best.values[p.objective],
        values=best.values,
        coarse={"alpha": float(a[ci]), "beta": float(b[cj]), "value": float(grid[p.objective][ci, cj])},
        margins=best.margins,
        distance_to_infeasible_deg=dist,
        evaluations=total,
        equivalent_deg=ties,
        feasible_share=float(mask.mean()),
        status=best.status,
        active=best.active,
        refined={
            "alpha": ra,
            "beta": rb,
            "value": vals[p.objective],
            "distance_deg": math.hypot(ra - best.alpha, rb - best.beta),
            "lattice_steps": best.steps,
        },
        fixed=dict(p.fixed),
    )


@dataclasses.dataclass
class OptimizeResult:
    """The optimum of :func:`optimize`. Angles [rad] in ``alpha``, ``beta``, ``equivalent``;
    the search and its lattice are in degrees (``alpha_deg``...); metric values in file units
    (docs/model.md section 11: degrees for angles)."""

    objective: str
    minimize: bool
    n: int
    constraints: str  # the constraints in words, e.g. "hoverable = 1, tilt_omni >= 10 deg"
    alpha_deg: float  # a multiple of 0.0001 deg unless the angle is fixed
    beta_deg: float
    value: float  # the objective there, file units
    values: dict  # every metric evaluated there (objective and constraints)
    coarse: dict  # best grid point: alpha, beta [deg], value
    margins: dict  # constraint -> Margin(value, unit, meaning), all on the feasible side
    distance_to_infeasible_deg: float | None  # to the nearest infeasible grid point
    evaluations: int  # metric evaluations of the refinement
    equivalent_deg: list  # [(alpha, beta)] other optima with the same value (symmetric designs)
    feasible_share: float  # share of the coarse grid that satisfies the constraints
    status: str = "optimal"  # "optimal", "boundary", "supremum_not_attained" / "infimum_not_attained"
    active: list = dataclasses.field(default_factory=list)  # constraints the optimum presses against
    refined: dict = dataclasses.field(default_factory=dict)  # the refinement's point off the lattice
    fixed: dict = dataclasses.field(default_factory=dict)  # make_gtmr keywords of the problem (SI)

    @property
    def alpha(self) -> float:
        """[rad]"""
        return math.radians(self.alpha_deg)

    @property
    def beta(self) -> float:
        """[rad]"""
        return math.radians(self.beta_deg)

    @property
    def equivalent(self) -> list:
        """[(alpha, beta)] [rad] of the equivalent optima."""
        return [(math.radians(a), math.radians(b)) for a, b in self.equivalent_deg]

    @property
    def unit(self) -> str:
        return units.metric_unit(self.objective)

    def platform(self, **overrides: Any) -> gtmr_core.Platform:
        """The optimal design as a platform: the fixed parameters of the problem (arm_length [m],
        kappa, mass [kg] or thrust_to_weight, ...), changed by `overrides`."""
        return gtmr_core.make_gtmr(self.n, self.alpha, self.beta, **{**self.fixed, **overrides})

    def to_dict(self) -> dict:
        """Plain values, as ``gtmr optimize --json`` prints them (angles in degrees)."""
        return {
            "objective": self.objective,
            "sense": "min" if self.minimize else "max",
            "unit": self.unit,
            "alpha_deg": self.alpha_deg,
            "beta_deg": self.beta_deg,
            "value": self.value,
            "metrics": dict(self.values),
            "constraints": self.constraints,
            "margins": {
                k: {"value": m.value, "unit": m.unit, "meaning": m.meaning} for k, m in self.margins.items()
            },
            "distance_to_infeasible_deg": self.distance_to_infeasible_deg,
            "coarse": dict(self.coarse),
            "equivalent_optima_deg": [list(t) for t in self.equivalent_deg],
            "feasible_share": self.feasible_share,
            "evaluations": self.evaluations,
            "status": self.status,
            "active_constraints": list(self.active),
            "angle_resolution_deg": ANGLE_QUANTUM,
            "refined": dict(self.refined),
        }
