#!/usr/bin/python3
"""cvxopt baseline for bench/convex_bench.cpp: the same programme on the same data.

    min eps  s.t.  c_i(Q) = xi_i' Q (2 xi_dot_i + lam xi_i) <= eps  (all i),
                   tr Q = n,  Q >= (n / max_condition) I,

in lyapcert's learning coordinates (unit RMS per component, time unit
1/rate_scale), lam = 0.5 / rate_scale. The data follow the seed-free formula of
BenchData() in convex_bench.cpp. Prints the solve time of cvxopt alone.

With a third argument "cvar" or "hinge", the objective of ConvexObjective::kCvar
(beta = 0.05) or kHinge (gamma = 0.01) instead, as the exact LP with one slack
per sample (sparse G; cvxopt's KKT system is dense in the N slacks, so keep
N to a few thousand):
    cvar:  min t + 1/(beta N) sum u_i   s.t. u_i >= c_i(Q) - t, u_i >= 0,
    hinge: min 1/N sum u_i              s.t. u_i >= c_i(Q) + gamma, u_i >= 0.

Usage: cvxopt_baseline.py N n [max|cvar|hinge]   (e.g. 100000 2)
"""
import sys
import time

import numpy as np
from cvxopt import matrix, solvers, spmatrix


def bench_data(count, m):
    n = 2 * m
    i = np.arange(count)
    run = i // 1000
    t = 0.01 * (i % 1000)
    amplitude = 1.0 + (run % 7) / 3.0
    xi = np.empty((count, n))
    xi_dot = np.empty((count, n))
    for k in range(m):
        a, w = 0.3 + 0.1 * k, 2.0 + 0.5 * k
        phase = 0.7 * (run + k)
        decay = amplitude * np.exp(-a * t)
        c, s = np.cos(w * t + phase), np.sin(w * t + phase)
        noise = 0.01 * np.sin(0.7071 * ((i + 1) * (k + 1)))
        xi[:, k] = decay * c + noise
        xi[:, m + k] = decay * (-a * c - w * s)
        xi_dot[:, k] = xi[:, m + k]
        xi_dot[:, m + k] = decay * ((a * a - w * w) * c + 2 * a * w * s) + 10 * noise
    scale = np.sqrt((xi ** 2).mean(axis=0))
    rate_scale = np.mean(scale[m:] / scale[:m])
    return xi / scale, xi_dot / scale / rate_scale, rate_scale


def constraint_rows(xi, xi_dot, lam):
    """Packed pairs (j <= k) and the N x len(pairs) matrix a with c_i = a_i . q:
    a = xi_j y_k + xi_k y_j (j < k), xi_j y_j (j = k), y = 2 xi_dot + lam xi."""
    n = xi.shape[1]
    pairs = [(j, k) for j in range(n) for k in range(j, n)]
    y = 2 * xi_dot + lam * xi
    a = np.empty((xi.shape[0], len(pairs)))
    for p, (j, k) in enumerate(pairs):
        a[:, p] = xi[:, j] * y[:, j] if j == k else xi[:, j] * y[:, k] + xi[:, k] * y[:, j]
    return pairs, a


def feasible_set(n, pairs, nv, max_condition):
    """F = {tr Q = n, Q >= delta I} over nv variables (q packed first):
    -Q + S = -delta I as (Gs, hs) (column-major vec of n x n), tr Q = n as A."""
    gs = np.zeros((n * n, nv))
    for p, (j, k) in enumerate(pairs):
        gs[j * n + k, p] = -1.0
        gs[k * n + j, p] = -1.0
    hs = matrix(-(n / max_condition) * np.eye(n))
    a_eq = np.zeros((1, nv))
    for p, (j, k) in enumerate(pairs):
        if j == k:
            a_eq[0, p] = 1.0
    return gs, hs, a_eq


def solve(xi, xi_dot, lam, max_condition=100.0):
    count, n = xi.shape
    pairs, a = constraint_rows(xi, xi_dot, lam)
    nv = len(pairs) + 1  # q (packed), eps
    c = matrix(np.r_[np.zeros(len(pairs)), 1.0])
    g_lin = matrix(np.c_[a, -np.ones(count)])
    h_lin = matrix(np.zeros(count))
    gs, hs, a_eq = feasible_set(n, pairs, nv, max_condition)
    solvers.options["show_progress"] = False
    start, cpu = time.perf_counter(), time.process_time()
    result = solvers.sdp(c, Gl=g_lin, hl=h_lin, Gs=[matrix(gs)], hs=[hs], A=matrix(a_eq),
                         b=matrix([float(n)]))
    return time.perf_counter() - start, time.process_time() - cpu, result


def solve_slacked(xi, xi_dot, lam, objective, max_condition=100.0, beta=0.05, gamma=0.01):
    count, n = xi.shape
    pairs, a = constraint_rows(xi, xi_dot, lam)
    p = len(pairs)
    has_t = objective == "cvar"
    first_u = p + (1 if has_t else 0)
    nv = first_u + count
    kappa = 1.0 / (beta * count) if has_t else 1.0 / count
    c = np.zeros(nv)
    if has_t:
        c[p] = 1.0
    c[first_u:] = kappa
    # Rows 0..N-1: a_i q - t - u_i <= -gamma (hinge: no t, h = -gamma); rows N..2N-1: -u_i <= 0.
    values, rows, cols = [], [], []
    for col in range(p):
        values += list(a[:, col]); rows += list(range(count)); cols += [col] * count
    if has_t:
        values += [-1.0] * count; rows += list(range(count)); cols += [p] * count
    values += [-1.0] * count; rows += list(range(count)); cols += list(range(first_u, nv))
    values += [-1.0] * count; rows += list(range(count, 2 * count)); cols += list(range(first_u, nv))
    g_lin = spmatrix(values, rows, cols, (2 * count, nv))
    h_lin = matrix(np.r_[np.full(count, 0.0 if has_t else -gamma), np.zeros(count)])
    gs, hs, a_eq = feasible_set(n, pairs, nv, max_condition)
    solvers.options["show_progress"] = False
    start, cpu = time.perf_counter(), time.process_time()
    result = solvers.sdp(matrix(c), Gl=g_lin, hl=h_lin, Gs=[matrix(gs)], hs=[hs],
                         A=matrix(a_eq), b=matrix([float(n)]))
    return time.perf_counter() - start, time.process_time() - cpu, result


def main():
    count = int(sys.argv[1]) if len(sys.argv) > 1 else 100000
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    objective = sys.argv[3] if len(sys.argv) > 3 else "max"
    xi, xi_dot, rate_scale = bench_data(count, n // 2)
    if objective == "max":
        seconds, cpu, result = solve(xi, xi_dot, 0.5 / rate_scale)
    else:
        seconds, cpu, result = solve_slacked(xi, xi_dot, 0.5 / rate_scale, objective)
    print(f"cvxopt {objective} N={count} n={n} status={result['status']} "
          f"objective={result['primal objective']:.9g} "
          f"solve_seconds={seconds:.3f} solve_cpu_seconds={cpu:.3f}")


if __name__ == "__main__":
    main()
