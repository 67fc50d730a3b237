"""Closed-loop NMPC simulations as ``gtmr simulate`` runs them: cases, batches, the static
prediction of a run, its summary, and its time series as an ``xarray.Dataset``.

A *case* is a dict keyed by the options of ``gtmr simulate`` (the keys of a batch file's
``[defaults]`` and ``[[cases]]`` tables, CASE_DEFAULTS) in their units: degrees for angles,
metres, seconds (docs/model.md section 11); messages name them as options (``--fail-rotor``).
The platform of a case is the physical GTMR of docs/model.md section 8.1 unless it names a
platform file; :func:`physical_gtmr` builds it (u_max or the mass from the thrust-to-weight
ratio). Runs go through ``gtmr_core.simulate`` (docs/model.md sections 6-7): a held
reference, a built-in path or a trajectory file (section 7.3), a plant that differs from the
controller's model (7.4), the disturbance observer (7.5) and the NMPC or the geometric
baseline (7.6); :func:`compare` flies both controllers on the same plant.

    cases = load_batch("examples/thesis_chapter4.toml")
    rows = run_batch(cases, plot_dir="figures")      # one summary row per case
    write_dataset("chapter4.csv", batch_table(rows))
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

import gtmr_core
from gtmr_core import _hold, io, units

__all__ = [
    "CASE_DEFAULTS",
    "PHYSICAL",
    "CaseRun",
    "batch_row",
    "batch_table",
    "build_options",
    "build_platform",
    "case_label",
    "check_cases",
    "compare",
    "load_batch",
    "path_prediction",
    "physical_gtmr",
    "read_trajectory",
    "run_batch",
    "run_case",
    "series",
    "static_prediction",
    "summary",
]

# The physical platform of docs/model.md section 8.1 (its source: the C++ core's
# physical_gtmr_spec()): c_f = 1, so u is a thrust in newtons and u_max = m g TWR / (n c_f).
_SPEC = gtmr_core.physical_gtmr_spec()
PHYSICAL = {
    "rotors": _SPEC["n"],
    "arm_length": _SPEC["arm_length"],
    "mass": _SPEC["mass"],
    "thrust_to_weight": _SPEC["thrust_to_weight"],
    "kappa": _SPEC["kappa"],
    "c_f": _SPEC["c_f"],
    "g": _SPEC["g"],
}


def _defaults() -> dict:
    """Case defaults: the physical platform and the core's NmpcOptions/SimulationOptions, in case units."""
    nm, so, pl = gtmr_core.NmpcOptions(), gtmr_core.SimulationOptions(), gtmr_core.PlantOptions()
    return {
        "platform_file": None,
        "rotors": None,
        "alpha": 0.0,
        "beta": 0.0,
        "arm": PHYSICAL["arm_length"],
        "cf": PHYSICAL["c_f"],
        "kappa": PHYSICAL["kappa"],
        "umax": None,
        "twr": None,
        "mass": None,
        "phi": 0.0,
        "theta": 0.0,
        "psi": 0.0,
        "pos": (0.0, 0.0, 0.0),
        "model": str(nm.model),
        "horizon": nm.horizon,
        "dt": nm.dt,
        "duration": so.duration,
        "sqp_iterations": nm.sqp_iterations,
        "eps": nm.zero_moment_tolerance,
        "hard": not nm.soft_constraints,
        "terminal_constraint": nm.terminal_constraint,
        "q_pos": None,
        "q_att": None,
        "q_vel": None,
        "q_rate": None,
        "r_input": nm.input_weight,
        "substeps": so.plant_substeps,
        "noise": so.force_noise,
        "noise_torque": so.torque_noise,
        "seed": so.seed,
        "fail_rotor": None,
        "fail_at": so.failure_time,
        "fail_known": so.failure_known,
        "pos_tol": so.position_tolerance,
        "att_tol": units.degree(so.attitude_tolerance),
        "trajectory": None,
        "path": so.path,
        "radius": so.path_radius,
        "period": so.path_period,
        "tilt": units.degree(so.path_tilt),
        "mass_error": pl.mass_error,
        "inertia_error": pl.inertia_error,
        "cf_error": pl.cf_error,
        "kappa_error": pl.kappa_error,
        "axis_error": units.degree(pl.axis_error),
        "motor_tau": pl.motor_tau,
        "rate_limit": pl.rate_limit,
        "wind": tuple(float(v) for v in pl.wind),
        "gust": pl.gust,
        "gust_time": pl.gust_time,
        "drag": pl.drag_coefficient,
        # std on the measured [p (m), eta (deg), v (m/s), omega (deg/s)] components
        "state_noise": (
            float(pl.state_noise[0]),
            units.degree(pl.state_noise[1]),
            float(pl.state_noise[2]),
            units.degree(pl.state_noise[3]),
        ),
        "observer": so.observer_time,
        "controller": so.controller,
    }


