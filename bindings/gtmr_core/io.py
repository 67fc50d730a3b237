"""Files: platforms (gtmr's own TOML and PX4 geometry), tables and datasets, atomic output.

Platform files (docs/model.md section 1.3), both TOML:

* gtmr's own schema: a ``[platform]`` table (``mass`` or ``thrust_to_weight``,
  ``gravity``, ``inertia``) and either a ``[gtmr]`` table (generator parameters,
  angles in degrees) or ``[[rotors]]`` with optional ``[rotor_defaults]``.
Exports (docs/model.md section 15): :func:`export` writes a platform in one of
``EXPORT_FORMATS`` (PX4 parameters and geometry, an ArduPilot 6DoF frame, URDF, SDF, the
allocation matrices as npz, csv or mat) atomically; :func:`export_bytes` gives the bytes.

* PX4 multirotor geometry files (``[info]``, ``[rotor_default]``, ``[[rotors]]``
  with ``position``, ``axis``, ``direction``, ``Ct``, ``Cm``), written in PX4's
  body frame FRD; gtmr's frame has z up, so positions and axes map as
  (x, y, z) -> (x, -y, -z). ``Ct`` is c_f, ``Cm`` kappa, ``CW`` spin +1.

Tables and datasets - sweep grids, simulation time series, batch tables - are
``xarray.Dataset`` objects written by one writer, :func:`write_dataset`, in the
format of the file's extension: ``.nc`` (NetCDF), ``.csv``, ``.zarr`` (optional
group ``zarr``). Every variable has a ``units`` attribute; CSV files carry them in
one header line ``# units: name=unit, ...`` (docs/model.md section 11). Every
output is written under a temporary name beside its target and renamed over it,
so a failed or interrupted run never leaves a half-written file.

Bad input raises ValueError with a message that names the file and what was expected.
"""

from __future__ import annotations

import contextlib
import csv
import json
import math
import os
import secrets
import shutil
import sys
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import gtmr_core
from gtmr_core import _signals, units
from gtmr_core._deps import available, require
from gtmr_core._export import EXPORT_FORMATS, FRD_TO_GTMR, check_export_name, export_bytes

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

__all__ = [
    "EXPORT_FORMATS",
    "FORMATS",
    "ChunkStore",
    "StagedOutputs",
    "atomic_directory",
    "atomic_file",
    "check_replaceable_directory",
    "check_dataset_output",
    "check_export_name",
    "check_output",
    "dataset_format",
    "export",
    "export_bytes",
    "gtmr_parameters",
    "json_text",
    "jsonable",
    "load_platform",
    "loads_platform",
    "open_dataset",
    "platform_dict",
    "platform_toml",
    "read_toml",
    "report_json",
    "save_platform",
    "staged_into",
    "staged_outputs",
    "writable",
    "write_dataset",
]

# docs/model.md section 8.1, from the core: the thrust-to-weight ratio of a file with neither
# mass nor thrust-to-weight, and the gravity of one without [platform] gravity.
_SPEC = gtmr_core.physical_gtmr_spec()
DEFAULT_TWR = _SPEC["thrust_to_weight"]
DEFAULT_GRAVITY = _SPEC["g"]

PLATFORM_KEYS = {"name", "mass", "thrust_to_weight", "gravity", "inertia"}
GTMR_KEYS = {"rotors", "alpha", "beta", "arm_length", "c_f", "kappa", "u_max"}
ROTOR_KEYS = {"position", "axis", "spin", "c_f", "kappa", "u_max"}
ROTOR_DEFAULT_KEYS = {"c_f", "kappa", "u_max"}
OWN_TOP_KEYS = {"platform", "gtmr", "rotor_defaults", "rotors"}
PX4_TOP_KEYS = {"info", "rotor_default", "rotors"}
PX4_ROTOR_KEYS = {"name", "position", "axis", "direction", "Ct", "Cm"}

# The ranges of a [gtmr] table, those of the command-line options: angles in degrees, and
# the rotor count (the core's analysis limit, docs/model.md 8.3).
GTMR_ANGLE_RANGE_DEG = (-180.0, 180.0)
GTMR_MAX_ROTORS = gtmr_core.MAX_ROTORS

FORMATS = {".nc": "NetCDF", ".csv": "CSV", ".zarr": "zarr"}


# ---------------------------------------------------------------------------------------------
# Atomic output


def _directory_of(target: Path) -> Path:
    directory = target.parent if str(target.parent) else Path(".")
    if not directory.is_dir():
        raise FileNotFoundError(2, "directory does not exist", str(directory))
    return directory


def writable(directory: str | os.PathLike) -> bool:
    """Whether a file can be created in `directory`: tried (an anonymous temporary file, gone
    when closed), since permission bits and os.access() do not tell for privileged users."""
    try:
        with tempfile.TemporaryFile(dir=directory):
            return True
    except OSError:
        return False


