"""``gtmr simulate``: fly a platform with the NMPC in closed loop (MODEL.md sections 6-8).

One run prints a summary (final errors, whether the reference was reached, input
saturation, peak |M u|, solver time, HPIPM status, the static prediction for the same
reference) and optionally writes the time series (CSV or NetCDF) and the thesis's
four-panel figure. ``--batch FILE.toml`` runs a list of cases and writes one row per case.

Units on the command line and in files: degrees for angles, deg/s for angular rates,
metres, seconds; solver times in milliseconds.
"""

from __future__ import annotations

import json
import math
import os
import sys
from pathlib import Path
from typing import Any

import click
import gtmr_core
import numpy as np

from gtmr_cli import __version__
from gtmr_cli.atomic import atomic_file, check_output_target
from gtmr_cli.errors import UserError
from gtmr_cli.options import ANGLE, FINITE, NONNEGATIVE, POSITIVE, CheckedFloat
from gtmr_cli.platform_io import load_platform, platform_from_options, read_toml
from gtmr_cli.report_format import dumps, fmt

# Physical defaults of MODEL.md section 8; c_f = 1, so u is the thrust in newtons and
# u_max = m g TWR / n.
DEFAULT_ROTORS = 6
DEFAULT_ARM = 0.25     # m
DEFAULT_MASS = 1.5     # kg
DEFAULT_TWR = 2.0
DEFAULT_KAPPA = 0.016  # m (kappa / c_f with c_f = 1)
DEFAULT_CF = 1.0
G = 9.81

DURATION = CheckedFloat(0.0, 3600.0, lo_open=True)
STEP = CheckedFloat(0.0, 1.0, lo_open=True)
TOLERANCE = CheckedFloat(0.0, None, lo_open=True)

STATE_COLUMNS = ["x", "y", "z", "phi", "theta", "psi", "vx", "vy", "vz", "wx", "wy", "wz"]
STATE_UNITS = ["m"] * 3 + ["deg"] * 3 + ["m/s"] * 3 + ["deg/s"] * 3
WRENCH_COLUMNS = ["fx", "fy", "fz", "tx", "ty", "tz"]
WRENCH_UNITS = ["N"] * 3 + ["N m"] * 3


# --------------------------------------------------------------------------------------------
# Files


def _table_format(path: str, option: str) -> str:
    check_output_target(path, option)
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        return "csv"
    if suffix in (".nc", ".nc4", ".netcdf"):
        return "netcdf"
    raise UserError(f"{option} {path}: unknown file type '{suffix}'; expected .csv or .nc")


def _figure_format(path: str, option: str) -> None:
    check_output_target(path, option)
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in ("png", "pdf", "svg", "jpg", "jpeg"):
        raise UserError(f"{option} {path}: unknown image type '.{suffix}'; expected .png, .pdf, .svg or .jpg")


def _output_directory(path: str, option: str) -> Path:
    """Check a directory that a batch writes into before any work: it may be missing (the run
    creates it, as --plots of gtmr sweep does), but its parent must exist and be writable, and
    it must not be a file."""
    d = check_output_target(path, option, directory_ok=True)
    if d.exists() and not d.is_dir():
        raise UserError(f"{option} {d}: exists and is not a directory")
    if d.is_dir() and not os.access(d, os.W_OK):
        raise UserError(f"{option} {d}: directory is not writable")
    return d


def series_columns(result: gtmr_core.SimulationResult) -> dict:
    """The time series in file units: name -> (values, unit, description)."""
    st = np.array(result.states, dtype=float)
    st[:, 3:6] = np.degrees(st[:, 3:6])
    st[:, 9:12] = np.degrees(st[:, 9:12])
    cols: dict = {"time": (np.array(result.time), "s", "time")}
    for i, (c, u) in enumerate(zip(STATE_COLUMNS, STATE_UNITS)):
        cols[c] = (st[:, i], u, "state (position/velocity world frame, Euler angles ZYX, body rates)")
    U = np.array(result.inputs)
    for i in range(U.shape[1]):
        cols[f"u{i + 1}"] = (U[:, i], "unit input", f"input of rotor {i + 1} as produced (after saturation/failure)")
    W = np.array(result.wrench)
    for i, (c, u) in enumerate(zip(WRENCH_COLUMNS, WRENCH_UNITS)):
        cols[c] = (W[:, i], u, "body wrench W u")
    cols["moment_norm"] = (np.array(result.moment_norm), "N m", "|M u|")
    cols["solve_time"] = (1e3 * np.array(result.solve_time), "ms", "NMPC prepare + feedback")
    cols["status"] = (np.array(result.status), "1", "HPIPM status (0 success, 1 max_iter, 2 min_step, 3 nan_sol)")
    cols["qp_iterations"] = (np.array(result.qp_iterations), "1", "HPIPM iterations")
    return cols


