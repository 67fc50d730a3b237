"""``gtmr simulate``: fly a platform with the NMPC in closed loop (docs/model.md sections 6-7),
or a batch of cases (``--batch FILE.toml``). The cases, their summary, the static prediction
and the batch runner are gtmr_core.simulation's; this module parses the options and prints.

Units on the command line and in files: degrees for angles, deg/s for angular rates,
metres, seconds; solver times in milliseconds (docs/model.md section 11).
"""

from __future__ import annotations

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
    ROTORS,
    CheckedFloat,
    StrictIntRange,
    core_range,
    with_options,
)
from gtmr_cli.outputs import dataset_output, figure_output, output_directory
from gtmr_cli.progress import ProgressBar
from gtmr_cli.report_format import dumps, fmt, summary_text

# Option ranges from the core's limit tables (SI units; the tolerances' lower bounds hold
# in degrees too).
NMPC = gtmr_core.NmpcOptions.limits()
SIM = gtmr_core.SimulationOptions.limits()
PROGRESS_STEPS = 2500  # runs longer than this many control steps (about a second) show a progress bar
OUTPUTS = ("batch", "out", "plot", "plot_dir", "series_dir", "quiet", "as_json")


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
        raise ValueError(f"{where}: {flag.lstrip('-')} = {e.message}") from None


def run_batch(
    path: str,
    overrides: dict,
    params: dict,
    out: str | None,
    plot_dir: str | None,
    series_dir: str | None,
    quiet: bool,
    as_json: bool,
) -> bool:
    """Run a batch file and print its table; True when the solver failed in any case."""
    if out is not None:
        dataset_output(out)
    for d, opt in ((plot_dir, "--plot-dir"), (series_dir, "--series-dir")):
        if d is not None:
            output_directory(d, opt)
    with naming("--batch"):
        cases = simulation.load_batch(
            path, overrides=overrides, convert=lambda key, v, where: _convert(params[key], v, where)
        )
    bar = ProgressBar(len(cases), "simulating", quiet, show_eta=False)
    # The table, figures and series are written together once every case has flown.
    with io.staged_outputs() as staged:
        try:
            rows = simulation.run_batch(
                cases, plot_dir=plot_dir, series_dir=series_dir, progress=bar, outputs=staged
            )
        finally:
            bar.close()
        if out is not None:
            io.write_dataset(out, simulation.batch_table(rows, {"batch": str(path)}), staged)
    failed = any(r["failed"] for r in rows)
    if as_json:
        click.echo(dumps(rows))
        return failed
    click.echo(
        f"{'case':<14} {'model':>5} {'reached':>7} {'pos err [m]':>11} {'att err [deg]':>13} "
        f"{'final phi':>9} {'sat %':>6} {'static':>9} {'median [ms]':>11}"
    )
    for r in rows:
        static = "-" if r["static_feasible"] is None else ("feasible" if r["static_feasible"] else "no")
        reached = ("yes" if r["reached"] else "no") + ("*" if r["failed"] else "")
        click.echo(
            f"{r['name']:<14} {r['model']:>5} {reached:>7} {fmt(r['final_position_error'], 3):>11} "
            f"{fmt(r['final_attitude_error'], 3):>13} {fmt(r['final_phi'], 3):>9} "
            f"{fmt(100 * r['saturation_fraction'], 3):>6} {static:>9} {fmt(r['solve_time_median_ms'], 3):>11}"
        )
    if failed:
        click.echo("* the solver failed during the run (see failure_status)")
    return failed


EPILOG = """\b
Examples:
  gtmr simulate --phi -15 --alpha 33 --beta 2 --plot fig4_4.png
  gtmr simulate --pos 0.2 0 0 --alpha 40 --beta 2 --model 2 --out run.nc
  gtmr simulate --phi -15 --alpha 33 --beta 2 --noise 1 --seed 7
  gtmr simulate --alpha 20 --beta 2 --fail-rotor 1 --fail-at 1 --fail-known --duration 6
  gtmr simulate --batch examples/thesis_chapter4.toml --out chapter4.csv --plot-dir figures/
"""
P = simulation.PHYSICAL