CASE_DEFAULTS: dict = _defaults()
# Batch-file keys that differ from the case keys.
FILE_KEYS = {"platform": "platform_file"}
# Case keys naming files, relative to a batch file.
PATH_KEYS = ("platform_file", "trajectory")
CONTROLLERS = tuple(gtmr_core.SimulationOptions.limits()["controller"].choices)
# The columns of a trajectory file (docs/model.md 7.3): time [s], position [m], angles [deg].
TRAJECTORY_COLUMNS = ("time", "x", "y", "z", "phi", "theta", "psi")

STATE_UNITS = ["m"] * 3 + ["deg"] * 3 + ["m/s"] * 3 + ["deg/s"] * 3
WRENCH_COLUMNS = ["fx", "fy", "fz", "tx", "ty", "tz"]
WRENCH_UNITS = ["N"] * 3 + ["N m"] * 3


def _g(x: float, digits: int = 6) -> str:
    return f"{float(x) + 0.0:.{digits}g}"


TERMINAL_FACTOR = 10.0  # terminal weight = TERMINAL_FACTOR x the state weights given
MAX_STATE_WEIGHT = float(np.finfo(float).max) / TERMINAL_FACTOR


def physical_gtmr(
    n: int = 6,
    alpha: float = 0.0,
    beta: float = 0.0,
    *,
    arm_length: float = PHYSICAL["arm_length"],
    c_f: float = PHYSICAL["c_f"],
    kappa: float = PHYSICAL["kappa"],
    u_max: float | None = None,
    mass: float | None = None,
    thrust_to_weight: float | None = None,
    g: float = PHYSICAL["g"],
) -> gtmr_core.Platform:
    """The physical GTMR of docs/model.md section 8.1 (alpha, beta [rad], l [m], kappa [N m per
    unit input]). At most two of mass [kg], thrust_to_weight and u_max; the third follows from
    m g TWR = n c_f u_max, with m = 1.5 kg and TWR = 2 for those not given."""
    if mass is not None and thrust_to_weight is not None and u_max is not None:
        raise ValueError("--mass, --twr and --umax over-determine the platform; give at most two of them")
    derived = ""  # the quantity computed from the others, named in an error about it
    if u_max is None:
        mass = PHYSICAL["mass"] if mass is None else mass
        thrust_to_weight = PHYSICAL["thrust_to_weight"] if thrust_to_weight is None else thrust_to_weight
        u_max = mass * g * thrust_to_weight / (n * c_f)
        derived = (
            f"u_max = m g TWR / (n c_f) = {u_max:g} from m = {mass:g} kg (--mass) "
            f"and TWR = {thrust_to_weight:g} (--twr)"
        )
    elif mass is None:
        ratio = PHYSICAL["thrust_to_weight"] if thrust_to_weight is None else thrust_to_weight
        mass = n * c_f * u_max / (g * ratio)
        derived = f"mass = n c_f u_max / (g TWR) = {mass:g} kg from u_max = {u_max:g} (--umax) and TWR = {ratio:g} (--twr)"
    try:
        return gtmr_core.make_gtmr(
            n, alpha, beta, arm_length=arm_length, c_f=c_f, kappa=kappa, u_max=u_max, mass=mass, g=g
        )
    except ValueError as e:
        about = str(e).split(" = ")[0]
        if derived and about in ("u_max", "mass", "force scale max c_f u_max"):
            raise ValueError(f"{derived}: {e}") from None
        raise


def build_platform(case: Mapping[str, Any]) -> gtmr_core.Platform:
    """The platform of a case: its platform file, or the physical GTMR (physical_gtmr)."""
    c = {**CASE_DEFAULTS, **case}
    if c["platform_file"] is not None:
        if c["rotors"] is not None:
            raise ValueError("--platform and --rotors are mutually exclusive; give one of them")
        if c["umax"] is not None:
            raise ValueError("--umax applies to --rotors platforms; a platform file sets u_max per rotor")
        try:
            p = io.load_platform(c["platform_file"], mass=c["mass"], thrust_to_weight=c["twr"])
            gtmr_core.check_analysis_rotors(p.n, c["platform_file"])  # before the run (docs/model.md 8.3)
            return p
        except ValueError as e:
            raise ValueError(f"--platform {e}") from None
    n = c["rotors"] if c["rotors"] is not None else PHYSICAL["rotors"]
    return physical_gtmr(
        n,
        math.radians(c["alpha"]),
        math.radians(c["beta"]),
        arm_length=c["arm"],
        c_f=c["cf"],
        kappa=c["kappa"],
        u_max=c["umax"],
        mass=c["mass"],
        thrust_to_weight=c["twr"],
        g=PHYSICAL["g"],
    )


