"""Platforms from files and options.

Two file formats, both TOML (read with the standard library's ``tomllib``):

* gtmr's own schema (``docs`` in README.md, examples in ``examples/``): a
  ``[platform]`` table (mass or thrust-to-weight, gravity, inertia) and either a
  ``[gtmr]`` table (generator parameters, angles in degrees) or ``[[rotors]]``
  with optional ``[rotor_defaults]``.
* PX4 multirotor geometry files (``[info]``, ``[rotor_default]``, ``[[rotors]]``
  with ``position``, ``axis``, ``direction``, ``Ct``, ``Cm``). PX4 writes them in
  its body frame FRD (x forward, y right, z down, ``axis`` = thrust direction);
  gtmr's body frame has z up, so positions and axes map as (x, y, z) -> (x, -y, -z)
  (a rotation by pi about x). ``Ct`` is c_f and ``Cm`` is kappa; ``CW`` is spin +1.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path
from typing import Any

import gtmr_core
import numpy as np

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

from gtmr_cli.errors import UserError

DEFAULT_TWR = 2.0
DEFAULT_G = 9.81

PLATFORM_KEYS = {"name", "mass", "thrust_to_weight", "gravity", "inertia"}
GTMR_KEYS = {"rotors", "alpha", "beta", "arm_length", "c_f", "kappa", "u_max"}
ROTOR_KEYS = {"position", "axis", "spin", "c_f", "kappa", "u_max"}
ROTOR_DEFAULT_KEYS = {"c_f", "kappa", "u_max"}
OWN_TOP_KEYS = {"platform", "gtmr", "rotor_defaults", "rotors"}

PX4_TOP_KEYS = {"info", "rotor_default", "rotors"}
PX4_ROTOR_KEYS = {"name", "position", "axis", "direction", "Ct", "Cm"}
FRD_TO_GTMR = np.diag([1.0, -1.0, -1.0])


def _unknown(keys: set, allowed: set, where: str, path: Path) -> None:
    extra = sorted(set(keys) - allowed)
    if extra:
        raise UserError(f"{path}: {where}: unknown key '{extra[0]}'; expected one of {', '.join(sorted(allowed))}")


def _number(value: Any, where: str, path: Path) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise UserError(f"{path}: {where} = {value!r}: expected a finite number")
    return float(value)


def _vector(value: Any, where: str, path: Path) -> np.ndarray:
    if not isinstance(value, list) or len(value) != 3:
        raise UserError(f"{path}: {where} = {value!r}: expected a list of 3 numbers")
    return np.array([_number(v, f"{where}[{i}]", path) for i, v in enumerate(value)])


def _inertia(value: Any, path: Path) -> np.ndarray:
    if isinstance(value, list) and len(value) == 3 and all(isinstance(r, list) for r in value):
        return np.array([_vector(r, f"[platform] inertia[{i}]", path) for i, r in enumerate(value)])
    return np.diag(_vector(value, "[platform] inertia", path))


def _parse_toml(p: Path) -> dict:
    try:
        with p.open("rb") as fh:
            return tomllib.load(fh)
    except FileNotFoundError:
        raise UserError(f"{p}: no such file") from None
    except IsADirectoryError:
        raise UserError(f"{p}: is a directory, expected a TOML file") from None
    except PermissionError:
        raise UserError(f"{p}: permission denied") from None
    except UnicodeDecodeError:
        raise UserError(f"{p}: not a text file") from None
    except tomllib.TOMLDecodeError as e:
        raise UserError(f"{p}: invalid TOML: {e}") from None
    except OSError as e:  # a socket, a device, ...: whatever the system says, in one line
        raise UserError(f"{p}: cannot be read ({e.strerror or e})") from None


def read_toml(path: str | Path, option: str = "--platform") -> dict:
    """Parse a TOML file; every failure becomes a one-line UserError naming `option`."""
    try:
        return _parse_toml(Path(path))
    except UserError as e:
        raise UserError(f"{option} {e.message}") from None


def is_px4(doc: dict) -> bool:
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
    raise UserError(f"{path}: {where} = {value!r}: expected \"cw\", \"ccw\", +1 or -1")


def _mass_args(mass: float | None, twr: float | None) -> dict:
    if mass is not None:
        return {"mass": mass}
    return {"thrust_to_weight": twr if twr is not None else DEFAULT_TWR}


def load_px4(doc: dict, path: Path, mass: float | None = None, twr: float | None = None,
             u_max: float = 1.0) -> gtmr_core.Platform:
    """A platform from a parsed PX4 geometry file (FRD converted to z up)."""
    _unknown(set(doc), PX4_TOP_KEYS, "top level", path)
    defaults = doc.get("rotor_default", {})
    if not isinstance(defaults, dict):
        raise UserError(f"{path}: [rotor_default] must be a table")
    _unknown(set(defaults), PX4_ROTOR_KEYS - {"name", "position"}, "[rotor_default]", path)
    rotors = doc.get("rotors")
    if not isinstance(rotors, list) or not rotors:
        raise UserError(f"{path}: missing [[rotors]]: expected at least one rotor")
    pos, ax, spins, ct, cm = [], [], [], [], []
    for i, r in enumerate(rotors, start=1):
        if not isinstance(r, dict):
            raise UserError(f"{path}: rotors[{i}] must be a table")
        where = f"rotor {i} ({r.get('name', 'unnamed')})"
        _unknown(set(r), PX4_ROTOR_KEYS, where, path)
        merged = {**defaults, **r}
        for key in ("position", "axis", "direction", "Ct", "Cm"):
            if key not in merged:
                raise UserError(f"{path}: {where}: missing '{key}' (and no [rotor_default] value)")
        direction = merged["direction"]
        if not isinstance(direction, str) or direction.upper() not in ("CW", "CCW"):
            raise UserError(f"{path}: {where} direction = {direction!r}: expected \"CW\" or \"CCW\"")
        pos.append(FRD_TO_GTMR @ _vector(merged["position"], f"{where} position", path))
        ax.append(FRD_TO_GTMR @ _vector(merged["axis"], f"{where} axis", path))
        spins.append(1 if direction.upper() == "CW" else -1)
        ct.append(_number(merged["Ct"], f"{where} Ct", path))
        cm.append(_number(merged["Cm"], f"{where} Cm", path))
    try:
        return gtmr_core.Platform(np.array(pos), np.array(ax), spins, c_f=np.array(ct), kappa=np.array(cm),
                                  u_max=u_max, **_mass_args(mass, twr))
    except ValueError as e:
        raise UserError(f"{path}: {e}") from None


def load_own(doc: dict, path: Path, mass: float | None = None, twr: float | None = None) -> gtmr_core.Platform:
    """A platform from a parsed gtmr TOML file."""
    _unknown(set(doc), OWN_TOP_KEYS, "top level", path)
    plat = doc.get("platform", {})
    if not isinstance(plat, dict):
        raise UserError(f"{path}: [platform] must be a table")
    _unknown(set(plat), PLATFORM_KEYS, "[platform]", path)
    if "mass" in plat and "thrust_to_weight" in plat:
        raise UserError(f"{path}: [platform] gives both mass and thrust_to_weight; expected one of them")
    file_mass = _number(plat["mass"], "[platform] mass", path) if "mass" in plat else None
    file_twr = _number(plat["thrust_to_weight"], "[platform] thrust_to_weight", path) if "thrust_to_weight" in plat else None
    if mass is None and twr is None:
        mass, twr = file_mass, file_twr
    g = _number(plat.get("gravity", DEFAULT_G), "[platform] gravity", path)
    inertia = _inertia(plat["inertia"], path) if "inertia" in plat else None
    common = {"g": g, "inertia": inertia, **_mass_args(mass, twr)}

    has_gtmr, has_rotors = "gtmr" in doc, "rotors" in doc
    if has_gtmr == has_rotors:
        raise UserError(f"{path}: expected either a [gtmr] table or [[rotors]] (exactly one of them)")
    try:
        if has_gtmr:
            gt = doc["gtmr"]
            if not isinstance(gt, dict):
                raise UserError(f"{path}: [gtmr] must be a table")
            _unknown(set(gt), GTMR_KEYS, "[gtmr]", path)
            if "rotors" not in gt:
                raise UserError(f"{path}: [gtmr]: missing 'rotors' (the rotor count)")
            n = gt["rotors"]
            if isinstance(n, bool) or not isinstance(n, int) or n < 1:
                raise UserError(f"{path}: [gtmr] rotors = {n!r}: expected an integer >= 1")
            kw = {k: _number(gt[k], f"[gtmr] {k}", path) for k in ("arm_length", "c_f", "kappa", "u_max") if k in gt}
            alpha = math.radians(_number(gt.get("alpha", 0.0), "[gtmr] alpha", path))
            beta = math.radians(_number(gt.get("beta", 0.0), "[gtmr] beta", path))
            return gtmr_core.make_gtmr(n, alpha, beta, **kw, **common)
        defaults = doc.get("rotor_defaults", {})
        if not isinstance(defaults, dict):
            raise UserError(f"{path}: [rotor_defaults] must be a table")
        _unknown(set(defaults), ROTOR_DEFAULT_KEYS, "[rotor_defaults]", path)
        rotors = doc["rotors"]
        if not isinstance(rotors, list) or not rotors:
            raise UserError(f"{path}: [[rotors]]: expected at least one rotor")
        pos, ax, spins, cf, kp, um = [], [], [], [], [], []
        for i, r in enumerate(rotors, start=1):
            if not isinstance(r, dict):
                raise UserError(f"{path}: rotors[{i}] must be a table")
            where = f"rotor {i}"
            _unknown(set(r), ROTOR_KEYS, where, path)
            merged = {"c_f": 1.0, "kappa": 0.0, "u_max": 1.0, **defaults, **r}
            for key in ("position", "axis", "spin"):
                if key not in merged:
                    raise UserError(f"{path}: {where}: missing '{key}'")
            pos.append(_vector(merged["position"], f"{where} position", path))
            ax.append(_vector(merged["axis"], f"{where} axis", path))
            spins.append(_spin(merged["spin"], f"{where} spin", path))
            cf.append(_number(merged["c_f"], f"{where} c_f", path))
            kp.append(_number(merged["kappa"], f"{where} kappa", path))
            um.append(_number(merged["u_max"], f"{where} u_max", path))
        return gtmr_core.Platform(np.array(pos), np.array(ax), spins, c_f=np.array(cf), kappa=np.array(kp),
                                  u_max=np.array(um), **common)
    except ValueError as e:
        raise UserError(f"{path}: {e}") from None


def load_platform(path: str | Path, mass: float | None = None, twr: float | None = None,
                  option: str = "--platform") -> gtmr_core.Platform:
    """A platform from a gtmr or PX4 TOML file; --mass/--twr override the file.
    Errors are one-line UserErrors naming `option` and the file."""
    return load_platform_and_gtmr(path, mass, twr, option)[0]


def load_platform_and_gtmr(path: str | Path, mass: float | None = None, twr: float | None = None,
                           option: str = "--platform") -> tuple[gtmr_core.Platform, dict | None]:
    """The platform of a file (as load_platform) and, when it is given by a [gtmr] table,
    that table's parameters as make_gtmr's keywords (n, SI units, radians; the [platform]
    mass, thrust_to_weight, g and inertia when given); None for rotor lists and PX4 files."""
    p = Path(path)
    try:
        doc = _parse_toml(p)
        platform = load_px4(doc, p, mass, twr) if is_px4(doc) else load_own(doc, p, mass, twr)
    except UserError as e:
        raise UserError(f"{option} {e.message}") from None
    return platform, (None if is_px4(doc) or "gtmr" not in doc else _gtmr_parameters(doc))


def _gtmr_parameters(doc: dict) -> dict:
    """make_gtmr's keywords from a validated gtmr file with a [gtmr] table."""
    g, plat = doc["gtmr"], doc.get("platform", {})
    out = {"n": int(g["rotors"]), **{k: float(g[k]) for k in ("arm_length", "c_f", "kappa", "u_max") if k in g}}
    out["alpha"], out["beta"] = math.radians(float(g.get("alpha", 0.0))), math.radians(float(g.get("beta", 0.0)))
    for key, name in (("mass", "mass"), ("thrust_to_weight", "thrust_to_weight"), ("gravity", "g")):
        if key in plat:
            out[name] = float(plat[key])
    if "inertia" in plat:
        out["inertia"] = _inertia(plat["inertia"], Path()).tolist()
    return out


def platform_from_options(platform_file: str | None, rotors: int | None, alpha: float, beta: float,
                          arm: float, cf: float, kappa: float, umax: float, twr: float | None,
                          mass: float | None, g: float = DEFAULT_G) -> gtmr_core.Platform:
    """The platform the shared options describe (angles in degrees)."""
    if twr is not None and mass is not None:
        raise UserError("--twr and --mass are mutually exclusive; give one of them")
    if platform_file is not None:
        if rotors is not None:
            raise UserError("--platform and --rotors are mutually exclusive; give one of them")
        return load_platform(platform_file, mass=mass, twr=twr)
    if rotors is None:
        raise UserError("missing --rotors N (or --platform FILE)")
    try:
        return gtmr_core.make_gtmr(rotors, math.radians(alpha), math.radians(beta), arm_length=arm, c_f=cf,
                                   kappa=kappa, u_max=umax, g=g, **_mass_args(mass, twr))
    except ValueError as e:
        raise UserError(str(e)) from None


def platform_summary(p: gtmr_core.Platform) -> dict:
    """Plain-value description of a platform, for reports and file attributes."""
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
