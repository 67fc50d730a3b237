"""``gtmr optimize``: the (alpha, beta) that maximises a metric under design constraints
(gtmr_core.study.optimize); this module parses the options and prints the result."""

from __future__ import annotations

import math

import click
import gtmr_core
from gtmr_core import io, study

from gtmr_cli.errors import UserError, fields_named, naming
from gtmr_cli.numbers import StrictIntRange
from gtmr_cli.options import NONNEGATIVE, POSITIVE, CheckedFloat, check_exclusive, core_range, parse_values
from gtmr_cli.report_format import dumps
from gtmr_cli.sweep_plan import SWEEP_MAX_ROTORS


def _range(text: str | None, option: str) -> tuple | None:
    """LO:HI or a fixed value [deg] as (lo, hi) [rad]; None for the default -90..90 deg."""
    if text is None:
        return None
    s = text.strip()
    if s.count(":") == 1:  # LO:HI
        s = s + ":1"
    v = parse_values(s, option, lo=-180, hi=180, unit=" deg")
    return (math.radians(float(v.min())), math.radians(float(v.max())))


def status_text(res: study.OptimizeResult) -> str:
    """One line on whether the optimum is attained, for people."""
    if res.status == "optimal":
        return "status: optimal (no constraint active at the printed precision)"
    where = ", ".join(res.active)
    steps = res.refined.get("lattice_steps", 0)
    quantum = res.to_dict()["angle_resolution_deg"]
    inside = f"this is the best design on the {quantum:g} deg grid" + (
        f" (stepped {steps * quantum:g} deg into the feasible set)" if steps else ""
    )
    if res.status == "boundary":
        return f"status: on the boundary of {where}, where the optimum lies; {inside}"
    bound = "infimum <=" if res.minimize else "supremum >="
    return (
        f"status: {res.status.split('_')[0]} not attained - {res.objective} improves toward the boundary of "
        f"{where} (a strict condition); {inside}; {bound} {res.refined['value']:.10g} {res.unit}"
    )