def build_options(case: Mapping[str, Any], platform: gtmr_core.Platform) -> gtmr_core.SimulationOptions:
    """The SimulationOptions of a case (its units converted to SI and radians), validated for
    the platform (ValueError naming the option)."""
    c = {**CASE_DEFAULTS, **case}
    nm = gtmr_core.NmpcOptions()
    nm.model = int(c["model"])
    nm.horizon = c["horizon"]
    nm.dt = c["dt"]
    nm.sqp_iterations = c["sqp_iterations"]
    nm.zero_moment_tolerance = c["eps"]
    nm.soft_constraints = not c["hard"]
    nm.terminal_constraint = c["terminal_constraint"]
    nm.input_weight = c["r_input"]
    w = np.array(nm.state_weight)
    for key, sl in (
        ("q_pos", slice(0, 3)),
        ("q_att", slice(3, 6)),
        ("q_vel", slice(6, 9)),
        ("q_rate", slice(9, 12)),
    ):
        if c[key] is not None:
            if not c[key] <= MAX_STATE_WEIGHT:  # the terminal weight, 10 times it, must be finite
                flag = "--" + key.replace("_", "-")
                raise ValueError(
                    f"{flag} {c[key]:g}: expected a weight <= {MAX_STATE_WEIGHT:g} "
                    f"(the terminal weight is {TERMINAL_FACTOR:g} times it and must be finite)"
                )
            w[sl] = c[key]
    if any(c[k] is not None for k in ("q_pos", "q_att", "q_vel", "q_rate")):
        nm.state_weight = w
        nm.terminal_weight = TERMINAL_FACTOR * w
    o = gtmr_core.SimulationOptions()
    o.nmpc = nm
    o.position_reference = np.array(c["pos"], dtype=float)
    o.attitude_reference = np.radians([c["phi"], c["theta"], c["psi"]])
    o.duration = c["duration"]
    o.plant_substeps = c["substeps"]
    o.force_noise = c["noise"]
    o.torque_noise = c["noise_torque"]
    o.seed = c["seed"]
    if c["fail_rotor"] is not None:
        if not 1 <= c["fail_rotor"] <= platform.n:
            raise ValueError(
                f"--fail-rotor {c['fail_rotor']}: out of range; expected a rotor number in 1..{platform.n}"
            )
        o.failed_rotor = c["fail_rotor"] - 1
        o.failure_time = c["fail_at"]
        o.failure_known = c["fail_known"]
    o.position_tolerance = c["pos_tol"]
    o.attitude_tolerance = math.radians(c["att_tol"])
    o.path = c["path"]
    o.path_radius = c["radius"]
    o.path_period = c["period"]
    o.path_tilt = math.radians(c["tilt"])
    if c["trajectory"] is not None:
        if c["path"] != "none":
            raise ValueError("--trajectory and --path are mutually exclusive; give one of them")
        try:
            o.reference = read_trajectory(c["trajectory"], nm.dt)
        except OSError as e:  # missing, unreadable: the file and the system's words, no errno
            raise ValueError(f"--trajectory {c['trajectory']}: {e.strerror or e}") from None
        except ValueError as e:
            raise ValueError(f"--trajectory {e}") from None
    pl = gtmr_core.PlantOptions()
    for key in ("mass_error", "inertia_error", "cf_error", "kappa_error", "motor_tau", "rate_limit", "gust"):
        setattr(pl, key, c[key])
    pl.axis_error = math.radians(c["axis_error"])
    pl.wind = np.array(c["wind"], dtype=float)
    pl.gust_time = c["gust_time"]
    pl.drag_coefficient = c["drag"]
    sn = np.array(c["state_noise"], dtype=float)
    pl.state_noise = [sn[0], math.radians(sn[1]), sn[2], math.radians(sn[3])]
    o.plant = pl
    o.observer_time = c["observer"]
    o.controller = c["controller"]
    try:
        o.validate(platform)
    except ValueError as e:
        field, sep, rest = str(e).partition(" = ")
        if sep and field == "controller":  # the geometric controller's rank condition
            raise ValueError(f"--controller {rest}") from None
        if c["trajectory"] is not None and str(e).startswith("reference row"):  # [rad], row k at t = k dt
            raise ValueError(f"--trajectory {c['trajectory']}: interpolated {e}") from None
        raise
    return o


