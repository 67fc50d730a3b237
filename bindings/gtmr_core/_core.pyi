"""
gtmr_core - exact static analysis of multirotors with tilted propellers.

Platforms, allocation matrices, force/moment/wrench zonotopes, the zero-moment
force polytope, hover and tilt limits, rotor failures and design-space sweeps.
SI units and radians throughout; invalid input raises ValueError.
"""
from __future__ import annotations
import collections.abc
import numpy
import numpy.typing
import typing
__all__: list[str] = ['Allocation', 'AllocationResult', 'FailureCase', 'GEOMETRY_TOLERANCE', 'GeometricOptions', 'MAX_ROTORS', 'METRICS', 'MetricInfo', 'NmpcOptions', 'NmpcSolver', 'OptionLimit', 'PlantOptions', 'Platform', 'Polytope', 'RANK_TOLERANCE', 'REFERENCE_NAMES', 'Report', 'STATE_NAMES', 'SWEEP_AXES', 'SimulationOptions', 'SimulationResult', 'SimulationSummary', 'StaticHover', 'StepReport', 'SweepGrid', 'TiltLimits', 'WrenchAllocator', 'Zonotope3', 'allocate', 'allocation', 'allocation_option_limits', 'analysis_rotor_limit', 'analyze', 'analyze_failure', 'attitude_error', 'ball_intersection_volume', 'cap_volume', 'characteristic_length', 'check_analysis_rotors', 'clip', 'clipped_volume', 'convex_hull', 'convex_hull_volume', 'echelon_kernel_basis', 'euler_rate_matrix', 'euler_rates', 'euler_rotation', 'failure_sets', 'force_matrix', 'generated_model_step', 'generated_state_derivative', 'gtmr_spec_limits', 'hover_attitude', 'hover_force', 'hover_lp', 'hover_volume', 'hover_wrench', 'kernel_basis', 'level_hover', 'make_gtmr', 'max_total_thrust', 'metric_info', 'metric_infos', 'moment_matrix', 'moving_reference', 'numerical_rank', 'path_reference', 'physical_gtmr_spec', 'plant_platform', 'qp_status_name', 'radial_function', 'reference_rows', 'report_option_limits', 'rk4_step', 'robust_to_failures', 'rot_x', 'rot_y', 'rot_z', 'rotated', 'row_space_basis', 'simulate', 'state_derivative', 'static_hover', 'sweep', 'sweep_option_limits', 'tilt_curve', 'tilt_limit', 'tilt_limits', 'validate', 'without_rotors', 'wrench_matrix', 'zero_moment_points', 'zero_moment_polytope', 'zero_moment_polytope_enumerated', 'zero_moment_polytope_thesis', 'zero_moment_volume_thesis', 'zonotope3', 'zonotope_volume']
class OptionLimit:
    """
    The accepted values of one option, from the C++ table its validator reads (option_limits.hpp).
    
    name                 the option (field or keyword) name
    min, max             bounds (inf: none; NaN for word options)
    min_open, max_open   whether the bound itself is excluded
    integer              an integer within [min, max]
    values               when non-empty: exactly one of these numbers
    choices              when non-empty: a word option, one of these
    unit                 SI unit of the bounds ("" when none or per component)
    description          what the option is
    expected             the accepted values in words, as in the ValueError messages
    """
    def __repr__(self) -> str:
        ...
    def accepts(self, value: float | str) -> bool:
        """
        Whether the validator accepts the value (a number, or a word for a word option).
        """
    def check(self, value: float | str, label: str = '') -> None:
        """
        Raise ValueError 'label = value: expected ...' (label: the name) unless accepted.
        """
    @property
    def choices(self) -> list[str]:
        ...
    @property
    def description(self) -> str:
        ...
    @property
    def expected(self) -> str:
        """
        The accepted values in words.
        """
    @property
    def integer(self) -> bool:
        ...
    @property
    def max(self) -> float:
        ...
    @property
    def max_open(self) -> bool:
        ...
    @property
    def min(self) -> float:
        ...
    @property
    def min_open(self) -> bool:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def unit(self) -> str:
        ...
    @property
    def values(self) -> list[float]:
        ...
