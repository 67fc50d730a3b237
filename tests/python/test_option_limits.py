"""The option tables of the C++ core (option_limits.hpp) as Python sees them: every listed
bound is the one the validator enforces, the defaults lie inside, and the ValueError names
the option and the table's wording of the accepted values."""

from __future__ import annotations

import math
import re

import gtmr_core
import numpy as np
import pytest
from gtmr_core import study

# The accepted rotor counts of every analysis, in words (platform.hpp, docs/model.md 8.3).
ROTORS_EXPECTED = re.escape(gtmr_core.analysis_rotor_limit().expected)


def outside(limit: gtmr_core.OptionLimit) -> list[float]:
    """Values just outside each finite bound (and NaN)."""
    out = [math.nan]
    step = 1.0 if limit.integer else 1e-3
    if math.isfinite(limit.min):
        out.append(limit.min if limit.min_open else limit.min - step)
    if math.isfinite(limit.max):
        out.append(limit.max if limit.max_open else limit.max + step)
    return out


def test_tables_are_dicts_of_limits_in_order():
    for table in (
        gtmr_core.NmpcOptions.limits(),
        gtmr_core.SimulationOptions.limits(),
        gtmr_core.Platform.limits(),
        gtmr_core.SweepGrid.limits(),
        gtmr_core.gtmr_spec_limits(),
        gtmr_core.report_option_limits(),
        gtmr_core.sweep_option_limits(),
    ):
        assert table and all(isinstance(v, gtmr_core.OptionLimit) and v.name == k for k, v in table.items())
        assert all(v.expected for v in table.values())
    assert list(gtmr_core.SweepGrid.limits()) == list(gtmr_core.SWEEP_AXES)
    h = gtmr_core.NmpcOptions.limits()["horizon"]
    assert (h.min, h.max, h.integer, h.expected) == (1, 10000, True, "an integer in 1..10000")
    dt = gtmr_core.NmpcOptions.limits()["dt"]
    assert (dt.min, dt.min_open, dt.max, dt.max_open, dt.unit) == (0, True, 10, False, "s")
    assert gtmr_core.NmpcOptions.limits()["qp_mode"].choices == [
        "auto",
        "speed_abs",
        "speed",
        "balance",
        "robust",
    ]


def test_nmpc_limits_are_what_validate_enforces():
    defaults = gtmr_core.NmpcOptions().to_dict()
    for name, limit in gtmr_core.NmpcOptions.limits().items():
        value = defaults[name]
        if limit.choices:
            assert limit.accepts(value) and not limit.accepts("fastest")
            continue
        assert all(limit.accepts(float(v)) for v in np.atleast_1d(value)), name
        for bad in outside(limit):
            assert not limit.accepts(bad)
            o = gtmr_core.NmpcOptions()
            if np.ndim(value):  # a weight vector: one component out of range
                w = np.array(value, dtype=float)
                w[0] = bad
                setattr(o, name, w)
                with pytest.raises(
                    ValueError, match=rf"^{name}\[x\] = .*: expected {re.escape(limit.expected)}$"
                ):
                    o.validate()
                continue
            try:
                setattr(o, name, int(bad) if limit.integer and math.isfinite(bad) else bad)
            except (ValueError, TypeError) as e:  # checked on assignment (model, horizon, dt)
                assert str(e).startswith(name) or isinstance(e, TypeError)
                continue
            with pytest.raises(ValueError, match=rf"^{name} = .*: expected "):
                o.validate()


def test_simulation_limits_are_what_validate_enforces():
    p = gtmr_core.make_gtmr(6, 0.3, 0.0, arm_length=0.25, kappa=0.016, mass=1.5)
    limits = gtmr_core.SimulationOptions.limits()
    for name in (
        "duration",
        "plant_substeps",
        "force_noise",
        "torque_noise",
        "failure_time",
        "position_tolerance",
        "attitude_tolerance",
        "settle_time",
    ):
        limit = limits[name]
        assert limit.accepts(getattr(gtmr_core.SimulationOptions(), name))
        for bad in outside(limit):
            o = gtmr_core.SimulationOptions()
            try:
                setattr(o, name, int(bad) if limit.integer and math.isfinite(bad) else bad)
            except TypeError:
                continue  # NaN into an integer field
            with pytest.raises(ValueError, match=rf"^{name} = .*: expected {re.escape(limit.expected)}$"):
                o.validate(p)
    pitch = limits["attitude_reference[theta]"]
    assert pitch.max == pytest.approx(math.pi / 2) and pitch.max_open and not pitch.accepts(math.pi / 2)
    with pytest.raises(ValueError, match=r"^attitude_reference\[theta\] = 2: expected \|theta\| < 90 deg"):
        gtmr_core.SimulationOptions(attitude_reference=[0, 2.0, 0]).validate(p)
    with pytest.raises(
        ValueError, match=r"^failed_rotor = 6: expected -1 \(none\) or a rotor index in 0\.\.5$"
    ):
        gtmr_core.SimulationOptions(failed_rotor=6).validate(p)