def check_output(path: str | os.PathLike, *, directory_ok: bool = False) -> Path:
    """Validate an output path before any work is done: its directory exists and is writable,
    and the path is not a directory (unless `directory_ok`). ValueError naming the path."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise ValueError(f"{p}: directory {parent} does not exist")
    if not writable(parent):
        raise ValueError(f"{p}: directory {parent} is not writable")
    if p.is_dir() and not directory_ok:
        raise ValueError(f"{p}: is a directory; expected a file name")
    return p


def _write_target(path: str | os.PathLike) -> Path:
    """Where writing `path` lands: through a symbolic link to the file it names (the link
    stays a link)."""
    p = Path(path)
    return Path(os.path.realpath(p)) if p.is_symlink() else p


# The attribute gtmr gives every zarr store it writes: only a directory that is such a store
# is replaced by a later write, never one gtmr did not write (open_dataset drops it again).
STORE_MARKER = "written_by_gtmr"


def _is_gtmr_store(directory: Path) -> bool:
    """Whether `directory` is a zarr store (format 3 or 2) whose root carries STORE_MARKER."""
    for meta, key in (("zarr.json", "attributes"), (".zattrs", None)):
        try:
            doc = json.loads((directory / meta).read_text())
        except (OSError, ValueError):
            continue
        attrs = doc.get(key, {}) if key else doc
        if isinstance(attrs, dict) and STORE_MARKER in attrs:
            return True
    return False


def check_replaceable_directory(path: str | os.PathLike) -> None:
    """ValueError unless `path` is missing or a zarr store gtmr wrote."""
    target = _write_target(path)
    if target.exists() and not (target.is_dir() and _is_gtmr_store(target)):
        what = "directory" if target.is_dir() else "file"
        raise ValueError(
            f"{path}: an existing {what} that gtmr did not write; remove it or choose another name"
        )


class StagedOutputs:
    """The files and directories one run writes, replaced together (docs/model.md section 11,
    "Writing and interruption"). Each is written under a temporary name beside its target
    (file(), directory()); commit() renames them all over their targets with SIGINT and
    SIGTERM held, so that a run replaces every target or none; abort() removes the temporary
    names and the directories the run created. A symbolic link is written through."""

    def __init__(self) -> None:
        self._staged: list = []  # (temporary, target, is_directory)
        self._created: list = []  # directories made by mkdir(), outermost first
        self._claimed: dict = {}  # real path -> "file", "directory" or "mkdir"

    def _claim(self, path: str | os.PathLike, kind: str) -> None:
        """ValueError when a run would write one path twice (two outputs given the same name)."""
        key = os.path.realpath(path)
        if key in self._claimed and not (kind == "mkdir" and self._claimed[key] == "mkdir"):
            raise ValueError(f"{path}: written twice by this run; give its outputs different names")
        self._claimed[key] = kind

    def mkdir(self, path: str | os.PathLike) -> Path:
        """Create directory `path` and missing parents now; an abort removes those left empty."""
        self._claim(path, "mkdir")
        missing = [p for p in [Path(path), *Path(path).parents] if not p.exists()][::-1]
        for d in missing:
            self._created.append(d)
            d.mkdir()
        return Path(path)

    def _temporary(self, target: Path, suffix: str) -> Path:
        name = f".{target.name}.{secrets.token_hex(4)}{suffix}"
        return _directory_of(target) / name

    def file(self, path: str | os.PathLike) -> Path:
        """An empty temporary file that replaces `path` at commit; its name keeps the target's
        suffix, so that writers choosing a format by extension (matplotlib, xarray) see it."""
        self._claim(path, "file")
        target = _write_target(path)
        tmp = self._temporary(target, f".tmp{target.suffix}")
        self._staged.append((tmp, target, False))  # registered first: an abort finds it
        os.close(os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))  # umask applies
        return tmp

    def directory(self, path: str | os.PathLike) -> Path:
        """An empty temporary directory that takes the place of `path` at commit; an existing
        directory is replaced only if it is a store gtmr wrote (check_replaceable_directory)."""
        check_replaceable_directory(path)
        self._claim(path, "directory")
        target = _write_target(path)
        tmp = self._temporary(target, ".tmp")
        self._staged.append((tmp, target, True))
        tmp.mkdir(0o777)  # umask applies
        return tmp

    def commit(self) -> None:
        """Rename every staged output over its target (old directories deleted afterwards)."""
        old_directories = []
        with _signals.held():
            for tmp, target, is_dir in self._staged:
                if is_dir and target.exists():
                    old = self._temporary(target, ".old")
                    os.replace(target, old)
                    old_directories.append(old)
                os.replace(tmp, target)
            self._staged.clear()
            self._created.clear()
        for old in old_directories:
            shutil.rmtree(old, ignore_errors=True)

    def name_targets(self, error: OSError) -> None:
        """Name in `error` the target a temporary output stands for (a file inside a staged
        directory by its place in the target): the user gave that name, not the temporary."""
        for attr in ("filename", "filename2"):
            name = getattr(error, attr, None)
            if not isinstance(name, (str, bytes, os.PathLike)):
                continue
            path = Path(os.fsdecode(name))
            for tmp, target, _ in self._staged:
                if path == tmp or tmp in path.parents:
                    setattr(error, attr, str(target / path.relative_to(tmp)) if path != tmp else str(target))
                    break

    def abort(self) -> None:
        """Remove every temporary output and the directories mkdir() created (if empty)."""
        for tmp, _, is_dir in reversed(self._staged):
            if is_dir:
                shutil.rmtree(tmp, ignore_errors=True)
            else:
                with contextlib.suppress(FileNotFoundError):
                    tmp.unlink()
        self._staged.clear()
        for d in reversed(self._created):
            with contextlib.suppress(OSError):
                d.rmdir()
        self._created.clear()


@contextlib.contextmanager
def staged_outputs() -> Iterator[StagedOutputs]:
    """A StagedOutputs committed when the block ends normally and aborted on any exception,
    KeyboardInterrupt included."""
    out = StagedOutputs()
    try:
        yield out
        out.commit()
    except BaseException as e:
        if isinstance(e, OSError):
            out.name_targets(e)
        out.abort()  # after a failed commit too: no temporary stays
        raise


def staged_into(outputs: StagedOutputs | None) -> contextlib.AbstractContextManager:
    """The writers' `outputs` argument as a context: the caller's StagedOutputs (committed
    with its other outputs), or with None a new one committed when the block ends."""
    return contextlib.nullcontext(outputs) if outputs is not None else staged_outputs()


@contextlib.contextmanager
def atomic_file(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary file that replaces `path` if the block succeeds (StagedOutputs.file)."""
    with staged_outputs() as out:
        yield out.file(path)