def write_series(path: str, result: gtmr_core.SimulationResult, attrs: dict) -> None:
    """The time series as CSV (units in a comment header) or NetCDF (units attributes)."""
    kind = _table_format(path, "--out")
    cols = series_columns(result)
    with atomic_file(path) as tmp:
        if kind == "csv":
            with open(tmp, "w", encoding="utf-8") as fh:
                fh.write(f"# gtmr {__version__} simulate; {json.dumps(attrs, allow_nan=False, default=str)}\n")
                fh.write("# units: " + ", ".join(f"{k} [{v[1]}]" for k, v in cols.items()) + "\n")
                fh.write(",".join(cols) + "\n")
                data = [v[0] for v in cols.values()]
                ints = {"status", "qp_iterations"}
                fh.writelines(",".join(str(int(d[r])) if k in ints else repr(float(d[r]))
                                       for k, d in zip(cols, data)) + "\n" for r in range(len(result.time)))
        else:
            import xarray as xr

            ds = xr.Dataset(coords={"time": ("time", cols["time"][0], {"units": "s"})})
            for k, (v, unit, desc) in cols.items():
                if k != "time":
                    ds[k] = ("time", v, {"units": unit, "long_name": desc})
            ds.attrs["source"] = f"gtmr {__version__} simulate"
            for k, v in attrs.items():  # NetCDF attributes: numbers and strings only
                ds.attrs[k] = int(v) if isinstance(v, bool) else v if isinstance(v, (str, int, float)) else \
                    json.dumps(v, default=str)
            ds.to_netcdf(tmp)


def write_table(path: str, rows: list) -> None:
    """Batch results, one row per case (CSV or NetCDF with a `case` dimension)."""
    kind = _table_format(path, "--out")
    keys = list(rows[0]) if rows else []
    with atomic_file(path) as tmp:
        if kind == "csv":
            import csv

            with open(tmp, "w", encoding="utf-8", newline="") as fh:
                fh.write(f"# gtmr {__version__} simulate --batch; angles in deg, times in ms, errors in m and deg\n")
                w = csv.DictWriter(fh, fieldnames=keys)
                w.writeheader()
                for r in rows:
                    w.writerow({k: ("" if v is None else v) for k, v in r.items()})
        else:
            import xarray as xr

            ds = xr.Dataset(coords={"case": ("case", np.arange(len(rows)))})
            for k in keys:
                vals = [r[k] for r in rows]
                if all(isinstance(v, (bool, np.bool_)) for v in vals):
                    ds[k] = ("case", np.array(vals, dtype=np.int8), {"units": "1", "flag_values": "0 1"})
                elif all(isinstance(v, (int, float, np.integer, np.floating)) or v is None for v in vals):
                    ds[k] = ("case", np.array([np.nan if v is None else v for v in vals], dtype=float))
                else:
                    ds[k] = ("case", np.array(["" if v is None else str(v) for v in vals], dtype=object))
            ds.attrs["source"] = f"gtmr {__version__} simulate --batch"
            ds.to_netcdf(tmp)


