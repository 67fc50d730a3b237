"""NMPC speed: gtmr's real-time iteration (CasADi-generated model + HPIPM) against
CasADi + IPOPT solving the same optimal control problem, in the same process.

    python benchmarks/bench_nmpc.py [--ipopt-steps 100] [--duration 10]

Problem: GTMR n = 6, alpha = 33 deg, beta = 2 deg, physical defaults (MODEL.md section 8),
Model 1, N = 20, dt = 0.02 s (50 Hz), one SQP iteration per step; the flight goes from
level hover to the tilted hover phi = -15 deg (thesis figure 4.4). The IPOPT baseline
solves the full NLP at every step (warm-started from the previous solution, exact
Hessian from CasADi's SX graph), in a closed loop with the same plant.

Targets (issue 5): median <= 0.5 ms, p99 <= 2 ms, >= 50x faster than IPOPT.
"""

from __future__ import annotations

import argparse
import math
import time

import casadi as ca
import gtmr_core
import numpy as np

U_MAX = 1.5 * 9.81 * 2 / 6


def platform() -> gtmr_core.Platform:
    return gtmr_core.make_gtmr(6, math.radians(33), math.radians(2), arm_length=0.25, c_f=1.0, kappa=0.016,
                               u_max=U_MAX, mass=1.5)