@contextlib.contextmanager
def atomic_directory(path: str | os.PathLike) -> Iterator[Path]:
    """A temporary directory that takes the place of `path` if the block succeeds
    (StagedOutputs.directory)."""
    with staged_outputs() as out:
        yield out.directory(path)


# ---------------------------------------------------------------------------------------------
# Platform files


def _unknown(keys: set, allowed: set, where: str, path: Path) -> None:
    extra = sorted(set(keys) - allowed)
    if extra:
        raise ValueError(
            f"{path}: {where}: unknown key '{extra[0]}'; expected one of {', '.join(sorted(allowed))}"
        )


def _table(value: Any, where: str, path: Path) -> dict:
    """A TOML table; a value of another type is bad input (ValueError naming the file)."""
    if isinstance(value, dict):
        return value
    raise ValueError(f"{path}: {where} must be a table")


def _number(value: Any, where: str, path: Path) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ValueError(f"{path}: {where} = {value!r}: expected a finite number")
    return float(value)


def _vector(value: Any, where: str, path: Path) -> np.ndarray:
    if not isinstance(value, list) or len(value) != 3:
        raise ValueError(f"{path}: {where} = {value!r}: expected a list of 3 numbers")
    return np.array([_number(v, f"{where}[{i}]", path) for i, v in enumerate(value)])


def _inertia(value: Any, path: Path) -> np.ndarray:
    if isinstance(value, list) and len(value) == 3 and all(isinstance(r, list) for r in value):
        return np.array([_vector(r, f"[platform] inertia[{i}]", path) for i, r in enumerate(value)])
    return np.diag(_vector(value, "[platform] inertia", path))


def _parse_toml(p: Path) -> dict:
    """The parsed file; every failure (missing, unreadable, not text, not TOML) is one ValueError.
    Only regular files are opened: a FIFO would block the read until some writer appears."""
    if p.exists() and not p.is_file() and not p.is_dir():
        raise ValueError(f"{p}: not a regular file (a FIFO, socket or device); expected a TOML file")
    try:
        data = p.read_bytes()
    except FileNotFoundError:
        raise ValueError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise ValueError(f"{p}: is a directory, expected a TOML file") from None
    except PermissionError:
        raise ValueError(f"{p}: permission denied") from None
    except OSError as e:  # a socket, a device, ...: whatever the system says, in one line
        raise ValueError(f"{p}: cannot be read ({e.strerror or e})") from None
    return _parse_toml_bytes(data, p)


def _parse_toml_bytes(data: bytes, p: Path) -> dict:
    """TOML text (as bytes) named `p` in messages; one ValueError for text that is not UTF-8 or not TOML."""
    try:
        return tomllib.loads(data.decode("utf-8"))
    except UnicodeDecodeError:
        raise ValueError(f"{p}: not a text file") from None
    except tomllib.TOMLDecodeError as e:
        raise ValueError(f"{p}: invalid TOML: {e}") from None
    except RecursionError:  # tomllib recurses once per nesting level of arrays and inline tables
        raise ValueError(f"{p}: invalid TOML: values nested too deeply") from None


def read_toml(path: str | os.PathLike) -> dict:
    """A TOML file as a dict; ValueError naming the file for any failure."""
    return _parse_toml(Path(path))


def _is_px4(doc: dict) -> bool:
    """PX4 geometry files have [info] or [rotor_default], and rotors with a direction."""
    if "info" in doc or "rotor_default" in doc:
        return True
    rotors = doc.get("rotors")
    return isinstance(rotors, list) and any(isinstance(r, dict) and "direction" in r for r in rotors)