def write_plot(path: str, result: gtmr_core.SimulationResult, platform: gtmr_core.Platform, title: str,
               pos_ref: np.ndarray, att_ref_deg: np.ndarray) -> None:
    """The four panels of thesis figures 4.3-4.15: 3-D path, positions, angles, inputs."""
    _figure_format(path, "--plot")
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = np.array(result.time)
    X = np.array(result.states)
    U = np.array(result.inputs)
    fig = plt.figure(figsize=(11, 8))
    ax = fig.add_subplot(2, 2, 1, projection="3d")
    ax.plot(X[:, 0], X[:, 1], X[:, 2], lw=1.5)
    ax.scatter(*X[0, :3], color="k", s=15, label="start")
    ax.scatter(*pos_ref, color="r", marker="x", s=40, label="reference")
    # At least 0.1 m per axis, so that rounding-level motion does not fill the box.
    for setter, col in ((ax.set_xlim, 0), (ax.set_ylim, 1), (ax.set_zlim, 2)):
        lo, hi = min(X[:, col].min(), pos_ref[col]), max(X[:, col].max(), pos_ref[col])
        mid, half = 0.5 * (lo + hi), max(0.5 * (hi - lo), 0.05) * 1.05
        setter(mid - half, mid + half)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_zlabel("z [m]")
    ax.set_title("(a) 3-D position trajectory")
    ax.legend(loc="upper left", fontsize=8)
    panels = [
        (2, "(b) position", X[:, :3], ["x", "y", "z"], "[m]", pos_ref),
        (3, "(c) angles", np.degrees(X[:, 3:6]), ["phi", "theta", "psi"], "[deg]", att_ref_deg),
    ]
    for idx, name, data, labels, unit, ref in panels:
        a = fig.add_subplot(2, 2, idx)
        for i, lab in enumerate(labels):
            line, = a.plot(t, data[:, i], label=lab)
            a.axhline(ref[i], color=line.get_color(), ls=":", lw=0.8)
        a.set_xlabel("t [s]")
        a.set_ylabel(unit)
        a.set_title(name)
        a.legend(fontsize=8)
        a.grid(alpha=0.3)
    a = fig.add_subplot(2, 2, 4)
    for i in range(U.shape[1]):
        a.plot(t, U[:, i], label=f"u{i + 1}", lw=1)
    a.axhline(float(np.max(platform.u_max)), color="k", ls="--", lw=0.8, label="u_max")
    a.set_xlabel("t [s]")
    a.set_ylabel("[unit input]")
    a.set_title("(d) inputs")
    a.legend(fontsize=7, ncol=2)
    a.grid(alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    with atomic_file(path) as tmp:
        fig.savefig(tmp, dpi=120)
    plt.close(fig)


# --------------------------------------------------------------------------------------------
# Cases


CASE_DEFAULTS: dict = {
    "platform_file": None, "rotors": None, "alpha": 0.0, "beta": 0.0, "arm": DEFAULT_ARM, "cf": DEFAULT_CF,
    "kappa": DEFAULT_KAPPA, "umax": None, "twr": None, "mass": None,
    "phi": 0.0, "theta": 0.0, "psi": 0.0, "pos": (0.0, 0.0, 0.0),
    "model": "1", "horizon": 20, "dt": 0.02, "duration": 5.0, "sqp_iterations": 1, "eps": 0.1, "hard": False,
    "terminal_constraint": False, "q_pos": None, "q_att": None, "q_vel": None, "q_rate": None, "r_input": 0.5,
    "substeps": 4, "noise": 0.0, "noise_torque": 0.0, "seed": 0, "fail_rotor": None, "fail_at": 0.0,
    "fail_known": False, "pos_tol": 0.05, "att_tol": 2.0,
}


def build_platform(c: dict) -> gtmr_core.Platform:
    """The platform of a case, with the physical defaults of MODEL.md section 8."""
    if c["platform_file"] is not None:
        if c["rotors"] is not None:
            raise UserError("--platform and --rotors are mutually exclusive; give one of them")
        if c["umax"] is not None:
            raise UserError("--umax applies to --rotors platforms; a platform file sets u_max per rotor")
        return load_platform(c["platform_file"], mass=c["mass"], twr=c["twr"])
    n = c["rotors"] if c["rotors"] is not None else DEFAULT_ROTORS
    given = [k for k in ("mass", "twr", "umax") if c[k] is not None]
    if len(given) == 3:
        raise UserError("--mass, --twr and --umax over-determine the platform; give at most two of them")
    mass, twr, umax, cf = c["mass"], c["twr"], c["umax"], c["cf"]
    if umax is None:
        mass = DEFAULT_MASS if mass is None else mass
        twr = DEFAULT_TWR if twr is None else twr
        umax = mass * G * twr / (n * cf)
    elif mass is None:
        mass = n * cf * umax / (G * (DEFAULT_TWR if twr is None else twr))
    return platform_from_options(None, n, c["alpha"], c["beta"], c["arm"], cf, c["kappa"], umax, None, mass, g=G)


def build_options(c: dict, p: gtmr_core.Platform) -> gtmr_core.SimulationOptions:
    """Simulation options of a case (CLI units converted to SI and radians)."""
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
    for key, sl in (("q_pos", slice(0, 3)), ("q_att", slice(3, 6)), ("q_vel", slice(6, 9)), ("q_rate", slice(9, 12))):
        if c[key] is not None:
            w[sl] = c[key]
    if any(c[k] is not None for k in ("q_pos", "q_att", "q_vel", "q_rate")):
        nm.state_weight = w
        nm.terminal_weight = 10.0 * w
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
        if not 1 <= c["fail_rotor"] <= p.n:
            raise UserError(f"--fail-rotor {c['fail_rotor']}: out of range; expected a rotor number in 1..{p.n}")
        o.failed_rotor = c["fail_rotor"] - 1
        o.failure_time = c["fail_at"]
        o.failure_known = c["fail_known"]
    o.position_tolerance = c["pos_tol"]
    o.attitude_tolerance = math.radians(c["att_tol"])
    try:
        o.validate(p)
    except ValueError as e:
        raise UserError(str(e)) from None
    return o


def static_prediction(p: gtmr_core.Platform, eta_ref: np.ndarray, failed: int | None = None) -> dict:
    """Whether the reference attitude is a static hover (f_h R_ref^T e3 in Z0) and the tilt
    limit toward its azimuth, from the exact zero-moment polytope (MODEL.md section 4)."""
    fh = p.mass * p.g
    d = gtmr_core.euler_rotation(eta_ref).T @ np.array([0.0, 0.0, 1.0])
    tilt = math.acos(max(-1.0, min(1.0, d[2])))
    azimuth = math.atan2(d[1], d[0])
    out: dict = {"required_tilt": math.degrees(tilt), "azimuth": math.degrees(azimuth)}
    try:
        z0 = gtmr_core.zero_moment_polytope(p, [] if failed is None else [failed])
        # Flat Z0 (a segment for the planar hexarotor) are fine: contains() works on them.
        out["feasible"] = bool(z0.dimension >= 0 and z0.contains(fh * d, 1e-9 * fh))
        limit = gtmr_core.tilt_limit(z0, fh, azimuth)
        out["tilt_limit"] = None if math.isnan(limit) else abs(math.degrees(limit))
    except (ValueError, RuntimeError) as e:  # analysis unavailable for this platform
        out.update({"feasible": None, "tilt_limit": None, "note": str(e)})
    return out


def summary_dict(result: gtmr_core.SimulationResult, p: gtmr_core.Platform, o: gtmr_core.SimulationOptions) -> dict:
    """The run summary in CLI units (deg, ms)."""
    s = result.summary
    st = np.array(result.status)
    counts = {gtmr_core.qp_status_name(int(k)): int((st == k).sum()) for k in np.unique(st)}
    pred = static_prediction(p, np.array(o.attitude_reference))
    if o.failed_rotor >= 0:
        pred["after_failure"] = static_prediction(p, np.array(s.attitude_reference), o.failed_rotor)
    return {
        "steps": s.steps,
        "duration": s.steps * o.nmpc.dt,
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
        "qp_status_counts": counts,
        "static_prediction": pred,
    }


def summary_text(d: dict, p: gtmr_core.Platform, o: gtmr_core.SimulationOptions, label: str) -> str:
    nm = o.nmpc
    lines = [
        f"gtmr simulate: {label}",
        (f"  platform   {p.n} rotors, mass {fmt(p.mass, 4)} kg, u_max {fmt(float(np.max(p.u_max)), 4)}, "
         f"thrust-to-weight {fmt(p.max_total_thrust / (p.mass * p.g), 4)}"),
        f"  controller Model {nm.model}, N = {nm.horizon}, dt = {fmt(nm.dt)} s, {nm.sqp_iterations} SQP iteration(s)"
        + (f", eps = {fmt(nm.zero_moment_tolerance)}" if nm.model == 1 else ""),
        (f"  reference  position {fmt_vec(o.position_reference)} m, attitude "
         f"{fmt_vec(np.degrees(o.attitude_reference))} deg"),
    ]
    if o.failed_rotor >= 0:
        lines.append(f"  failure    rotor {o.failed_rotor + 1} at t = {fmt(o.failure_time)} s, controller "
                     f"{'told' if o.failure_known else 'not told'}"
                     + (f"; attitude reference retargeted to {fmt_vec(d['attitude_reference'])} deg"
                        if d["retargeted"] else ""))
    lines += [
        "",
        f"  simulated               {fmt(d['duration'], 4)} s ({d['steps']} steps)"
        + (f" - STOPPED: {d['message']}" if d["failed"] else ""),
        f"  final position          {fmt_vec(d['final_position'])} m (error {fmt(d['final_position_error'], 4)} m)",
        f"  final attitude          {fmt_vec(d['final_attitude'])} deg (error {fmt(d['final_attitude_error'], 4)} deg)",
        (f"  reference reached       {'yes' if d['reached'] else 'no'} (within {fmt(o.position_tolerance)} m and "
         f"{fmt(math.degrees(o.attitude_tolerance))} deg over the last {fmt(o.settle_time)} s)"),
        f"  input saturation        {fmt(100 * d['saturation_fraction'], 3)} % of steps with a rotor at 0 or u_max",
        f"  peak |M u|              {fmt(d['peak_moment'], 4)} N m (peak |A^T u| {fmt(d['peak_zero_moment_residual'], 4)})",
        (f"  solver time             median {fmt(d['solve_time_median_ms'], 3)} ms, "
         f"p99 {fmt(d['solve_time_p99_ms'], 3)} ms, max {fmt(d['solve_time_max_ms'], 3)} ms"),
        "  HPIPM status            " + ", ".join(f"{k} {v}" for k, v in d["qp_status_counts"].items()),
    ]
    pr = d["static_prediction"]
    lines.append("  static prediction       " + prediction_text(pr))
    if "after_failure" in pr:
        lines.append("  after the failure       " + prediction_text(pr["after_failure"]))
    return "\n".join(lines)


def prediction_text(pr: dict) -> str:
    if pr.get("feasible") is None:
        return "unavailable" + (f" ({pr['note']})" if pr.get("note") else "")
    lim = "no level hover" if pr.get("tilt_limit") is None else f"tilt limit {fmt(pr['tilt_limit'], 4)} deg"
    return (f"{'feasible' if pr['feasible'] else 'NOT feasible'}: tilt {fmt(pr['required_tilt'], 4)} deg toward "
            f"azimuth {fmt(pr['azimuth'], 4)} deg; {lim} there (exact zero-moment polytope)")


def fmt_vec(v: Any) -> str:
    return "[" + ", ".join(fmt(float(x), 4) for x in np.asarray(v, dtype=float)) + "]"


def case_label(c: dict, p: gtmr_core.Platform) -> str:
    if c["platform_file"]:
        return f"{c['platform_file']} ({p.n} rotors)"
    return (f"{p.n} rotors, alpha {fmt(c['alpha'])} deg, beta {fmt(c['beta'])} deg, arm {fmt(c['arm'])} m, "
            f"kappa {fmt(c['kappa'])}")


# Runs longer than this many control steps (about a second of computing) show a progress bar.
PROGRESS_STEPS = 2500


def run_case(c: dict, quiet: bool = True) -> tuple:
    p = build_platform(c)
    o = build_options(c, p)
    steps = math.ceil(o.duration / o.nmpc.dt - 1e-9)
    bar = None
    if not quiet and steps > PROGRESS_STEPS:
        bar = click.progressbar(length=steps, label="simulating", file=sys.stderr, show_pos=True)

    def progress(done: int, total: int) -> None:
        bar.update(done - bar.pos)

    try:
        result = gtmr_core.simulate(p, o, progress if bar is not None else None)
    except ValueError as e:
        raise UserError(str(e)) from None
    finally:
        if bar is not None:
            bar.render_finish()
    return p, o, result


# --------------------------------------------------------------------------------------------
# Batch files


def _convert(param: click.Parameter, value: Any, where: str) -> Any:
    """A batch-file value through the same checks as the command-line option."""
    flag = f"--{param.name.replace('_', '-')}"
    try:
        if isinstance(param, click.Option) and param.is_flag:
            if not isinstance(value, bool):
                raise click.BadParameter(f"{value!r}: expected true or false")
            return value
        if param.nargs > 1:
            if not isinstance(value, list) or len(value) != param.nargs:
                raise click.BadParameter(f"{value!r}: expected a list of {param.nargs} numbers")
            return tuple(param.type.convert(v, param, None) for v in value)
        if isinstance(value, (bool, list, dict)):
            raise click.BadParameter(f"{value!r}: expected a single value")
        if isinstance(param.type, click.Choice):
            value = str(value)
        if isinstance(param.type, click.IntRange) and isinstance(value, float):
            raise click.BadParameter(f"{value!r}: expected an integer")
        return param.type.convert(value, param, None)
    except click.BadParameter as e:
        raise UserError(f"{where}: {flag.lstrip('-')} = {e.format_message()}") from None


def load_batch(path: str, base: dict, params: dict, overrides: dict | None = None) -> list:
    """[[cases]] of a batch file, each merged over [defaults] and `base`; `overrides`
    (options given on the command line) win over the file."""
    doc = read_toml(path, option="--batch")
    extra = sorted(set(doc) - {"defaults", "cases"})
    if extra:
        raise UserError(f"{path}: unknown top-level key '{extra[0]}'; expected [defaults] and [[cases]]")
    allowed = set(params) - {"batch", "out", "plot", "plot_dir", "series_dir", "quiet", "as_json"}
    name_of = {k: k for k in allowed}
    name_of["platform"] = "platform_file"

    def parse(table: Any, where: str) -> dict:
        if not isinstance(table, dict):
            raise UserError(f"{where}: expected a table")
        out = {}
        for k, v in table.items():
            if k == "name" and where != "[defaults]":
                out[k] = str(v)
                continue
            key = name_of.get(k.replace("-", "_"))
            if key is None:
                raise UserError(f"{where}: unknown key '{k}'; expected option names such as phi, alpha, pos, model")
            if key == "platform_file":
                out[key] = str(Path(path).parent / str(v)) if not Path(str(v)).is_absolute() else str(v)
            else:
                out[key] = _convert(params[key], v, where)
        return out

    defaults = parse(doc.get("defaults", {}), "[defaults]")
    cases = doc.get("cases")
    if not isinstance(cases, list) or not cases:
        raise UserError(f"{path}: missing [[cases]]: expected at least one case")
    out = []
    for i, table in enumerate(cases, start=1):
        c = {**base, **defaults, **parse(table, f"{path}: case {i}"), **(overrides or {})}
        c.setdefault("name", f"case{i}")
        out.append(c)
    return out


def batch_row(c: dict, p: gtmr_core.Platform, o: gtmr_core.SimulationOptions, r: gtmr_core.SimulationResult) -> dict:
    d = summary_dict(r, p, o)
    pr = d["static_prediction"]
    return {
        "name": c.get("name"),
        "rotors": p.n, "alpha": None if c["platform_file"] else c["alpha"],
        "beta": None if c["platform_file"] else c["beta"], "model": o.nmpc.model,
        "phi": c["phi"], "theta": c["theta"], "psi": c["psi"],
        "x_ref": c["pos"][0], "y_ref": c["pos"][1], "z_ref": c["pos"][2],
        "noise": c["noise"], "fail_rotor": c["fail_rotor"], "duration": c["duration"],
        "reached": d["reached"], "failed": d["failed"], "failure_status": d["failure_status"] or "",
        "final_position_error": d["final_position_error"], "final_attitude_error": d["final_attitude_error"],
        "final_phi": d["final_attitude"][0], "final_theta": d["final_attitude"][1],
        "saturation_fraction": d["saturation_fraction"], "peak_moment": d["peak_moment"],
        "solve_time_median_ms": d["solve_time_median_ms"], "solve_time_p99_ms": d["solve_time_p99_ms"],
        "static_feasible": pr.get("feasible"), "static_tilt_limit": pr.get("tilt_limit"),
    }


def run_batch(path: str, base: dict, overrides: dict, params: dict, out: str | None, plot_dir: str | None,
              series_dir: str | None, quiet: bool, as_json: bool) -> None:
    if out is not None:
        _table_format(out, "--out")
    dirs = [_output_directory(d, opt) for d, opt in ((plot_dir, "--plot-dir"), (series_dir, "--series-dir"))
            if d is not None]
    cases = load_batch(path, base, params, overrides)
    names = [c["name"] for c in cases]
    if len(set(names)) != len(names):
        raise UserError(f"{path}: case names must be unique")
    # Every case's platform and options before the first run, so a bad case creates nothing.
    for c in cases:
        try:
            build_options(c, build_platform(c))
        except UserError as e:
            raise UserError(f"case '{c['name']}': {e.format_message()}") from None
    for d in dirs:
        d.mkdir(exist_ok=True)
    rows = []
    bar = None if quiet else click.progressbar(length=len(cases), label="simulating", file=sys.stderr, show_pos=True)
    try:
        for c in cases:
            try:
                p, o, r = run_case(c)
            except UserError as e:
                raise UserError(f"case '{c['name']}': {e.format_message()}") from None
            rows.append(batch_row(c, p, o, r))
            safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in c["name"])
            if plot_dir is not None:
                write_plot(str(Path(plot_dir) / f"{safe}.png"), r, p, f"{c['name']}: {case_label(c, p)}",
                           np.array(o.position_reference), np.degrees(o.attitude_reference))
            if series_dir is not None:
                write_series(str(Path(series_dir) / f"{safe}.csv"), r, {"case": c["name"]})
            if bar is not None:
                bar.update(1)
    finally:
        if bar is not None:
            bar.render_finish()
    if out is not None:
        write_table(out, rows)
    if as_json:
        click.echo(dumps(rows))
        return
    click.echo(f"{'case':<14} {'model':>5} {'reached':>7} {'pos err [m]':>11} {'att err [deg]':>13} "
               f"{'final phi':>9} {'sat %':>6} {'static':>9} {'median [ms]':>11}")
    for r in rows:
        static = "-" if r["static_feasible"] is None else ("feasible" if r["static_feasible"] else "no")
        click.echo(f"{r['name']:<14} {r['model']:>5} {('yes' if r['reached'] else 'no') + ('*' if r['failed'] else ''):>7} "
                   f"{fmt(r['final_position_error'], 3):>11} {fmt(r['final_attitude_error'], 3):>13} "
                   f"{fmt(r['final_phi'], 3):>9} {fmt(100 * r['saturation_fraction'], 3):>6} {static:>9} "
                   f"{fmt(r['solve_time_median_ms'], 3):>11}")
    if any(r["failed"] for r in rows):
        click.echo("* the solver failed during the run (see failure_status)")


