#!/usr/bin/env python3
"""Seeded closed-loop logs for the side-by-side benchmark (bench/compare.py).

Per axis k the tracking error obeys e_ddot = -w_k^2 e - 2 z_k w_k e_dot (a
stable, underdamped loop: a drone altitude hold for axis 0), integrated
exactly (matrix exponential of the 2x2 system over one sample period); the
reference steps every `step_seconds` by a seeded random amount, which makes e
jump by that amount. Written either in error mode (time, <a>_err,
<a>_err_rate, <a>_err_accel: the exact values plus seeded noise, read
identically by lyapcert and by the NumPy baselines) or in positions mode
(time, <a>_ref, <a>: reference and measured state with sensor noise, so
lyapcert estimates the derivatives).

--mode convex-bench writes instead the data of cvxopt_baseline.py's
bench_data(samples, 1) in physical units (before its unit-RMS scaling):
columns time,e,de,dde with time = 0.01 * row, runs of 1000 samples of a
decaying oscillation with a deterministic 0.01 * sin(0.7071 * (i + 1))
disturbance (the log of `lyapcert certify --method convex` in docs/data.md;
bench/data_bench.cpp's BM_LoadCsvConvexLog writes the same rows).
"""

import argparse

import numpy as np


def expm(a):
    """Matrix exponential by scaling and squaring with a Taylor series."""
    norm = np.abs(a).sum(axis=1).max()
    squarings = max(0, int(np.ceil(np.log2(norm))) + 1) if norm > 0 else 0
    scaled = a / (2.0 ** squarings)
    result = np.eye(a.shape[0])
    term = np.eye(a.shape[0])
    for k in range(1, 20):
        term = term @ scaled / k
        result = result + term
    for _ in range(squarings):
        result = result @ result
    return result


def simulate(samples, axes, rate, step_seconds, noise, seed):
    rng = np.random.default_rng(seed)
    dt = 1.0 / rate
    m = len(axes)
    t = np.arange(samples) * dt
    e = np.zeros((samples, m))
    v = np.zeros((samples, m))
    acc = np.zeros((samples, m))
    ref = np.zeros((samples, m))
    step_every = max(1, int(round(step_seconds * rate)))
    for k in range(m):
        omega = 2.0 + 1.3 * k
        zeta = 0.6 - 0.15 * k
        a = np.array([[0.0, 1.0], [-omega * omega, -2.0 * zeta * omega]])
        phi = expm(a * dt)
        state = np.zeros(2)
        r = 0.0
        for i in range(samples):
            if i % step_every == 0:
                jump = rng.uniform(0.5, 1.0) * rng.choice([-1.0, 1.0])
                r += jump
                state[0] += jump  # e = r - x, x continuous
            e[i, k], v[i, k] = state
            acc[i, k] = a[1] @ state
            ref[i, k] = r
            state = phi @ state
    return t, e, v, acc, ref, rng


def convex_bench(samples):
    """bench_data(samples, 1) of cvxopt_baseline.py, unscaled."""
    i = np.arange(samples)
    run = i // 1000
    t = 0.01 * (i % 1000)
    amplitude = 1.0 + (run % 7) / 3.0
    a, w = 0.3, 2.0
    phase = 0.7 * run
    decay = amplitude * np.exp(-a * t)
    c, s = np.cos(w * t + phase), np.sin(w * t + phase)
    noise = 0.01 * np.sin(0.7071 * (i + 1))
    e = decay * c + noise
    de = decay * (-a * c - w * s)
    dde = decay * ((a * a - w * w) * c + 2 * a * w * s) + 10 * noise
    return np.column_stack([0.01 * i, e, de, dde]), ["time", "e", "de", "dde"]


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--out", required=True)
    p.add_argument("--samples", type=int, required=True)
    p.add_argument("--axes", default="x")
    p.add_argument("--mode", choices=["error", "positions", "convex-bench"], default="error")
    p.add_argument("--rate", type=float, default=100.0, help="samples per second")
    p.add_argument("--step-seconds", type=float, default=4.0)
    p.add_argument("--noise", type=float, default=1e-3, help="noise std (position units)")
    p.add_argument("--seed", type=int, default=1)
    args = p.parse_args()
    if args.mode == "convex-bench":
        table, names = convex_bench(args.samples)
        np.savetxt(args.out, table, delimiter=",", header=",".join(names), comments="",
                   fmt="%.17g")
        return
    axes = args.axes.split(",")
    t, e, v, acc, ref, rng = simulate(args.samples, axes, args.rate, args.step_seconds,
                                      args.noise, args.seed)
    if args.mode == "error":
        cols = [t]
        names = ["time"]
        for k, a in enumerate(axes):
            cols += [e[:, k] + args.noise * rng.standard_normal(len(t)),
                     v[:, k] + args.noise * rng.standard_normal(len(t)),
                     acc[:, k] + args.noise * rng.standard_normal(len(t))]
            names += [a + "_err", a + "_err_rate", a + "_err_accel"]
    else:
        cols = [t]
        names = ["time"]
        for k, a in enumerate(axes):
            x = ref[:, k] - e[:, k] + args.noise * rng.standard_normal(len(t))
            cols += [ref[:, k], x]
            names += [a + "_ref", a]
    np.savetxt(args.out, np.column_stack(cols), delimiter=",", header=",".join(names),
               comments="", fmt="%.17g")


if __name__ == "__main__":
    main()