def _spin(value: Any, where: str, path: Path) -> int:
    if isinstance(value, str) and value.strip().lower() in ("cw", "ccw"):
        return 1 if value.strip().lower() == "cw" else -1
    if isinstance(value, int) and not isinstance(value, bool) and value in (1, -1):
        return int(value)
    raise ValueError(f'{path}: {where} = {value!r}: expected "cw", "ccw", +1 or -1')


def _mass_args(mass: float | None, twr: float | None) -> dict:
    if mass is not None:
        return {"mass": mass}
    return {"thrust_to_weight": twr if twr is not None else DEFAULT_TWR}


def _load_px4(doc: dict, path: Path, mass: float | None, twr: float | None) -> gtmr_core.Platform:
    """A platform from a parsed PX4 geometry file (FRD converted to z up; u_max = 1)."""
    _unknown(set(doc), PX4_TOP_KEYS, "top level", path)
    defaults = _table(doc.get("rotor_default", {}), "[rotor_default]", path)
    _unknown(set(defaults), PX4_ROTOR_KEYS - {"name", "position"}, "[rotor_default]", path)
    rotors = doc.get("rotors")
    if not isinstance(rotors, list) or not rotors:
        raise ValueError(f"{path}: missing [[rotors]]: expected at least one rotor")
    pos, ax, spins, ct, cm = [], [], [], [], []
    for i, r in enumerate(rotors, start=1):
        r = _table(r, f"rotors[{i}]", path)
        where = f"rotor {i} ({r.get('name', 'unnamed')})"
        _unknown(set(r), PX4_ROTOR_KEYS, where, path)
        merged = {**defaults, **r}
        for key in ("position", "axis", "direction", "Ct", "Cm"):
            if key not in merged:
                raise ValueError(f"{path}: {where}: missing '{key}' (and no [rotor_default] value)")
        direction = merged["direction"]
        if not isinstance(direction, str) or direction.upper() not in ("CW", "CCW"):
            raise ValueError(f'{path}: {where} direction = {direction!r}: expected "CW" or "CCW"')
        pos.append(FRD_TO_GTMR @ _vector(merged["position"], f"{where} position", path))
        ax.append(FRD_TO_GTMR @ _vector(merged["axis"], f"{where} axis", path))
        spins.append(1 if direction.upper() == "CW" else -1)
        ct.append(_number(merged["Ct"], f"{where} Ct", path))
        cm.append(_number(merged["Cm"], f"{where} Cm", path))
    try:
        return gtmr_core.Platform(
            np.array(pos),
            np.array(ax),
            spins,
            c_f=np.array(ct),
            kappa=np.array(cm),
            u_max=1.0,
            **_mass_args(mass, twr),
        )
    except ValueError as e:
        raise ValueError(f"{path}: {e}") from None


def _load_own(doc: dict, path: Path, mass: float | None, twr: float | None) -> gtmr_core.Platform:
    """A platform from a parsed gtmr TOML file."""
    _unknown(set(doc), OWN_TOP_KEYS, "top level", path)
    plat = _table(doc.get("platform", {}), "[platform]", path)
    _unknown(set(plat), PLATFORM_KEYS, "[platform]", path)
    if "mass" in plat and "thrust_to_weight" in plat:
        raise ValueError(f"{path}: [platform] gives both mass and thrust_to_weight; expected one of them")
    file_mass = _number(plat["mass"], "[platform] mass", path) if "mass" in plat else None
    file_twr = (
        _number(plat["thrust_to_weight"], "[platform] thrust_to_weight", path)
        if "thrust_to_weight" in plat
        else None
    )
    if mass is None and twr is None:
        mass, twr = file_mass, file_twr
    g = _number(plat.get("gravity", DEFAULT_GRAVITY), "[platform] gravity", path)
    inertia = _inertia(plat["inertia"], path) if "inertia" in plat else None
    common = {"g": g, "inertia": inertia, **_mass_args(mass, twr)}
    has_gtmr, has_rotors = "gtmr" in doc, "rotors" in doc
    if has_gtmr == has_rotors:
        raise ValueError(f"{path}: expected either a [gtmr] table or [[rotors]] (exactly one of them)")
    try:
        if has_gtmr:
            kw = _gtmr_table(doc, path)
            n, alpha, beta = kw.pop("n"), kw.pop("alpha"), kw.pop("beta")
            return gtmr_core.make_gtmr(n, alpha, beta, **kw, **common)
        defaults = _table(doc.get("rotor_defaults", {}), "[rotor_defaults]", path)
        _unknown(set(defaults), ROTOR_DEFAULT_KEYS, "[rotor_defaults]", path)
        rotors = doc["rotors"]
        if not isinstance(rotors, list) or not rotors:
            raise ValueError(f"{path}: [[rotors]]: expected at least one rotor")
        pos, ax, spins, cf, kp, um = [], [], [], [], [], []
        for i, r in enumerate(rotors, start=1):
            r = _table(r, f"rotors[{i}]", path)
            where = f"rotor {i}"
            _unknown(set(r), ROTOR_KEYS, where, path)
            merged = {"c_f": 1.0, "kappa": 0.0, "u_max": 1.0, **defaults, **r}
            for key in ("position", "axis", "spin"):
                if key not in merged:
                    raise ValueError(f"{path}: {where}: missing '{key}'")
            pos.append(_vector(merged["position"], f"{where} position", path))
            ax.append(_vector(merged["axis"], f"{where} axis", path))
            spins.append(_spin(merged["spin"], f"{where} spin", path))
            cf.append(_number(merged["c_f"], f"{where} c_f", path))
            kp.append(_number(merged["kappa"], f"{where} kappa", path))
            um.append(_number(merged["u_max"], f"{where} u_max", path))
        return gtmr_core.Platform(
            np.array(pos),
            np.array(ax),
            spins,
            c_f=np.array(cf),
            kappa=np.array(kp),
            u_max=np.array(um),
            **common,
        )
    except ValueError as e:
        message = str(e)
        raise ValueError(message if message.startswith(f"{path}: ") else f"{path}: {message}") from None