# --------------------------------------------------------------------------------------------
# The command


EPILOG = """\b
Examples:
  gtmr simulate --phi -15 --alpha 33 --beta 2 --plot fig4_4.png
  gtmr simulate --pos 0.2 0 0 --alpha 40 --beta 2 --model 2 --out run.nc
  gtmr simulate --phi -15 --alpha 33 --beta 2 --noise 1 --seed 7
  gtmr simulate --alpha 20 --beta 2 --fail-rotor 1 --fail-at 1 --fail-known --duration 6
  gtmr simulate --batch examples/thesis_chapter4.toml --out chapter4.csv --plot-dir figures/
"""


@click.command(epilog=EPILOG)
@click.option("--platform", "platform_file", type=click.Path(dir_okay=False),
              help="Platform file (gtmr or PX4 TOML) instead of the GTMR parameters.")
@click.option("--rotors", "-n", type=click.IntRange(1, 64), default=None, help="GTMR rotor count n [default: 6].")
@click.option("--alpha", type=ANGLE, default=0.0, show_default=True, help="Sideways tilt alpha [deg].")
@click.option("--beta", type=ANGLE, default=0.0, show_default=True, help="Inward/outward tilt beta [deg].")
@click.option("--arm", type=NONNEGATIVE, default=DEFAULT_ARM, show_default=True, help="Arm length l [m].")
@click.option("--cf", type=POSITIVE, default=DEFAULT_CF, show_default=True, help="Thrust coefficient c_f.")
@click.option("--kappa", type=NONNEGATIVE, default=DEFAULT_KAPPA, show_default=True,
              help="Drag coefficient kappa (kappa/c_f [m]).")