class Platform:
    """
    A rigid body with n rotors (docs/model.md section 1), body frame z up.
    
    Platform(positions, axes, spins, c_f=1.0, kappa=0.0, u_max=1.0, mass=None,
             thrust_to_weight=2.0, inertia=None, g=9.81)
    
    positions : (n, 3) rotor positions [m]
    axes      : (n, 3) thrust directions (normalised on use)
    spins     : (n,) +1 clockwise, -1 counter-clockwise, seen from above along the axis
    c_f       : thrust coefficient [N per unit input], scalar or (n,)
    kappa     : drag coefficient magnitude [N m per unit input], scalar or (n,)
    u_max     : input upper bound [unit input], scalar or (n,)
    mass      : [kg]; None: m g = sum(c_f u_max) / thrust_to_weight
    inertia   : (3, 3) or its diagonal (3,) [kg m^2]; None: diag(0.029, 0.029, 0.055)
    g         : [m/s^2]
    """
    @staticmethod
    def limits() -> dict:
        """
        The accepted values of the rotor fields (per rotor; position and axis per component), mass and g: name -> OptionLimit.
        """
    def __getstate__(self) -> tuple:
        ...
    def __init__(self, positions: numpy.typing.ArrayLike, axes: numpy.typing.ArrayLike, spins: numpy.typing.ArrayLike, c_f: numpy.typing.ArrayLike = 1.0, kappa: numpy.typing.ArrayLike = 0.0, u_max: numpy.typing.ArrayLike = 1.0, mass: float | None = None, thrust_to_weight: typing.SupportsFloat | typing.SupportsIndex = 2.0, inertia: numpy.typing.ArrayLike | None = None, g: typing.SupportsFloat | typing.SupportsIndex = 9.81) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def __setstate__(self, arg0: tuple) -> None:
        ...
    @property
    def axes(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (n, 3) unit thrust axes.
        """
    @property
    def c_f(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Thrust coefficients.
        """
    @property
    def g(self) -> float:
        """
        Gravity [m/s^2].
        """
    @property
    def hover_force(self) -> float:
        """
        m g [N].
        """
    @property
    def inertia(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
        """
        Inertia [kg m^2].
        """
    @property
    def kappa(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Drag coefficients.
        """
    @property
    def mass(self) -> float:
        """
        Mass [kg].
        """
    @property
    def max_total_thrust(self) -> float:
        """
        sum_i c_f,i u_max,i [N].
        """
    @property
    def n(self) -> int:
        """
        Rotor count.
        """
    @property
    def positions(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (n, 3) rotor positions [m].
        """
    @property
    def spins(self) -> list[int]:
        """
        Spin directions, +1 clockwise, -1 counter-clockwise.
        """
    @property
    def u_max(self) -> numpy.typing.NDArray[numpy.float64]:
        """
        Input upper bounds.
        """
class Allocation:
    """
    F, M, W, ranks and the decoupling T = [A | B] (docs/model.md section 2).
    """
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (n, rank M) orthonormal basis of Im M^T.
        """
    @property
    def B(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (n, n - rank M) orthonormal basis of Ker M.
        """
    @property
    def F(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, n]"]:
        """
        (3, n) force matrix.
        """
    @property
    def M(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, n]"]:
        """
        (3, n) moment matrix.
        """
    @property
    def T(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (n, n) [A | B], orthogonal.
        """
    @property
    def W(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, n]"]:
        """
        (6, n) wrench matrix [F; M].
        """
    @property
    def fully_actuated(self) -> bool:
        """
        rank W = 6.
        """
    @property
    def rank_F(self) -> int:
        ...
    @property
    def rank_M(self) -> int:
        ...
    @property
    def rank_W(self) -> int:
        ...
class Zonotope3:
    """
    A 3-D zonotope in closed form.
    """
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (m, 3) unit facet normals.
        """
    @property
    def b(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        (m,) offsets: A f <= b.
        """
    @property
    def dimension(self) -> int:
        """
        Affine dimension 0..3.
        """
    @property
    def facets(self) -> list[list[int]]:
        """
        Vertex indices of each facet, counter-clockwise from outside.
        """
    @property
    def vertices(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        """
        (V, 3) vertices.
        """
class Polytope:
    """
    A convex 3-D polytope in V- and H-representation (the set {f : A f <= b}).
    
    vertices : (V, 3) corners
    A, b     : (m, 3) unit facet normals and (m,) offsets
    facets   : vertex indices of each facet, counter-clockwise seen from outside
    edges    : (E, 2) vertex index pairs
    volume   : exact volume (0 for flat sets)
    dimension: affine dimension 0..3, -1 when empty
    """
    def __repr__(self) -> str:
        ...
    def contains(self, x: numpy.typing.ArrayLike, tol: typing.SupportsFloat | typing.SupportsIndex = 1e-09) -> bool:
        """
        Whether A x <= b + tol.
        """
    @property
    def A(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        ...
    @property
    def b(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def dimension(self) -> int:
        ...
    @property
    def edges(self) -> list[typing.Annotated[list[int], "FixedSize(2)"]]:
        ...
    @property
    def facets(self) -> list[list[int]]:
        ...
    @property
    def vertices(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
        ...
    @property
    def volume(self) -> float:
        ...
class StaticHover:
    """
    Static hoverability and its margin (docs/model.md section 4).
    """
    @property
    def certified(self) -> bool:
        """
        lp_margin equals margin within 1e-9 max u_max (certify=True)
        """
    @property
    def direction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        body direction of the hover force at the margin
        """
    @property
    def hoverable(self) -> bool:
        ...
    @property
    def input(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        an input at the margin with F u = f_h direction (the exact LP's when certified)
        """
    @property
    def lp_margin(self) -> float:
        """
        the exact LP's optimum at `direction` (certify=True; NaN if it failed)
        """
    @property
    def margin(self) -> float:
        """
        largest t with some u, t <= u_i <= u_max - t, M u = 0, |F u| = f_h [unit input]; -inf when no widening of the bounds gives one (docs/model.md 4.2)
        """
    @property
    def rank_M(self) -> int:
        """
        rank of M over the working rotors
        """
class TiltLimits:
    """
    Extremes of the tilt curve and roll/pitch ranges [rad].
    """
    @property
    def pitch_max(self) -> float:
        ...
    @property
    def pitch_min(self) -> float:
        ...
    @property
    def roll_max(self) -> float:
        ...
    @property
    def roll_min(self) -> float:
        ...
    @property
    def tilt_max(self) -> float:
        ...
    @property
    def tilt_max_azimuth(self) -> float:
        ...
    @property
    def tilt_omni(self) -> float:
        ...
    @property
    def tilt_omni_azimuth(self) -> float:
        ...
class FailureCase:
    """
    Analysis with the rotors in `failed` (0-based) off.
    """
    def to_dict(self) -> dict:
        ...
    @property
    def failed(self) -> list[int]:
        ...
    @property
    def hover_margin(self) -> float:
        ...
    @property
    def hoverable(self) -> bool:
        ...
    @property
    def level_hover(self) -> bool:
        ...
    @property
    def max_force(self) -> float:
        ...
    @property
    def rank_F(self) -> int:
        ...
    @property
    def rank_M(self) -> int:
        ...
    @property
    def rank_W(self) -> int:
        ...
    @property
    def tilt_max(self) -> float:
        ...
    @property
    def tilt_omni(self) -> float:
        ...
    @property
    def z0_volume(self) -> float:
        ...
class MetricInfo:
    """
    A metric of the registry (metrics.hpp, docs/model.md section 10): name, SI unit, kind, description and the analysis stages it needs.
    """
    def __repr__(self) -> str:
        ...
    @property
    def description(self) -> str:
        ...
    @property
    def is_angle(self) -> bool:
        """
        kind == 'angle'
        """
    @property
    def kind(self) -> str:
        """
        'count', 'flag', 'real' or 'angle'
        """
    @property
    def name(self) -> str:
        ...
    @property
    def stages(self) -> list[str]:
        """
        the parts of analyze() the metric needs
        """
    @property
    def unit(self) -> str:
        """
        SI unit; 'rad' for angles, '1' for counts and flags
        """
class Report:
    """
    Every metric of docs/model.md section 10 (SI units, radians).
    """
    def metric(self, name: str) -> float:
        """
        A metric as a float (flags 0/1, NaN when not evaluated).
        """
    def to_dict(self) -> dict:
        """
        Metrics (SI, radians) and details as plain Python values and arrays.
        """
    @property
    def cap_volume(self) -> float:
        """
        vol(Z0 outside the ball of radius f_h) [N^3]
        """
    @property
    def failures(self) -> list[FailureCase]:
        ...
    @property
    def force_radius(self) -> float:
        """
        radius of the largest ball around the level-hover force f_h e3 inside Z0 (0 without level hover) [N]
        """
    @property
    def force_volume(self) -> float:
        """
        volume of the force zonotope F U [N^3]
        """
    @property
    def force_zonotope(self) -> Zonotope3:
        ...
    @property
    def fully_actuated(self) -> bool | None:
        """
        rank W = 6 (1 yes, 0 no) [1]
        """
    @property
    def hover_direction(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @property
    def hover_effort(self) -> float:
        """
        min sum (c_f,i u_i)^2 / f_h^2 over level zero-moment hover inputs (>= 1/n; NaN without level hover) [1]
        """
    @property
    def hover_force(self) -> float:
        """
        m g [N]
        """
    @property
    def hover_input(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def hover_margin(self) -> float:
        """
        largest t with t <= u_i <= u_max - t at a zero-moment hover at some attitude (-inf: unreachable) [unit input]
        """
    @property
    def hover_volume(self) -> float:
        """
        vol(Z0 with f_z >= f_h) [N^3]
        """
    @property
    def hoverable(self) -> bool | None:
        """
        statically hoverable (rank M = 3 and positive margin; 1 yes, 0 no) [1]
        """
    @property
    def level_hover(self) -> bool | None:
        """
        f_h e3 in Z0: level hover possible (1 yes, 0 no) [1]
        """
    @property
    def level_input(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def max_force(self) -> float:
        """
        largest zero-moment force max |f| over Z0 [N]
        """
    @property
    def moment_radius(self) -> float:
        """
        radius of the largest ball around 0 inside the moments M u of level-hover inputs (0 without level hover) [N m]
        """
    @property
    def moment_volume(self) -> float:
        """
        volume of the moment zonotope M U [N^3 m^3]
        """
    @property
    def pitch_max(self) -> float:
        """
        largest hover pitch reachable from level hover [rad]
        """
    @property
    def pitch_min(self) -> float:
        """
        most negative hover pitch reachable from level hover [rad]
        """
    @property
    def rank_F(self) -> int:
        """
        rank of the force matrix F [1]
        """
    @property
    def rank_M(self) -> int:
        """
        rank of the moment matrix M [1]
        """
    @property
    def rank_W(self) -> int:
        """
        rank of the wrench matrix W = [F; M] [1]
        """
    @property
    def robust1(self) -> bool | None:
        """
        statically hoverable after any single rotor failure (1 yes, 0 no) [1]
        """
    @property
    def robust2(self) -> bool | None:
        """
        statically hoverable after any two rotor failures (1 yes, 0 no) [1]
        """
    @property
    def roll_max(self) -> float:
        """
        largest hover roll reachable from level hover [rad]
        """
    @property
    def roll_min(self) -> float:
        """
        most negative hover roll reachable from level hover [rad]
        """
    @property
    def tilt_delta(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        delta_max at tilt_psi [rad]
        """
    @property
    def tilt_max(self) -> float:
        """
        largest hover tilt over all azimuths [rad]
        """
    @property
    def tilt_max_azimuth(self) -> float:
        """
        [rad]
        """
    @property
    def tilt_omni(self) -> float:
        """
        hover tilt reachable toward every azimuth [rad]
        """
    @property
    def tilt_omni_azimuth(self) -> float:
        """
        [rad]
        """
    @property
    def tilt_psi(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        azimuths of the tilt curve [rad]
        """
    @property
    def wrench_condition(self) -> float:
        """
        condition number of [F; M/l] (inf when rank W < 6) [1]
        """
    @property
    def wrench_sigma_min(self) -> float:
        """
        smallest singular value of [F; M/l] (l the characteristic length; 0 when rank W < 6) [N/unit input]
        """
    @property
    def wrench_volume(self) -> float:
        """
        6-D volume of the wrench zonotope W U [N^6 m^3]
        """
    @property
    def z0(self) -> Polytope:
        ...
    @property
    def z0_thesis(self) -> Polytope:
        ...
    @property
    def z0_vertices(self) -> int:
        """
        number of vertices of Z0 [1]
        """
    @property
    def z0_volume(self) -> float:
        """
        volume of the zero-moment force polytope Z0 (exact) [N^3]
        """
    @property
    def z0_volume_thesis(self) -> float:
        """
        volume of the thesis's inner approximation of Z0 (3.6)-(3.8) [N^3]
        """
class NmpcOptions:
    """
    Options of the NMPC (docs/model.md section 7). NmpcOptions(**fields); every field is an attribute.
    
    model                 1 (input u, hard 0 <= u <= u_max, soft |A^T u| <= eps) or
                          2 (u = B u~_B: zero moment by construction, soft 0 <= u <= u_max)
    horizon               N shooting intervals
    dt                    interval length = control period [s]
    sqp_iterations        Gauss-Newton SQP iterations per control step (1 = real-time iteration)
    state_weight          (12,) weights on [p (1/m^2), eta (1/rad^2), v (s^2/m^2), eta_dot (s^2/rad^2)]
    terminal_weight       (12,) the same for the terminal stage
    input_weight          weight on u - u_hover, every rotor
    zero_moment_tolerance eps of Model 1 [unit input]
    soft_constraints      False: the soft constraints become hard
    slack_linear, slack_quadratic   slack penalty z s + Z/2 s^2
    terminal_constraint   hard |x_N - [p_ref, eta_ref, 0, 0]| <= terminal_tolerance (0: equality)
    qp_mode               "auto" (speed_abs; robust with the terminal constraint), "speed_abs",
                          "speed", "balance", "robust"
    qp_max_iterations, qp_tolerance, qp_accept_residual, qp_warm_start   HPIPM settings
    """
    qp_mode: str
    qp_warm_start: bool
    soft_constraints: bool
    terminal_constraint: bool
    @staticmethod
    def limits() -> dict:
        """
        The accepted values of the fields (weights per component; booleans not listed): name -> OptionLimit, the table validate() reads.
        """
    def __init__(self, **kwargs) -> None:
        ...
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first invalid field.
        """
    @property
    def dt(self) -> float:
        ...
    @dt.setter
    def dt(self, arg1: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def horizon(self) -> int:
        ...
    @horizon.setter
    def horizon(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def input_weight(self) -> float:
        ...
    @input_weight.setter
    def input_weight(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def model(self) -> int:
        ...
    @model.setter
    def model(self, arg1: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def qp_accept_residual(self) -> float:
        ...
    @qp_accept_residual.setter
    def qp_accept_residual(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def qp_max_iterations(self) -> int:
        ...
    @qp_max_iterations.setter
    def qp_max_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def qp_tolerance(self) -> float:
        ...
    @qp_tolerance.setter
    def qp_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def slack_linear(self) -> float:
        ...
    @slack_linear.setter
    def slack_linear(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def slack_quadratic(self) -> float:
        ...
    @slack_quadratic.setter
    def slack_quadratic(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def sqp_iterations(self) -> int:
        ...
    @sqp_iterations.setter
    def sqp_iterations(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def state_weight(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @state_weight.setter
    def state_weight(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def terminal_tolerance(self) -> float:
        ...
    @terminal_tolerance.setter
    def terminal_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def terminal_weight(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @terminal_weight.setter
    def terminal_weight(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def zero_moment_tolerance(self) -> float:
        ...
    @zero_moment_tolerance.setter
    def zero_moment_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class StepReport:
    """
    Outcome of one NMPC step: HPIPM status, QP iterations, residual, ok.
    """
    def __repr__(self) -> str:
        ...
    @property
    def ok(self) -> bool:
        ...
    @property
    def qp_iterations(self) -> int:
        ...
    @property
    def qp_residual(self) -> float:
        ...
    @property
    def status(self) -> int:
        ...
    @property
    def status_name(self) -> str:
        ...
class NmpcSolver:
    """
    The multiple-shooting Gauss-Newton NMPC with HPIPM (docs/model.md section 7).
    
    NmpcSolver(platform, options=NmpcOptions(), failed=())  -- failed: 0-based rotor indices
    removed from the controller's model. Real-time iteration: prepare(), feedback(x0), shift();
    solve(x0, iterations) runs full SQP iterations.
    """
    def __init__(self, platform: Platform, options: NmpcOptions = ..., failed: collections.abc.Iterable[int] = ()) -> None:
        ...
    def feedback(self, x0: numpy.typing.ArrayLike) -> StepReport:
        """
        Solve the QP for the measured state x0 and update the guess.
        """
    def hover_input(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        Least-norm input holding the reference attitude in hover (n,).
        """
    def initialize(self, x0: numpy.typing.ArrayLike) -> None:
        """
        Initial guess: x0 at every stage, the hover input at every stage.
        """
    def input(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        """
        First input of the guess (n rotors).
        """
    def input_trajectory(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N, n) predicted rotor inputs.
        """
    def objective(self) -> float:
        """
        Objective of the current guess, slack penalties included.
        """
    def prepare(self) -> None:
        """
        Linearise at the current guess (before the state is measured).
        """
    def set_disturbance(self, disturbance: numpy.typing.ArrayLike) -> None:
        """
        The disturbance [f_ext (N, world), tau_ext (N m, body)] the model predicts with.
        """
    def set_reference(self, position: numpy.typing.ArrayLike, attitude: numpy.typing.ArrayLike) -> None:
        """
        Position [m] and attitude eta [rad] to hold.
        """
    def set_reference_trajectory(self, stages: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> None:
        """
        Stage references (N+1, 15): [p, eta, v, a, eta_dot] per stage (REFERENCE_NAMES), SI units and radians.
        """
    def shift(self) -> None:
        """
        Shift the guess one interval ahead.
        """
    def solve(self, x0: numpy.typing.ArrayLike, iterations: typing.SupportsInt | typing.SupportsIndex = 1) -> StepReport:
        """
        Full SQP iterations (prepare + feedback) for x0.
        """
    def state_trajectory(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (N+1, 12) predicted states.
        """
    def zero_moment_basis(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        Model 1's A (n x rank M).
        """
    @property
    def input_size(self) -> int:
        """
        Decision inputs per stage.
        """
    @property
    def options(self) -> NmpcOptions:
        ...
    @property
    def rotor_count(self) -> int:
        ...
class PlantOptions:
    """
    The plant's departures from the controller's model (docs/model.md 7.4). PlantOptions(**fields).
    
    mass_error, inertia_error, cf_error, kappa_error   [%]: the plant's value is the model's x (1 + PCT/100)
    axis_error [rad]      each rotor axis tilted by it about a seeded random perpendicular
    motor_tau [s]         first-order motor time constant (0: none); rate_limit [unit input/s] (0: none)
    wind (3,) [m/s]       mean wind, world frame; gust [m/s] std of the seeded gust per axis,
                          gust_time [s] its correlation time; drag_coefficient [N s^2/m^2]
    state_noise (4,)      std on the measured [p (m), eta (rad), v (m/s), omega (rad/s)] components
    """
    @staticmethod
    def limits() -> dict:
        """
        The accepted values of the fields (vectors per component): name -> OptionLimit.
        """
    def __init__(self, **kwargs) -> None:
        ...
    def to_dict(self) -> dict:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first invalid field.
        """
    @property
    def axis_error(self) -> float:
        ...
    @axis_error.setter
    def axis_error(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def cf_error(self) -> float:
        ...
    @cf_error.setter
    def cf_error(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def drag_coefficient(self) -> float:
        ...
    @drag_coefficient.setter
    def drag_coefficient(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gust(self) -> float:
        ...
    @gust.setter
    def gust(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def gust_time(self) -> float:
        ...
    @gust_time.setter
    def gust_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def inertia_error(self) -> float:
        ...
    @inertia_error.setter
    def inertia_error(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def kappa_error(self) -> float:
        ...
    @kappa_error.setter
    def kappa_error(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def mass_error(self) -> float:
        ...
    @mass_error.setter
    def mass_error(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def motor_tau(self) -> float:
        ...
    @motor_tau.setter
    def motor_tau(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def rate_limit(self) -> float:
        ...
    @rate_limit.setter
    def rate_limit(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def state_noise(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[4, 1]"]:
        ...
    @state_noise.setter
    def state_noise(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def wind(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @wind.setter
    def wind(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
class GeometricOptions:
    """
    Gains of the geometric baseline controller (docs/model.md 7.6). GeometricOptions(**fields).
    
    position_frequency w_p [rad/s], attitude_frequency w_a [rad/s], damping zeta of both loops
    """
    @staticmethod
    def limits() -> dict:
        """
        The accepted values of the fields: name -> OptionLimit.
        """
    def __init__(self, **kwargs) -> None:
        ...
    def to_dict(self) -> dict:
        ...
    def validate(self) -> None:
        """
        Raise ValueError naming the first invalid field.
        """
    @property
    def attitude_frequency(self) -> float:
        ...
    @attitude_frequency.setter
    def attitude_frequency(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def damping(self) -> float:
        ...
    @damping.setter
    def damping(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def position_frequency(self) -> float:
        ...
    @position_frequency.setter
    def position_frequency(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SimulationOptions:
    """
    Closed-loop simulation options. SimulationOptions(**fields).
    
    nmpc                NmpcOptions
    position_reference  (3,) [m];  attitude_reference (3,) eta_ref [rad]
    initial_state       (12,) [p, eta, v, omega]
    duration [s], plant_substeps (plant RK4 steps per control interval)
    force_noise [N], torque_noise [N m]: std of the Gaussian disturbances drawn every control step; seed
    failed_rotor (0-based, -1 none), failure_time [s], failure_known (the controller is told),
    failure_retarget (then hold the most robust hover attitude if the reference is infeasible)
    position_tolerance [m], attitude_tolerance [rad], settle_time [s]: "reference reached"
    path ("none", "circle", "lemniscate", "line"), path_radius [m], path_period [s], path_tilt [rad]:
                        a moving reference from position_reference (docs/model.md 7.3)
    reference           (rows, 15) table sampled at nmpc.dt (REFERENCE_NAMES), or empty
    plant               PlantOptions (docs/model.md 7.4)
    observer_time [s]   disturbance observer time constant, 0: off (docs/model.md 7.5)
    controller          "nmpc" or "geometric"; geometric: GeometricOptions (docs/model.md 7.6)
    """
    controller: str
    failure_known: bool
    failure_retarget: bool
    geometric: GeometricOptions
    nmpc: NmpcOptions
    path: str
    plant: PlantOptions
    @staticmethod
    def limits() -> dict:
        """
        The accepted values of the fields (vectors per component, the pitch entries 'initial_state[theta]' and 'attitude_reference[theta]', failed_rotor up to n - 1; nmpc: NmpcOptions.limits()): name -> OptionLimit, the table validate() reads.
        """
    def __init__(self, **kwargs) -> None:
        ...
    def to_dict(self) -> dict:
        """
        Every field as plain Python values (nmpc as NmpcOptions.to_dict()).
        """
    def validate(self, platform: Platform) -> None:
        ...
    @property
    def attitude_reference(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @attitude_reference.setter
    def attitude_reference(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def attitude_tolerance(self) -> float:
        ...
    @attitude_tolerance.setter
    def attitude_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def duration(self) -> float:
        ...
    @duration.setter
    def duration(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def failed_rotor(self) -> int:
        ...
    @failed_rotor.setter
    def failed_rotor(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def failure_time(self) -> float:
        ...
    @failure_time.setter
    def failure_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def force_noise(self) -> float:
        ...
    @force_noise.setter
    def force_noise(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def initial_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[12, 1]"]:
        ...
    @initial_state.setter
    def initial_state(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def observer_time(self) -> float:
        ...
    @observer_time.setter
    def observer_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def path_period(self) -> float:
        ...
    @path_period.setter
    def path_period(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def path_radius(self) -> float:
        ...
    @path_radius.setter
    def path_radius(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def path_tilt(self) -> float:
        ...
    @path_tilt.setter
    def path_tilt(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def plant_substeps(self) -> int:
        ...
    @plant_substeps.setter
    def plant_substeps(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def position_reference(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        ...
    @position_reference.setter
    def position_reference(self, arg1: numpy.typing.ArrayLike) -> None:
        ...
    @property
    def position_tolerance(self) -> float:
        ...
    @position_tolerance.setter
    def position_tolerance(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def reference(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @reference.setter
    def reference(self, arg1: typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]", "flags.f_contiguous"]) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, arg0: typing.SupportsInt | typing.SupportsIndex) -> None:
        ...
    @property
    def settle_time(self) -> float:
        ...
    @settle_time.setter
    def settle_time(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
    @property
    def torque_noise(self) -> float:
        ...
    @torque_noise.setter
    def torque_noise(self, arg0: typing.SupportsFloat | typing.SupportsIndex) -> None:
        ...
class SimulationSummary:
    """
    Summary of a closed-loop run (SI units, radians, seconds).
    """
    def to_dict(self) -> dict:
        ...
    @property
    def attitude_error_max(self) -> float:
        """
        [rad]
        """
    @property
    def attitude_error_rms(self) -> float:
        """
        [rad]
        """
    @property
    def attitude_reference(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
        """
        Attitude reference in force at the end [rad] (changed by a failure retarget).
        """
    @property
    def energy(self) -> float:
        """
        sum u dt [unit input s]
        """
    @property
    def failed(self) -> bool:
        ...
    @property
    def failure_status(self) -> int:
        """
        HPIPM status of the failed step.
        """
    @property
    def failure_time(self) -> float:
        ...
    @property
    def final_attitude_error(self) -> float:
        """
        [rad]
        """
    @property
    def final_position_error(self) -> float:
        """
        [m]
        """
    @property
    def interrupted(self) -> bool:
        """
        The progress callback stopped the run.
        """
    @property
    def message(self) -> str:
        ...
    @property
    def peak_moment(self) -> float:
        """
        max |M u| [N m]
        """
    @property
    def peak_zero_moment_residual(self) -> float:
        """
        max |A^T u|_inf
        """
    @property
    def position_error_max(self) -> float:
        """
        [m]
        """
    @property
    def position_error_rms(self) -> float:
        """
        [m] against the reference in force
        """
    @property
    def reached(self) -> bool:
        ...
    @property
    def retargeted(self) -> bool:
        ...
    @property
    def saturation_fraction(self) -> float:
        ...
    @property
    def saturation_time(self) -> float:
        """
        [s] steps with a rotor at a bound x dt
        """
    @property
    def solve_time_max(self) -> float:
        """
        [s]
        """
    @property
    def solve_time_median(self) -> float:
        """
        [s]
        """
    @property
    def solve_time_p99(self) -> float:
        """
        [s]
        """
    @property
    def steps(self) -> int:
        ...
class SimulationResult:
    """
    Time series of a closed-loop run, one row per control step k (time k dt): the measured
    state, the applied rotor inputs over [k dt, (k+1) dt), their body wrench, |M u|, the solver
    time [s], HPIPM status and QP iterations. A failed step's row holds its state and status
    and the last applied input; the run stops there. No value is ever NaN.
    """
    @property
    def final_state(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[12, 1]"]:
        ...
    @property
    def hover_input(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def inputs(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def moment_norm(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def qp_iterations(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"]:
        ...
    @property
    def reference(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        """
        (K, 15) reference in force (REFERENCE_NAMES)
        """
    @property
    def solve_time(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def states(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
    @property
    def status(self) -> typing.Annotated[numpy.typing.NDArray[numpy.int32], "[m, 1]"]:
        ...
    @property
    def summary(self) -> SimulationSummary:
        ...
    @property
    def time(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def wrench(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
        ...
class AllocationResult:
    """
    The allocation of one wrench (docs/model.md section 14).
    
    status: "feasible_unique", "feasible" (a family of inputs) or "infeasible"; input [unit input]
    (n, failed rotors 0); wrench = W input [N, N m] (the closest attainable wrench when
    infeasible); residual = requested - achieved; effort = |input - u_ref|_R [unit input];
    margin [unit input] (negative when infeasible, -inf when the wrench is not in Im W, NaN
    without margin); qp_status (HPIPM's, 0 success; -1: CGAL's exact QP; -2: the exact LP's input, feasible only within the tolerance) and qp_iterations.
    """
    def __repr__(self) -> str:
        ...
    def to_dict(self) -> dict:
        """
        The fields as a dict (arrays as numpy arrays).
        """
    @property
    def effort(self) -> float:
        ...
    @property
    def input(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def margin(self) -> float:
        ...
    @property
    def qp_iterations(self) -> int:
        ...
    @property
    def qp_status(self) -> int:
        ...
    @property
    def residual(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
    @property
    def status(self) -> str:
        ...
    @property
    def wrench(self) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
        ...
class WrenchAllocator:
    """
    A platform's wrench allocator, set up once (matrices, rank decisions, HPIPM workspaces), for
    repeated calls such as a controller's. Options as in allocate(); margin=False skips the exact
    LP (feasibility then comes from HPIPM alone and margin is NaN).
    """
    def __init__(self, platform: Platform, *, failed: collections.abc.Iterable[int] | None = None, effort_weights: numpy.typing.ArrayLike | None = None, reference: numpy.typing.ArrayLike | None = None, wrench_weights: numpy.typing.ArrayLike | None = None, margin: bool = True) -> None:
        ...
    def allocate(self, wrench: numpy.typing.ArrayLike) -> AllocationResult:
        """
        The allocation of wrench = [fx, fy, fz, tx, ty, tz] [N, N m] (body frame).
        """
    @property
    def rotors(self) -> int:
        ...
class SweepGrid:
    """
    A Cartesian grid of GTMR parameters and failure sets (sweep.hpp).
    
    axes          : (name, values) pairs or a dict, first axis outermost, last fastest.
                    Names: alpha, beta [rad], rotors, arm_length [m], kappa [N m],
                    thrust_to_weight, failed (indices into failure_sets).
    n, alpha, beta, arm_length, c_f, kappa, u_max, mass, thrust_to_weight, inertia, g:
                    the fixed GTMR parameters (as make_gtmr); an axis overrides its field.
    platform      : a fixed Platform instead of the GTMR (axes thrust_to_weight, failed only).
    failure_sets  : lists of 0-based rotors the 'failed' axis selects from ([] = none).
    failed        : rotors (0-based) off at every point when there is no 'failed' axis.
    """
    @staticmethod
    def from_dict(state: dict) -> SweepGrid:
        """
        The grid of a to_dict() result (validated).
        """
    @staticmethod
    def limits() -> dict:
        """
        The accepted values of every axis (name -> OptionLimit); the fixed parameters are gtmr_spec_limits().
        """
    def __getstate__(self) -> dict:
        ...
    def __init__(self, axes: collections.abc.Mapping[str, numpy.typing.ArrayLike] | collections.abc.Iterable[tuple[str, numpy.typing.ArrayLike]], *, n: typing.SupportsInt | typing.SupportsIndex = 6, alpha: typing.SupportsFloat | typing.SupportsIndex = 0.0, beta: typing.SupportsFloat | typing.SupportsIndex = 0.0, arm_length: typing.SupportsFloat | typing.SupportsIndex = 1.0, c_f: typing.SupportsFloat | typing.SupportsIndex = 1.0, kappa: typing.SupportsFloat | typing.SupportsIndex = 0.0, u_max: typing.SupportsFloat | typing.SupportsIndex = 1.0, mass: float | None = None, thrust_to_weight: typing.SupportsFloat | typing.SupportsIndex = 2.0, inertia: numpy.typing.ArrayLike | None = None, g: typing.SupportsFloat | typing.SupportsIndex = 9.81, platform: Platform | None = None, failure_sets: collections.abc.Iterable[collections.abc.Iterable[int]] | None = None, failed: collections.abc.Iterable[int] | None = None) -> None:
        ...
    def __setstate__(self, arg0: dict) -> None:
        ...
    def point(self, index: typing.SupportsInt | typing.SupportsIndex) -> tuple[Platform, list[int]]:
        """
        (Platform, failed rotors) at flat row-major index `index`.
        """
    def to_dict(self) -> dict:
        """
        The grid as plain Python values (axes, base, platform state, failure sets).
        """
    @property
    def axes(self) -> list:
        """
        [(name, values)] in grid order.
        """
    @property
    def axis_names(self) -> list[str]:
        """
        Axis names in grid order.
        """
    @property
    def failed(self) -> list[int]:
        """
        Rotors (0-based) off at every point (no 'failed' axis).
        """
    @property
    def failure_sets(self) -> list[list[int]]:
        """
        Rotor sets (0-based) the 'failed' axis selects from.
        """
    @property
    def shape(self) -> tuple:
        """
        Length of every axis.
        """
    @property
    def size(self) -> int:
        """
        Number of points.
        """
def allocate(platform: Platform, wrench: numpy.typing.ArrayLike, *, failed: collections.abc.Iterable[int] | None = None, effort_weights: numpy.typing.ArrayLike | None = None, reference: numpy.typing.ArrayLike | None = None, wrench_weights: numpy.typing.ArrayLike | None = None, margin: bool = True) -> AllocationResult:
    """
    Wrench allocation under saturation (docs/model.md section 14).
    
    The input 0 <= u <= u_max (failed rotors, 0-based, at 0) producing the body wrench
    w = [f (N); m (N m)] with the least effort |u - reference|_R (R = effort_weights, default
    ones; reference default zeros); when w is not attainable, the attainable wrench closest to it
    in sum_k q_k (w - W u)_k^2 (q = wrench_weights, default [1, 1, 1, 1/l^2, 1/l^2, 1/l^2],
    l = characteristic_length) and the input producing it. margin=True decides feasibility and
    computes the margin with CGAL's exact LP.
    """
def allocation(platform: Platform) -> Allocation:
    """
    Allocation matrices, ranks and decoupling of a platform.
    """
def allocation_option_limits() -> dict:
    """
    The accepted entries of effort_weights, reference and wrench_weights (name -> OptionLimit).
    """
def analysis_rotor_limit() -> OptionLimit:
    """
    The OptionLimit 'rotors' of every analysis: an integer in 1..MAX_ROTORS (docs/model.md 8.3).
    """
def analyze(platform: Platform, failures: typing.SupportsInt | typing.SupportsIndex = 1, robust2: bool = False, tilt_samples: typing.SupportsInt | typing.SupportsIndex = 360, tilt_grid: typing.SupportsInt | typing.SupportsIndex = 36, certify: bool = True, metrics: str | collections.abc.Iterable[str] | None = None, failed: collections.abc.Iterable[int] | None = None) -> Report:
    """
    The full static analysis of a platform (docs/model.md sections 2-5).
    
    failures     : list every failure set of size 1..failures (0, 1, 2)
    robust2      : evaluate robust2 even when failures < 2
    tilt_samples : points of the tilt curve over psi in [-pi, pi)
    tilt_grid    : azimuths sampled beside tilt_max's exact candidates
    certify      : exact-LP hover inputs
    metrics      : names to evaluate (default: all); skips what they do not need
    failed       : rotors (0-based) off for the whole analysis
    """
def analyze_failure(platform: Platform, failed: collections.abc.Iterable[int], tilt_grid: typing.SupportsInt | typing.SupportsIndex = 36) -> FailureCase:
    """
    Ranks, hoverability and margin, Z0 and tilt limits with the rotors in `failed` (0-based) off.
    """
def attitude_error(eta_a: numpy.typing.ArrayLike, eta_b: numpy.typing.ArrayLike) -> float:
    """
    Rotation angle [rad] between two attitudes (geodesic on SO(3)).
    """
def ball_intersection_volume(polytope: Polytope, radius: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    Exact vol(P intersected with the ball of the given radius about the origin).
    """
def cap_volume(z0: Polytope, hover_force: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    vol(Z0 outside Ball(f_h)) [N^3].
    """
def characteristic_length(platform: Platform) -> float:
    """
    max_i max(|p_i|, kappa_i / c_f,i) [m] (0 when all are 0): the length of the scales, of the wrench metrics and of the allocation's default wrench weights.
    """
def check_analysis_rotors(n: typing.SupportsInt | typing.SupportsIndex, what: str = 'platform') -> None:
    """
    Raise ValueError '<what> with n rotors: expected ...' when n is outside analysis_rotor_limit().
    """
def clip(polytope: Polytope, a: numpy.typing.ArrayLike, b: typing.SupportsFloat | typing.SupportsIndex) -> Polytope:
    """
    The polytope intersected with {x : a . x <= b}.
    """
def clipped_volume(polytope: Polytope, a: numpy.typing.ArrayLike, b: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    vol(P intersected with {x : a . x <= b}).
    """
def convex_hull(points: numpy.typing.ArrayLike) -> Polytope:
    """
    Convex hull of (N, 3) points with CGAL's exact predicates; flat inputs give flat polytopes.
    """
def convex_hull_volume(points: numpy.typing.ArrayLike) -> float:
    """
    Volume of the convex hull of (N, 3) points, equal to convex_hull(points).volume, without building its facets (0 for flat inputs).
    """
def echelon_kernel_basis(A: numpy.typing.ArrayLike, rel_tol: typing.SupportsFloat | typing.SupportsIndex = 1e-10) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Kernel basis in SageMath's echelon form (first rows the identity), thesis (3.6).
    """
def euler_rate_matrix(eta: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    W(eta) of thesis (2.38): omega = W(eta) eta_dot.
    """
def euler_rates(eta: numpy.typing.ArrayLike, omega: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    eta_dot = W(eta)^-1 omega [rad/s].
    """
def euler_rotation(eta: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    R = Rz(psi) Ry(theta) Rx(phi) for eta = [phi, theta, psi] [rad] (body to world).
    """
def failure_sets(n: typing.SupportsInt | typing.SupportsIndex, k: typing.SupportsInt | typing.SupportsIndex) -> list[list[int]]:
    """
    All k-subsets of range(n).
    """
def force_matrix(platform: Platform) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, n]"]:
    """
    F (3, n): column i = c_f,i z_i (2.23).
    """
def generated_model_step(platform: Platform, x: numpy.typing.ArrayLike, wrench: numpy.typing.ArrayLike, dt: typing.SupportsFloat | typing.SupportsIndex, disturbance: numpy.typing.ArrayLike | None = None) -> tuple[typing.Annotated[numpy.typing.NDArray[numpy.float64], "[12, 1]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[12, 12]"], typing.Annotated[numpy.typing.NDArray[numpy.float64], "[12, 6]"]]:
    """
    The CasADi-generated RK4 step used by the NMPC: (x_next, A = dx+/dx (12x12), B = dx+/dwrench (12x6)).
    """
def generated_state_derivative(platform: Platform, x: numpy.typing.ArrayLike, wrench: numpy.typing.ArrayLike, disturbance: numpy.typing.ArrayLike | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[12, 1]"]:
    """
    x_dot from the CasADi-generated model.
    """
def gtmr_spec_limits() -> dict:
    """
    The accepted values of make_gtmr's parameters (and SweepGrid's fixed ones): name -> OptionLimit.
    """
def hover_attitude(direction: numpy.typing.ArrayLike, psi: typing.SupportsFloat | typing.SupportsIndex = 0.0) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 1]"]:
    """
    Attitude eta [rad] with yaw psi whose hover force R^T e3 points along the body direction.
    """
def hover_force(platform: Platform) -> float:
    """
    f_h = m g [N].
    """
def hover_lp(platform: Platform, failed: collections.abc.Iterable[int] | None, force: numpy.typing.ArrayLike) -> tuple[float, numpy.typing.NDArray[numpy.float64]] | tuple[None, None]:
    """
    Exact LP: max t s.t. M u = 0, F u = force, t <= u_i <= u_max,i - t. Returns (t, u) or (None, None).
    """
def hover_volume(z0: Polytope, hover_force: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    vol(Z0 with f_z >= f_h) [N^3].
    """
def hover_wrench(platform: Platform, roll: typing.SupportsFloat | typing.SupportsIndex, pitch: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, 1]"]:
    """
    The static-hover wrench [f_h R^T e3; 0] at roll, pitch [rad] (R = Ry(pitch) Rx(roll)).
    """
def kernel_basis(A: numpy.typing.ArrayLike, rel_tol: typing.SupportsFloat | typing.SupportsIndex = 1e-10) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Orthonormal basis of Ker A (columns).
    """
def level_hover(z0: Polytope, hover_force: typing.SupportsFloat | typing.SupportsIndex) -> bool:
    """
    Whether f_h e3 lies in Z0.
    """
def make_gtmr(n: typing.SupportsInt | typing.SupportsIndex, alpha: typing.SupportsFloat | typing.SupportsIndex, beta: typing.SupportsFloat | typing.SupportsIndex, arm_length: typing.SupportsFloat | typing.SupportsIndex = 1.0, c_f: typing.SupportsFloat | typing.SupportsIndex = 1.0, kappa: typing.SupportsFloat | typing.SupportsIndex = 0.0, u_max: typing.SupportsFloat | typing.SupportsIndex = 1.0, mass: float | None = None, thrust_to_weight: typing.SupportsFloat | typing.SupportsIndex = 2.0, inertia: numpy.typing.ArrayLike | None = None, g: typing.SupportsFloat | typing.SupportsIndex = 9.81) -> Platform:
    """
    The generically tilted star-shaped multirotor (thesis (2.17)-(2.20)).
    
    alpha, beta in radians; rotor i (1-based) at Rz(gamma_i) l e1 with axis
    Rz(gamma_i) Ry(beta) Rx((-1)^i alpha) e3, rotor 1 clockwise then alternating.
    mass None: from thrust_to_weight (m g = n c_f u_max / thrust_to_weight).
    """
def max_total_thrust(platform: Platform) -> float:
    """
    sum_i c_f,i u_max,i [N].
    """
def metric_info(name: str) -> MetricInfo:
    """
    The MetricInfo of a metric name; ValueError lists the known names.
    """
def metric_infos() -> list[MetricInfo]:
    """
    The metrics of the registry (docs/model.md section 10), in order.
    """
def moment_matrix(platform: Platform) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, n]"]:
    """
    M (3, n): column i = c_f,i p_i x z_i + s_i kappa_i z_i.
    """
def moving_reference(options: SimulationOptions) -> bool:
    """
    True when the options give a path or a reference table (docs/model.md 7.3).
    """
def numerical_rank(A: numpy.typing.ArrayLike, rel_tol: typing.SupportsFloat | typing.SupportsIndex = 1e-10) -> int:
    """
    Singular values above rel_tol times the largest one.
    """
def path_reference(shape: str, radius: typing.SupportsFloat | typing.SupportsIndex, period: typing.SupportsFloat | typing.SupportsIndex, origin: numpy.typing.ArrayLike, attitude: numpy.typing.ArrayLike, dt: typing.SupportsFloat | typing.SupportsIndex, first_row: typing.SupportsInt | typing.SupportsIndex, rows: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    A built-in path (circle, lemniscate, line) sampled at t = k dt, k = first_row..first_row+rows-1:
    (rows, 15) [p (m), eta (rad), v (m/s), a (m/s^2), eta_dot (rad/s)] (REFERENCE_NAMES), docs/model.md 7.3.
    """
def physical_gtmr_spec() -> dict:
    """
    The physical default platform of the simulation (docs/model.md section 8.1) as
    make_gtmr keywords: n = 6, l = 0.25 m, m = 1.5 kg, c_f = 1, kappa = 0.016, TWR = 2
    (u_max = m g TWR / (n c_f)), g = 9.81, J = diag(0.029, 0.029, 0.055); alpha = beta = 0.
    """
def plant_platform(platform: Platform, options: PlantOptions, seed: typing.SupportsInt | typing.SupportsIndex = 0) -> Platform:
    """
    The platform a simulation's plant flies: the parameter and (seeded) axis errors applied (docs/model.md 7.4).
    """
def qp_status_name(status: typing.SupportsInt | typing.SupportsIndex) -> str:
    """
    HPIPM status name: success, max_iter, min_step, nan_sol, incons_eq.
    """
def radial_function(polytope: Polytope, direction: numpy.typing.ArrayLike) -> float:
    """
    max {s >= 0 : s d in P}; NaN when the origin is outside P.
    """
def reference_rows(options: SimulationOptions, first: typing.SupportsInt | typing.SupportsIndex, count: typing.SupportsInt | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Rows first..first+count-1 (t = k dt) of the options' reference, (count, 15) (docs/model.md 7.3).
    """
def report_option_limits() -> dict:
    """
    The accepted values of analyze()'s numeric options: name -> OptionLimit.
    """
def rk4_step(platform: Platform, x: numpy.typing.ArrayLike, wrench: numpy.typing.ArrayLike, dt: typing.SupportsFloat | typing.SupportsIndex, disturbance: numpy.typing.ArrayLike | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[12, 1]"]:
    """
    One explicit RK4 step of length dt [s] of the plant (the generated model), wrench and disturbance held.
    """
def robust_to_failures(platform: Platform, k: typing.SupportsInt | typing.SupportsIndex) -> bool:
    """
    Statically hoverable after every failure set of size k.
    """
def rot_x(angle: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Rotation about x by `angle` [rad], thesis (2.1).
    """
def rot_y(angle: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Rotation about y by `angle` [rad], thesis (2.2).
    """
def rot_z(angle: typing.SupportsFloat | typing.SupportsIndex) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[3, 3]"]:
    """
    Rotation about z by `angle` [rad], thesis (2.3).
    """
def rotated(platform: Platform, R: typing.Annotated[numpy.typing.ArrayLike, numpy.float64, "[3, 3]"]) -> Platform:
    """
    The platform with positions and axes rotated by R.
    """
def row_space_basis(A: numpy.typing.ArrayLike, rel_tol: typing.SupportsFloat | typing.SupportsIndex = 1e-10) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Orthonormal basis of Im A^T (columns).
    """
def simulate(platform: Platform, options: SimulationOptions = ..., progress: collections.abc.Callable[[int, int], bool | None] | None = None) -> SimulationResult:
    """
    Fly the platform with the NMPC in closed loop (RK4 plant, saturation, noise, rotor failure).
    
    progress: optional callable(done, total) called every 100 steps; a false return stops the
    run (summary.interrupted). Raises ValueError on invalid options; solver failures are
    reported in result.summary (failed, failure_status = HPIPM's status, message). The GIL is
    released while it runs; Ctrl-C interrupts it.
    """
def state_derivative(platform: Platform, x: numpy.typing.ArrayLike, wrench: numpy.typing.ArrayLike, disturbance: numpy.typing.ArrayLike | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[12, 1]"]:
    """
    x_dot of docs/model.md section 6: the plant, which evaluates the generated model.
    
    x = [p (m), eta (rad), v (m/s), omega (rad/s, body)]; wrench = [f (N), tau (N m)] in the
    body frame; disturbance = [f_ext (N, world), tau_ext (N m, body)]. Mass, inertia and g
    come from the platform.
    """
def static_hover(platform: Platform, failed: collections.abc.Iterable[int] | None = None, certify: bool = False) -> StaticHover:
    """
    Static hoverability, exact margin and (certify=True) an LP-certified hover input.
    """
def sweep(grid: SweepGrid, metrics: str | collections.abc.Iterable[str] | None = None, begin: typing.SupportsInt | typing.SupportsIndex = 0, end: int | None = None, threads: typing.SupportsInt | typing.SupportsIndex = 0, tilt_grid: typing.SupportsInt | typing.SupportsIndex = 36, progress: collections.abc.Callable[[int, int], None] | None = None, progress_interval: typing.SupportsFloat | typing.SupportsIndex = 0.1) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, n]"]:
    """
    Evaluate metrics at the points [begin, end) of a SweepGrid on `threads` C++ threads.
    
    Returns an array (end - begin, len(metrics)) in metric_value() units (SI,
    radians, flags 0/1, NaN where undefined), identical to point-by-point analyze()
    calls. metrics: names (default: all, in METRICS order). progress(done, total)
    is called on this thread every progress_interval seconds and at the end; an
    exception from it (or KeyboardInterrupt) stops the workers and propagates.
    """
def sweep_option_limits() -> dict:
    """
    The accepted values of sweep()'s numeric options: name -> OptionLimit.
    """
def tilt_curve(z0: Polytope, hover_force: typing.SupportsFloat | typing.SupportsIndex, psi: numpy.typing.ArrayLike) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 1]"]:
    """
    delta_max at every azimuth of `psi` [rad].
    """
def tilt_limit(z0: Polytope, hover_force: typing.SupportsFloat | typing.SupportsIndex, psi: typing.SupportsFloat | typing.SupportsIndex) -> float:
    """
    delta_max(psi) [rad]; NaN without level hover, pi when the whole meridian is feasible.
    """
def tilt_limits(z0: Polytope, hover_force: typing.SupportsFloat | typing.SupportsIndex, grid: typing.SupportsInt | typing.SupportsIndex = 36) -> TiltLimits:
    """
    tilt_max (exact candidates, a grid of `grid` azimuths as a safety net), tilt_omni (closed form), roll and pitch ranges.
    """
def validate(platform: Platform) -> None:
    """
    Raise ValueError naming the first invalid field.
    """
def without_rotors(platform: Platform, removed: collections.abc.Sequence[typing.SupportsInt | typing.SupportsIndex]) -> Platform:
    """
    The platform without the rotors in `removed` (0-based); mass, inertia, g kept.
    """
def wrench_matrix(platform: Platform) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[6, n]"]:
    """
    W = [F; M] (6, n).
    """
def zero_moment_points(platform: Platform, failed: collections.abc.Iterable[int] | None = None) -> typing.Annotated[numpy.typing.NDArray[numpy.float64], "[m, 3]"]:
    """
    (V, 3) forces F u at the vertices of the zero-moment input slice (with repeats).
    """
def zero_moment_polytope(platform: Platform, failed: collections.abc.Iterable[int] | None = None) -> Polytope:
    """
    Z0 = {F u : 0 <= u <= u_max, M u = 0}, exact; `failed` rotors (0-based) have u_i = 0.
    """
def zero_moment_polytope_enumerated(platform: Platform, failed: collections.abc.Iterable[int] | None = None) -> Polytope:
    """
    Z0 by the enumeration of the slice's basic solutions and their hull (the construction zero_moment_polytope's closed form is checked against); the same polytope.
    """
def zero_moment_polytope_thesis(platform: Platform) -> Polytope:
    """
    The thesis's inner approximation of Z0 (3.6)-(3.8); empty when 1_n is not in Ker M.
    """
def zero_moment_volume_thesis(platform: Platform) -> float:
    """
    Volume of the thesis's approximation [N^3] without building its facets; NaN when 1_n is not in Ker M.
    """
def zonotope3(generators: numpy.typing.ArrayLike) -> Zonotope3:
    """
    Vertices and facets of {G x : 0 <= x <= 1}, G of shape (3, n).
    """
def zonotope_volume(generators: numpy.typing.ArrayLike) -> float:
    """
    Exact volume of {G x : 0 <= x <= 1} for G of shape (d, n): sum over d-subsets of |det|.
    """
GEOMETRY_TOLERANCE: float = 1e-10
MAX_ROTORS: int = 18
METRICS: tuple = ('rank_F', 'rank_M', 'rank_W', 'fully_actuated', 'force_volume', 'moment_volume', 'wrench_volume', 'z0_volume', 'z0_volume_thesis', 'z0_vertices', 'level_hover', 'hoverable', 'hover_margin', 'max_force', 'hover_volume', 'cap_volume', 'tilt_max', 'tilt_omni', 'roll_min', 'roll_max', 'pitch_min', 'pitch_max', 'force_radius', 'moment_radius', 'hover_effort', 'wrench_sigma_min', 'wrench_condition', 'robust1', 'robust2')
RANK_TOLERANCE: float = 1e-10
REFERENCE_NAMES: tuple = ('x', 'y', 'z', 'phi', 'theta', 'psi', 'vx', 'vy', 'vz', 'ax', 'ay', 'az', 'phi_dot', 'theta_dot', 'psi_dot')
STATE_NAMES: tuple = ('x', 'y', 'z', 'phi', 'theta', 'psi', 'vx', 'vy', 'vz', 'wx', 'wy', 'wz')
SWEEP_AXES: tuple = ('alpha', 'beta', 'rotors', 'arm_length', 'kappa', 'thrust_to_weight', 'failed')
__version__: str = '0.1.0'
