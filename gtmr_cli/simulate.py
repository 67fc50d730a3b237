"""``gtmr simulate``: fly a platform with the NMPC in closed loop (docs/model.md sections 6-7),
or a batch of cases (``--batch FILE.toml``). The cases, their summary, the static prediction
and the batch runner are gtmr_core.simulation's; this module parses the options and prints.

Units on the command line and in files: degrees for angles, deg/s for angular rates,
metres, seconds; solver times in milliseconds (docs/model.md section 11).
"""

from __future__ import annotations

import math
from typing import Any

import click
import gtmr_core
import numpy as np
from gtmr_core import io, simulation
from gtmr_core.simulation import CASE_DEFAULTS as D

from gtmr_cli.errors import UserError, naming
from gtmr_cli.options import (
    ANGLE,
    FINITE,
    NONNEGATIVE,
    POSITIVE,
    CheckedFloat,
    core_range,
    dataset_output,
    figure_output,
    output_directory,
)
from gtmr_cli.progress import ProgressBar
from gtmr_cli.report_format import dumps, fmt, fmt_vec

# Option ranges from the core's limit tables (SI units; the tolerances' lower bounds hold
# in degrees too).
NMPC = gtmr_core.NmpcOptions.limits()
SIM = gtmr_core.SimulationOptions.limits()
PROGRESS_STEPS = 2500  # runs longer than this many control steps (about a second) show a progress bar
OUTPUTS = ("batch", "out", "plot", "plot_dir", "series_dir", "quiet", "as_json")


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


def run_batch(path: str, overrides: dict, params: dict, out: str | None, plot_dir: str | None,
              series_dir: str | None, quiet: bool, as_json: bool) -> None:
    if out is not None:
        dataset_output(out)
    for d, opt in ((plot_dir, "--plot-dir"), (series_dir, "--series-dir")):
        if d is not None:
            output_directory(d, opt)
    with naming("--batch"):
        cases = simulation.load_batch(path, overrides=overrides,
                                      convert=lambda key, v, where: _convert(params[key], v, where))
    bar = ProgressBar(len(cases), "simulating", quiet, show_eta=False)
    try:
        rows = simulation.run_batch(cases, plot_dir=plot_dir, series_dir=series_dir, progress=bar)
    finally:
        bar.close()
    if out is not None:
        io.write_dataset(out, simulation.batch_table(rows, {"batch": str(path)}))
    if as_json:
        click.echo(dumps(rows))
        return
    click.echo(f"{'case':<14} {'model':>5} {'reached':>7} {'pos err [m]':>11} {'att err [deg]':>13} "
               f"{'final phi':>9} {'sat %':>6} {'static':>9} {'median [ms]':>11}")
    for r in rows:
        static = "-" if r["static_feasible"] is None else ("feasible" if r["static_feasible"] else "no")
        reached = ("yes" if r["reached"] else "no") + ("*" if r["failed"] else "")
        click.echo(f"{r['name']:<14} {r['model']:>5} {reached:>7} {fmt(r['final_position_error'], 3):>11} "
                   f"{fmt(r['final_attitude_error'], 3):>13} {fmt(r['final_phi'], 3):>9} "
                   f"{fmt(100 * r['saturation_fraction'], 3):>6} {static:>9} {fmt(r['solve_time_median_ms'], 3):>11}")
    if any(r["failed"] for r in rows):
        click.echo("* the solver failed during the run (see failure_status)")


EPILOG = """\b
Examples:
  gtmr simulate --phi -15 --alpha 33 --beta 2 --plot fig4_4.png
  gtmr simulate --pos 0.2 0 0 --alpha 40 --beta 2 --model 2 --out run.nc
  gtmr simulate --phi -15 --alpha 33 --beta 2 --noise 1 --seed 7
  gtmr simulate --alpha 20 --beta 2 --fail-rotor 1 --fail-at 1 --fail-known --duration 6
  gtmr simulate --batch examples/thesis_chapter4.toml --out chapter4.csv --plot-dir figures/
"""
P = simulation.PHYSICAL