def read_trajectory(path: str | Path, dt: float) -> np.ndarray:
    """A trajectory file as the reference table of docs/model.md 7.3 sampled every dt [s]:
    (rows, 15) [p (m), eta (rad), v (m/s), a (m/s^2), eta_dot (rad/s)] (gtmr_core.REFERENCE_NAMES).
    The file is a CSV (``#`` comment lines allowed, as ``gtmr simulate --out`` writes) or a
    NetCDF/zarr dataset with the columns TRAJECTORY_COLUMNS: time [s] strictly increasing,
    position [m], Euler angles [deg]. Its first time is the start of the run; position and
    (unwrapped) angles are interpolated with a not-a-knot cubic spline (scipy CubicSpline),
    whose derivatives are the velocity, acceleration and Euler rates. ValueError naming the
    file and the column."""
    from scipy.interpolate import CubicSpline

    p = Path(path)
    if io.dataset_format(p) == "CSV":
        import pandas as pd

        try:
            frame = pd.read_csv(p, comment="#", skipinitialspace=True)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as e:
            raise ValueError(f"{p}: not a CSV table ({' '.join(str(e).split())})") from None
        columns = {k: frame[k].to_numpy() for k in TRAJECTORY_COLUMNS if k in frame}
    else:
        ds = io.open_dataset(p)
        columns = {k: ds[k].values for k in TRAJECTORY_COLUMNS if k in ds.variables}
    for k in TRAJECTORY_COLUMNS:
        if k not in columns:
            raise ValueError(
                f"{p}: missing column '{k}'; expected {', '.join(TRAJECTORY_COLUMNS)} (s, m, deg)"
            )
        try:
            columns[k] = np.asarray(columns[k], dtype=float).ravel()
        except ValueError:
            raise ValueError(f"{p}: column '{k}' is not numeric") from None
        if not np.all(np.isfinite(columns[k])):
            raise ValueError(f"{p}: column '{k}' has a value that is not a finite number")
    t = columns["time"]
    if len(t) < 2:
        raise ValueError(f"{p}: {len(t)} row(s); expected at least 2 (time, x, y, z, phi, theta, psi)")
    if not np.all(np.diff(t) > 0):
        raise ValueError(f"{p}: column 'time' is not strictly increasing")
    t = t - t[0]
    if t[-1] / dt > 1e7:
        raise ValueError(f"{p}: {t[-1]:g} s spans more than 1e7 control steps of {dt:g} s")
    pos = np.column_stack([columns[k] for k in ("x", "y", "z")])
    eta = np.unwrap(np.radians(np.column_stack([columns[k] for k in ("phi", "theta", "psi")])), axis=0)
    tk = dt * np.arange(math.floor(t[-1] / dt + 1e-9) + 1)
    sp, se = CubicSpline(t, pos, axis=0), CubicSpline(t, eta, axis=0)
    return np.column_stack([sp(tk), se(tk), sp(tk, 1), sp(tk, 2), se(tk, 1)])


def steps(options: gtmr_core.SimulationOptions) -> int:
    """Control steps of a run."""
    return math.ceil(options.duration / options.nmpc.dt - 1e-9)


def static_prediction(
    platform: gtmr_core.Platform, attitude: Sequence[float], failed: int | None = None
) -> dict:
    """Whether an attitude [rad] is a static hover - f_h R^T e3 in the exact zero-moment polytope
    (docs/model.md sections 3.2, 4.4) - and the tilt limit toward its azimuth, with rotor
    `failed` (0-based) off. Angles in degrees: required_tilt, azimuth, tilt_limit (None without
    level hover); feasible None (and a note) when the analysis is unavailable."""
    fh = platform.mass * platform.g
    d = gtmr_core.euler_rotation(np.asarray(attitude, dtype=float)).T @ np.array([0.0, 0.0, 1.0])
    tilt = math.acos(max(-1.0, min(1.0, d[2])))
    azimuth = math.atan2(d[1], d[0])
    out: dict = {"required_tilt": math.degrees(tilt), "azimuth": math.degrees(azimuth)}
    try:
        z0 = gtmr_core.zero_moment_polytope(platform, [] if failed is None else [failed])
        # Flat Z0 (a segment for the planar hexarotor) are fine: contains() works on them.
        out["feasible"] = bool(z0.dimension >= 0 and z0.contains(fh * d, 1e-9 * fh))
        limit = gtmr_core.tilt_limit(z0, fh, azimuth)
        out["tilt_limit"] = None if math.isnan(limit) else abs(math.degrees(limit))
    except (ValueError, RuntimeError) as e:  # analysis unavailable for this platform
        out.update({"feasible": None, "tilt_limit": None, "note": str(e)})
    return out


PATH_PREDICTION_SAMPLES = 20000  # at most this many reference rows are checked, evenly spaced


def path_prediction(platform: gtmr_core.Platform, options: gtmr_core.SimulationOptions) -> dict:
    """Whether a moving reference can be flown without moment (docs/model.md 7.3): at every
    reference row over the run (at most PATH_PREDICTION_SAMPLES, evenly spaced) the body force
    m R^T (a + g e3) must lie in the exact zero-moment polytope Z0. Returns feasible (None when
    Z0 is unavailable, with a note), infeasible_fraction, the largest required tilt [deg] and
    first_infeasible_time [s] (None when feasible)."""
    rows = steps(options)
    picks = np.unique(np.linspace(0, rows - 1, min(rows, PATH_PREDICTION_SAMPLES)).round().astype(int))
    ref = np.vstack([gtmr_core.reference_rows(options, int(k), 1) for k in picks])
    m, g = platform.mass, platform.g
    forces = []
    for r in ref:
        world = m * (r[9:12] + np.array([0.0, 0.0, g]))
        forces.append(gtmr_core.euler_rotation(r[3:6]).T @ world)
    forces = np.array(forces)
    tilt = np.degrees(np.arccos(np.clip(forces[:, 2] / np.linalg.norm(forces, axis=1), -1.0, 1.0)))
    out: dict = {"required_tilt_max": float(tilt.max())}
    try:
        z0 = gtmr_core.zero_moment_polytope(platform, [])
        inside = np.array([z0.dimension >= 0 and z0.contains(f, 1e-9 * m * g) for f in forces])
    except (ValueError, RuntimeError) as e:
        return {
            **out,
            "feasible": None,
            "infeasible_fraction": None,
            "first_infeasible_time": None,
            "note": str(e),
        }
    bad = np.flatnonzero(~inside)
    out.update(
        {
            "feasible": bool(bad.size == 0),
            "infeasible_fraction": float(bad.size / len(picks)),
            "first_infeasible_time": None if bad.size == 0 else float(picks[bad[0]] * options.nmpc.dt),
        }
    )
    return out