def _gtmr_table(doc: dict, path: Path) -> dict:
    """make_gtmr's n, alpha, beta [rad] and generator keywords from a [gtmr] table (validated)."""
    gt = _table(doc["gtmr"], "[gtmr]", path)
    _unknown(set(gt), GTMR_KEYS, "[gtmr]", path)
    if "rotors" not in gt:
        raise ValueError(f"{path}: [gtmr]: missing 'rotors' (the rotor count)")
    n = gt["rotors"]
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= GTMR_MAX_ROTORS:
        raise ValueError(f"{path}: [gtmr] rotors = {n!r}: expected an integer in 1..{GTMR_MAX_ROTORS}")
    kw: dict = {
        "n": n,
        **{
            k: _number(gt[k], f"[gtmr] {k}", path) for k in ("arm_length", "c_f", "kappa", "u_max") if k in gt
        },
    }
    lo, hi = GTMR_ANGLE_RANGE_DEG
    for key in ("alpha", "beta"):
        deg = _number(gt.get(key, 0.0), f"[gtmr] {key}", path)
        if not lo <= deg <= hi:
            raise ValueError(f"{path}: [gtmr] {key} = {deg:g}: expected a number in [{lo:g}, {hi:g}] deg")
        kw[key] = math.radians(deg)
    return kw


def load_platform(
    path: str | os.PathLike, *, mass: float | None = None, thrust_to_weight: float | None = None
) -> gtmr_core.Platform:
    """The platform of a gtmr or PX4 TOML file (the format is recognised from its tables).

    mass [kg] or thrust_to_weight override the file's (PX4 files have neither; the default
    is TWR = 2). ValueError naming the file and the offending key for any problem."""
    p = Path(path)
    return _platform_of(_parse_toml(p), p, mass, thrust_to_weight)


def loads_platform(
    data: bytes | str, name: str, *, mass: float | None = None, thrust_to_weight: float | None = None
) -> gtmr_core.Platform:
    """The platform of the text of a gtmr or PX4 TOML file (an upload: no file is read), as
    :func:`load_platform`; messages name it `name`."""
    raw = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    p = Path(name)
    return _platform_of(_parse_toml_bytes(raw, p), p, mass, thrust_to_weight)


def _platform_of(
    doc: dict, p: Path, mass: float | None, thrust_to_weight: float | None
) -> gtmr_core.Platform:
    return (
        _load_px4(doc, p, mass, thrust_to_weight)
        if _is_px4(doc)
        else _load_own(doc, p, mass, thrust_to_weight)
    )


def gtmr_parameters(path: str | os.PathLike) -> dict | None:
    """The GTMR parameters of a platform file with a ``[gtmr]`` table, as make_gtmr's keywords
    (``n``, ``alpha``, ``beta`` [rad], ``arm_length``, ... and the ``[platform]`` mass,
    thrust_to_weight, g and inertia when given); None for rotor lists and PX4 files.
    The whole file is validated first (ValueError as load_platform)."""
    p = Path(path)
    load_platform(p)
    doc = _parse_toml(p)
    if _is_px4(doc) or "gtmr" not in doc:
        return None
    out = _gtmr_table(doc, p)
    plat = doc.get("platform", {})
    for key, name in (("mass", "mass"), ("thrust_to_weight", "thrust_to_weight"), ("gravity", "g")):
        if key in plat:
            out[name] = float(plat[key])
    if "inertia" in plat:
        out["inertia"] = _inertia(plat["inertia"], p).tolist()
    return out


def _toml_float(x: float) -> str:
    """A float as TOML writes it, exactly (repr round-trips; TOML has inf and nan)."""
    x = float(x)
    if math.isnan(x):
        return "nan"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    return repr(x)


def _toml_list(v: Sequence[float]) -> str:
    return "[" + ", ".join(_toml_float(x) for x in v) + "]"


def _axes_as_given(platform: gtmr_core.Platform) -> np.ndarray:
    """The rotor axes as the platform was given them (any non-zero length; the core normalises
    them on use, docs/model.md section 1.1), from its pickle state: writing these, rather than
    the unit ``platform.axes``, makes ``load_platform(save_platform(p))`` equal to ``p`` field
    for field, bit for bit."""
    return np.asarray(platform.__getstate__()[1], dtype=float)