def case(flag: str, kind: click.ParamType | None, text: str, **kw: Any) -> tuple[tuple[str, ...], dict]:
    """An option of a simulation case, its default the case default of the same name."""
    name = flag.split("/")[0].lstrip("-").replace("-", "_")
    extra = {"type": kind} if kind is not None else {}
    return (flag,), {**extra, "default": D[name], "show_default": True, "help": text, **kw}


def plain(*flags: str, **kw: Any) -> tuple[tuple[str, ...], dict]:
    return flags, kw


OPTIONS = [
    plain(
        "--platform",
        "platform_file",
        type=click.Path(dir_okay=False),
        help="Platform file (gtmr or PX4 TOML).",
    ),
    plain("--rotors", "-n", type=ROTORS, help=f"GTMR rotor count n [default: {P['rotors']}]."),
    case("--alpha", ANGLE, "Sideways tilt alpha [deg]."),
    case("--beta", ANGLE, "Inward/outward tilt beta [deg]."),
    case("--arm", NONNEGATIVE, "Arm length l [m]."),
    case("--cf", POSITIVE, "Thrust coefficient c_f."),
    case("--kappa", NONNEGATIVE, "Drag coefficient kappa (kappa/c_f [m])."),
    plain("--umax", type=POSITIVE, help="Input bound u_max [default: m g TWR / (n c_f)]."),
    plain("--twr", type=POSITIVE, help=f"Thrust-to-weight ratio [default: {P['thrust_to_weight']:g}]."),
    plain("--mass", type=POSITIVE, help=f"Mass [kg] [default: {P['mass']:g}]."),
    case("--phi", CheckedFloat(-89.0, 89.0), "Roll reference [deg]."),
    case("--theta", CheckedFloat(-89.0, 89.0), "Pitch reference [deg]."),
    case("--psi", ANGLE, "Yaw reference [deg]."),
    case("--pos", FINITE, "Position reference [m] (world frame, z up).", nargs=3, metavar="X Y Z"),
    case("--model", click.Choice(["1", "2"]), "1: input u, soft |A^T u| <= eps; 2: u = T u~, u~_A = 0."),
    case("--horizon", core_range(NMPC["horizon"]), "Horizon N (intervals)."),
    case("--dt", core_range(NMPC["dt"]), "Control period and interval length [s]."),
    case("--duration", core_range(SIM["duration"]), "Simulated time [s]."),
    case("--sqp-iterations", core_range(NMPC["sqp_iterations"]), "SQP iterations per step (1: RTI)."),
    case(
        "--eps", core_range(NMPC["zero_moment_tolerance"]), "Model 1 tolerance |A^T u| <= eps [unit input]."
    ),
    case("--hard", None, "Make the soft constraints hard (no slacks).", is_flag=True, show_default=False),
    case(
        "--terminal-constraint",
        None,
        "Hard terminal box around the reference.",
        is_flag=True,
        show_default=False,
    ),
    plain("--q-pos", type=NONNEGATIVE, help="Position weight [default: 20, 20, 40]."),
    plain("--q-att", type=NONNEGATIVE, help="Euler-angle weight [default: 20]."),
    plain("--q-vel", type=NONNEGATIVE, help="Velocity weight [default: 2]."),
    plain("--q-rate", type=NONNEGATIVE, help="Euler-rate weight [default: 0.5]."),
    case("--r-input", core_range(NMPC["input_weight"]), "Weight on u - u_hover."),
    case("--substeps", core_range(SIM["plant_substeps"]), "Plant RK4 steps per control period."),
    case("--noise", core_range(SIM["force_noise"]), "Std of the random force on each world axis [N]."),
    case(
        "--noise-torque", core_range(SIM["torque_noise"]), "Std of the random torque on each body axis [N m]."
    ),
    case("--seed", StrictIntRange(0, 2**63 - 1), "Noise seed."),
    plain(
        "--fail-rotor",
        type=StrictIntRange(1, gtmr_core.MAX_ROTORS),
        help="Rotor (1..n) that fails in flight.",
    ),
    case("--fail-at", core_range(SIM["failure_time"]), "Failure time [s]."),
    case("--fail-known/--fail-unknown", None, "Whether the controller is told of the failure."),
    case("--pos-tol", core_range(SIM["position_tolerance"]), "'Reached' position tolerance [m]."),
    case("--att-tol", core_range(SIM["attitude_tolerance"]), "'Reached' attitude tolerance [deg]."),
    plain(
        "--out",
        type=click.Path(dir_okay=False),
        help="Time series (batch: a row per case): .csv, .nc, .zarr.",
    ),
    plain("--plot", type=click.Path(dir_okay=False), help="Figure: 3-D path, positions, angles, inputs."),
    plain("--batch", type=click.Path(dir_okay=False), help="TOML file of cases ([[cases]])."),
    plain("--plot-dir", type=click.Path(file_okay=False), help="Batch: a figure per case in this directory."),
    plain("--series-dir", type=click.Path(file_okay=False), help="Batch: a time-series CSV per case here."),
    plain("--json", "as_json", is_flag=True, help="Print the summary as JSON (degrees, milliseconds)."),
    plain("--quiet", "-q", is_flag=True, help="No progress bar."),
]