def summary(
    result: gtmr_core.SimulationResult, platform: gtmr_core.Platform, options: gtmr_core.SimulationOptions
) -> dict:
    """The run summary in file units (deg, ms), as ``gtmr simulate --json`` prints it: final
    errors, reached, the run metrics (RMS and max tracking errors, saturation, energy, peak
    |M u|, solver times; docs/model.md 7.7), HPIPM status counts and the static prediction for
    the reference's attitude (and, after a failure, for the attitude flown then; along a
    moving reference, path_prediction)."""
    s = result.summary
    st = np.array(result.status)
    counts = {gtmr_core.qp_status_name(int(k)): int((st == k).sum()) for k in np.unique(st)}
    moving = gtmr_core.moving_reference(options)
    pred = static_prediction(platform, gtmr_core.reference_rows(options, 0, 1)[0, 3:6])
    if options.failed_rotor >= 0:
        pred["after_failure"] = static_prediction(
            platform, np.array(s.attitude_reference), options.failed_rotor
        )
    out = {
        "controller": options.controller,
        "steps": s.steps,
        "duration": s.steps * options.nmpc.dt,
        "failed": s.failed,
        "message": s.message,
        "failure_status": gtmr_core.qp_status_name(s.failure_status) if s.failed else None,
        "final_position": np.array(result.final_state[:3]),
        "final_attitude": np.degrees(result.final_state[3:6]),
        "final_position_error": s.final_position_error,
        "final_attitude_error": math.degrees(s.final_attitude_error),
        "reached": s.reached,
        "attitude_reference": np.degrees(s.attitude_reference),
        "retargeted": s.retargeted,
        "saturation_fraction": s.saturation_fraction,
        "peak_moment": s.peak_moment,
        "peak_zero_moment_residual": s.peak_zero_moment_residual,
        "solve_time_median_ms": 1e3 * s.solve_time_median,
        "solve_time_p99_ms": 1e3 * s.solve_time_p99,
        "solve_time_max_ms": 1e3 * s.solve_time_max,
        "position_error_rms": s.position_error_rms,
        "position_error_max": s.position_error_max,
        "attitude_error_rms": math.degrees(s.attitude_error_rms),
        "attitude_error_max": math.degrees(s.attitude_error_max),
        "saturation_time": s.saturation_time,
        "energy": s.energy,
        "qp_status_counts": counts,
        "static_prediction": pred,
    }
    if moving:
        out["path_prediction"] = path_prediction(platform, options)
    return out


def case_label(case: Mapping[str, Any], platform: gtmr_core.Platform) -> str:
    """The platform of a case in a few words."""
    c = {**CASE_DEFAULTS, **case}
    if c["platform_file"]:
        return f"{c['platform_file']} ({platform.n} rotors)"
    return (
        f"{platform.n} rotors, alpha {_g(c['alpha'])} deg, beta {_g(c['beta'])} deg, arm {_g(c['arm'])} m, "
        f"kappa {_g(c['kappa'])}"
    )