@click.option("--umax", type=POSITIVE, default=None, help="Input bound u_max [default: m g TWR / (n c_f)].")
@click.option("--twr", type=POSITIVE, default=None, help="Thrust-to-weight ratio [default: 2].")
@click.option("--mass", type=POSITIVE, default=None, help="Mass [kg] [default: 1.5].")
@click.option("--phi", type=CheckedFloat(-89.0, 89.0), default=0.0, show_default=True, help="Roll reference [deg].")
@click.option("--theta", type=CheckedFloat(-89.0, 89.0), default=0.0, show_default=True, help="Pitch reference [deg].")
@click.option("--psi", type=ANGLE, default=0.0, show_default=True, help="Yaw reference [deg].")
@click.option("--pos", type=FINITE, nargs=3, default=(0.0, 0.0, 0.0), show_default=True, metavar="X Y Z",
              help="Position reference [m] (world frame, z up).")
@click.option("--model", type=click.Choice(["1", "2"]), default="1", show_default=True,
              help="1: input u, hard bounds, soft |A^T u| <= eps; 2: u = T u~ with u~_A = 0 (zero moment).")
@click.option("--horizon", type=click.IntRange(1, 1000), default=20, show_default=True, help="Horizon N (intervals).")
@click.option("--dt", type=STEP, default=0.02, show_default=True, help="Control period and interval length [s].")
@click.option("--duration", type=DURATION, default=5.0, show_default=True, help="Simulated time [s].")
@click.option("--sqp-iterations", type=click.IntRange(1, 100), default=1, show_default=True,
              help="Gauss-Newton SQP iterations per step (1 = real-time iteration).")