def platform_toml(platform: gtmr_core.Platform, *, name: str | None = None) -> str:
    """A platform as gtmr's own TOML text (``[platform]`` and one ``[[rotors]]`` table per
    rotor), what :func:`save_platform` writes."""
    axes = _axes_as_given(platform)
    lines = ["# gtmr platform (docs/model.md section 1.3): body frame z up, SI units", "", "[platform]"]
    if name is not None:
        lines.append(f"name = {json.dumps(str(name))}")
    lines += [
        f"mass = {_toml_float(platform.mass)}                 # kg",
        f"gravity = {_toml_float(platform.g)}              # m/s^2",
        "inertia = [" + ", ".join(_toml_list(r) for r in np.asarray(platform.inertia)) + "]  # kg m^2",
    ]
    for i in range(platform.n):
        lines += [
            "",
            "[[rotors]]",
            f"position = {_toml_list(platform.positions[i])}   # m",
            f"axis = {_toml_list(axes[i])}",
            f'spin = "{"cw" if platform.spins[i] > 0 else "ccw"}"',
            f"c_f = {_toml_float(platform.c_f[i])}      # N per unit input",
            f"kappa = {_toml_float(platform.kappa[i])}    # N m per unit input",
            f"u_max = {_toml_float(platform.u_max[i])}    # unit input",
        ]
    return "\n".join(lines) + "\n"


def save_platform(path: str | os.PathLike, platform: gtmr_core.Platform, *, name: str | None = None) -> Path:
    """Write a platform as gtmr's own TOML (:func:`platform_toml`), atomically; returns the path.
    ``load_platform`` gives the same platform back: every field equal, floats bit for bit (they
    are written with their shortest exact decimal form), the axes as they were given
    (``platform.axes`` is their normalisation)."""
    p = check_output(path)
    text = platform_toml(platform, name=name)
    with atomic_file(p) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return p


def platform_dict(p: gtmr_core.Platform) -> dict:
    """A platform as plain values (SI units): for reports, JSON and file attributes."""
    return {
        "n": int(p.n),
        "mass": float(p.mass),
        "g": float(p.g),
        "hover_force": float(p.hover_force),
        "max_total_thrust": float(p.max_total_thrust),
        "thrust_to_weight": float(p.max_total_thrust / p.hover_force),
        "positions": p.positions.tolist(),
        "axes": p.axes.tolist(),
        "spins": list(p.spins),
        "c_f": p.c_f.tolist(),
        "kappa": p.kappa.tolist(),
        "u_max": p.u_max.tolist(),
        "inertia": np.asarray(p.inertia).tolist(),
    }


def export(
    platform: gtmr_core.Platform,
    fmt: str,
    path: str | os.PathLike,
    *,
    name: str = "gtmr",
    outputs: StagedOutputs | None = None,
) -> Path:
    """Write `platform` as a file of format `fmt` (one of EXPORT_FORMATS, docs/model.md 15)
    at `path`, atomically (staged in `outputs` when given); returns the path. The path is
    checked and the contents built before anything is written (ValueError naming what is wrong)."""
    check_output(_write_target(path))
    data = export_bytes(platform, fmt, name=name)
    with staged_into(outputs) as out:
        out.file(path).write_bytes(data)
    return Path(path)