@click.command(epilog=EPILOG)
@click.option("--platform", "platform_file", type=click.Path(dir_okay=False),
              help="Platform file (gtmr or PX4 TOML) instead of the GTMR parameters.")
@click.option("--rotors", "-n", type=click.IntRange(1, 64), default=None,
              help=f"GTMR rotor count n [default: {P['rotors']}].")
@click.option("--alpha", type=ANGLE, default=D["alpha"], show_default=True, help="Sideways tilt alpha [deg].")
@click.option("--beta", type=ANGLE, default=D["beta"], show_default=True, help="Inward/outward tilt beta [deg].")
@click.option("--arm", type=NONNEGATIVE, default=D["arm"], show_default=True, help="Arm length l [m].")
@click.option("--cf", type=POSITIVE, default=D["cf"], show_default=True, help="Thrust coefficient c_f.")
@click.option("--kappa", type=NONNEGATIVE, default=D["kappa"], show_default=True,
              help="Drag coefficient kappa (kappa/c_f [m]).")
@click.option("--umax", type=POSITIVE, default=None, help="Input bound u_max [default: m g TWR / (n c_f)].")
@click.option("--twr", type=POSITIVE, default=None, help=f"Thrust-to-weight ratio [default: {P['thrust_to_weight']:g}].")
@click.option("--mass", type=POSITIVE, default=None, help=f"Mass [kg] [default: {P['mass']:g}].")
@click.option("--phi", type=CheckedFloat(-89.0, 89.0), default=D["phi"], show_default=True, help="Roll reference [deg].")
@click.option("--theta", type=CheckedFloat(-89.0, 89.0), default=D["theta"], show_default=True,
              help="Pitch reference [deg].")
@click.option("--psi", type=ANGLE, default=D["psi"], show_default=True, help="Yaw reference [deg].")
@click.option("--pos", type=FINITE, nargs=3, default=D["pos"], show_default=True, metavar="X Y Z",
              help="Position reference [m] (world frame, z up).")
@click.option("--model", type=click.Choice(["1", "2"]), default=D["model"], show_default=True,
              help="1: input u, hard bounds, soft |A^T u| <= eps; 2: u = T u~ with u~_A = 0 (zero moment).")
@click.option("--horizon", type=core_range(NMPC["horizon"]), default=D["horizon"], show_default=True,
              help="Horizon N (intervals).")
@click.option("--dt", type=core_range(NMPC["dt"]), default=D["dt"], show_default=True, help="Control period and interval length [s].")
@click.option("--duration", type=core_range(SIM["duration"]), default=D["duration"], show_default=True, help="Simulated time [s].")
@click.option("--sqp-iterations", type=core_range(NMPC["sqp_iterations"]), default=D["sqp_iterations"], show_default=True,
              help="Gauss-Newton SQP iterations per step (1 = real-time iteration).")
@click.option("--eps", type=core_range(NMPC["zero_moment_tolerance"]), default=D["eps"], show_default=True,
              help="Model 1 zero-moment tolerance |A^T u| <= eps [unit input].")
@click.option("--hard", is_flag=True, default=D["hard"], help="Make the soft constraints hard (no slacks).")
@click.option("--terminal-constraint", is_flag=True, default=D["terminal_constraint"],
              help="Hard terminal box around the reference.")
@click.option("--q-pos", type=NONNEGATIVE, default=None, help="Position weight [default: 20, 20, 40].")
@click.option("--q-att", type=NONNEGATIVE, default=None, help="Euler-angle weight [default: 20].")
@click.option("--q-vel", type=NONNEGATIVE, default=None, help="Velocity weight [default: 2].")
@click.option("--q-rate", type=NONNEGATIVE, default=None, help="Euler-rate weight [default: 0.5].")
@click.option("--r-input", type=core_range(NMPC["input_weight"]), default=D["r_input"], show_default=True, help="Weight on u - u_hover.")
@click.option("--substeps", type=core_range(SIM["plant_substeps"]), default=D["substeps"], show_default=True,
              help="Plant RK4 steps per control period.")