@click.option("--eps", type=NONNEGATIVE, default=0.1, show_default=True,
              help="Model 1 zero-moment tolerance |A^T u| <= eps [unit input].")
@click.option("--hard", is_flag=True, help="Make the soft constraints hard (no slacks).")
@click.option("--terminal-constraint", is_flag=True, help="Hard terminal box around the reference.")
@click.option("--q-pos", type=NONNEGATIVE, default=None, help="Position weight [default: 20, 20, 40].")
@click.option("--q-att", type=NONNEGATIVE, default=None, help="Euler-angle weight [default: 20].")
@click.option("--q-vel", type=NONNEGATIVE, default=None, help="Velocity weight [default: 2].")
@click.option("--q-rate", type=NONNEGATIVE, default=None, help="Euler-rate weight [default: 0.5].")
@click.option("--r-input", type=POSITIVE, default=0.5, show_default=True, help="Weight on u - u_hover.")
@click.option("--substeps", type=click.IntRange(1, 1000), default=4, show_default=True,
              help="Plant RK4 steps per control period.")
@click.option("--noise", type=NONNEGATIVE, default=0.0, show_default=True,
              help="Std of the random force on each world axis, drawn every step [N].")
@click.option("--noise-torque", type=NONNEGATIVE, default=0.0, show_default=True,
              help="Std of the random torque on each body axis [N m].")
