"""Closed-loop NMPC simulations (gtmr_core.simulate): hover, position steps, the two
constraint models, the thesis's tilted hovers, noise, rotor failures, solver failures."""

from __future__ import annotations

import math
import threading

import gtmr_core
import numpy as np
import pytest

U_MAX = 1.5 * 9.81 * 2 / 6  # TWR 2, six rotors, c_f = 1


def physical(alpha_deg: float, beta_deg: float = 2.0) -> gtmr_core.Platform:
    """The physical defaults of docs/model.md section 8."""
    return gtmr_core.make_gtmr(
        6,
        math.radians(alpha_deg),
        math.radians(beta_deg),
        arm_length=0.25,
        c_f=1.0,
        kappa=0.016,
        u_max=U_MAX,
        mass=1.5,
    )


def run(p, duration=4.0, model=1, pos=(0, 0, 0), att_deg=(0, 0, 0), **kw):
    o = gtmr_core.SimulationOptions(duration=duration, **kw)
    o.nmpc.model = model
    o.position_reference = pos
    o.attitude_reference = np.radians(att_deg)
    return gtmr_core.simulate(p, o)


def assert_finite(r):
    for name in ("time", "states", "inputs", "wrench", "moment_norm", "solve_time", "final_state"):
        assert np.isfinite(getattr(r, name)).all(), name


@pytest.mark.parametrize("model", [1, 2])
def test_hover_holds_without_noise(model):
    p = physical(33)
    r = run(p, duration=2.0, model=model)
    s = r.summary
    assert not s.failed and s.reached and s.steps == 100
    assert np.abs(r.states).max() < 1e-6  # the QP tolerance, not drift
    np.testing.assert_allclose(r.inputs, np.tile(r.hover_input, (100, 1)), atol=1e-5)
    # Level hover of the GTMR with even n: every rotor at m g / (6 e3^T F 1) (1_n in Ker M).
    assert r.hover_input == pytest.approx(
        np.full(6, p.mass * p.g / gtmr_core.allocation(p).F[2].sum()), abs=1e-9
    )
    np.testing.assert_allclose(r.wrench[:, 2], p.mass * p.g, rtol=1e-6)
    assert (r.status == 0).all()
    assert_finite(r)


@pytest.mark.parametrize("axis", [0, 1, 2])
@pytest.mark.parametrize("model", [1, 2])
def test_position_step_reaches_reference(axis, model):
    pos = np.zeros(3)
    pos[axis] = 0.3
    r = run(physical(40), duration=4.0, model=model, pos=pos)
    s = r.summary
    assert s.reached, s.to_dict()
    assert s.final_position_error < 0.02
    # The other axes stay put.
    other = [i for i in range(3) if i != axis]
    assert np.abs(r.states[:, other]).max() < 0.02
    if model == 2:
        assert s.peak_moment < 1e-8  # zero moment by construction
        assert np.abs(r.states[:, 3:6]).max() < 1e-8  # so the attitude never changes
    else:
        eps = gtmr_core.NmpcOptions().zero_moment_tolerance
        al = gtmr_core.allocation(physical(40))
        assert np.abs(r.inputs @ al.A).max() <= eps + 1e-7
        assert s.peak_zero_moment_residual <= eps + 1e-7
    assert (r.status == 0).mean() > 0.99


def test_thesis_tilted_hovers_follow_the_static_limits():
    """Figures 4.3-4.5: phi = -15 deg is a static hover for alpha = 33 deg but not for 10 deg,
    phi = +15 deg is not for alpha = 33 deg (its roll range is [-18.0, 13.2] deg)."""
    z0 = gtmr_core.zero_moment_polytope(physical(33))
    lim = gtmr_core.tilt_limits(z0, 1.5 * 9.81)
    assert math.degrees(lim.roll_min) == pytest.approx(-18.0, abs=0.1)
    assert math.degrees(lim.roll_max) == pytest.approx(13.2, abs=0.1)

    ok = run(physical(33), duration=5.0, att_deg=(-15, 0, 0)).summary
    assert ok.reached and math.degrees(ok.final_attitude_error) < 0.05 and ok.saturation_fraction == 0.0
    bad = run(physical(33), duration=5.0, att_deg=(15, 0, 0)).summary
    assert not bad.reached and bad.saturation_fraction > 0.5  # the u1-u4 pair saturates
    low = run(physical(10), duration=5.0, att_deg=(-15, 0, 0))
    assert not low.summary.reached
    # It settles near its static roll limit (-5.0 deg) instead: "not more than 5 degrees of tilt".
    assert -7.0 < np.degrees(low.states[-50:, 3]).mean() < -4.0


def test_noise_is_seeded_and_rejected():
    p = physical(33)
    a = run(p, duration=3.0, att_deg=(-15, 0, 0), force_noise=1.0, seed=3)
    b = run(p, duration=3.0, att_deg=(-15, 0, 0), force_noise=1.0, seed=3)
    c = run(p, duration=3.0, att_deg=(-15, 0, 0), force_noise=1.0, seed=4)
    np.testing.assert_array_equal(a.states, b.states)
    assert np.abs(a.states - c.states).max() > 1e-4
    assert a.summary.reached and a.summary.final_position_error < 0.05
    # The disturbance moves the vehicle measurably (it is applied).
    ideal = run(p, duration=3.0, att_deg=(-15, 0, 0))
    assert np.abs(a.states[:, :3] - ideal.states[:, :3]).max() > 1e-3