@click.command(
    epilog="""\b
Examples:
  gtmr optimize --rotors 6 --objective force_volume --beta 0
  gtmr optimize --rotors 6 --objective tilt_omni --require hover
  gtmr optimize --rotors 6 --objective hover_volume --require hoverable --min-tilt 10
  gtmr optimize --rotors 6 --arm 0.25 --kappa 0.016 --objective z0_volume --require robust1 --json
"""
)
@click.option(
    "--rotors",
    "-n",
    type=StrictIntRange(1, SWEEP_MAX_ROTORS),
    default=None,
    help=f"GTMR rotor count (1..{SWEEP_MAX_ROTORS}).",
)
@click.option(
    "--platform",
    "platform_file",
    type=click.Path(dir_okay=False),
    default=None,
    help="gtmr platform file with a [gtmr] table giving the fixed parameters.",
)
@click.option(
    "--objective",
    required=True,
    metavar="NAME",
    help="Metric to maximise (docs/model.md section 10; delta_omni/delta_max are tilt_omni/tilt_max).",
)
@click.option("--minimize", is_flag=True, help="Minimise the objective instead.")
@click.option(
    "--require",
    "requires",
    multiple=True,
    metavar="NAME",
    help=f"Constraint (repeatable): {', '.join(n for n in study.REQUIREMENTS if n != 'level_hover')}.",
)
@click.option(
    "--min-tilt",
    type=CheckedFloat(0.0, 90.0),
    default=None,
    metavar="DEG",
    help="Require tilt_omni >= DEG: hover tilted by DEG toward every azimuth.",
)
@click.option(
    "--alpha",
    default=None,
    metavar="RANGE",
    help="Search range LO:HI or a fixed value [deg].  [default: -90:90]",
)
@click.option(
    "--beta",
    default=None,
    metavar="RANGE",
    help="Search range LO:HI or a fixed value [deg].  [default: -90:90]",
)
@click.option(
    "--step",
    type=CheckedFloat(0.1, 30.0),
    default=5.0,
    show_default=True,
    help="Coarse grid step [deg]; the refinement searches +-step around the best grid points.",
)
@click.option("--arm", type=POSITIVE, default=None, help="Arm length [m].  [default: 1]")
@click.option("--kappa", type=NONNEGATIVE, default=None, help="Drag coefficient.  [default: 0]")
@click.option("--twr", type=POSITIVE, default=None, help="Thrust-to-weight ratio.  [default: 2]")
@click.option("--mass", type=POSITIVE, default=None, help="Mass [kg] (instead of --twr).")
@click.option("--cf", type=POSITIVE, default=None, help="Thrust coefficient.  [default: 1]")
@click.option("--umax", type=POSITIVE, default=None, help="Input bound.  [default: 1]")
@click.option(
    "--threads",
    type=core_range(gtmr_core.sweep_option_limits()["threads"]),
    default=0,
    help="C++ threads (0: all cores).",
)
@click.option("--json", "as_json", is_flag=True, help="Print JSON.")
def optimize(
    rotors,
    platform_file,
    objective,
    minimize,
    requires,
    min_tilt,
    alpha,
    beta,
    step,
    arm,
    kappa,
    twr,
    mass,
    cf,
    umax,
    threads,
    as_json,
):
    """Find the (alpha, beta) that maximises a metric under constraints.

    The angles are printed to 0.0001 deg and the design printed satisfies every
    constraint (stepped up to 0.001 deg into the feasible set if rounding left it);
    the status line says whether the optimum is interior, on the boundary of a
    constraint, or a supremum that no feasible design attains (strict constraints
    such as robust1)."""
    with naming("--objective"):
        study.resolve_metric(objective)
    for r in requires:
        with naming("--require"):
            study.requirement(r)
    check_exclusive(platform_file, rotors, twr, mass)
    fixed: dict = {}
    if platform_file is not None:
        with naming("--platform"):
            fixed = io.gtmr_parameters(platform_file)
        if fixed is None:
            raise UserError(
                f"--platform {platform_file}: optimize varies alpha and beta, so it needs a "
                "[gtmr] table; this file gives a fixed rotor geometry"
            )
        for key in ("alpha", "beta"):
            fixed.pop(key)  # [gtmr] rotors is within the limit: the file's range is the core's
    elif rotors is None:
        raise UserError("missing --rotors N (or --platform FILE)")
    else:
        fixed["n"] = rotors
    for key, val in (("arm_length", arm), ("kappa", kappa), ("c_f", cf), ("u_max", umax)):
        if val is not None:
            fixed[key] = float(val)
    if twr is not None:
        fixed["thrust_to_weight"], fixed["mass"] = float(twr), None
    if mass is not None:
        fixed["mass"], fixed["thrust_to_weight"] = float(mass), None
    with fields_named():
        res = study.optimize(
            objective,
            require=requires,
            min_tilt=None if min_tilt is None else math.radians(min_tilt),
            alpha=_range(alpha, "--alpha"),
            beta=_range(beta, "--beta"),
            minimize=minimize,
            step=math.radians(step),
            threads=threads,
            **fixed,
        )
    if as_json:
        click.echo(dumps(res.to_dict()))
        return
    click.echo(
        f"{'minimum' if minimize else 'maximum'} of {res.objective} for n = {res.n}, "
        f"constraints: {res.constraints}"
    )
    click.echo(f"  alpha = {res.alpha_deg:.4f} deg, beta = {res.beta_deg:.4f} deg")
    click.echo(
        f"  {res.objective} = {res.value:.10g} {res.unit}   (best grid point {res.coarse['value']:.6g} at "
        f"alpha = {res.coarse['alpha']:g}, beta = {res.coarse['beta']:g}; {res.evaluations} refinement "
        "evaluations)"
    )
    click.echo("  " + status_text(res))
    for name, (v, u, meaning) in res.margins.items():
        click.echo(f"  margin {name}: {v:.6g} {u} ({meaning})")
    if res.distance_to_infeasible_deg is not None and (requires or min_tilt is not None):
        click.echo(
            f"  nearest infeasible grid point: {res.distance_to_infeasible_deg:.3g} deg away "
            f"({100 * res.feasible_share:.3g} % of the grid is feasible)"
        )
    for x, y in res.equivalent_deg:
        click.echo(f"  equivalent optimum: alpha = {x:.4f} deg, beta = {y:.4f} deg")