def series(
    result: gtmr_core.SimulationResult, attrs: Mapping[str, Any] | None = None, *, moving: bool = False
) -> Any:
    """The time series of a run as an xarray Dataset over ``time`` [s], in file units
    (docs/model.md section 11): states (angles in deg, body rates in deg/s), inputs u1..un as
    produced, the body wrench, |M u|, solver time [ms], HPIPM status and iterations; with
    `moving` (a path or trajectory) also the reference x_ref .. psi_ref."""
    import xarray as xr

    st = np.array(result.states, dtype=float)
    st[:, 3:6] = np.degrees(st[:, 3:6])
    st[:, 9:12] = np.degrees(st[:, 9:12])
    data: dict = {}
    what = "state (position/velocity world frame, Euler angles ZYX, body rates)"
    for i, (c, u) in enumerate(zip(gtmr_core.STATE_NAMES, STATE_UNITS)):
        data[c] = ("time", st[:, i], {"units": u, "long_name": what})
    inputs = np.array(result.inputs)
    for i in range(inputs.shape[1]):
        data[f"u{i + 1}"] = (
            "time",
            inputs[:, i],
            {
                "units": "unit input",
                "long_name": f"input of rotor {i + 1} as produced (after saturation/failure)",
            },
        )
    wrench = np.array(result.wrench)
    for i, (c, u) in enumerate(zip(WRENCH_COLUMNS, WRENCH_UNITS)):
        data[c] = ("time", wrench[:, i], {"units": u, "long_name": "body wrench W u"})
    ref = np.array(result.reference, dtype=float)
    if moving:
        for i, (c, u) in enumerate(zip(gtmr_core.STATE_NAMES[:6], STATE_UNITS[:6])):
            values = np.degrees(ref[:, i]) if i >= 3 else ref[:, i]
            data[f"{c}_ref"] = ("time", values, {"units": u, "long_name": "reference in force"})
    data["moment_norm"] = ("time", np.array(result.moment_norm), {"units": "N m", "long_name": "|M u|"})
    data["solve_time"] = (
        "time",
        1e3 * np.array(result.solve_time),
        {"units": "ms", "long_name": "NMPC prepare + feedback"},
    )
    data["status"] = (
        "time",
        np.array(result.status),
        {
            "units": "1",
            "long_name": "HPIPM status (0 success, 1 max_iter, 2 min_step, 3 nan_sol, 4 incons_eq)",
        },
    )
    data["qp_iterations"] = (
        "time",
        np.array(result.qp_iterations),
        {"units": "1", "long_name": "HPIPM iterations"},
    )
    ds = xr.Dataset(
        data, coords={"time": ("time", np.array(result.time), {"units": "s", "long_name": "time"})}
    )
    ds.attrs = io.netcdf_attrs(
        {
            "title": "gtmr simulate: time series",
            "source": f"gtmr {gtmr_core.__version__} simulate",
            **(attrs or {}),
        }
    )
    return ds


def batch_row(
    case: Mapping[str, Any],
    platform: gtmr_core.Platform,
    options: gtmr_core.SimulationOptions,
    result: gtmr_core.SimulationResult,
) -> dict:
    """One row of a batch table (case units: deg, ms, m)."""
    c = {**CASE_DEFAULTS, **case}
    d = summary(result, platform, options)
    pr = d["static_prediction"]
    return {
        "name": c.get("name"),
        "rotors": platform.n,
        "alpha": None if c["platform_file"] else c["alpha"],
        "beta": None if c["platform_file"] else c["beta"],
        "model": options.nmpc.model,
        "phi": c["phi"],
        "theta": c["theta"],
        "psi": c["psi"],
        "x_ref": c["pos"][0],
        "y_ref": c["pos"][1],
        "z_ref": c["pos"][2],
        "noise": c["noise"],
        "fail_rotor": c["fail_rotor"],
        "controller": options.controller,
        "path": "file" if c["trajectory"] else c["path"],
        "duration": c["duration"],
        "reached": d["reached"],
        "failed": d["failed"],
        "failure_status": d["failure_status"] or "",
        "final_position_error": d["final_position_error"],
        "final_attitude_error": d["final_attitude_error"],
        "final_phi": d["final_attitude"][0],
        "final_theta": d["final_attitude"][1],
        "saturation_fraction": d["saturation_fraction"],
        "peak_moment": d["peak_moment"],
        "solve_time_median_ms": d["solve_time_median_ms"],
        "solve_time_p99_ms": d["solve_time_p99_ms"],
        "position_error_rms": d["position_error_rms"],
        "position_error_max": d["position_error_max"],
        "attitude_error_rms": d["attitude_error_rms"],
        "attitude_error_max": d["attitude_error_max"],
        "saturation_time": d["saturation_time"],
        "energy": d["energy"],
        "static_feasible": pr.get("feasible"),
        "static_tilt_limit": pr.get("tilt_limit"),
        "path_feasible": d.get("path_prediction", {}).get("feasible"),
    }


# Units of the batch table's columns (docs/model.md section 11: angles in deg, times in ms).
ROW_UNITS = {
    "rotors": "1",
    "alpha": "deg",
    "beta": "deg",
    "model": "1",
    "phi": "deg",
    "theta": "deg",
    "psi": "deg",
    "x_ref": "m",
    "y_ref": "m",
    "z_ref": "m",
    "noise": "N",
    "fail_rotor": "1",
    "duration": "s",
    "reached": "1",
    "failed": "1",
    "final_position_error": "m",
    "final_attitude_error": "deg",
    "final_phi": "deg",
    "final_theta": "deg",
    "saturation_fraction": "1",
    "peak_moment": "N m",
    "solve_time_median_ms": "ms",
    "solve_time_p99_ms": "ms",
    "position_error_rms": "m",
    "position_error_max": "m",
    "attitude_error_rms": "deg",
    "attitude_error_max": "deg",
    "saturation_time": "s",
    "energy": "unit input s",
    "static_feasible": "1",
    "static_tilt_limit": "deg",
    "path_feasible": "1",
}