def test_known_rotor_failure_retargets_to_a_hoverable_attitude():
    p = physical(20)
    r = run(p, duration=6.0, failed_rotor=0, failure_time=1.0, failure_known=True)
    s = r.summary
    assert s.retargeted and not s.failed and s.reached
    k = round(1.0 / 0.02)
    assert (r.inputs[k:, 0] == 0).all() and (r.inputs[:k, 0] > 0).all()
    # The new attitude holds the hover force inside the failed platform's Z0.
    z0 = gtmr_core.zero_moment_polytope(p, [0])
    f = p.mass * p.g * gtmr_core.euler_rotation(s.attitude_reference).T @ [0, 0, 1]
    assert z0.contains(f, 1e-9)
    assert not gtmr_core.level_hover(z0, p.mass * p.g)


def test_unknown_rotor_failure_is_lost_but_reported_without_nan():
    r = run(physical(20), duration=6.0, failed_rotor=0, failure_time=1.0, failure_known=False)
    s = r.summary
    assert not s.reached
    assert s.failed and s.message
    assert s.steps == len(r.time) and r.time[-1] >= 1.0
    assert_finite(r)


def test_infeasible_hard_terminal_constraint_reports_hpipm_status():
    r = run(
        physical(33),
        duration=1.0,
        pos=(3.0, 0, 0),
        nmpc=gtmr_core.NmpcOptions(terminal_constraint=True, soft_constraints=False),
    )
    s = r.summary
    assert s.failed and s.failure_status in (1, 2, 3)  # max_iter / min_step / nan_sol
    assert gtmr_core.qp_status_name(s.failure_status) in s.message
    assert r.status[-1] == s.failure_status and s.steps == len(r.time) == 1
    assert_finite(r)
    # The same constraint with a reachable reference flies.
    ok = run(
        physical(33), duration=1.0, pos=(0.05, 0, 0), nmpc=gtmr_core.NmpcOptions(terminal_constraint=True)
    )
    assert not ok.summary.failed and ok.summary.final_position_error < 0.01


def test_options_are_validated():
    p = physical(33)
    for kw, word in [
        ({"duration": 0.0}, "duration"),
        ({"failed_rotor": 6}, "failed_rotor"),
        ({"force_noise": -1.0}, "force_noise"),
        ({"duration": float("nan")}, "duration"),
    ]:
        with pytest.raises(ValueError, match=word):
            gtmr_core.simulate(p, gtmr_core.SimulationOptions(**kw))
    for kw, word in [
        ({"model": 3}, "model"),
        ({"horizon": 0}, "horizon"),
        ({"dt": 0.0}, "dt"),
        ({"dt": -1.0}, "dt"),
        ({"qp_mode": "fast"}, "qp_mode"),
        ({"bogus": 1}, "bogus"),
    ]:
        with pytest.raises(ValueError, match=word):
            gtmr_core.NmpcOptions(**kw)
    bad = gtmr_core.NmpcOptions()
    bad.input_weight = 0.0
    with pytest.raises(ValueError, match="input_weight"):
        gtmr_core.NmpcSolver(p, bad)
    with pytest.raises(ValueError, match="rotor"):
        gtmr_core.NmpcSolver(p, gtmr_core.NmpcOptions(), failed=[7])
    # Model 2 needs Ker M: a planar quadrotor has rank M = 3, one kernel direction; a tricopter none.
    tri = gtmr_core.make_gtmr(3, 0.3, 0.0, kappa=0.01)
    with pytest.raises(ValueError, match="model"):
        gtmr_core.NmpcSolver(tri, gtmr_core.NmpcOptions(model=2))


def test_simulation_releases_the_gil():
    p = physical(33)
    o = gtmr_core.SimulationOptions(duration=4.0)
    o.attitude_reference = [math.radians(-15), 0, 0]
    count = 0
    done = threading.Event()

    def spin():
        nonlocal count
        while not done.is_set():
            count += 1

    t = threading.Thread(target=spin)
    t.start()
    try:
        before = count
        r = gtmr_core.simulate(p, o)
        during = count - before
    finally:
        done.set()
        t.join()
    assert r.summary.reached
    assert during > 1000  # the Python thread ran while the C++ loop did


def test_progress_callback_reports_and_can_stop_the_run():
    p = physical(33)
    calls = []

    def progress(done, total):
        calls.append((done, total))
        return done < 200

    r = gtmr_core.simulate(p, gtmr_core.SimulationOptions(duration=10.0), progress)
    assert calls == [(100, 500), (200, 500)]
    s = r.summary
    assert s.interrupted and not s.failed and not s.reached and s.steps == 200 and "interrupted" in s.message
    assert len(r.time) == 200 and np.isfinite(r.states).all()

    def broken(done, total):
        raise RuntimeError("callback failed")

    with pytest.raises(RuntimeError, match="callback failed"):
        gtmr_core.simulate(p, gtmr_core.SimulationOptions(duration=3.0), broken)
