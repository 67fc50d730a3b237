"""The CasADi-generated prediction model and the C++ plant against a direct numpy
implementation of docs/model.md section 6 (one RK4 step; Jacobians against finite differences)."""

from __future__ import annotations

import math

import gtmr_core
import numpy as np
import pytest


def rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def w_matrix(eta):
    """W(eta) of thesis (2.38): omega = W eta_dot."""
    phi, theta = eta[0], eta[1]
    return np.array(
        [
            [1, 0, -math.sin(theta)],
            [0, math.cos(phi), math.cos(theta) * math.sin(phi)],
            [0, -math.sin(phi), math.cos(theta) * math.cos(phi)],
        ]
    )


ZERO6 = np.zeros(6)


def xdot(x, w, m, J, g, d=ZERO6):
    """docs/model.md section 6 with the body wrench w = [F u; M u] and d = [f_ext (world); tau_ext (body)]."""
    eta, v, om = x[3:6], x[6:9], x[9:12]
    R = rz(eta[2]) @ ry(eta[1]) @ rx(eta[0])
    return np.concatenate(
        [
            v,
            np.linalg.solve(w_matrix(eta), om),
            np.array([0, 0, -g]) + (R @ w[:3] + d[:3]) / m,
            np.linalg.solve(J, -np.cross(om, J @ om) + w[3:] + d[3:]),
        ]
    )


def rk4(x, w, m, J, g, dt, d=ZERO6):
    k1 = xdot(x, w, m, J, g, d)
    k2 = xdot(x + dt / 2 * k1, w, m, J, g, d)
    k3 = xdot(x + dt / 2 * k2, w, m, J, g, d)
    k4 = xdot(x + dt * k3, w, m, J, g, d)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


@pytest.fixture
def platform():
    # A full (non-diagonal) inertia checks the layout of J in the generated parameters.
    J = np.array([[0.031, 0.002, -0.001], [0.002, 0.027, 0.0015], [-0.001, 0.0015, 0.057]])
    return gtmr_core.make_gtmr(
        6,
        math.radians(33),
        math.radians(2),
        arm_length=0.25,
        kappa=0.016,
        u_max=4.905,
        mass=1.5,
        inertia=J,
        g=9.80665,
    )


def random_states(rng, count):
    x = rng.normal(size=(count, 12))
    x[:, 3:6] = rng.uniform(-0.8, 0.8, size=(count, 3))  # away from theta = 90 deg
    x[:, 9:12] *= 2.0
    return x


def test_generated_step_matches_numpy_rk4(platform):
    rng = np.random.default_rng(5)
    J = np.asarray(platform.inertia)
    for x in random_states(rng, 20):
        w = rng.normal(size=6) * [3, 3, 20, 0.3, 0.3, 0.1]
        d = rng.normal(size=6) * [1, 1, 1, 0.05, 0.05, 0.05]
        dt = rng.uniform(0.005, 0.05)
        ref = rk4(x, w, platform.mass, J, platform.g, dt, d)
        xn, _, _ = gtmr_core.generated_model_step(platform, x, w, dt, d)
        np.testing.assert_allclose(xn, ref, rtol=1e-12, atol=1e-12)
        # The C++ plant integrates the same model.
        np.testing.assert_allclose(gtmr_core.rk4_step(platform, x, w, dt, d), ref, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(
            gtmr_core.generated_state_derivative(platform, x, w, d),
            xdot(x, w, platform.mass, J, platform.g, d),
            rtol=1e-12,
            atol=1e-12,
        )
        np.testing.assert_allclose(
            gtmr_core.state_derivative(platform, x, w, d),
            xdot(x, w, platform.mass, J, platform.g, d),
            rtol=1e-12,
            atol=1e-12,
        )


def test_generated_jacobians_match_finite_differences(platform):
    rng = np.random.default_rng(7)
    J = np.asarray(platform.inertia)
    h = 1e-6
    for x in random_states(rng, 5):
        w = rng.normal(size=6) * [3, 3, 20, 0.3, 0.3, 0.1]
        dt = 0.02
        _, A, B = gtmr_core.generated_model_step(platform, x, w, dt)
        A_fd = np.column_stack(
            [
                (
                    rk4(x + h * e, w, platform.mass, J, platform.g, dt)
                    - rk4(x - h * e, w, platform.mass, J, platform.g, dt)
                )
                / (2 * h)
                for e in np.eye(12)
            ]
        )
        B_fd = np.column_stack(
            [
                (
                    rk4(x, w + h * e, platform.mass, J, platform.g, dt)
                    - rk4(x, w - h * e, platform.mass, J, platform.g, dt)
                )
                / (2 * h)
                for e in np.eye(6)
            ]
        )
        np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-8)
        np.testing.assert_allclose(B, B_fd, rtol=1e-6, atol=1e-8)


def test_euler_conventions():
    eta = np.array([0.3, -0.4, 1.1])
    np.testing.assert_allclose(gtmr_core.euler_rotation(eta), rz(1.1) @ ry(-0.4) @ rx(0.3), atol=1e-15)
    np.testing.assert_allclose(gtmr_core.euler_rate_matrix(eta), w_matrix(eta), atol=1e-15)
    om = np.array([0.2, -1.0, 0.5])
    np.testing.assert_allclose(
        gtmr_core.euler_rate_matrix(eta) @ gtmr_core.euler_rates(eta, om), om, atol=1e-14
    )
    # The geodesic attitude error: a pure rotation by 0.25 rad about any axis.
    assert gtmr_core.attitude_error([0, 0, 0], [0.25, 0, 0]) == pytest.approx(0.25, abs=1e-14)
    assert gtmr_core.attitude_error([0, 0, math.pi - 0.1], [0, 0, -math.pi + 0.1]) == pytest.approx(
        0.2, abs=1e-12
    )
    # hover_attitude inverts R^T e3.
    d = np.array([0.2, -0.3, 0.9])
    e = gtmr_core.hover_attitude(d, 0.7)
    np.testing.assert_allclose(gtmr_core.euler_rotation(e).T @ [0, 0, 1], d / np.linalg.norm(d), atol=1e-14)
    assert e[2] == 0.7


def test_free_fall_and_hover_are_exact(platform):
    """At rest with the hover wrench nothing moves; without thrust the body falls with g."""
    x = np.zeros(12)
    w = np.array([0, 0, platform.mass * platform.g, 0, 0, 0])
    np.testing.assert_allclose(gtmr_core.generated_model_step(platform, x, w, 0.1)[0], x, atol=1e-15)
    xn = gtmr_core.rk4_step(platform, x, np.zeros(6), 0.5)
    assert xn[2] == pytest.approx(-0.5 * platform.g * 0.25, rel=1e-14)
    assert xn[8] == pytest.approx(-platform.g * 0.5, rel=1e-14)


def test_bad_shapes_raise_value_error(platform):
    with pytest.raises(ValueError, match="x"):
        gtmr_core.generated_model_step(platform, np.zeros(11), np.zeros(6), 0.02)
    with pytest.raises(ValueError, match="dt"):
        gtmr_core.generated_model_step(platform, np.zeros(12), np.zeros(6), 0.0)
    with pytest.raises(ValueError, match="wrench"):
        gtmr_core.rk4_step(platform, np.zeros(12), np.zeros(5), 0.02)