def batch_table(rows: Sequence[Mapping[str, Any]], attrs: Mapping[str, Any] | None = None) -> Any:
    """Batch rows as an xarray Dataset over ``name`` (the case names): flags as int8 0/1
    (float with NaN where one is unknown), numbers as float (NaN for None), text as strings."""
    import xarray as xr

    names = [str(r["name"]) for r in rows]
    data = {}
    for k in list(rows[0]) if rows else []:
        if k == "name":
            continue
        vals = [r[k] for r in rows]
        a = {"units": ROW_UNITS[k]} if k in ROW_UNITS else {}
        if all(isinstance(v, (bool, np.bool_)) for v in vals):
            data[k] = (
                "name",
                np.array(vals, dtype=np.int8),
                {**a, "flag_values": np.array([0, 1], np.int8), "flag_meanings": "no yes"},
            )
        elif all(isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_)) for v in vals):
            data[k] = ("name", np.array(vals, dtype=np.int64), a)
        elif all(v is None or isinstance(v, (bool, int, float, np.integer, np.floating)) for v in vals):
            data[k] = ("name", np.array([np.nan if v is None else float(v) for v in vals]), a)
        else:
            data[k] = ("name", np.array(["" if v is None else str(v) for v in vals], dtype=object), a)
    ds = xr.Dataset(data, coords={"name": ("name", np.array(names, dtype=object), {"long_name": "case"})})
    ds.attrs = io.netcdf_attrs(
        {
            "title": "gtmr simulate --batch: one row per case",
            "source": f"gtmr {gtmr_core.__version__} simulate --batch",
            **(attrs or {}),
        }
    )
    return ds


def _check_value(key: str, value: Any, where: str) -> Any:
    """The default conversion of a batch-file value: the type of the option (numbers, integers,
    flags, a 3-vector); ranges are checked when the case is built."""
    default = CASE_DEFAULTS[key]
    if key in ("platform_file", "trajectory", "model", "path", "controller"):
        return str(value)
    if isinstance(default, bool) or key in ("hard", "terminal_constraint", "fail_known"):
        if not isinstance(value, bool):
            raise ValueError(f"{where}: {key} = {value!r}: expected true or false")
        return value
    if isinstance(default, tuple):  # pos, wind, state_noise
        size = len(default)
        if not (
            isinstance(value, list)
            and len(value) == size
            and all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in value)
        ):
            raise ValueError(f"{where}: {key} = {value!r}: expected a list of {size} numbers")
        return tuple(float(v) for v in value)
    integer = key in ("rotors", "horizon", "sqp_iterations", "substeps", "seed", "fail_rotor")
    if (
        isinstance(value, bool)
        or not isinstance(value, (int, float))
        or (integer and not isinstance(value, int))
    ):
        raise ValueError(f"{where}: {key} = {value!r}: expected {'an integer' if integer else 'a number'}")
    if not math.isfinite(value):
        raise ValueError(f"{where}: {key} = {value!r}: expected a finite number")
    return int(value) if integer else float(value)


Convert = Callable[[str, Any, str], Any]


def load_batch(
    path: str | Path,
    base: Mapping[str, Any] | None = None,
    overrides: Mapping[str, Any] | None = None,
    convert: Convert | None = None,
) -> list:
    """The ``[[cases]]`` of a batch file, each merged over ``[defaults]`` and `base` (default
    CASE_DEFAULTS); `overrides` win over the file. Keys are the options of gtmr simulate
    (``platform`` for the platform file, relative to the batch file). convert(key, value,
    where) checks each value (default: its type). Every case has a unique name (default
    ``caseN``). ValueError naming the file, the case and the key."""
    doc = io.read_toml(path)
    extra = sorted(set(doc) - {"defaults", "cases"})
    if extra:
        raise ValueError(f"{path}: unknown top-level key '{extra[0]}'; expected [defaults] and [[cases]]")
    check = convert or _check_value

    def parse(table: Any, where: str) -> dict:
        if not isinstance(table, dict):
            raise ValueError(f"{where}: expected a table")  # noqa: TRY004 - bad file content
        out = {}
        for k, v in table.items():
            if k == "name" and where != f"{path}: [defaults]":
                out[k] = str(v)
                continue
            key = k.replace("-", "_")
            key = FILE_KEYS.get(key, key)
            if key not in CASE_DEFAULTS:
                raise ValueError(
                    f"{where}: unknown key '{k}'; expected option names such as phi, alpha, pos, model"
                )
            if key in PATH_KEYS:
                out[key] = str(Path(path).parent / str(v)) if not Path(str(v)).is_absolute() else str(v)
            else:
                out[key] = check(key, v, where)
        return out

    defaults = parse(doc.get("defaults", {}), f"{path}: [defaults]")
    cases = doc.get("cases")
    if not isinstance(cases, list) or not cases:
        raise ValueError(f"{path}: missing [[cases]]: expected at least one case")
    out = []
    for i, table in enumerate(cases, start=1):
        c = {
            **CASE_DEFAULTS,
            **(base or {}),
            **defaults,
            **parse(table, f"{path}: case {i}"),
            **(overrides or {}),
        }
        c.setdefault("name", f"case{i}")
        out.append(c)
    names = [c["name"] for c in out]
    if len(set(names)) != len(names):
        raise ValueError(f"{path}: case names must be unique")
    return out


