"""Design studies: sweeps of every metric over a grid of designs, as an ``xarray.Dataset``,
and the optimisation of a design (:func:`optimize`).

``sweep(n=6, alpha=..., beta=..., metrics=...)`` evaluates the metrics of docs/model.md
section 10 over alpha x beta (radians; default -90..90 deg in 1 deg steps) and over any of
``n``, ``arm_length``, ``kappa``, ``thrust_to_weight`` given as arrays, and over failure
sets (``failed=[[], [0], "any2"]``). It returns the Dataset that ``gtmr sweep`` writes for
the same arguments: dimensions ``rotors, arm_length, kappa, thrust_to_weight, failed, alpha,
beta`` (those that vary; alpha and beta in degrees), one variable per metric in file units
(docs/model.md section 11: degrees for angles, flags and counts as integers, NaN where
undefined) with ``units`` and ``description``, and the fixed parameters as attributes.

The grid is the C++ ``SweepGrid`` (docs/model.md section 10); a :class:`SweepPlan` carries
it with the metrics and the chunking. Chunks of whole alpha rows run on local C++ threads
(``backend="local"``) or as Dask tasks (``backend="dask"``, optional group ``dask``), with
identical numbers. With ``store=DIR`` every finished chunk is kept in DIR, and
``resume=True`` computes only the missing ones after an interruption.

Each stored chunk passes the test hook point ``chunk`` (gtmr_core._hold: ``GTMR_HOLD=chunk:N``
holds a run after N chunks until it is signalled).
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
import os
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

import gtmr_core
from gtmr_core import _hold, _optimize, units
from gtmr_core._optimize import REQUIREMENTS, Margin, OptimizeResult, requirement
from gtmr_core.io import ChunkStore

__all__ = [
    "DIMENSIONS",
    "METRIC_ALIASES",
    "REQUIREMENTS",
    "Margin",
    "OptimizeResult",
    "SweepPlan",
    "SweepRun",
    "dask_client",
    "optimize",
    "plan",
    "requirement",
    "resolve_metric",
    "sweep",
]

# The names for two metrics; files always use docs/model.md's names.
METRIC_ALIASES = {"delta_omni": "tilt_omni", "delta_max": "tilt_max"}

# Grid dimensions in file order (outermost first), with their file units and descriptions.
DIMENSIONS = {
    "rotors": ("1", "rotor count n"),
    "arm_length": ("m", "arm length l"),
    "kappa": ("N m", "drag coefficient kappa per unit input (kappa/c_f is the drag-to-thrust ratio)"),
    "thrust_to_weight": ("1", "thrust-to-weight ratio TWR: hover force f_h = sum c_f u_max / TWR"),
    "failed": ("1", "rotors off, numbered from 1 ('none': every rotor works)"),
    "alpha": ("deg", "sideways tilt alpha of the rotor axes (alternating sign), docs/model.md section 1.2"),
    "beta": ("deg", "inward/outward tilt beta of the rotor axes, docs/model.md section 1.2"),
}
CONVENTIONS = (
    "gtmr docs/model.md: body frame z up; GTMR rotor i (1-based) at Rz(gamma_i) l e1, gamma_i = (i-1) 2 pi/n, "
    "axis Rz(gamma_i) Ry(beta) Rx((-1)^i alpha) e3, rotor 1 clockwise then alternating; inputs "
    "0 <= u_i <= u_max (squared rotor speed); force f = c_f u z, drag moment s kappa u z; hover force "
    "f_h = m g or sum c_f u_max / TWR; angles in degrees; flags 0/1; NaN where a metric is undefined "
    "(tilt without level hover)"
)
TARGET_CHUNK_POINTS = 2048  # default chunk: whole rows, about this many points
MAX_VALUES = 500_000_000  # the results are held in memory, 8 bytes each
# A local Dask cluster has at most one worker process per core: more would only compete for
# them (and each takes about 100 MB).
MAX_LOCAL_WORKERS = (
    len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
)

Progress = Callable[[int, int], Any]


def resolve_metric(name: str) -> str:
    """The registry name of a metric (aliases delta_omni, delta_max accepted); ValueError
    listing the known names."""
    m = METRIC_ALIASES.get(name, name)
    if m not in gtmr_core.METRICS:
        raise ValueError(
            f"{name}: unknown metric; expected one of {', '.join(gtmr_core.METRICS)} "
            f"(or the aliases {', '.join(METRIC_ALIASES)})"
        )
    return m


def _plain(obj: Any) -> Any:
    """JSON for SweepGrid.to_dict(): arrays as lists, numpy scalars as Python numbers."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    raise TypeError(f"not serialisable: {type(obj).__name__}")