@click.option("--seed", type=click.IntRange(0, 2**63 - 1), default=0, show_default=True, help="Noise seed.")
@click.option("--fail-rotor", type=click.IntRange(1, 64), default=None, help="Rotor (1..n) that fails in flight.")
@click.option("--fail-at", type=CheckedFloat(0.0, None), default=0.0, show_default=True, help="Failure time [s].")
@click.option("--fail-known/--fail-unknown", default=False, show_default=True,
              help="Whether the controller is told of the failure.")
@click.option("--pos-tol", type=TOLERANCE, default=0.05, show_default=True, help="'Reached' position tolerance [m].")
@click.option("--att-tol", type=TOLERANCE, default=2.0, show_default=True, help="'Reached' attitude tolerance [deg].")
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="Time series (batch: one row per case) as .csv or .nc.")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Figure: 3-D path, positions, angles, inputs (.png, .pdf, .svg).")
@click.option("--batch", type=click.Path(dir_okay=False), default=None, help="TOML file of cases ([[cases]]).")
@click.option("--plot-dir", type=click.Path(file_okay=False), default=None,
              help="Batch: one figure per case in this directory (created if missing).")
@click.option("--series-dir", type=click.Path(file_okay=False), default=None,
              help="Batch: one time-series CSV per case in this directory (created if missing).")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON (degrees, milliseconds).")
