"""Generate the C code of the NMPC prediction model with CasADi (docs/model.md section 6).

Run by CMake at build time:

    python generate_model.py OUTDIR

writes ``OUTDIR/gtmr_nmpc_model.c`` and ``OUTDIR/gtmr_nmpc_model.h``. The code
needs only libm; no CasADi at run time.

The model is the rigid body driven by its body wrench ``w = [f; tau]`` (6), not
by the rotor inputs: the rotors enter as ``w = W u`` in the C++ solver, so one
generated file serves every platform and every rotor count.

    x = [p (3), eta (3), v (3), omega (3)]       eta = [phi, theta, psi]
    w = [f_body (3), tau_body (3)]               [N], [N m], body frame
    q = [m, J (9, row-major), g, dt, f_ext (3), tau_ext (3)]   (18 parameters)

    p_dot     = v
    eta_dot   = W(eta)^-1 omega                  W as thesis (2.38)
    v_dot     = -g e3 + (R f_body + f_ext) / m   R = Rz(psi) Ry(theta) Rx(phi)
    omega_dot = J^-1 (-omega x J omega + tau_body + tau_ext)

Functions (all outputs dense, column-major):

    gtmr_nmpc_ode(x, w, q)        -> xdot
    gtmr_nmpc_rk4(x, w, q)        -> x_next                  one explicit RK4 step of length dt
    gtmr_nmpc_rk4_sens(x, w, q)   -> x_next, A (12x12), Bw (12x6)   A = dx+/dx, Bw = dx+/dw
    gtmr_nmpc_euler_rates(x)      -> eta_dot (3), E (3x12)   E = d eta_dot / dx (cost residual)
"""

from __future__ import annotations

import sys
from pathlib import Path

import casadi as ca

NX, NW, NQ = 12, 6, 18
NAME = "gtmr_nmpc_model"


def rotation(eta: ca.SX) -> ca.SX:
    """R = Rz(psi) Ry(theta) Rx(phi), thesis (2.1)-(2.3)."""
    phi, theta, psi = eta[0], eta[1], eta[2]
    cx, sx = ca.cos(phi), ca.sin(phi)
    cy, sy = ca.cos(theta), ca.sin(theta)
    cz, sz = ca.cos(psi), ca.sin(psi)
    rx = ca.vertcat(ca.horzcat(1, 0, 0), ca.horzcat(0, cx, -sx), ca.horzcat(0, sx, cx))
    ry = ca.vertcat(ca.horzcat(cy, 0, sy), ca.horzcat(0, 1, 0), ca.horzcat(-sy, 0, cy))
    rz = ca.vertcat(ca.horzcat(cz, -sz, 0), ca.horzcat(sz, cz, 0), ca.horzcat(0, 0, 1))
    return rz @ ry @ rx


def euler_rates(eta: ca.SX, omega: ca.SX) -> ca.SX:
    """eta_dot = W(eta)^-1 omega, the closed-form inverse of thesis (2.38)."""
    phi, theta = eta[0], eta[1]
    cx, sx = ca.cos(phi), ca.sin(phi)
    cy, ty = ca.cos(theta), ca.tan(theta)
    winv = ca.vertcat(
        ca.horzcat(1, sx * ty, cx * ty), ca.horzcat(0, cx, -sx), ca.horzcat(0, sx / cy, cx / cy)
    )
    return winv @ omega


def inertia(q: ca.SX) -> ca.SX:
    return ca.reshape(q[1:10], 3, 3).T  # row-major in q


def ode(x: ca.SX, w: ca.SX, q: ca.SX, Jinv: ca.SX) -> ca.SX:
    """Continuous dynamics of docs/model.md section 6; Jinv = J^-1, inverted once per call of
    the generated function (a symbolic solve in every RK4 stage cost 8 % more time)."""
    eta, v, omega = x[3:6], x[6:9], x[9:12]
    m, J = q[0], inertia(q)
    g, f_ext, tau_ext = q[10], q[12:15], q[15:18]
    R = rotation(eta)
    v_dot = ca.vertcat(0, 0, -g) + (R @ w[0:3] + f_ext) / m
    omega_dot = Jinv @ (-ca.cross(omega, J @ omega) + w[3:6] + tau_ext)
    return ca.vertcat(v, euler_rates(eta, omega), v_dot, omega_dot)


def rk4(x: ca.SX, w: ca.SX, q: ca.SX) -> ca.SX:
    """One explicit Runge-Kutta 4 step of length q[11], the input held constant."""
    dt = q[11]
    Jinv = ca.inv(inertia(q))
    k1 = ode(x, w, q, Jinv)
    k2 = ode(x + dt / 2 * k1, w, q, Jinv)
    k3 = ode(x + dt / 2 * k2, w, q, Jinv)
    k4 = ode(x + dt * k3, w, q, Jinv)
    return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)


def functions() -> list:
    x, w, q = ca.SX.sym("x", NX), ca.SX.sym("w", NW), ca.SX.sym("q", NQ)
    xn = rk4(x, w, q)
    ed = euler_rates(x[3:6], x[9:12])
    dense = ca.densify
    return [
        ca.Function(
            "gtmr_nmpc_ode", [x, w, q], [ode(x, w, q, ca.inv(inertia(q)))], ["x", "w", "q"], ["xdot"]
        ),
        ca.Function("gtmr_nmpc_rk4", [x, w, q], [xn], ["x", "w", "q"], ["x_next"]),
        ca.Function(
            "gtmr_nmpc_rk4_sens",
            [x, w, q],
            [xn, dense(ca.jacobian(xn, x)), dense(ca.jacobian(xn, w))],
            ["x", "w", "q"],
            ["x_next", "A", "Bw"],
        ),
        ca.Function("gtmr_nmpc_euler_rates", [x], [ed, dense(ca.jacobian(ed, x))], ["x"], ["eta_dot", "E"]),
    ]


def main(argv: list) -> int:
    if len(argv) != 2:
        print("usage: generate_model.py OUTDIR", file=sys.stderr)
        return 2
    out = Path(argv[1])
    out.mkdir(parents=True, exist_ok=True)
    gen = ca.CodeGenerator(
        f"{NAME}.c", {"with_header": True, "casadi_real": "double", "casadi_int": "long long"}
    )
    for f in functions():
        gen.add(f)
    gen.generate(f"{out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
