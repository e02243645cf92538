#!/usr/bin/env python3
"""The reference method's training as its predecessor ran it: a per-sample
Python loop (forward and backward of each sample, every epoch), gradients
summed over the samples, one plain gradient-descent step per epoch.

Prints the wall time of the training epochs alone (no start-up, no loading)
and the first and final loss. Same mathematics, initialisation and report
line as paper_vectorized.py, so the losses agree to rounding.
"""


import numpy as np

import paper_common as pc


def train(xi, xi_dot, weights, biases, epochs, lr, lam, gamma):
    samples, n = xi.shape
    order = pc.triangle_order(n)
    layers = len(weights)
    losses = []
    for _ in range(epochs):
        grads_w = [np.zeros_like(w) for w in weights]
        grads_b = [np.zeros_like(b) for b in biases]
        loss = 0.0
        for i in range(samples):
            x = xi[i]
            xd = xi_dot[i]
            acts = [x]
            for l in range(layers):
                z = weights[l] @ acts[-1] + biases[l]
                acts.append(np.maximum(z, 0.0) if l + 1 < layers else z)
            raw = acts[-1]
            lmat = np.zeros((n, n))
            for t, (j, k) in enumerate(order):
                lmat[j, k] = pc.softplus(raw[t]) if j == k else raw[t]
            q = lmat @ lmat.T
            c = 2.0 * (x @ q @ xd) + lam * (x @ q @ x)
            # Forward and backward for every sample, as an autograd loop
            # does; an inactive hinge contributes a zero gradient.
            active = 1.0 if c + gamma > 0.0 else 0.0
            loss += active * (c + gamma)
            gq = (active / samples) * np.outer(x, 2.0 * xd + lam * x)
            dl = (gq + gq.T) @ lmat
            delta = np.empty_like(raw)
            for t, (j, k) in enumerate(order):
                delta[t] = dl[j, k] * pc.sigmoid(raw[t]) if j == k else dl[j, k]
            for l in reversed(range(layers)):
                grads_w[l] += np.outer(delta, acts[l])
                grads_b[l] += delta
                if l > 0:
                    delta = (weights[l].T @ delta) * (acts[l] > 0.0)
        losses.append(loss / samples)
        for l in range(layers):
            weights[l] -= lr * grads_w[l]
            biases[l] -= lr * grads_b[l]
    return losses


if __name__ == "__main__":
    pc.run("loop", train, __doc__)