@dataclasses.dataclass(frozen=True, eq=False)
class SweepPlan:
    """A sweep: the C++ grid, the metrics (registry names), rows per chunk (0: about
    TARGET_CHUNK_POINTS points) and a short name (output file names, titles)."""

    grid: gtmr_core.SweepGrid
    metrics: tuple
    chunk_rows: int = 0
    name: str = "sweep"

    @property
    def dims(self) -> list:
        return list(self.grid.axis_names)

    @property
    def shape(self) -> tuple:
        return tuple(self.grid.shape)

    @property
    def size(self) -> int:
        return int(self.grid.size)

    def coords(self) -> dict:
        """Dimension -> coordinate values in file units (degrees, 1-based failure labels)."""
        labels = [units.failed_label(s) for s in self.grid.failure_sets]
        out = {}
        for d, v in self.grid.axes:
            if d in ("alpha", "beta"):
                out[d] = units.degrees(v)
            elif d == "failed":
                out[d] = np.array([labels[int(i)] for i in v], dtype=object)
            elif d == "rotors":
                out[d] = np.asarray(v).astype(int)
            else:
                out[d] = np.asarray(v, dtype=float)
        return out

    def chunks(self) -> list:
        """[(begin, end)] flat index ranges of `chunk_rows` whole rows each."""
        row = self.shape[-1] if self.shape else 1
        rows = self.size // row
        per = self.chunk_rows if self.chunk_rows > 0 else max(1, math.ceil(TARGET_CHUNK_POINTS / row))
        return [(r * row, min(rows, r + per) * row) for r in range(0, rows, per)]

    def to_dict(self) -> dict:
        """Plain values: the grid's to_dict(), metrics, chunk rows, name."""
        grid = json.loads(json.dumps(self.grid.to_dict(), default=_plain))
        return {"grid": grid, "metrics": list(self.metrics), "chunk_rows": self.chunk_rows, "name": self.name}

    def fingerprint(self) -> str:
        """Identifies the sweep (grid, metrics, chunking, gtmr version) for resuming."""
        d = self.to_dict()
        d.pop("name")
        text = json.dumps({**d, "version": gtmr_core.__version__}, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()

    def store(self, directory: str | os.PathLike) -> ChunkStore:
        """The chunk store of this sweep in `directory`."""
        return ChunkStore(directory, self.fingerprint(), self.to_dict())

    def attrs(self) -> dict:
        """Global attributes: the fixed parameters (NetCDF-compatible values)."""
        d = self.grid.to_dict()
        dims = set(self.dims)
        a: dict = {}
        if d["platform"] is not None:
            positions, axes, spins, c_f, kappa, u_max, mass, inertia, g = d["platform"]
            a.update(
                {
                    "platform": "fixed rotor geometry (see positions, axes, spins)",
                    "n": len(spins),
                    "positions": np.asarray(positions, float).ravel().tolist(),
                    "axes": np.asarray(axes, float).ravel().tolist(),
                    "spins": [int(s) for s in spins],
                    "c_f": np.asarray(c_f, float).tolist(),
                    "kappa": np.asarray(kappa, float).tolist(),
                    "u_max": np.asarray(u_max, float).tolist(),
                    "g": float(g),
                    "inertia": np.asarray(inertia, float).ravel().tolist(),
                }
            )
            if "thrust_to_weight" not in dims:
                a["mass"] = float(mass)
        else:
            b = d["base"]
            a["platform"] = "GTMR (generically tilted star-shaped multirotor), docs/model.md section 1.2"
            swept = {"n": "rotors", "arm_length": "arm_length", "kappa": "kappa"}
            for key in ("n", "arm_length", "c_f", "kappa", "u_max"):
                if swept.get(key) not in dims:
                    a[key] = int(b[key]) if key == "n" else float(b[key])
            if b.get("mass") is not None:
                a["mass"] = float(b["mass"])
            elif "thrust_to_weight" not in dims:
                a["thrust_to_weight"] = float(b["thrust_to_weight"])
            a["g"] = float(b["g"])
            inertia = np.asarray(b["inertia"], float)
            if not np.array_equal(inertia, _default_inertia()):  # recorded when it was given
                a["inertia"] = inertia.ravel().tolist()
            for angle in ("alpha", "beta"):
                if angle not in dims:
                    a[angle] = units.degree(b[angle])
        if "failed" not in dims:
            a["failed"] = units.failed_label(d["failed"])
        return a

    def describe(self) -> str:
        """The fixed parameters in a few words, e.g. 'n = 6, l = 1 m, kappa = 0, TWR = 2'."""
        a = self.attrs()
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

    def dataset(self, values: np.ndarray) -> Any:
        """The Dataset of the values (points, metrics) in engine units: one variable per metric
        over the plan's dims, in file units (degrees for angles; flags int8 and counts int16
        unless a value is NaN)."""
        import xarray as xr

        shape = self.shape
        coords = {}
        for d, v in self.coords().items():
            unit, desc = DIMENSIONS[d]
            coords[d] = (d, v, {"units": unit, "long_name": desc, "description": desc})
        data = {}
        for j, name in enumerate(self.metrics):
            info = gtmr_core.metric_info(name)
            col = np.asarray(values[:, j]).reshape(shape)
            if info.is_angle:
                col = np.degrees(col)
            attrs = {
                "units": units.metric_unit(name),
                "description": info.description,
                "long_name": info.description,
            }
            if info.kind == "flag":
                attrs.update({"flag_values": np.array([0, 1], dtype=np.int8), "flag_meanings": "no yes"})
            if info.kind in ("flag", "count") and not np.isnan(col).any():
                col = col.astype(np.int8 if info.kind == "flag" else np.int16)
            data[name] = (self.dims, col, attrs)
        version = gtmr_core.__version__
        attrs = {
            "title": f"gtmr sweep: {self.describe()}",
            "source": f"gtmr {version} sweep (exact static analysis, docs/model.md)",
            "gtmr_version": version,
            "conventions": CONVENTIONS,
            "metrics": " ".join(self.metrics),
            **self.attrs(),
        }
        return xr.Dataset(data, coords=coords, attrs=attrs)

    def run(
        self,
        *,
        threads: int = 0,
        backend: str | None = None,
        scheduler: Any = None,
        workers: int | None = None,
        store: str | os.PathLike | ChunkStore | None = None,
        resume: bool = False,
        progress: Progress | None = None,
    ) -> SweepRun:
        """Evaluate every point; see :func:`sweep` for the keywords. Returns the values in engine
        units (SI, radians, flags 0/1) with timings. The store is left in place afterwards, and
        locked while the run uses it (ValueError when another process is writing it)."""
        if isinstance(store, (str, os.PathLike)):
            store = self.store(store)
        with store.locked() if store is not None else contextlib.nullcontext():
            return self._run_locked(threads, backend, scheduler, workers, store, resume, progress)

    def _run_locked(
        self,
        threads: int,
        backend: str | None,
        scheduler: Any,
        workers: int | None,
        store: ChunkStore | None,
        resume: bool,
        progress: Progress | None,
    ) -> SweepRun:
        backend = _backend(backend, scheduler, workers)
        t0 = time.perf_counter()
        chunks = self.chunks() if (store is not None or backend == "dask") else [(0, self.size)]
        values = np.full((self.size, len(self.metrics)), np.nan)
        saved = [0]

        def report(done: int) -> None:
            if progress is not None:
                progress(min(done, self.size), self.size)

        finished_points = [0]

        def finish(i: int, v: np.ndarray) -> None:
            b, e = chunks[i]
            values[b:e] = v
            if store is not None:
                store.save(i, v)
            saved[0] += 1
            finished_points[0] += e - b
            report(finished_points[0])
            _hold.point("chunk")

        if store is not None and resume:
            store.check_resumable()
        with _dask_session(backend, scheduler, workers, threads or 1) as client:
            done: dict = {}
            if store is not None:
                store.start(resume)
                if resume:
                    done = {
                        i: v for i, v in store.finished(chunks).items() if v.shape[1] == len(self.metrics)
                    }
            for i, v in done.items():
                values[chunks[i][0] : chunks[i][1]] = v
            pending = [i for i in range(len(chunks)) if i not in done]
            finished_points[0] = sum(chunks[i][1] - chunks[i][0] for i in done)
            report(finished_points[0])
            try:
                if client is not None:
                    from gtmr_core import _dask

                    backend = _dask.run_chunks(
                        client, self.to_dict()["grid"], self.metrics, chunks, pending, finish, threads or 1
                    )
                    if isinstance(scheduler, str) or workers is not None:
                        backend += f" ({scheduler if isinstance(scheduler, str) else 'local cluster'})"
                else:
                    for i in pending:
                        b, e = chunks[i]
                        base = finished_points[0]
                        hook = None if progress is None else (lambda d, t, base=base: report(base + d))
                        finish(
                            i,
                            gtmr_core.sweep(
                                self.grid, list(self.metrics), b, e, threads=threads, progress=hook
                            ),
                        )
            except BaseException:
                if store is not None and not done and saved[0] == 0:
                    store.remove()  # nothing worth resuming
                raise
        return SweepRun(
            values=values,
            seconds=time.perf_counter() - t0,
            computed_points=self.size - sum(chunks[i][1] - chunks[i][0] for i in done),
            resumed_chunks=len(done),
            chunks=len(chunks),
            backend=backend,
        )


@dataclasses.dataclass
class SweepRun:
    """The outcome of SweepPlan.run: values (points, metrics) in engine units and timings."""

    values: np.ndarray
    seconds: float
    computed_points: int
    resumed_chunks: int = 0
    chunks: int = 1
    backend: str = "local"


def _default_inertia() -> np.ndarray:
    return np.asarray(gtmr_core.make_gtmr(1, 0.0, 0.0).inertia)  # the core's default


def _backend(backend: str | None, scheduler: Any, workers: int | None) -> str:
    if backend is None:
        return "dask" if scheduler is not None or workers is not None else "local"
    if backend not in ("local", "dask"):
        raise ValueError(f"backend {backend!r}: expected 'local' or 'dask'")
    if backend == "local" and (scheduler is not None or workers is not None):
        raise ValueError("scheduler and workers need backend='dask'")
    if scheduler is not None and workers is not None:
        raise ValueError("scheduler and workers are mutually exclusive (workers starts a local cluster)")
    if workers is not None and not (isinstance(workers, int) and 1 <= workers <= MAX_LOCAL_WORKERS):
        raise ValueError(
            f"workers = {workers!r}: expected an integer in 1..{MAX_LOCAL_WORKERS} (the cores of this machine; "
            "a larger cluster is reached by its scheduler address)"
        )
    return backend


class _dask_session:
    """None for local runs; for Dask a client: the one given as `scheduler`, or one connected to
    the scheduler address or to a new local cluster of `workers` processes (closed on exit)."""

    def __init__(self, backend: str, scheduler: Any, workers: int | None, threads: int):
        self.backend, self.scheduler, self.workers, self.threads = backend, scheduler, workers, threads
        self._cm: Any = None

    def __enter__(self) -> Any:
        if self.backend != "dask":
            return None
        if self.scheduler is not None and not isinstance(self.scheduler, str):
            return self.scheduler  # a distributed.Client
        from gtmr_core import _dask

        self._cm = _dask.client(self.workers, self.scheduler, self.threads)
        return self._cm.__enter__()

    def __exit__(self, *exc: object) -> None:
        if self._cm is not None:
            self._cm.__exit__(*exc)


def dask_client(workers: int | None = None, scheduler: str | None = None, threads: int = 1) -> Any:
    """A context manager giving a distributed.Client (optional group ``dask``): connected to the
    scheduler at `scheduler` (tcp://HOST:PORT), or to a new local cluster of `workers` processes
    with `threads` threads each (shut down on exit). Pass it as ``scheduler=`` to :func:`sweep`
    to run several sweeps on one cluster. ValueError naming the address when it cannot connect."""
    from gtmr_core import _dask

    return _dask.client(workers, scheduler, threads)


def _is_axis(value: Any) -> bool:
    return np.ndim(value) == 1


def _failure_spec(failed: Any, n_min: int) -> tuple:
    """(failure_sets of a 'failed' axis, fixed failed set) of the `failed` keyword: None or
    'none' (every rotor works), a set of 0-based rotors [0, 3], 'any1'/'any2' (every single /
    double failure) or a list of sets and those words (an axis)."""

    def one(spec: Any) -> list:
        if isinstance(spec, str):
            s = spec.strip().lower()
            if s == "none":
                return [[]]
            if s in ("any1", "any2"):
                k = int(s[3])
                if k >= n_min:
                    raise ValueError(
                        f"failed {spec!r}: needs more than {k} rotors (the grid has n = {n_min})"
                    )
                return [list(c) for c in gtmr_core.failure_sets(n_min, k)]
            raise ValueError(f"failed {spec!r}: expected 'none', 'any1', 'any2' or a list of 0-based rotors")
        rotors = [int(i) for i in spec]
        if any(not 0 <= i < n_min for i in rotors):
            raise ValueError(
                f"failed {list(spec)}: rotor out of range; expected 0-based rotors 0..{n_min - 1}"
            )
        if len(set(rotors)) != len(rotors):
            raise ValueError(f"failed {list(spec)}: repeated rotor; expected distinct rotors")
        if len(rotors) >= n_min:
            raise ValueError(f"failed {list(spec)}: every rotor off; expected at least one working rotor")
        return [sorted(rotors)]

    if failed is None:
        return [], []
    if isinstance(failed, str):
        sets = one(failed)
        return ([], sets[0]) if failed.strip().lower() == "none" else (sets, [])
    items = list(failed)
    if all(isinstance(x, (int, np.integer)) for x in items):
        return [], one(items)[0]
    sets: list = []
    for item in items:
        for s in one(item):
            if s not in sets:
                sets.append(s)
    return sets, []


def plan(
    n: int | Sequence[int] = 6,
    alpha: Any = None,
    beta: Any = None,
    metrics: Sequence[str] | None = None,
    *,
    arm_length: Any = None,
    c_f: float | None = None,
    kappa: Any = None,
    u_max: float | None = None,
    mass: float | None = None,
    thrust_to_weight: Any = None,
    inertia: Any = None,
    g: float | None = None,
    platform: gtmr_core.Platform | None = None,
    failed: Any = None,
    chunk: int = 0,
    name: str | None = None,
) -> SweepPlan:
    """The plan of a sweep (the keywords of :func:`sweep`); ValueError naming a bad value."""
    names = tuple(dict.fromkeys(resolve_metric(m) for m in (metrics or gtmr_core.METRICS)))
    if mass is not None and thrust_to_weight is not None:
        raise ValueError("mass and thrust_to_weight are mutually exclusive; give one of them")
    if not (isinstance(chunk, (int, np.integer)) and chunk >= 0):
        raise ValueError(f"chunk = {chunk!r}: expected a number of rows >= 0 (0: automatic)")
    axes: dict = {}
    kw: dict = {}
    if platform is not None:
        given = [
            k
            for k, v in (
                ("alpha", alpha),
                ("beta", beta),
                ("arm_length", arm_length),
                ("c_f", c_f),
                ("kappa", kappa),
                ("u_max", u_max),
                ("inertia", inertia),
                ("g", g),
            )
            if v is not None
        ]
        if given or _is_axis(n) or int(n) not in (6, platform.n):
            what = given[0] if given else "n"
            raise ValueError(f"{what} needs a GTMR: a fixed platform varies only thrust_to_weight and failed")
        n_min = platform.n
        p = platform
        if _is_axis(thrust_to_weight):
            axes["thrust_to_weight"] = np.asarray(thrust_to_weight, dtype=float)
            kw["mass"] = None
        else:
            if (
                thrust_to_weight is not None
            ):  # mass from the thrust-to-weight ratio: m g = sum c_f u_max / TWR
                twr = float(thrust_to_weight)
                if not (math.isfinite(twr) and twr > 0):
                    raise ValueError(f"thrust_to_weight = {thrust_to_weight!r}: expected a finite number > 0")
                mass = p.max_total_thrust / (twr * p.g)
            if mass is not None:
                p = gtmr_core.Platform(
                    p.positions,
                    p.axes,
                    p.spins,
                    c_f=p.c_f,
                    kappa=p.kappa,
                    u_max=p.u_max,
                    mass=float(mass),
                    inertia=p.inertia,
                    g=p.g,
                )
            kw["mass"] = float(p.mass)
        kw["platform"] = p
        default_name = f"n{platform.n}"
    else:
        if _is_axis(n):
            rotors = np.asarray(n)
            if not np.all(np.mod(rotors, 1) == 0):
                raise ValueError(f"n = {list(rotors)}: expected integer rotor counts")
            axes["rotors"] = rotors.astype(float)
            n_min = int(rotors.min()) if len(rotors) else 1
            default_name = f"n{int(rotors.min())}-{int(rotors.max())}" if len(rotors) else "sweep"
        else:
            if not float(n).is_integer():
                raise ValueError(f"n = {n!r}: expected an integer rotor count")
            kw["n"] = n_min = int(n)
            default_name = f"n{int(n)}"
        for key, value in (
            ("arm_length", arm_length),
            ("kappa", kappa),
            ("thrust_to_weight", thrust_to_weight),
        ):
            if value is None:
                continue
            if _is_axis(value):
                axes[key] = np.asarray(value, dtype=float)
            else:
                kw[key] = float(value)
        for key, value in (("c_f", c_f), ("u_max", u_max), ("mass", mass), ("g", g)):
            if value is not None:
                kw[key] = float(value)
        if inertia is not None:
            kw["inertia"] = np.asarray(inertia, dtype=float)
        full = np.radians(np.arange(-90.0, 91.0))
        axes["alpha"] = full if alpha is None else np.atleast_1d(np.asarray(alpha, dtype=float))
        axes["beta"] = full if beta is None else np.atleast_1d(np.asarray(beta, dtype=float))
    sets, fixed_failed = _failure_spec(failed, n_min)
    if sets:
        axes["failed"] = np.arange(len(sets), dtype=float)
        kw["failure_sets"] = sets
    elif fixed_failed:
        kw["failed"] = fixed_failed
    ordered = [(d, axes[d]) for d in DIMENSIONS if d in axes]
    if not ordered:
        raise ValueError(
            "nothing to sweep: a fixed platform varies only thrust_to_weight (several values) "
            "and failed (several sets)"
        )
    size = math.prod(len(v) for _, v in ordered)
    if size * len(names) > MAX_VALUES:
        raise ValueError(
            f"the grid has {size} points x {len(names)} metrics; expected at most {MAX_VALUES} "
            "values (use coarser steps, fewer metrics or several runs)"
        )
    grid = gtmr_core.SweepGrid(ordered, **kw)  # ValueError naming a bad value
    return SweepPlan(grid=grid, metrics=names, chunk_rows=int(chunk), name=name or default_name)


def sweep(
    n: int | Sequence[int] = 6,
    alpha: Any = None,
    beta: Any = None,
    metrics: Sequence[str] | None = None,
    *,
    failed: Any = None,
    threads: int = 0,
    backend: str | None = None,
    scheduler: Any = None,
    workers: int | None = None,
    store: str | os.PathLike | None = None,
    resume: bool = False,
    progress: Progress | None = None,
    chunk: int = 0,
    **fixed: Any,
) -> Any:
    """Every metric (or those named) over a grid of designs, as an ``xarray.Dataset``.

    n, alpha, beta [rad], arm_length [m], kappa [N m], thrust_to_weight: a scalar fixes the
        parameter, an array makes it a dimension (alpha and beta are always dimensions;
        default -90..90 deg in 1 deg steps). c_f, u_max, mass [kg], inertia [kg m^2], g
        [m/s^2] are fixed (the keywords of ``gtmr_core.SweepGrid``; unset ones take the
        core's defaults, docs/model.md section 8.1).
    platform: a fixed Platform instead of a GTMR; only thrust_to_weight (an array, or a
        scalar that sets the mass) and failed vary.
    failed: rotors off (0-based) at every point, e.g. [0, 3]; or a list of such sets and
        'none'/'any1'/'any2' (every single/double failure): a 'failed' dimension.
    metrics: registry names (docs/model.md section 10; aliases delta_omni, delta_max).
    threads: C++ threads per process (0: all cores locally; 1 per Dask task by default).
    backend: 'local' (C++ threads) or 'dask' (scheduler = 'tcp://HOST:PORT' or a
        distributed.Client; workers = N starts a local cluster); default: 'dask' when
        scheduler or workers is given.
    store, resume: a directory that keeps every finished chunk (it stays after the run);
        resume=True reuses the chunks of an interrupted run of the same sweep.
    progress: progress(points done, total) on this thread, about every 0.1 s and per chunk.
    chunk: rows of alpha (all beta values) per chunk; 0: about 2048 points.

    Returns the Dataset that ``gtmr sweep`` writes (docs/model.md section 11); ValueError
    names a bad value. The numbers equal point-by-point ``gtmr_core.analyze`` calls."""
    p = plan(n, alpha, beta, metrics, failed=failed, chunk=chunk, **fixed)
    run = p.run(
        threads=threads,
        backend=backend,
        scheduler=scheduler,
        workers=workers,
        store=store,
        resume=resume,
        progress=progress,
    )
    return p.dataset(run.values)


def _angle_range(value: Any, name: str) -> tuple:
    """(lo, hi) [deg] of an alpha/beta keyword: None (-90..90 deg), an angle [rad] (fixed) or
    (lo, hi) [rad]."""
    if value is None:
        return (-90.0, 90.0)
    v = np.atleast_1d(np.asarray(value, dtype=float))
    if v.ndim != 1 or len(v) not in (1, 2) or not np.all(np.isfinite(v)):
        raise ValueError(f"{name} = {value!r}: expected an angle or a range (lo, hi) in radians")
    lo, hi = units.degree(v.min()), units.degree(v.max())
    if len(v) == 2 and v[0] > v[1]:
        raise ValueError(f"{name} = {value!r}: expected lo <= hi")
    return (lo, hi)


def optimize(
    objective: str,
    n: int = 6,
    require: Sequence[str] = (),
    min_tilt: float | None = None,
    *,
    alpha: Any = None,
    beta: Any = None,
    minimize: bool = False,
    step: float = math.radians(5.0),
    starts: int = 4,
    threads: int = 0,
    failed: Sequence[int] | None = None,
    **fixed: Any,
) -> OptimizeResult:
    """The GTMR design (alpha, beta) that maximises `objective` under constraints.

    objective: a metric name (docs/model.md section 10; aliases delta_omni, delta_max).
    n: rotor count. require: constraint names (hover, hoverable, robust1, robust2,
    fully_actuated). min_tilt [rad]: require tilt_omni >= min_tilt.
    alpha, beta: None (search -90..90 deg), an angle (fixed) or a range (lo, hi) [rad].
    minimize: minimise instead. step [rad]: the coarse grid step (the refinement searches
    +-step around the best `starts` grid maxima). failed: rotors (0-based) off throughout.
    fixed: make_gtmr's keywords (arm_length [m], c_f, kappa, u_max, mass [kg] or
    thrust_to_weight, inertia, g); the core's defaults for the others.

    Returns the optimum on the 0.0001 deg lattice, feasible as reported (see
    :class:`OptimizeResult`); ValueError for bad input or when no design is feasible."""
    unknown = sorted(set(fixed) - set(_optimize.FIXED_KEYWORDS))
    if unknown:
        raise TypeError(f"optimize() got an unexpected keyword argument '{unknown[0]}'")
    if fixed.get("mass") is not None and fixed.get("thrust_to_weight") is not None:
        raise ValueError("mass and thrust_to_weight are mutually exclusive; give one of them")
    if isinstance(require, str):
        require = [require]
    if not (isinstance(step, (int, float)) and math.isfinite(step) and step > 0):
        raise ValueError(f"step = {step!r}: expected a finite angle > 0 [rad]")
    if min_tilt is not None and not math.isfinite(min_tilt):
        raise ValueError(f"min_tilt = {min_tilt!r}: expected a finite angle [rad]")
    p = _optimize.Problem(
        n=int(n),
        fixed={k: v for k, v in fixed.items() if v is not None},
        objective=resolve_metric(objective),
        requires=list(dict.fromkeys(_optimize.requirement(r) for r in require)),
        min_tilt=None if min_tilt is None else units.degree(min_tilt),
        alpha=_angle_range(alpha, "alpha"),
        beta=_angle_range(beta, "beta"),
        minimize=bool(minimize),
        failed=list(failed or []),
    )
    p.platform(0.5 * sum(p.alpha), 0.5 * sum(p.beta))  # ValueError for bad parameters before the sweep
    return _optimize.solve(p, step=units.degree(step), starts=starts, threads=threads)