def check_cases(cases: Sequence[Mapping[str, Any]]) -> None:
    """Build every case's platform and options before the first run, so that a bad case stops a
    batch before anything is written; ValueError naming the case."""
    for c in cases:
        try:
            build_options(c, build_platform(c))
        except ValueError as e:
            raise ValueError(f"case '{c.get('name')}': {e}") from None


@dataclasses.dataclass
class CaseRun:
    """A case flown: its platform, options and result."""

    case: dict
    platform: gtmr_core.Platform
    options: gtmr_core.SimulationOptions
    result: gtmr_core.SimulationResult

    def summary(self) -> dict:
        return summary(self.result, self.platform, self.options)

    def label(self) -> str:
        return case_label(self.case, self.platform)


def run_case(case: Mapping[str, Any], progress: Callable[[int, int], Any] | None = None) -> CaseRun:
    """Fly one case (gtmr_core.simulate releases the GIL; progress(done, total) every 100 steps)."""
    c = {**CASE_DEFAULTS, **case}
    p = build_platform(c)
    o = build_options(c, p)
    return CaseRun(c, p, o, gtmr_core.simulate(p, o, progress))


def compare(case: Mapping[str, Any], progress: Callable[[int, int], Any] | None = None) -> dict:
    """Fly one case with every controller (CONTROLLERS: the NMPC and the geometric baseline) on
    the same plant, reference and seed: controller name -> CaseRun. Both cases are built
    before either flies (a ValueError stops it before any work); progress(done, total) counts
    the steps of all runs."""
    cases = {name: {**CASE_DEFAULTS, **case, "controller": name} for name in CONTROLLERS}
    built = {name: (build_platform(c), c) for name, c in cases.items()}
    options = {}
    for name, (p, c) in built.items():
        try:
            options[name] = build_options(c, p)
        except ValueError as e:
            raise ValueError(f"--compare: {e}") from None
    runs = {}
    for i, (name, (p, c)) in enumerate(built.items()):

        def step(done: int, total: int, before: int = i) -> Any:  # one count over every run
            return None if progress is None else progress(before * total + done, len(built) * total)

        runs[name] = CaseRun(c, p, options[name], gtmr_core.simulate(p, options[name], step))
    return runs


def file_stem(name: str) -> str:
    """The stem of a case's files in run_batch's directories: letters, digits, '-', '_' and '.'
    kept, anything else (a path separator, a space) '_', and no leading '.' (a hidden file)."""
    stem = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name)
    return "_" + stem[1:] if stem.startswith(".") else stem or "_"


def check_file_stems(cases: Sequence[Mapping[str, Any]]) -> None:
    """ValueError when two cases would write the same files (names 'a/b' and 'a_b')."""
    seen: dict = {}
    for c in cases:
        name = str(c.get("name"))
        stem = file_stem(name)
        if stem in seen:
            raise ValueError(
                f"cases '{seen[stem]}' and '{name}' would both write the files {stem}.*; rename one"
            )
        seen[stem] = name


def run_batch(
    cases: Sequence[Mapping[str, Any]],
    *,
    plot_dir: str | Path | None = None,
    series_dir: str | Path | None = None,
    progress: Callable[[int, int], Any] | None = None,
    outputs: io.StagedOutputs | None = None,
) -> list:
    """Fly every case (all checked first: check_cases, check_file_stems); one figure per case in
    `plot_dir` (plot.trajectory, PNG) and one time-series CSV in `series_dir` (both created if
    missing), written together when every case has flown (staged in `outputs` if given, to be
    committed with the caller's other outputs). progress(cases done, total) after each.
    Returns the batch rows (batch_row)."""
    check_cases(cases)
    if plot_dir is not None or series_dir is not None:
        check_file_stems(cases)
    rows = []
    with io.staged_into(outputs) as staged:
        for d in (plot_dir, series_dir):
            if d is not None:
                staged.mkdir(d)
        for k, c in enumerate(cases, start=1):
            try:
                run = run_case(c)
            except ValueError as e:
                raise ValueError(f"case '{c.get('name')}': {e}") from None
            rows.append(batch_row(run.case, run.platform, run.options, run.result))
            name = str(run.case.get("name"))
            if plot_dir is not None:
                from gtmr_core import plot

                figure = plot.trajectory(
                    run.result, platform=run.platform, options=run.options, title=f"{name}: {run.label()}"
                )
                plot.save(figure, Path(plot_dir) / f"{file_stem(name)}.png", staged)
            if series_dir is not None:
                path = Path(series_dir) / f"{file_stem(name)}.csv"
                io.write_dataset(
                    path,
                    series(run.result, {"case": name}, moving=gtmr_core.moving_reference(run.options)),
                    staged,
                )
            if progress is not None:
                progress(k, len(cases))
            _hold.point("case")
    return rows