@click.command(epilog=EPILOG)
@with_options(OPTIONS)
@click.pass_context
def simulate(
    ctx: click.Context,
    batch: str | None,
    out: str | None,
    plot: str | None,
    plot_dir: str | None,
    series_dir: str | None,
    as_json: bool,
    quiet: bool,
    **case: Any,
) -> None:
    """Fly the platform with the NMPC (CasADi model, HPIPM real-time iteration) in closed
    loop: from level hover at the origin to the position and attitude reference, with
    optional noise and a rotor failure. Prints a summary; --out writes the time series,
    --plot the figure. Physical defaults: 6 rotors, l = 0.25 m, m = 1.5 kg, kappa/c_f =
    0.016 m, TWR 2, c_f = 1 (u in newtons), J = diag(0.029, 0.029, 0.055) kg m^2.
    Exit code 1 when the solver failed during the run (in any case of a batch)."""
    params = {p.name: p for p in ctx.command.params if p.name not in OUTPUTS}
    if batch is not None:
        if plot is not None:
            raise UserError("--plot draws one run; with --batch use --plot-dir DIR")
        # Options given explicitly on the command line override the batch file.
        explicit = {
            k: v for k, v in case.items() if ctx.get_parameter_source(k) != click.core.ParameterSource.DEFAULT
        }
        if run_batch(batch, explicit, params, out, plot_dir, series_dir, quiet, as_json):
            ctx.exit(1)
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
    attrs = {
        "platform": label,
        "model": o.nmpc.model,
        "horizon": o.nmpc.horizon,
        "dt": o.nmpc.dt,
        "position_reference_m": list(o.position_reference),
        "attitude_reference_deg": list(np.degrees(o.attitude_reference)),
        "noise_N": o.force_noise,
        "seed": o.seed,
        "failed": d["failed"],
        "message": d["message"],
        "reached": d["reached"],
    }
    with io.staged_outputs() as staged:  # the series and the figure together
        if out is not None:
            io.write_dataset(out, simulation.series(result, attrs), staged)
        if plot is not None:
            from gtmr_core import plot as figures

            title = f"{label}; Model {o.nmpc.model}"
            figures.save(figures.trajectory(result, platform=p, options=o, title=title), plot, staged)
    click.echo(dumps(d) if as_json else summary_text(d, p, o, label))
    if d["failed"]:
        ctx.exit(1)