def jsonable(obj: Any) -> Any:
    """Plain JSON values: arrays to lists, NaN and inf to None."""
    if isinstance(obj, dict):
        return {str(k): jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return jsonable(obj.tolist())
    if isinstance(obj, (bool, np.bool_)):
        return bool(obj)
    if isinstance(obj, (int, np.integer)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        return float(obj) if math.isfinite(obj) else None
    return obj


def json_text(obj: Any) -> str:
    """Strict JSON (no NaN) with arrays as lists."""
    return json.dumps(jsonable(obj), indent=2, allow_nan=False)


# The fields of a failure case in the JSON report (metric names: their units are the metrics').
FAILURE_FIELDS = (
    "rank_F",
    "rank_M",
    "rank_W",
    "level_hover",
    "hoverable",
    "hover_margin",
    "max_force",
    "z0_volume",
    "tilt_max",
    "tilt_omni",
)


def report_json(platform: gtmr_core.Platform, report: gtmr_core.Report) -> dict:
    """The JSON report of one analysis (``gtmr analyze --json``, the explorer's download) in
    file units (degrees for angles, docs/model.md section 11); json_text() writes it."""
    d = report.to_dict()
    alloc = gtmr_core.allocation(platform)
    failures = [
        {"failed": [i + 1 for i in c["failed"]], **{k: units.metric_value(k, c[k]) for k in FAILURE_FIELDS}}
        for c in d["failures"]
    ]
    return {
        "platform": platform_dict(platform),
        "metrics": {name: units.metric_value(name, d[name]) for name in gtmr_core.METRICS},
        "units": {name: units.metric_unit(name) for name in gtmr_core.METRICS},
        "tilt_max_azimuth": units.metric_value("tilt_max", d["tilt_max_azimuth"]),
        "tilt_omni_azimuth": units.metric_value("tilt_max", d["tilt_omni_azimuth"]),
        "matrices": {"F": alloc.F, "M": alloc.M, "A": alloc.A, "B": alloc.B},
        "hover_direction": d["hover_direction"],
        "hover_input": d["hover_input"],
        "level_input": d["level_input"],
        "failures": failures,
        "failures_numbering": "rotors numbered from 1",
        "tilt_curve": {
            "psi_deg": np.degrees(d["tilt_curve"]["psi"]),
            "delta_deg": np.degrees(d["tilt_curve"]["delta"]),
        },
    }


# ---------------------------------------------------------------------------------------------
# Tables and datasets


def dataset_format(path: str | os.PathLike) -> str:
    """The format a path's extension selects: ``NetCDF`` (.nc), ``CSV`` (.csv), ``zarr`` (.zarr);
    ValueError naming the path otherwise."""
    p = Path(path)
    fmt = FORMATS.get(p.suffix.lower())
    if fmt is None:
        raise ValueError(f"{p}: unknown extension '{p.suffix}'; expected one of .nc (NetCDF), .csv, .zarr")
    return fmt


def check_dataset_output(path: str | os.PathLike) -> Path:
    """Validate a dataset output path before any work: known format, existing writable parent,
    not a directory (except an existing ``.zarr`` store gtmr wrote, which is replaced), and the format's
    optional dependency installed (MissingDependencyError naming the group)."""
    fmt = dataset_format(path)
    if fmt == "zarr":
        if not available("zarr"):
            require("zarr", "zarr", "writing .zarr stores")
        check_replaceable_directory(path)
    return check_output(_write_target(path), directory_ok=fmt == "zarr")


def _csv_value(v: Any) -> str:
    if isinstance(v, (float, np.floating)):
        return "nan" if math.isnan(v) else repr(float(v))
    if isinstance(v, (bool, np.bool_)):
        return str(int(v))
    if isinstance(v, np.integer):
        return str(int(v))
    return str(v)


def _write_csv(ds: Any, path: Path) -> None:
    """One row per point of the dataset's dimensions: the coordinates, then one column per
    variable. Leading ``#`` lines: the title, the attributes and ``units: name=unit, ...``."""
    dims = list(ds.sizes)
    names = list(ds.data_vars)
    with open(path, "w", newline="", encoding="utf-8") as fh:
        title = ds.attrs.get("title", "gtmr")
        fh.write(f"# {' '.join(str(title).split())}\n")
        fh.write(f"# one row per {', '.join(dims) or 'point'}; 'nan' where a value is undefined\n")
        fh.writelines(f"# {k}: {' '.join(str(v).split())}\n" for k, v in ds.attrs.items() if k != "title")
        units = [f"{c}={ds[c].attrs['units']}" for c in dims + names if "units" in ds[c].attrs]
        fh.write("# units: " + ", ".join(units) + "\n")
        w = csv.writer(fh, lineterminator="\n")
        w.writerow(dims + names)
        coords = np.meshgrid(*[ds[d].values for d in dims], indexing="ij")
        columns = [c.ravel() for c in coords] + [ds[n].transpose(*dims).values.ravel() for n in names]
        for row in zip(*columns):
            w.writerow([_csv_value(v) for v in row])


def netcdf_attrs(attrs: Mapping[str, Any]) -> dict:
    """Attributes as NetCDF stores them: numbers, strings and lists of numbers; bools as 0/1,
    None as '', anything else as JSON text."""
    out: dict = {}
    for k, v in attrs.items():
        if isinstance(v, (bool, np.bool_)):
            out[k] = int(v)
        elif v is None:
            out[k] = ""
        elif isinstance(v, (str, int, float, np.integer, np.floating)):
            out[k] = v
        elif (
            isinstance(v, (list, tuple, np.ndarray))
            and len(v)
            and all(
                isinstance(x, (int, float, np.integer, np.floating)) and not isinstance(x, bool)
                for x in np.asarray(v, dtype=object).ravel()
            )
        ):
            out[k] = np.asarray(v, dtype=float).ravel().tolist()
        else:
            out[k] = json.dumps(v, default=str)
    return out


def write_dataset(path: str | os.PathLike, ds: Any, outputs: StagedOutputs | None = None) -> str:
    """Write an xarray Dataset atomically in the format of the path's extension (.nc, .csv,
    .zarr); returns the format. Sweep grids, simulation series and batch tables all go
    through here, so every CSV has the same header and units line. With `outputs` the file is
    staged there (replaced at its commit) instead of at once."""
    p = Path(path)
    fmt = dataset_format(p)
    if fmt == "zarr":
        require("zarr", "zarr", "writing .zarr stores")
    with staged_into(outputs) as out:
        if fmt == "NetCDF":
            ds.to_netcdf(out.file(p), engine="netcdf4")
        elif fmt == "CSV":
            _write_csv(ds, out.file(p))
        else:
            marked = ds.assign_attrs({STORE_MARKER: f"gtmr {gtmr_core.__version__}"})
            marked.to_zarr(out.directory(p), mode="w", consolidated=False)
    return fmt


def open_dataset(path: str | os.PathLike) -> Any:
    """A dataset written by write_dataset (NetCDF or zarr) as an xarray Dataset, fully loaded."""
    import xarray as xr

    p = Path(path)
    if dataset_format(p) == "zarr":
        require("zarr", "zarr", "reading .zarr stores")
        with xr.open_zarr(p, consolidated=False) as ds:
            ds = ds.load()
        ds.attrs.pop(STORE_MARKER, None)
        return ds
    with xr.open_dataset(p) as ds:
        return ds.load()


# ---------------------------------------------------------------------------------------------
# The chunk store of resumable sweeps


class ChunkStore:
    """Finished chunks of one sweep, one ``chunk_<fingerprint>_NNNNNN.npy`` each (written
    atomically, named by the sweep they belong to, so that a resume can never read another
    sweep's values), and ``plan.json`` with that fingerprint, in one directory.

    One writer at a time: :meth:`locked` holds an OS lock on ``<directory>/lock`` for as long
    as a run uses the store; a second process gets a ValueError naming the first."""

    def __init__(self, directory: str | os.PathLike, fingerprint: str, plan: dict):
        self.directory = Path(directory)
        self.fingerprint = fingerprint
        self.plan = plan
        self._lock_depth = 0
        self._lock_file: Any = None

    def _chunk_path(self, index: int) -> Path:
        return self.directory / f"chunk_{self.fingerprint[:16]}_{index:06d}.npy"

    @property
    def lock_path(self) -> Path:
        return self.directory / "lock"

    @contextlib.contextmanager
    def locked(self) -> Iterator[ChunkStore]:
        """Hold the store's lock (re-entrant in this object); ValueError when another process
        holds it. The OS releases it when the process ends, however it ends."""
        import fcntl

        if self._lock_depth == 0:
            while True:
                self.directory.mkdir(exist_ok=True)
                fh = open(self.lock_path, "a+")
                try:
                    fcntl.flock(fh.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
                except BlockingIOError:
                    fh.seek(0)
                    holder = fh.read().strip() or "another process"
                    fh.close()
                    raise ValueError(
                        f"{self.directory} is in use by a running sweep ({holder}); wait for it "
                        "to finish or write elsewhere"
                    ) from None
                try:  # still the lock file of the directory (not one its last user removed)?
                    same = os.stat(self.lock_path).st_ino == os.fstat(fh.fileno()).st_ino
                except OSError:
                    same = False
                if same:
                    break
                fh.close()
            fh.seek(0)
            fh.truncate()
            fh.write(f"gtmr pid {os.getpid()}")
            fh.flush()
            self._lock_file = fh
        self._lock_depth += 1
        try:
            yield self
        finally:
            self._lock_depth -= 1
            if self._lock_depth == 0:
                fh, self._lock_file = self._lock_file, None
                if self.directory.is_dir() and not self.exists():
                    shutil.rmtree(self.directory, ignore_errors=True)  # nothing was stored
                fh.close()

    def stored_fingerprint(self) -> str | None:
        try:
            return json.loads((self.directory / "plan.json").read_text())["fingerprint"]
        except (OSError, ValueError, KeyError, TypeError):
            return None

    def exists(self) -> bool:
        """Whether the directory holds (part of) a sweep: its plan.json."""
        return (self.directory / "plan.json").is_file()

    def check_resumable(self) -> None:
        """ValueError when the directory holds chunks of a different sweep."""
        if self.exists() and self.stored_fingerprint() != self.fingerprint:
            raise ValueError(
                f"{self.directory} holds partial results of a different sweep (other grid, metrics "
                "or parameters); run without resume to start afresh"
            )

    def start(self, resume: bool) -> None:
        """Create the directory (discarding a previous sweep's chunks unless resuming); call
        it under :meth:`locked`."""
        if self.exists() and not resume:
            for entry in self.directory.iterdir():  # all but the lock this run holds
                if entry.name != "lock":
                    shutil.rmtree(entry) if entry.is_dir() else entry.unlink()
        self.directory.mkdir(exist_ok=True)
        plan_file = self.directory / "plan.json"
        if not plan_file.exists():
            with atomic_file(plan_file) as tmp:
                tmp.write_text(json.dumps({"fingerprint": self.fingerprint, "plan": self.plan}, indent=1))

    def finished(self, chunks: Sequence[tuple]) -> dict:
        """{chunk index: values} of the stored chunks whose shape matches their range."""
        done = {}
        for i, (begin, end) in enumerate(chunks):
            f = self._chunk_path(i)
            if not f.is_file():
                continue
            try:
                v = np.load(f, allow_pickle=False)
            except (OSError, ValueError):
                continue  # unreadable: recompute
            if v.ndim == 2 and v.shape[0] == end - begin:
                done[i] = v
        return done

    def save(self, index: int, values: np.ndarray) -> None:
        with atomic_file(self._chunk_path(index)) as tmp, open(tmp, "wb") as fh:
            np.save(fh, np.ascontiguousarray(values, dtype=np.float64), allow_pickle=False)

    def remove(self) -> None:
        with self.locked():
            shutil.rmtree(self.directory, ignore_errors=True)