def test_platform_and_gtmr_limits_are_what_validation_enforces():
    for name in ("c_f", "kappa", "u_max"):
        limit = gtmr_core.Platform.limits()[name]
        assert gtmr_core.gtmr_spec_limits()[name].expected == limit.expected
        for bad in outside(limit):
            with pytest.raises(ValueError, match=rf"^{name} = .*: expected {re.escape(limit.expected)}$"):
                gtmr_core.make_gtmr(6, 0.0, 0.0, **{name: bad})
            with pytest.raises(
                ValueError, match=rf"^rotor 1 {name} = .*: expected {re.escape(limit.expected)}$"
            ):
                gtmr_core.Platform([[1, 0, 0]], [[0, 0, 1]], [1], mass=1.0, **{name: bad})
    assert gtmr_core.gtmr_spec_limits()["n"].min == 1
    with pytest.raises(ValueError, match=rf"^rotors = 2000: expected {ROTORS_EXPECTED}$"):
        gtmr_core.SweepGrid({"rotors": [2000]})
    with pytest.raises(ValueError, match=r"^tilt_grid = 4: expected an integer >= 8$"):
        gtmr_core.analyze(gtmr_core.make_gtmr(6, 0.3, 0.0), tilt_grid=4)


def test_one_rotor_limit_for_every_analysis_refused_before_any_work():
    """Every analysis takes at most MAX_ROTORS rotors (docs/model.md 8.3: the exact zero-moment
    enumeration visits C(n, 3) 2^(n-3) candidates): one limit, read by the GTMR generator, the
    sweep grid and every analysis entry point, which refuse more before any work. A Platform
    itself may have more rotors."""
    limit = gtmr_core.MAX_ROTORS
    assert limit == 18
    assert gtmr_core.analysis_rotor_limit().max == limit
    assert gtmr_core.SweepGrid.limits()["rotors"].max == limit
    assert gtmr_core.gtmr_spec_limits()["n"].max == limit
    gtmr_core.SweepGrid({"alpha": [0.0]}, n=limit, arm_length=0.0, kappa=0.0)  # the limit itself works
    with pytest.raises(ValueError, match=rf"^n = 19: expected {ROTORS_EXPECTED}$"):
        gtmr_core.SweepGrid({"alpha": [0.0]}, n=19)
    with pytest.raises(ValueError, match=rf"^rotors = 30: expected {ROTORS_EXPECTED}$"):
        gtmr_core.SweepGrid({"rotors": [6, 30]})
    with pytest.raises(ValueError, match=rf"^n = 30: expected {ROTORS_EXPECTED}$"):
        study.plan(30, [0.0], [0.0])
    with pytest.raises(ValueError, match=rf"^n = 19: expected {ROTORS_EXPECTED}$"):
        gtmr_core.make_gtmr(19, 0.0, 0.0)
    # A larger fixed platform: valid, but refused by every analysis and by a sweep grid.
    angles = np.linspace(0.0, 2 * np.pi, 20, endpoint=False)
    big = gtmr_core.Platform(
        np.c_[np.cos(angles), np.sin(angles), np.zeros(20)], [[0, 0, 1]] * 20, [1, -1] * 10, mass=1.0
    )
    gtmr_core.validate(big)
    for call, what in (
        (lambda: gtmr_core.analyze(big), "platform"),
        (lambda: gtmr_core.zero_moment_polytope(big), "zero-moment enumeration"),
        (lambda: gtmr_core.static_hover(big), "zero-moment enumeration"),
        (lambda: gtmr_core.SweepGrid({"thrust_to_weight": [2.0]}, platform=big), "sweep platform"),
        (lambda: gtmr_core.check_analysis_rotors(20), "platform"),
    ):
        with pytest.raises(ValueError, match=rf"^{what} with 20 rotors: expected {ROTORS_EXPECTED}$"):
            call()


def test_python_defaults_are_the_cpp_ones():
    # The keyword defaults of the bindings are read from the C++ structs: a GTMR made with
    # every default equals one made with the documented values (docs/model.md section 8.1).
    a = gtmr_core.make_gtmr(6, 0.2, 0.1)
    b = gtmr_core.make_gtmr(
        6,
        0.2,
        0.1,
        arm_length=1.0,
        c_f=1.0,
        kappa=0.0,
        u_max=1.0,
        thrust_to_weight=2.0,
        inertia=[0.029, 0.029, 0.055],
        g=9.81,
    )
    assert np.array_equal(a.inertia, b.inertia) and a.mass == b.mass and a.g == b.g
    q = gtmr_core.Platform([[1, 0, 0]], [[0, 0, 1]], [1])
    assert np.array_equal(q.inertia, a.inertia)


def test_physical_defaults_and_simulation_defaults_come_from_cpp():
    s = gtmr_core.physical_gtmr_spec()
    assert (s["n"], s["arm_length"], s["mass"], s["kappa"], s["c_f"], s["g"]) == (
        6,
        0.25,
        1.5,
        0.016,
        1.0,
        9.81,
    )
    assert s["u_max"] == pytest.approx(1.5 * 9.81 * 2.0 / 6.0, rel=1e-15)
    p = gtmr_core.make_gtmr(**s)
    assert p.hover_force == pytest.approx(p.max_total_thrust / 2.0)
    d = gtmr_core.SimulationOptions().to_dict()
    assert d["nmpc"] == {
        **gtmr_core.NmpcOptions().to_dict(),
        "state_weight": d["nmpc"]["state_weight"],
        "terminal_weight": d["nmpc"]["terminal_weight"],
    }
    assert (d["duration"], d["plant_substeps"], d["failed_rotor"]) == (5.0, 4, -1)
    assert d["attitude_tolerance"] == pytest.approx(math.radians(2.0))
    limits = gtmr_core.SimulationOptions.limits()
    assert all(limits[k].accepts(d[k]) for k in limits if k in d and np.ndim(d[k]) == 0)