@click.option("--noise", type=core_range(SIM["force_noise"]), default=D["noise"], show_default=True,
              help="Std of the random force on each world axis, drawn every step [N].")
@click.option("--noise-torque", type=core_range(SIM["torque_noise"]), default=D["noise_torque"], show_default=True,
              help="Std of the random torque on each body axis [N m].")
@click.option("--seed", type=click.IntRange(0, 2**63 - 1), default=D["seed"], show_default=True, help="Noise seed.")
@click.option("--fail-rotor", type=click.IntRange(1, 64), default=None, help="Rotor (1..n) that fails in flight.")
@click.option("--fail-at", type=core_range(SIM["failure_time"]), default=D["fail_at"], show_default=True,
              help="Failure time [s].")
@click.option("--fail-known/--fail-unknown", default=D["fail_known"], show_default=True,
              help="Whether the controller is told of the failure.")
@click.option("--pos-tol", type=core_range(SIM["position_tolerance"]), default=D["pos_tol"], show_default=True,
              help="'Reached' position tolerance [m].")
@click.option("--att-tol", type=core_range(SIM["attitude_tolerance"]), default=D["att_tol"], show_default=True,
              help="'Reached' attitude tolerance [deg].")
@click.option("--out", type=click.Path(dir_okay=False), default=None,
              help="Time series (batch: one row per case) as .csv, .nc or .zarr.")
@click.option("--plot", type=click.Path(dir_okay=False), default=None,
              help="Figure: 3-D path, positions, angles, inputs (.png, .svg, .pdf, .jpg).")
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
    params = {p.name: p for p in ctx.command.params if p.name not in OUTPUTS}
    if batch is not None:
        if plot is not None:
            raise UserError("--plot draws one run; with --batch use --plot-dir DIR")
        # Options given explicitly on the command line override the batch file.
        explicit = {k: v for k, v in case.items()
                    if ctx.get_parameter_source(k) != click.core.ParameterSource.DEFAULT}
        run_batch(batch, explicit, params, out, plot_dir, series_dir, quiet, as_json)
        return
    for opt, val in (("--plot-dir", plot_dir), ("--series-dir", series_dir)):
        if val is not None:
            raise UserError(f"{opt} applies to --batch runs; use --out and --plot for one run")
    if out is not None:
        dataset_output(out)
    if plot is not None:
        figure_output(plot, "--plot")
    p = simulation.build_platform(case)
    o = simulation.build_options(case, p)
    steps = simulation.steps(o)
    bar = ProgressBar(steps, "simulating", quiet or steps <= PROGRESS_STEPS, show_eta=False)
    try:
        result = gtmr_core.simulate(p, o, None if bar.quiet else bar)
    finally:
        bar.close()
    d = simulation.summary(result, p, o)
    label = simulation.case_label(case, p)
    attrs = {"platform": label, "model": o.nmpc.model, "horizon": o.nmpc.horizon, "dt": o.nmpc.dt,
             "position_reference_m": list(o.position_reference),
             "attitude_reference_deg": list(np.degrees(o.attitude_reference)),
             "noise_N": o.force_noise, "seed": o.seed, "failed": d["failed"], "message": d["message"],
             "reached": d["reached"]}
    if out is not None:
        io.write_dataset(out, simulation.series(result, attrs))
    if plot is not None:
        from gtmr_core import plot as figures

        figures.save(figures.trajectory(result, platform=p, options=o, title=f"{label}; Model {o.nmpc.model}"), plot)
    click.echo(dumps(d) if as_json else summary_text(d, p, o, label))
    if d["failed"]:
        ctx.exit(1)
