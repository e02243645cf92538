"""Shared pieces of the reference-method baselines (DESIGN.md, "The reference
method"): reading the same CSV lyapcert reads, the initialisation, the
command line and the report line. NumPy only (Debian python3-numpy).

The network maps xi = [e; e_dot] (n = 2 per axis) to the n(n+1)/2 entries of a
lower-triangular L: the n diagonal entries first (through Softplus), then the
strictly lower ones column by column (lyapcert's TriangleOrder). Per sample
Q_i = L(xi_i) L(xi_i)^T, c_i = 2 xi_i^T Q_i xi_dot_i + lambda xi_i^T Q_i xi_i,
loss = (1/N) sum_i max(0, c_i + gamma), plain full-batch gradient descent.
"""

import argparse
import csv
import time

import numpy as np


def parse_args(description):
    p = argparse.ArgumentParser(description=description)
    p.add_argument("csv", help="error-mode CSV: time, <axis>_err, <axis>_err_rate, <axis>_err_accel")
    p.add_argument("--axes", default="x", help="comma-separated axis names (columns <axis>_err...)")
    p.add_argument("--epochs", type=int, default=100)
    p.add_argument("--samples", type=int, default=0, help="use only the first K samples (0 = all)")
    p.add_argument("--hidden", default="32,32")
    p.add_argument("--lr", type=float, default=1e-2)
    p.add_argument("--lam", type=float, default=0.1, help="lambda, 1/s")
    p.add_argument("--gamma", type=float, default=1e-4)
    p.add_argument("--seed", type=int, default=1)
    return p.parse_args()


def load(path, axes, samples=0):
    """xi (N x n) = [e; e_dot] and xi_dot (N x n) = [e_dot; e_ddot]."""
    with open(path, newline="", encoding="utf-8-sig") as f:
        header = next(csv.reader(f))
    index = {name.strip(): k for k, name in enumerate(header)}
    cols = [index[a + "_err"] for a in axes] + [index[a + "_err_rate"] for a in axes]
    dcols = [index[a + "_err_rate"] for a in axes] + [index[a + "_err_accel"] for a in axes]
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if samples > 0:
        data = data[:samples]
    return np.ascontiguousarray(data[:, cols]), np.ascontiguousarray(data[:, dcols])


def triangle_order(n):
    order = [(j, j) for j in range(n)]
    for k in range(n):
        for j in range(k + 1, n):
            order.append((j, k))
    return order


def init_params(n, hidden, seed):
    """Weights N(0, 1), biases 0 (the reference's initialisation)."""
    rng = np.random.default_rng(seed)
    widths = [n] + hidden + [n * (n + 1) // 2]
    weights = [rng.standard_normal((widths[l + 1], widths[l])) for l in range(len(widths) - 1)]
    biases = [np.zeros(widths[l + 1]) for l in range(len(widths) - 1)]
    return weights, biases


def softplus(x):
    return np.maximum(x, 0.0) + np.log1p(np.exp(-np.abs(x)))


def sigmoid(x):
    # The correct Softplus derivative, at the raw output (the reference
    # evaluated it at the already-transformed value).
    return 1.0 / (1.0 + np.exp(-x))


def report(method, samples, epochs, seconds, cpu_seconds, losses):
    """One line of key=value pairs: wall and CPU time of the training alone."""
    print(f"method={method} samples={samples} epochs={epochs} train_seconds={seconds:.6f} "
          f"train_cpu_seconds={cpu_seconds:.6f} "
          f"us_per_sample_epoch={1e6 * seconds / (samples * epochs):.4f} "
          f"first_loss={losses[0]!r} final_loss={losses[-1]!r}")


def run(method, train, doc):
    """The command line of a baseline: load, initialise, time `train` alone, report."""
    args = parse_args(doc)
    xi, xi_dot = load(args.csv, args.axes.split(","), args.samples)
    hidden = [int(h) for h in args.hidden.split(",")]
    weights, biases = init_params(xi.shape[1], hidden, args.seed)
    start, start_cpu = time.perf_counter(), time.process_time()
    losses = train(xi, xi_dot, weights, biases, args.epochs, args.lr, args.lam, args.gamma)
    seconds, cpu = time.perf_counter() - start, time.process_time() - start_cpu
    report(method, xi.shape[0], args.epochs, seconds, cpu, losses)
