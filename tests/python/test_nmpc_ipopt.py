"""One NMPC solve (several Gauss-Newton SQP iterations with HPIPM) against the same
optimal control problem written independently in CasADi and solved by IPOPT.

The CasADi problem below is built from docs/model.md sections 6-7 directly (its own RK4,
rotation, Euler-rate map, cost and soft constraints with explicit slack variables);
it shares nothing with the generated model but the platform matrices.
"""

from __future__ import annotations

import math

import casadi as ca
import gtmr_core
import numpy as np
import pytest

N = 10  # short horizon: IPOPT stays fast
DT = 0.02
U_MAX = 1.5 * 9.81 * 2 / 6


def physical(alpha_deg: float, beta_deg: float) -> gtmr_core.Platform:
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


def rot(eta):
    cx, sx = ca.cos(eta[0]), ca.sin(eta[0])
    cy, sy = ca.cos(eta[1]), ca.sin(eta[1])
    cz, sz = ca.cos(eta[2]), ca.sin(eta[2])
    Rx = ca.blockcat([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    Ry = ca.blockcat([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    Rz = ca.blockcat([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def euler_rates(eta, omega):
    # Solve W(eta) eta_dot = omega with W of thesis (2.38), rather than using a closed-form inverse.
    cx, sx = ca.cos(eta[0]), ca.sin(eta[0])
    cy, sy = ca.cos(eta[1]), ca.sin(eta[1])
    W = ca.blockcat([[1, 0, -sy], [0, cx, cy * sx], [0, -sx, cy * cx]])
    return ca.solve(W, omega)


def ocp_ipopt(p: gtmr_core.Platform, opts: gtmr_core.NmpcOptions, x0, p_ref, eta_ref, u_hover):
    """The NMPC problem of docs/model.md section 7 solved by IPOPT; returns (X (N+1,12), U (N,n))."""
    al = gtmr_core.allocation(p)
    W = np.vstack([al.F, al.M])
    n = p.n
    J = np.asarray(p.inertia)
    m, g = p.mass, p.g

    def f(x, w):
        eta, v, om = x[3:6], x[6:9], x[9:12]
        vdot = ca.vertcat(0, 0, -g) + rot(eta) @ w[0:3] / m
        omdot = ca.solve(ca.DM(J), -ca.cross(om, ca.DM(J) @ om) + w[3:6])
        return ca.vertcat(v, euler_rates(eta, om), vdot, omdot)

    def rk4(x, w):
        k1 = f(x, w)
        k2 = f(x + DT / 2 * k1, w)
        k3 = f(x + DT / 2 * k2, w)
        k4 = f(x + DT * k3, w)
        return x + DT / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    def state_cost(x, wt):
        h = ca.vertcat(x[0:3] - p_ref, x[3:6] - eta_ref, x[6:9], euler_rates(x[3:6], x[9:12]))
        return 0.5 * ca.dot(h, ca.DM(wt) * h)

    if opts.model == 1:
        Um, A = np.eye(n), al.A
    else:
        Um, A = al.B, None
    nv = Um.shape[1]
    X = [ca.DM(x0)] + [ca.MX.sym(f"x{k}", 12) for k in range(1, N + 1)]
    V = [ca.MX.sym(f"v{k}", nv) for k in range(N)]
    ns = A.shape[1] if opts.model == 1 else n
    SL = [ca.MX.sym(f"sl{k}", ns) for k in range(N)]
    SU = [ca.MX.sym(f"su{k}", ns) for k in range(N)]
    z, Z = opts.slack_linear, opts.slack_quadratic
    J_obj = 0
    g_con, lbg, ubg = [], [], []
    for k in range(N):
        u = ca.DM(Um) @ V[k]
        J_obj += state_cost(X[k], opts.state_weight) + 0.5 * opts.input_weight * ca.sumsqr(u - u_hover)
        J_obj += ca.sum1(z * SL[k] + 0.5 * Z * SL[k] ** 2) + ca.sum1(z * SU[k] + 0.5 * Z * SU[k] ** 2)
        g_con.append(X[k + 1] - rk4(X[k], ca.DM(W) @ u))
        lbg += [0.0] * 12
        ubg += [0.0] * 12
        if opts.model == 1:
            a = ca.DM(A.T) @ u
            eps = opts.zero_moment_tolerance
            g_con += [a + SL[k], a - SU[k]]  # a >= -eps - sl,  a <= eps + su
            lbg += [-eps] * ns + [-np.inf] * ns
            ubg += [np.inf] * ns + [eps] * ns
        else:
            g_con += [u + SL[k], u - SU[k]]  # u >= -sl,  u <= u_max + su
            lbg += [0.0] * ns + [-np.inf] * ns
            ubg += [np.inf] * ns + list(p.u_max)
    J_obj += state_cost(X[N], opts.terminal_weight)

    w = ca.vertcat(*X[1:], *V, *SL, *SU)
    nx_all = 12 * N
    lbw = (
        [-np.inf] * nx_all
        + ([0.0] * (nv * N) if opts.model == 1 else [-np.inf] * (nv * N))
        + [0.0] * (2 * ns * N)
    )
    ubw = (
        [np.inf] * nx_all
        + (list(np.tile(p.u_max, N)) if opts.model == 1 else [np.inf] * (nv * N))
        + [np.inf] * (2 * ns * N)
    )
    v0 = Um.T @ u_hover
    w0 = np.concatenate([np.tile(x0, N), np.tile(v0, N), np.zeros(2 * ns * N)])
    solver = ca.nlpsol(
        "ocp",
        "ipopt",
        {"x": w, "f": J_obj, "g": ca.vertcat(*g_con)},
        {
            "print_time": False,
            "ipopt": {
                "print_level": 0,
                "tol": 1e-12,
                "acceptable_tol": 1e-12,
                "max_iter": 500,
                "sb": "yes",
                "bound_relax_factor": 0.0,
            },
        },
    )
    sol = solver(x0=w0, lbx=lbw, ubx=ubw, lbg=lbg, ubg=ubg)
    assert solver.stats()["success"], solver.stats()["return_status"]
    wopt = np.asarray(sol["x"]).ravel()
    Xo = np.vstack([x0, wopt[:nx_all].reshape(N, 12)])
    Vo = wopt[nx_all : nx_all + nv * N].reshape(N, nv)
    return Xo, Vo @ Um.T, float(sol["f"])


@pytest.mark.parametrize(
    "model, p_ref, eta_deg, slack, active",
    [
        (1, [0.0, 0.0, 0.0], [-15.0, 0.0, 0.0], None, True),  # tilted hover: the zero-moment rows bind
        (1, [0.2, -0.1, 0.1], [0.0, 5.0, 10.0], None, True),
        (2, [0.2, 0.0, 0.1], [0.0, 0.0, 0.0], None, False),
        (2, [0.0, 0.0, 1.5], [0.0, 0.0, 0.0], (0.0, 1.0), True),  # cheap slacks: the soft bounds are violated
    ],
)
def test_sqp_solve_matches_ipopt(model, p_ref, eta_deg, slack, active):
    p = physical(33, 2)
    opts = gtmr_core.NmpcOptions(model=model, horizon=N, dt=DT, qp_tolerance=1e-10, qp_max_iterations=100)
    if slack is not None:
        opts.slack_linear, opts.slack_quadratic = slack
    eta_ref = np.radians(eta_deg)
    solver = gtmr_core.NmpcSolver(p, opts)
    solver.set_reference(p_ref, eta_ref)
    x0 = np.zeros(12)
    solver.initialize(x0)
    rep = solver.solve(x0, iterations=30)
    assert rep.ok and rep.status == 0
    u_hover = solver.hover_input()
    # The hover input is the least-norm solution of W u = [m g R^T e3; 0].
    al = gtmr_core.allocation(p)
    w_h = np.concatenate([p.mass * p.g * gtmr_core.euler_rotation(eta_ref).T @ [0, 0, 1], np.zeros(3)])
    np.testing.assert_allclose(
        u_hover, np.linalg.lstsq(np.vstack([al.F, al.M]), w_h, rcond=None)[0], atol=1e-10
    )

    X_ip, U_ip, J_ip = ocp_ipopt(p, opts, x0, p_ref, eta_ref, u_hover)
    X, U = solver.state_trajectory(), solver.input_trajectory()
    np.testing.assert_allclose(U, U_ip, atol=1e-4)
    np.testing.assert_allclose(X, X_ip, atol=1e-4)
    assert solver.objective() == pytest.approx(J_ip, rel=1e-6)
    if model == 1:
        # The soft zero-moment rows are met, and binding when the rotation needs moment.
        a = np.abs(U @ al.A).max()
        assert a <= opts.zero_moment_tolerance + 1e-8
        assert (a > opts.zero_moment_tolerance - 1e-6) == active
    else:
        assert np.abs(U @ al.M.T).max() < 1e-10
        assert (U.max() > U_MAX + 1e-3) == active
