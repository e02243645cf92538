#!/usr/bin/env python3
"""The reference method's training, full-batch and vectorised with NumPy.

Prints the wall time of the training epochs alone (no start-up, no loading)
and the first and final loss (the loss of the last epoch's forward pass).
Same mathematics, initialisation and report line as paper_loop.py.
"""


import numpy as np

import paper_common as pc


def train(xi, xi_dot, weights, biases, epochs, lr, lam, gamma):
    """Samples along the columns (features x N), so every operation is a
    long contiguous vector operation or one matrix product per layer.
    c_i = 2 xi_i^T Q_i xi_dot_i + lam xi_i^T Q_i xi_i = xi_i^T Q_i w_i with
    w_i = 2 xi_dot_i + lam xi_i, and with Q_i = L_i L_i^T it equals a_i . b_i,
    a_i = L_i^T xi_i, b_i = L_i^T w_i: the per-sample Q without forming
    N small matrices (NumPy's stacked 2x2 products are far slower)."""
    samples, n = xi.shape
    order = pc.triangle_order(n)
    x_t = np.ascontiguousarray(xi.T)  # n x N
    w_t = np.ascontiguousarray((2.0 * xi_dot + lam * xi).T)
    losses = []
    layers = len(weights)
    for _ in range(epochs):
        acts = [x_t]
        for l in range(layers):
            z = weights[l] @ acts[-1]
            z += biases[l][:, None]
            acts.append(np.maximum(z, 0.0) if l + 1 < layers else z)
        raw = acts[-1]  # p x N
        entries = np.empty_like(raw)  # entries of L_i in triangle order
        entries[:n] = pc.softplus(raw[:n])
        entries[n:] = raw[n:]
        a = np.zeros((n, samples))
        b = np.zeros((n, samples))
        for t, (j, k) in enumerate(order):
            a[k] += entries[t] * x_t[j]
            b[k] += entries[t] * w_t[j]
        hinge = (a * b).sum(axis=0) + gamma
        losses.append(float(np.maximum(hinge, 0.0).sum() / samples))

        # Backward: dc_i/dL_jk = xi_j b_k + w_j a_k; Softplus' = sigmoid(raw).
        g = (hinge > 0.0) / samples
        delta = np.empty_like(raw)
        for t, (j, k) in enumerate(order):
            delta[t] = g * (x_t[j] * b[k] + w_t[j] * a[k])
        delta[:n] *= pc.sigmoid(raw[:n])
        grads_w = [None] * layers
        grads_b = [None] * layers
        for l in reversed(range(layers)):
            grads_w[l] = delta @ acts[l].T
            grads_b[l] = delta.sum(axis=1)
            if l > 0:
                delta = (weights[l].T @ delta) * (acts[l] > 0.0)
        for l in range(layers):
            weights[l] -= lr * grads_w[l]
            biases[l] -= lr * grads_b[l]
    return losses


if __name__ == "__main__":
    pc.run("vectorized", train, __doc__)