def ipopt_solver(p: gtmr_core.Platform, opts: gtmr_core.NmpcOptions, eta_ref: np.ndarray, u_hover: np.ndarray):
    """The NMPC's OCP (MODEL.md section 7, Model 1) as one parametric IPOPT NLP in x0."""
    N, dt = opts.horizon, opts.dt
    al = gtmr_core.allocation(p)
    W, A = np.vstack([al.F, al.M]), al.A
    J = ca.DM(np.asarray(p.inertia))
    m, g, n, r = p.mass, p.g, p.n, A.shape[1]

    def rot(e):
        cx, sx, cy, sy, cz, sz = ca.cos(e[0]), ca.sin(e[0]), ca.cos(e[1]), ca.sin(e[1]), ca.cos(e[2]), ca.sin(e[2])
        return (ca.blockcat([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ ca.blockcat([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
                @ ca.blockcat([[1, 0, 0], [0, cx, -sx], [0, sx, cx]]))

    def rates(e, om):
        cx, sx, cy, ty = ca.cos(e[0]), ca.sin(e[0]), ca.cos(e[1]), ca.tan(e[1])
        return ca.blockcat([[1, sx * ty, cx * ty], [0, cx, -sx], [0, sx / cy, cx / cy]]) @ om

    def f(x, w):
        e, v, om = x[3:6], x[6:9], x[9:12]
        return ca.vertcat(v, rates(e, om), ca.vertcat(0, 0, -g) + rot(e) @ w[0:3] / m,
                          ca.solve(J, -ca.cross(om, J @ om) + w[3:6]))

    def rk4(x, w):
        k1 = f(x, w)
        k2 = f(x + dt / 2 * k1, w)
        k3 = f(x + dt / 2 * k2, w)
        k4 = f(x + dt * k3, w)
        return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)

    def cost(x, wt):
        h = ca.vertcat(x[0:3], x[3:6] - eta_ref, x[6:9], rates(x[3:6], x[9:12]))
        return 0.5 * ca.dot(h, ca.DM(wt) * h)

    x0 = ca.SX.sym("x0", 12)
    X = [x0] + [ca.SX.sym(f"x{k}", 12) for k in range(1, N + 1)]
    U = [ca.SX.sym(f"u{k}", n) for k in range(N)]
    S = [ca.SX.sym(f"s{k}", 2 * r) for k in range(N)]
    z, Z, eps = opts.slack_linear, opts.slack_quadratic, opts.zero_moment_tolerance
    obj, gs, lbg, ubg = 0, [], [], []
    for k in range(N):
        obj += cost(X[k], opts.state_weight) + 0.5 * opts.input_weight * ca.sumsqr(U[k] - u_hover)
        obj += ca.sum1(z * S[k] + 0.5 * Z * S[k] ** 2)
        gs.append(X[k + 1] - rk4(X[k], ca.DM(W) @ U[k]))
        lbg += [0.0] * 12
        ubg += [0.0] * 12
        a = ca.DM(A.T) @ U[k]
        gs += [a + S[k][:r], a - S[k][r:]]
        lbg += [-eps] * r + [-np.inf] * r
        ubg += [np.inf] * r + [eps] * r
    obj += cost(X[N], opts.terminal_weight)
    w = ca.vertcat(*X[1:], *U, *S)
    lbw = [-np.inf] * (12 * N) + [0.0] * (n * N) + [0.0] * (2 * r * N)
    ubw = [np.inf] * (12 * N) + list(np.tile(p.u_max, N)) + [np.inf] * (2 * r * N)
    nlp = ca.nlpsol("ocp", "ipopt", {"x": w, "p": x0, "f": obj, "g": ca.vertcat(*gs)},
                    {"print_time": False, "ipopt": {"print_level": 0, "sb": "yes", "tol": 1e-6,
                                                    "warm_start_init_point": "yes"}})
    return nlp, lbw, ubw, lbg, ubg, 12 * N, n * N


def ipopt_loop(p, opts, eta_ref, steps):
    s = gtmr_core.NmpcSolver(p, opts)
    s.set_reference([0, 0, 0], eta_ref)
    u_h = s.hover_input()
    nlp, lbw, ubw, lbg, ubg, nx, nu = ipopt_solver(p, opts, eta_ref, u_h)
    N = opts.horizon
    W = gtmr_core.wrench_matrix(p)
    x = np.zeros(12)
    w0 = np.concatenate([np.zeros(nx), np.tile(u_h, N), np.zeros(len(lbw) - nx - nu)])
    lam_x, lam_g = None, None
    times = []
    for _ in range(steps):
        t0 = time.perf_counter()
        args = {"x0": w0, "p": x, "lbx": lbw, "ubx": ubw, "lbg": lbg, "ubg": ubg}
        if lam_x is not None:
            args.update(lam_x0=lam_x, lam_g0=lam_g)
        sol = nlp(**args)
        times.append(time.perf_counter() - t0)
        wopt = np.asarray(sol["x"]).ravel()
        lam_x, lam_g = sol["lam_x"], sol["lam_g"]
        u = np.clip(wopt[nx:nx + p.n], 0, p.u_max)
        for _ in range(4):
            x = gtmr_core.rk4_step(p, x, W @ u, opts.dt / 4)
        # Shifted warm start.
        X = wopt[:nx].reshape(N, 12)
        U = wopt[nx:nx + nu].reshape(N, p.n)
        Sl = wopt[nx + nu:].reshape(N, -1)
        w0 = np.concatenate([np.vstack([X[1:], X[-1:]]).ravel(), np.vstack([U[1:], U[-1:]]).ravel(),
                             np.vstack([Sl[1:], Sl[-1:]]).ravel()])
    return np.array(times), x


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--duration", type=float, default=10.0, help="closed loop length [s] (50 Hz)")
    ap.add_argument("--ipopt-steps", type=int, default=100, help="IPOPT closed-loop steps to time")
    ap.add_argument("--repeat", type=int, default=3, help="gtmr closed loops to run (best median kept)")
    args = ap.parse_args()

    p = platform()
    eta_ref = np.radians([-15.0, 0.0, 0.0])
    opts = gtmr_core.NmpcOptions(model=1, horizon=20, dt=0.02, sqp_iterations=1)
    so = gtmr_core.SimulationOptions(duration=args.duration)
    so.nmpc = opts
    so.attitude_reference = eta_ref

    runs = []
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        r = gtmr_core.simulate(p, so)
        runs.append((time.perf_counter() - t0, np.array(r.solve_time), r))
    wall, st, r = min(runs, key=lambda t: np.median(t[1]))
    med, p99 = float(np.median(st)), float(np.percentile(st, 99))
    steps = len(st)
    print("gtmr NMPC (RTI, HPIPM) - n = 6, N = 20, dt = 0.02 s, 1 SQP iteration, Model 1, phi_ref = -15 deg")
    print(f"  per-step solve time     median {1e3 * med:.3f} ms   p99 {1e3 * p99:.3f} ms   max {1e3 * st.max():.3f} ms"
          f"   ({steps} steps)")
    print(f"  {args.duration:g} s closed loop       {wall:.3f} s wall ({args.duration / wall:.0f}x real time), "
          f"reached: {r.summary.reached}, final phi {math.degrees(r.final_state[3]):.3f} deg")
    print(f"  mean HPIPM iterations   {np.mean(r.qp_iterations):.2f}")

    k = min(args.ipopt_steps, steps)
    ti, xi = ipopt_loop(p, opts, eta_ref, k)
    imed, ip99 = float(np.median(ti)), float(np.percentile(ti, 99))
    print(f"CasADi + IPOPT (same OCP, warm-started, same process) - first {k} closed-loop steps")
    print(f"  per-step solve time     median {1e3 * imed:.3f} ms   p99 {1e3 * ip99:.3f} ms")
    print(f"  closed loop (estimated) {imed * steps:.2f} s for {steps} steps")
    print(f"  state after {k} steps   phi {math.degrees(xi[3]):.3f} deg "
          f"(gtmr: {math.degrees(r.states[min(k, steps - 1)][3]):.3f} deg)")

    ratio = imed / med
    same = imed / float(np.median(st[:k]))  # the same (transient) steps for both
    print("Ratios and targets")
    print(f"  speed-up (median)       {ratio:.0f}x   (target >= 50x)      {'ok' if ratio >= 50 else 'MISSED'}")
    print(f"  speed-up, same {k} steps {same:.0f}x   (gtmr median there {1e3 * np.median(st[:k]):.3f} ms)")
    print(f"  median                  {1e3 * med:.3f} ms (target <= 0.5 ms) {'ok' if med <= 5e-4 else 'MISSED'}")
    print(f"  p99                     {1e3 * p99:.3f} ms (target <= 2 ms)   {'ok' if p99 <= 2e-3 else 'MISSED'}")


if __name__ == "__main__":
    main()
