"""``gtmr sweep``: every metric of the static analysis over the (alpha, beta)
design space - and over rotor counts, arm lengths, drag coefficients,
thrust-to-weight ratios and failure sets - on all local cores or on Dask.

The grid is a :class:`SweepPlan`; the C++ engine (``gtmr_core.sweep``)
evaluates flat index ranges of it. A run splits the grid into chunks of whole
rows (all ``beta`` values of a few ``alpha`` values), stores each finished
chunk in ``<output>.partial/`` and, at the end, writes the output file
atomically. The same chunks go to Dask workers with ``--workers`` or
``--scheduler``; values are identical either way, bit for bit.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import importlib
import json
import math
import re
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any, Callable

import click
import gtmr_core
import numpy as np

from gtmr_cli import __version__
from gtmr_cli.errors import UserError
from gtmr_cli.grid_io import ChunkStore, check_output_path, output_format, write_grid
from gtmr_cli.options import POSITIVE
from gtmr_cli.platform_io import DEFAULT_G, DEFAULT_TWR, load_platform_and_gtmr
from gtmr_cli.report_format import ANGLE_METRICS, cli_unit

# Command-line aliases (the names); files always use MODEL.md's names.
METRIC_ALIASES = {"delta_omni": "tilt_omni", "delta_max": "tilt_max"}

# Grid dimensions in file order (outermost first); alpha and beta are always dimensions
# of a GTMR sweep, the others only when swept.
DIM_ORDER = ("rotors", "arm_length", "kappa", "thrust_to_weight", "failed", "alpha", "beta")
DIM_INFO = {
    "rotors": ("1", "rotor count n"),
    "arm_length": ("m", "arm length l"),
    "kappa": ("N m", "drag coefficient kappa per unit input (kappa/c_f is the drag-to-thrust ratio)"),
    "thrust_to_weight": ("1", "thrust-to-weight ratio TWR: hover force f_h = sum c_f u_max / TWR"),
    "failed": ("1", "rotors off, numbered from 1 ('none': every rotor works)"),
    "alpha": ("deg", "sideways tilt alpha of the rotor axes (alternating sign), MODEL.md section 1"),
    "beta": ("deg", "inward/outward tilt beta of the rotor axes, MODEL.md section 1"),
}
COUNT_METRICS = {"rank_F", "rank_M", "rank_W", "z0_vertices"}
FLAG_METRICS = {i.name for i in gtmr_core.metric_infos()
                if i.unit == "1" and i.name not in COUNT_METRICS}
CONVENTIONS = (
    "gtmr MODEL.md: body frame z up; GTMR rotor i (1-based) at Rz(gamma_i) l e1, gamma_i = (i-1) 2 pi/n, "
    "axis Rz(gamma_i) Ry(beta) Rx((-1)^i alpha) e3, rotor 1 clockwise then alternating; inputs "
    "0 <= u_i <= u_max (squared rotor speed); force f = c_f u z, drag moment s kappa u z; hover force "
    "f_h = m g or sum c_f u_max / TWR; angles in degrees; flags 0/1; NaN where a metric is undefined "
    "(tilt without level hover)")
TARGET_CHUNK_POINTS = 2048  # default chunk: whole rows, about this many points

_NUMBER = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"


# ---------------------------------------------------------------------------------------------
# Parsing the command line


def resolve_metric(name: str) -> str:
    """A metric name of MODEL.md section 10 (aliases delta_omni, delta_max accepted)."""
    m = METRIC_ALIASES.get(name, name)
    if m not in gtmr_core.METRICS:
        raise UserError(f"--metric {name}: unknown metric; expected one of {', '.join(gtmr_core.METRICS)} "
                        f"(or the aliases {', '.join(METRIC_ALIASES)})")
    return m


def parse_values(text: str, option: str, *, lo: float | None = None, hi: float | None = None,
                 lo_open: bool = False, integer: bool = False, unit: str = "") -> np.ndarray:
    """Values of an option: ``X``, ``START:STOP:STEP`` (STOP included when on the grid) or ``X,Y,...``.

    Raises UserError naming the option and the accepted form or range.
    """
    s = text.strip()
    form = "X, START:STOP:STEP or X,Y,..."
    ends: list = []  # a range's START and STOP, checked first so that errors name what was typed
    if re.fullmatch(rf"\s*{_NUMBER}\s*(:\s*{_NUMBER}\s*){{2}}", s):
        start, stop, step = (float(x) for x in s.split(":"))
        if not step > 0:
            raise UserError(f"{option} {text}: step {step:g} must be > 0")
        if stop < start:
            raise UserError(f"{option} {text}: STOP {stop:g} < START {start:g}; expected START <= STOP")
        count = math.floor((stop - start) / step + 1e-9) + 1
        if count > 1_000_000:
            raise UserError(f"{option} {text}: {count} values; expected at most 1000000 per axis")
        # Rounded so that 0.1-degree steps give clean coordinates (and identical ones every run).
        values = np.round(start + step * np.arange(count), 10)
        ends = [start, stop]
    elif re.fullmatch(rf"\s*{_NUMBER}\s*(,\s*{_NUMBER}\s*)*", s):
        values = np.array([float(x) for x in s.split(",")])
        if len(set(values.tolist())) != len(values):
            raise UserError(f"{option} {text}: repeated value; expected distinct values")
    else:
        raise UserError(f"{option} {text!r}: expected {form}")
    if not np.all(np.isfinite(values)):
        raise UserError(f"{option} {text}: expected finite numbers")
    rng = []
    if lo is not None:
        rng.append(f"{'>' if lo_open else '>='} {lo:g}")
    if hi is not None:
        rng.append(f"<= {hi:g}")
    for v in [*ends, *values]:
        if (lo is not None and (v < lo or (lo_open and v == lo))) or (hi is not None and v > hi):
            raise UserError(f"{option} {text}: {v:g}{unit} is out of range; expected values {' and '.join(rng)}")
    for v in values:
        if integer and v != math.floor(v):
            raise UserError(f"{option} {text}: {v:g} is not an integer")
    return values.astype(int) if integer else values


def parse_failed(specs: Sequence[str], n_min: int) -> list:
    """Failure sets from ``--failed`` values: ``none``, ``3``, ``1,4`` (rotors from 1), ``any1``, ``any2``."""
    sets: list = []
    for spec in specs:
        s = spec.strip().lower()
        if s == "none":
            new = [[]]
        elif re.fullmatch(r"any[12]", s):
            k = int(s[3])
            if k >= n_min:
                raise UserError(f"--failed {spec}: needs more than {k} rotors (the grid has n = {n_min})")
            new = [list(c) for c in gtmr_core.failure_sets(n_min, k)]
        elif re.fullmatch(r"\d+(\s*,\s*\d+)*", s):
            idx = [int(x) for x in s.split(",")]
            bad = [i for i in idx if not 1 <= i <= n_min]
            if bad:
                raise UserError(f"--failed {spec}: rotor {bad[0]} out of range; expected rotors 1..{n_min}")
            if len(set(idx)) != len(idx):
                raise UserError(f"--failed {spec}: repeated rotor; expected distinct rotors")
            if len(idx) >= n_min:
                raise UserError(f"--failed {spec}: every rotor off; expected at least one working rotor")
            new = [sorted(i - 1 for i in idx)]
        else:
            raise UserError(f"--failed {spec!r}: expected none, a rotor list like 1 or 1,4 (numbered from 1), "
                            "any1 or any2")
        for f in new:
            if f not in sets:
                sets.append(f)
    return sets


def failed_label(s: Sequence[int]) -> str:
    """``none`` or the 1-based rotor list, e.g. ``1,4``."""
    return ",".join(str(i + 1) for i in s) if s else "none"


# ---------------------------------------------------------------------------------------------
# The plan


@dataclasses.dataclass
class SweepPlan:
    """A sweep grid in command-line units, serialisable to JSON (for Dask tasks and resume).

    coords: dimension -> values in file units (degrees for alpha and beta; failure-set
    labels for ``failed``), in DIM_ORDER order. base: fixed GTMR parameters (as
    gtmr_core.make_gtmr's keywords), or platform: a fixed platform's arrays.
    """

    coords: dict
    metrics: list
    base: dict | None = None
    platform: dict | None = None
    failure_sets: list = dataclasses.field(default_factory=list)  # 0-based, values of the 'failed' dim
    failed: list = dataclasses.field(default_factory=list)        # fixed failure set (0-based)
    chunk_rows: int = 0                                           # rows (all of the last dim) per chunk
    name: str = "sweep"

    @property
    def dims(self) -> list:
        return list(self.coords)

    @property
    def shape(self) -> tuple:
        return tuple(len(v) for v in self.coords.values())

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64)) if self.coords else 1

    def engine_axes(self) -> list:
        """(name, values) for gtmr_core.SweepGrid: radians, failure-set indices."""
        axes = []
        for d, v in self.coords.items():
            if d in ("alpha", "beta"):
                axes.append((d, np.radians(np.asarray(v, dtype=float))))
            elif d == "failed":
                axes.append((d, np.arange(len(v), dtype=float)))
            else:
                axes.append((d, np.asarray(v, dtype=float)))
        return axes

    def grid(self) -> gtmr_core.SweepGrid:
        """The engine's grid (raises ValueError naming a bad value)."""
        kw: dict = {"failure_sets": self.failure_sets or None, "failed": self.failed or None}
        if self.platform is not None:
            kw["platform"] = platform_from_dict(self.platform)
            kw["mass"] = None if "thrust_to_weight" in self.coords else self.platform["mass"]
        else:
            kw.update(self.base)
        return gtmr_core.SweepGrid(self.engine_axes(), **kw)

    def chunks(self) -> list:
        """[(begin, end)] flat index ranges of `chunk_rows` whole rows each."""
        row = self.shape[-1] if self.coords else 1
        rows = self.size // row
        per = self.chunk_rows if self.chunk_rows > 0 else max(1, math.ceil(TARGET_CHUNK_POINTS / row))
        return [(r * row, min(rows, r + per) * row) for r in range(0, rows, per)]

    def to_dict(self) -> dict:
        d = dataclasses.asdict(self)
        d["coords"] = {k: [x if isinstance(x, str) else (int(x) if k == "rotors" else float(x)) for x in v]
                       for k, v in self.coords.items()}
        return d

    @classmethod
    def from_dict(cls, d: dict) -> SweepPlan:
        return cls(**d)

    def fingerprint(self) -> str:
        """Identifies the sweep (grid, parameters, metrics, chunking, gtmr version) for --resume."""
        text = json.dumps({"plan": self.to_dict(), "version": __version__}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()

    def describe(self) -> str:
        """The fixed parameters in a few words, e.g. 'n = 6, l = 1 m, kappa = 0, TWR = 2'."""
        a = self.fixed_attrs()
        parts = []
        if "n" in a:
            parts.append(f"n = {a['n']}")
        if "arm_length" in a:
            parts.append(f"l = {a['arm_length']:g} m")
        if "kappa" in a and not isinstance(a["kappa"], list):
            parts.append(f"kappa = {a['kappa']:g}")
        if "thrust_to_weight" in a:
            parts.append(f"TWR = {a['thrust_to_weight']:g}")
        elif "mass" in a:
            parts.append(f"m = {a['mass']:g} kg")
        if a.get("failed", "none") != "none":
            parts.append(f"rotors {a['failed']} off")
        return ", ".join(parts) if parts else self.name

    def fixed_attrs(self) -> dict:
        """Global attributes: the fixed parameters (NetCDF-compatible values)."""
        a: dict = {}
        if self.platform is not None:
            p = self.platform
            a.update({"platform": "fixed rotor geometry (see positions, axes, spins)", "n": len(p["spins"]),
                      "positions": np.asarray(p["positions"], float).ravel().tolist(),
                      "axes": np.asarray(p["axes"], float).ravel().tolist(),
                      "spins": [int(s) for s in p["spins"]], "c_f": list(map(float, p["c_f"])),
                      "kappa": list(map(float, p["kappa"])), "u_max": list(map(float, p["u_max"])),
                      "g": float(p["g"]), "inertia": np.asarray(p["inertia"], float).ravel().tolist()})
            if "thrust_to_weight" not in self.coords:
                a["mass"] = float(p["mass"])
        else:
            b = self.base
            a["platform"] = "GTMR (generically tilted star-shaped multirotor), MODEL.md section 1"
            names = {"n": "rotors", "arm_length": "arm_length", "kappa": "kappa"}
            for key in ("n", "arm_length", "c_f", "kappa", "u_max"):
                if names.get(key) not in self.coords:
                    a[key] = b[key]
            if b.get("mass") is not None:
                a["mass"] = float(b["mass"])
            elif "thrust_to_weight" not in self.coords:
                a["thrust_to_weight"] = float(b["thrust_to_weight"])
            a["g"] = float(b["g"])
            if b.get("inertia") is not None:
                a["inertia"] = np.asarray(b["inertia"], float).ravel().tolist()
        if "failed" not in self.coords:
            a["failed"] = failed_label(self.failed)
        for d in ("alpha", "beta"):
            if d not in self.coords and self.platform is None:
                a[d] = math.degrees(self.base[d])
        return a


def platform_to_dict(p: gtmr_core.Platform) -> dict:
    """A platform's arrays as plain lists (JSON, Dask)."""
    return {"positions": np.asarray(p.positions).tolist(), "axes": np.asarray(p.axes).tolist(),
            "spins": [int(s) for s in p.spins], "c_f": p.c_f.tolist(), "kappa": p.kappa.tolist(),
            "u_max": p.u_max.tolist(), "mass": float(p.mass), "inertia": np.asarray(p.inertia).tolist(),
            "g": float(p.g)}


def platform_from_dict(d: dict) -> gtmr_core.Platform:
    return gtmr_core.Platform(np.array(d["positions"]), np.array(d["axes"]), d["spins"], c_f=np.array(d["c_f"]),
                              kappa=np.array(d["kappa"]), u_max=np.array(d["u_max"]), mass=d["mass"],
                              inertia=np.array(d["inertia"]), g=d["g"])


def gtmr_base(n: int = 6, *, arm_length: float = 1.0, c_f: float = 1.0, kappa: float = 0.0, u_max: float = 1.0,
              mass: float | None = None, thrust_to_weight: float = DEFAULT_TWR, inertia: Any = None,
              g: float = DEFAULT_G, alpha: float = 0.0, beta: float = 0.0) -> dict:
    """Fixed GTMR parameters (SI, radians) as SweepGrid keywords; MODEL.md section 8 defaults."""
    return {"n": int(n), "arm_length": float(arm_length), "c_f": float(c_f), "kappa": float(kappa),
            "u_max": float(u_max), "mass": None if mass is None else float(mass),
            "thrust_to_weight": float(thrust_to_weight),
            "inertia": None if inertia is None else np.asarray(inertia, float).tolist(), "g": float(g),
            "alpha": float(alpha), "beta": float(beta)}


def gtmr_plan(n: int = 6, *, alpha: Any = None, beta: Any = None, metrics: Sequence[str] | None = None,
              extra: dict | None = None, failure_sets: list | None = None, chunk_rows: int = 0,
              **base: Any) -> SweepPlan:
    """A GTMR sweep plan; alpha, beta in degrees (default -90..90 step 1); extra: other dims' values."""
    coords: dict = {}
    extra = dict(extra or {})
    if failure_sets is not None:
        extra["failed"] = [failed_label(s) for s in failure_sets]
    for d in DIM_ORDER[:-2]:
        if d in extra:
            coords[d] = list(extra[d])
    coords["alpha"] = list(np.arange(-90.0, 91.0) if alpha is None else np.atleast_1d(alpha).astype(float))
    coords["beta"] = list(np.arange(-90.0, 91.0) if beta is None else np.atleast_1d(beta).astype(float))
    return SweepPlan(coords=coords, metrics=list(metrics or gtmr_core.METRICS), base=gtmr_base(n, **base),
                     failure_sets=[list(s) for s in failure_sets or []], chunk_rows=chunk_rows,
                     name=f"n{n}")


# ---------------------------------------------------------------------------------------------
# Running


def evaluate_chunk(plan: dict, begin: int, end: int, threads: int = 1) -> np.ndarray:
    """Values (end - begin, metrics) of the points [begin, end) of a plan given as a dict.

    The unit of work of every backend: called in-process for local runs and on Dask
    workers for distributed ones, so both give identical numbers.
    """
    p = SweepPlan.from_dict(plan)
    return gtmr_core.sweep(p.grid(), p.metrics, begin, end, threads=threads)


class ProgressBar:
    """A progress bar on stderr (nothing with quiet=True); counts points."""

    def __init__(self, total: int, label: str, quiet: bool = False):
        self.total, self.quiet, self.pos = total, quiet, 0
        self._bar = None
        if not quiet:
            self._bar = click.progressbar(length=total, label=label, file=sys.stderr, show_pos=True,
                                          show_eta=True, width=32)
            self._bar.__enter__()

    def update_to(self, pos: int) -> None:
        pos = min(pos, self.total)
        if self._bar is not None and pos > self.pos:
            self._bar.update(pos - self.pos)
        self.pos = max(self.pos, pos)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.__exit__(None, None, None)
            self._bar = None


@dataclasses.dataclass
class SweepRun:
    """The outcome of run_sweep: values (points, metrics) in engine units and timings."""

    values: np.ndarray
    seconds: float
    computed_points: int
    resumed_chunks: int = 0
    chunks: int = 1
    backend: str = "local"


def run_sweep(plan: SweepPlan, *, store: ChunkStore | None = None, resume: bool = False,
              threads: int = 0, workers: int | None = None, scheduler: str | None = None,
              quiet: bool = True, label: str = "sweep",
              on_chunk: Callable[[int], None] | None = None) -> SweepRun:
    """Evaluate a plan locally (C++ threads) or on Dask; with a store, chunk by chunk, resumably.

    threads: C++ threads per process (0: all cores locally, 1 per Dask task by default).
    Returns every point's values in engine units (SI, radians, flags 0/1).
    """
    t0 = time.perf_counter()
    plan.grid()  # validates before anything is created
    chunks = plan.chunks() if (store is not None or workers or scheduler) else [(0, plan.size)]
    n_metrics = len(plan.metrics)
    values = np.full((plan.size, n_metrics), np.nan)
    done: dict = {}
    saved = [0]

    def finish(i: int, v: np.ndarray) -> None:
        b, e = chunks[i]
        values[b:e] = v
        if store is not None:
            store.save(i, v)
            saved[0] += 1
        if on_chunk is not None:
            on_chunk(i)

    backend = "local"
    with contextlib.ExitStack() as stack:
        client = None
        if workers or scheduler:
            from gtmr_cli.distributed import dask_client, run_chunks

            # Connect (or start the cluster) before creating files or showing progress.
            client = stack.enter_context(dask_client(workers, scheduler, threads or 1))
        if store is not None:
            if resume:
                store.check_resumable()
            store.start(resume)
            if resume:
                done = {i: v for i, v in store.finished(chunks).items() if v.shape[1] == n_metrics}
        for i, v in done.items():
            b, e = chunks[i]
            values[b:e] = v
        pending = [i for i in range(len(chunks)) if i not in done]
        resumed_points = sum(chunks[i][1] - chunks[i][0] for i in done)
        bar = ProgressBar(plan.size, label, quiet)
        stack.callback(bar.close)
        bar.update_to(resumed_points)
        try:
            if client is not None:
                backend = run_chunks(plan.to_dict(), chunks, pending, finish, threads=threads or 1,
                                     progress=bar.update_to, already=resumed_points, client=client,
                                     where=scheduler or "local cluster")
            else:
                grid = plan.grid()
                finished_points = resumed_points
                for i in pending:
                    b, e = chunks[i]
                    v = gtmr_core.sweep(grid, plan.metrics, b, e, threads=threads,
                                        progress=lambda d, t, base=finished_points: bar.update_to(base + d))
                    finish(i, v)
                    finished_points += e - b
                    bar.update_to(finished_points)
        except BaseException:
            if store is not None and not done and saved[0] == 0:
                store.remove()  # nothing worth resuming
            raise
    return SweepRun(values=values, seconds=time.perf_counter() - t0, computed_points=plan.size - resumed_points,
                    resumed_chunks=len(done), chunks=len(chunks), backend=backend)


# ---------------------------------------------------------------------------------------------
# Results as xarray


def metric_attrs(name: str) -> dict:
    info = gtmr_core.metric_info(name)
    a = {"units": cli_unit(name), "description": info.description, "long_name": info.description}
    if name in FLAG_METRICS:
        a.update({"flag_values": np.array([0, 1], dtype=np.int8), "flag_meanings": "no yes"})
    return a


def to_dataset(plan: SweepPlan, values: np.ndarray):
    """An xarray Dataset: one variable per metric over the plan's dims, in CLI units
    (degrees for angles; flags and counts as integers; NaN where undefined)."""
    import xarray as xr

    shape = plan.shape
    coords = {}
    for d, v in plan.coords.items():
        unit, desc = DIM_INFO[d]
        arr = np.array(v, dtype=object) if d == "failed" else np.asarray(v, dtype=int if d == "rotors" else float)
        coords[d] = (d, arr, {"units": unit, "long_name": desc, "description": desc})
    data = {}
    for j, name in enumerate(plan.metrics):
        col = values[:, j].reshape(shape)
        if name in ANGLE_METRICS:
            col = np.degrees(col)
        if (name in FLAG_METRICS or name in COUNT_METRICS) and not np.isnan(col).any():
            col = col.astype(np.int8 if name in FLAG_METRICS else np.int16)
        data[name] = (plan.dims, col, metric_attrs(name))
    attrs = {
        "title": f"gtmr sweep: {plan.describe()}",
        "source": f"gtmr {__version__} sweep (exact static analysis, MODEL.md)",
        "gtmr_version": __version__,
        "conventions": CONVENTIONS,
        "metrics": " ".join(plan.metrics),
        **plan.fixed_attrs(),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def peak_summary(ds) -> list:
    """Lines: where each metric peaks (first maximum), and the hoverable share of the grid."""
    lines = []
    dims = list(ds.sizes)
    width = max([len(n) for n in ds.data_vars] + [6])
    lines.append(f"  {'metric':<{width}}  {'max':>12}  {'at ' + ', '.join(dims):<28}  unit")
    for name, var in ds.data_vars.items():
        v = np.asarray(var.values, dtype=float)
        if name in FLAG_METRICS:
            share = np.nanmean(v) * 100 if np.isfinite(v).any() else float("nan")
            lines.append(f"  {name:<{width}}  {share:>11.4g}%  {'(share of the grid with 1)':<28}  flag")
            continue
        if not np.isfinite(v).any():
            lines.append(f"  {name:<{width}}  {'-':>12}  {'(undefined everywhere)':<28}  {var.attrs.get('units', '')}")
            continue
        flat = int(np.nanargmax(v))
        idx = np.unravel_index(flat, v.shape)
        at = ", ".join(_coord_text(ds[d].values[i]) for d, i in zip(dims, idx))
        lines.append(f"  {name:<{width}}  {np.nanmax(v):>12.6g}  {at:<28}  {var.attrs.get('units', '')}")
    for flag, what in (("level_hover", "level hover"), ("hoverable", "statically hoverable")):
        if flag in ds:
            lines.append(f"{what}: {100 * float(np.mean(ds[flag].values)):.4g} % of the grid")
    return lines


def _coord_text(v: Any) -> str:
    if isinstance(v, (str, np.str_)):
        return str(v)
    return f"{float(v):g}"


# ---------------------------------------------------------------------------------------------
# The command


def build_plan(*, platform_file: str | None, rotors: str | None, alpha: str | None, beta: str | None,
               arm: str | None, kappa: str | None, twr: str | None, cf: float | None,
               umax: float | None, mass: float | None, failed: Sequence[str], metrics: Sequence[str],
               chunk_rows: int = 0) -> SweepPlan:
    """The plan the command-line options describe; UserError for any bad or conflicting input."""
    names = [resolve_metric(m) for m in metrics] if metrics else list(gtmr_core.METRICS)
    names = list(dict.fromkeys(names))
    if twr is not None and mass is not None:
        raise UserError("--twr and --mass are mutually exclusive; give one of them")
    extra: dict = {}
    if platform_file is not None:
        if rotors is not None:
            raise UserError("--platform and --rotors are mutually exclusive; give one of them")
        fixed, table = load_platform_and_gtmr(platform_file)  # validates the whole file, one-line errors
        if table is None:
            for opt, val in (("--alpha", alpha), ("--beta", beta), ("--arm", arm), ("--kappa", kappa),
                             ("--cf", cf), ("--umax", umax)):
                if val is not None:
                    raise UserError(f"{opt} needs a GTMR: {platform_file} gives a fixed rotor geometry "
                                    "([[rotors]] or PX4); only --twr, --mass and --failed vary it")
            pdict = platform_to_dict(fixed)
            if mass is not None:
                pdict["mass"] = float(mass)
            coords: dict = {}
            if twr is not None:
                values = parse_values(twr, "--twr", lo=0.0, lo_open=True)
                if len(values) == 1:
                    pdict["mass"] = float(fixed.max_total_thrust / (values[0] * fixed.g))
                else:
                    coords["thrust_to_weight"] = values.tolist()
            n = len(pdict["spins"])
            sets = parse_failed(failed, n) if failed else []
            plan_failed: list = []
            if len(sets) == 1:
                plan_failed = sets[0]
            elif sets:
                coords["failed"] = [failed_label(s) for s in sets]
            coords = {d: coords[d] for d in DIM_ORDER if d in coords}
            if not coords:
                raise UserError(f"nothing to sweep: {platform_file} gives a fixed rotor geometry; "
                                "give --twr START:STOP:STEP or several --failed sets")
            plan = SweepPlan(coords=coords, metrics=names, platform=pdict,
                             failure_sets=sets if "failed" in coords else [], failed=plan_failed,
                             chunk_rows=chunk_rows, name=Path(platform_file).stem)
            plan.grid()
            return plan
        base = gtmr_base(**table)
        name = Path(platform_file).stem
    else:
        if rotors is None:
            raise UserError("missing --rotors N (or --platform FILE)")
        ns = parse_values(rotors, "--rotors", lo=1, hi=64, integer=True)
        base = gtmr_base(int(ns[0]))
        if len(ns) > 1:
            extra["rotors"] = [int(x) for x in ns]
        name = f"n{ns[0]}" if len(ns) == 1 else f"n{min(ns)}-{max(ns)}"
    if cf is not None:
        base["c_f"] = float(cf)
    if umax is not None:
        base["u_max"] = float(umax)
    if mass is not None:
        base["mass"] = float(mass)
    for opt, text, key, lo, lo_open in (("--arm", arm, "arm_length", 0.0, False),
                                        ("--kappa", kappa, "kappa", 0.0, False),
                                        ("--twr", twr, "thrust_to_weight", 0.0, True)):
        if text is None:
            continue
        values = parse_values(text, opt, lo=lo, lo_open=lo_open)
        if len(values) == 1:
            base[key] = float(values[0])
            if key == "thrust_to_weight":
                base["mass"] = None
        else:
            extra[key] = values.tolist()
            if key == "thrust_to_weight":
                base["mass"] = None
    n_min = min(extra.get("rotors", [base["n"]]))
    sets = parse_failed(failed, n_min) if failed else []
    if len(sets) > 1:
        extra["failed"] = [failed_label(s) for s in sets]
    a = parse_values(alpha, "--alpha", lo=-180, hi=180, unit=" deg") if alpha else np.arange(-90.0, 91.0)
    b = parse_values(beta, "--beta", lo=-180, hi=180, unit=" deg") if beta else np.arange(-90.0, 91.0)
    coords = {d: extra[d] for d in DIM_ORDER[:-2] if d in extra}
    coords["alpha"], coords["beta"] = a.tolist(), b.tolist()
    plan = SweepPlan(coords=coords, metrics=names, base=base, failure_sets=sets if len(sets) > 1 else [],
                     failed=sets[0] if len(sets) == 1 else [], chunk_rows=chunk_rows, name=name)
    if plan.size * len(plan.metrics) > 500_000_000:  # the results are held in memory (8 bytes each)
        raise UserError(f"the grid has {plan.size} points x {len(plan.metrics)} metrics; expected at most "
                        "500000000 values (use coarser steps, fewer metrics or several runs)")
    plan.grid()  # ValueError naming a bad value -> one line, exit 2
    return plan


def _grid_text(plan: SweepPlan) -> str:
    parts = []
    for d, v in plan.coords.items():
        if d in ("alpha", "beta") and len(v) > 2:
            step = v[1] - v[0]
            uniform = np.allclose(np.diff(v), step)
            parts.append(f"{d} {v[0]:g}..{v[-1]:g}" + (f" step {step:g}" if uniform else "") + " deg")
        else:
            parts.append(f"{d} {', '.join(_coord_text(x) for x in v)}")
    return "; ".join(parts)


def _prewarm(modules: list) -> threading.Thread:
    """Import modules on a background thread (failures surface at the real import later)."""
    def work() -> None:
        for m in modules:
            try:
                if m == "matplotlib.pyplot":
                    import matplotlib

                    matplotlib.use("Agg")
                importlib.import_module(m)
            except Exception:  # noqa: BLE001 - only a warm-up
                return

    t = threading.Thread(target=work, name="gtmr-prewarm", daemon=True)
    t.start()
    return t


def default_output(plan: SweepPlan) -> Path:
    return Path(f"gtmr_sweep_{plan.name}.nc")


@click.command(epilog="""\b
Examples:
  gtmr sweep --rotors 6
  gtmr sweep --rotors 8 --metric force_volume --metric z0_volume --out octo.nc
  gtmr sweep --rotors 6 --alpha 0:90:0.5 --beta -30:30:0.5 --metric tilt_omni --plots figs/
  gtmr sweep --rotors 4,6,8 --twr 1.5:3:0.5 --metric hover_volume --out study.zarr --workers 4
  gtmr sweep --platform examples/hexa_tilted.toml --failed any1 --metric z0_volume --out fail.nc
  gtmr sweep --rotors 6 --scheduler tcp://10.0.0.5:8786 --out big.nc --resume
""")
@click.option("--rotors", "-n", default=None, metavar="N",
              help="GTMR rotor count; a list 4,6,8 or range 4:8:2 makes it an axis.")
@click.option("--platform", "platform_file", type=click.Path(dir_okay=False), default=None,
              help="Platform file with the fixed parameters (a [gtmr] table: alpha/beta are swept; "
                   "a fixed rotor geometry: only --twr/--failed).")
@click.option("--alpha", default=None, metavar="RANGE",
              help="Sideways tilt [deg]: START:STOP:STEP, X,Y,... or X.  [default: -90:90:1]")
@click.option("--beta", default=None, metavar="RANGE", help="Inward/outward tilt [deg].  [default: -90:90:1]")
@click.option("--metric", "metrics", multiple=True, metavar="NAME",
              help="Metric to evaluate (repeatable; MODEL.md section 10 names).  [default: every metric]")
@click.option("--arm", default=None, metavar="RANGE", help="Arm length [m] (value or range).  [default: 1]")
@click.option("--kappa", default=None, metavar="RANGE",
              help="Drag coefficient kappa [N m per unit input] (value or range).  [default: 0]")
@click.option("--twr", default=None, metavar="RANGE", help="Thrust-to-weight ratio (value or range).  [default: 2]")
@click.option("--cf", type=POSITIVE, default=None, help="Thrust coefficient c_f.  [default: 1]")
@click.option("--umax", type=POSITIVE, default=None, help="Input bound u_max.  [default: 1]")
@click.option("--mass", type=POSITIVE, default=None, help="Mass [kg] (f_h = m g, instead of --twr).")
@click.option("--failed", multiple=True, metavar="SET",
              help="Rotors off, numbered from 1: none, 3, 1,4, any1 (every single failure), any2; "
                   "repeat for a failure-set axis.")
@click.option("--out", "out", type=click.Path(), default=None,
              help="Output file: .nc (NetCDF, default), .csv or .zarr.  [default: gtmr_sweep_<name>.nc]")
@click.option("--plots", type=click.Path(file_okay=False), default=None,
              help="Directory for the heat maps.  [default: <out>_plots]")
@click.option("--no-plots", is_flag=True, help="Do not draw heat maps.")
@click.option("--format", "plot_format", type=click.Choice(["png", "svg", "pdf"]), default="png",
              show_default=True, help="Heat map file format.")
@click.option("--workers", type=click.IntRange(1, 1024), default=None,
              help="Run on a local Dask cluster of N worker processes.")
@click.option("--scheduler", default=None, metavar="ADDRESS", help="Run on the Dask cluster at tcp://HOST:PORT.")
@click.option("--threads", type=click.IntRange(0, 1024), default=0,
              help="C++ threads per process (0: all cores; 1 per Dask task unless given).")
@click.option("--chunk", "chunk_rows", type=click.IntRange(0, 10**9), default=0,
              help="Rows of the grid (all beta values of one alpha) per chunk; 0: about 2048 points.")
@click.option("--resume", is_flag=True, help="Keep the finished chunks of an interrupted run of the same sweep.")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar and no summary.")
def sweep(rotors, platform_file, alpha, beta, metrics, arm, kappa, twr, cf, umax, mass, failed, out, plots,
          no_plots, plot_format, workers, scheduler, threads, chunk_rows, resume, quiet):
    """Map metrics of the static analysis over a design-space grid.

    `gtmr sweep --rotors 6` evaluates every metric over alpha, beta in
    [-90, 90] deg (1 deg steps) for the normalised hexarotor of MODEL.md
    section 8 on all cores, writes gtmr_sweep_n6.nc and one heat map per metric,
    and prints where each metric peaks. Angles are in degrees in the file, flags
    0/1, NaN where undefined; every variable records its units.
    """
    if workers is not None and scheduler is not None:
        raise UserError("--workers and --scheduler are mutually exclusive (--workers starts a local cluster)")
    if no_plots and plots is not None:
        raise UserError("--plots and --no-plots are mutually exclusive")
    if scheduler is not None and not re.fullmatch(r"(tcp|tls|inproc|ucx|ws|wss)://\S+", scheduler):
        raise UserError(f"--scheduler {scheduler!r}: expected an address like tcp://HOST:PORT")
    plan = build_plan(platform_file=platform_file, rotors=rotors, alpha=alpha, beta=beta, arm=arm, kappa=kappa,
                      twr=twr, cf=cf, umax=umax, mass=mass, failed=failed, metrics=metrics, chunk_rows=chunk_rows)
    out_path = check_output_path(out) if out is not None else default_output(plan)
    fmt = output_format(out_path)
    plot_dir = None
    if not no_plots:
        plot_dir = Path(plots) if plots is not None else out_path.with_name(out_path.stem + "_plots")
        parent = plot_dir.parent if str(plot_dir.parent) else Path(".")
        if not parent.is_dir():
            raise UserError(f"--plots {plot_dir}: directory {parent} does not exist")
        if plot_dir.exists() and not plot_dir.is_dir():
            raise UserError(f"--plots {plot_dir}: exists and is not a directory")
    store = ChunkStore(out_path, plan.fingerprint(), plan.to_dict())
    if resume:
        store.check_resumable()
    elif store.exists() and not quiet:
        click.echo(f"gtmr: note: discarding the partial results in {store.directory} "
                   "(rerun with --resume to continue an interrupted sweep)", err=True)

    shape = " x ".join(str(s) for s in plan.shape)
    label = f"sweep {plan.name} ({shape})"
    # The C++ engine releases the GIL: import the writers (and matplotlib) meanwhile. xarray
    # itself imports dask.array and dask.distributed when dask is installed (duck-array and
    # scheduler checks), the largest part of the import time.
    warm = _prewarm(["xarray", "dask.array", "dask.distributed", "netCDF4" if fmt == "NetCDF" else "zarr"]
                    + (["matplotlib.pyplot", "gtmr_cli.heatmaps"] if plot_dir is not None else []))
    try:
        run = run_sweep(plan, store=store, resume=resume, threads=threads, workers=workers, scheduler=scheduler,
                        quiet=quiet, label=label)
    except KeyboardInterrupt:
        kept = len(store.finished(plan.chunks())) if store.exists() else 0
        click.echo(f"gtmr: interrupted; {kept} of {len(plan.chunks())} chunks kept in {store.directory} "
                   "(rerun the same command with --resume to finish)", err=True)
        sys.exit(130)
    warm.join()
    ds = to_dataset(plan, run.values)
    t_write = time.perf_counter()
    write_grid(ds, out_path)
    store.remove()
    t_write = time.perf_counter() - t_write
    figures: list = []
    if plot_dir is not None:
        from gtmr_cli.heatmaps import write_heatmaps

        figures = write_heatmaps(ds, plot_dir, fmt=plot_format, quiet=quiet)
    if quiet:
        return
    rate = run.computed_points / run.seconds if run.seconds > 0 else float("inf")
    metrics_text = f"{len(plan.metrics)} metric{'s' if len(plan.metrics) != 1 else ''}"
    click.echo(f"gtmr sweep {plan.name}: {plan.size} points ({_grid_text(plan)}), {metrics_text}, "
               f"{run.seconds:.2f} s ({rate:.0f} points/s, {run.backend})"
               + (f", {run.resumed_chunks} of {run.chunks} chunks resumed" if run.resumed_chunks else ""))
    for line in peak_summary(ds):
        click.echo(line)
    click.echo(f"wrote {out_path} ({fmt}, {t_write:.2f} s)")
    if figures:
        from gtmr_cli.heatmaps import layout

        kind = "heat map" if layout(ds)[0] == "heatmap" else "figure"
        click.echo(f"wrote {len(figures)} {kind}{'s' if len(figures) != 1 else ''} to {plot_dir}/")