@click.option("--quiet", "-q", is_flag=True, help="No progress bar.")
@click.pass_context
def simulate(ctx: click.Context, batch: str | None, out: str | None, plot: str | None,
             plot_dir: str | None, series_dir: str | None, as_json: bool, quiet: bool, **case: Any) -> None:
    """Fly the platform with the NMPC (CasADi model, HPIPM real-time iteration) in closed
    loop: from level hover at the origin to the position and attitude reference, with
    optional noise and a rotor failure. Prints a summary; --out writes the time series,
    --plot the figure. Physical defaults: 6 rotors, l = 0.25 m, m = 1.5 kg, kappa/c_f =
    0.016 m, TWR 2, c_f = 1 (u in newtons), J = diag(0.029, 0.029, 0.055) kg m^2.
    Exit code 1 when the solver failed during the run."""
    params = {p.name: p for p in ctx.command.params}
    if batch is not None:
        if plot is not None:
            raise UserError("--plot draws one run; with --batch use --plot-dir DIR")
        # Options given explicitly on the command line override the batch file.
        explicit = {k: v for k, v in case.items()
                    if ctx.get_parameter_source(k) != click.core.ParameterSource.DEFAULT}
        run_batch(batch, dict(CASE_DEFAULTS), explicit, params, out, plot_dir, series_dir, quiet, as_json)
        return
    for opt, val in (("--plot-dir", plot_dir), ("--series-dir", series_dir)):
        if val is not None:
            raise UserError(f"{opt} applies to --batch runs; use --out and --plot for one run")
    if out is not None:
        _table_format(out, "--out")
    if plot is not None:
        _figure_format(plot, "--plot")
    c = {**CASE_DEFAULTS, **case}
    p, o, result = run_case(c, quiet=quiet)
    d = summary_dict(result, p, o)
    attrs = {"platform": case_label(c, p), "model": o.nmpc.model, "horizon": o.nmpc.horizon, "dt": o.nmpc.dt,
             "position_reference_m": list(o.position_reference),
             "attitude_reference_deg": list(np.degrees(o.attitude_reference)),
             "noise_N": o.force_noise, "seed": o.seed, "failed": d["failed"], "message": d["message"],
             "reached": d["reached"]}
    if out is not None:
        write_series(out, result, attrs)
    if plot is not None:
        write_plot(plot, result, p, f"{case_label(c, p)}; Model {o.nmpc.model}",
                   np.array(o.position_reference), np.degrees(o.attitude_reference))
    if as_json:
        click.echo(dumps(d))
    else:
        click.echo(summary_text(d, p, o, case_label(c, p)))
    if d["failed"]:
        ctx.exit(1)

