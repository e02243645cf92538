"""Certify a tracking loop from a NumPy .npz log, notebook style (docs/python.md).

    PYTHONPATH=build/python python3 examples/python/certify_npz.py [LOG.npz]

LOG.npz holds arrays `t`, `reference`, `state` (1-D, or one column per axis).
Without an argument a log is simulated first and written to a temporary
drone_altitude.npz: an altitude-hold loop (natural frequency 2 rad/s, damping
0.7) stepping between setpoints, with gusts and 5 mm sensor noise, 100 Hz for
30 s (seeded: the same file every run).
"""
import os
import sys
import tempfile

import numpy as np

import lyapcert


def simulate_altitude_log(path, seed=3):
    rng = np.random.default_rng(seed)
    dt, duration = 0.01, 30.0
    t = np.arange(0.0, duration, dt)
    reference = np.select([t < 8, t < 16, t < 24], [10.0, 12.0, 9.0], 11.0)
    wn, zeta = 2.0, 0.7
    z, vz = 9.0, 0.0
    gust = 0.0
    state = np.empty_like(t)
    for i, r in enumerate(reference):
        state[i] = z
        gust += -0.5 * gust * dt + 0.3 * np.sqrt(dt) * rng.standard_normal()
        acceleration = wn * wn * (r - z) - 2 * zeta * wn * vz + gust
        vz += acceleration * dt
        z += vz * dt
    state += 0.005 * rng.standard_normal(t.size)
    np.savez(path, t=t, reference=reference, state=state)


def main():
    if len(sys.argv) > 1:
        path = sys.argv[1]
    else:
        path = os.path.join(tempfile.mkdtemp(prefix="lyapcert-"), "drone_altitude.npz")
        simulate_altitude_log(path)
        print(f"simulated log: {path}")

    log = np.load(path)
    cert = lyapcert.certify(log["t"], reference=log["reference"], state=log["state"],
                            axes="altitude", source=path)
    print(cert.summary())

    # Typed fields for further analysis.
    print("Q =\n", cert.Q)
    print(f"lambda = {cert.lambda_:.3g} /s, level = {cert.level:.3g}, "
          f"ultimate bound |altitude| <= {cert.ultimate_bound[0]:.3g} m")

    # The certificate re-checked on the log with this verifier's thresholds.
    check = lyapcert.verify(cert, log["t"], reference=log["reference"], state=log["state"])
    print("verify:", "holds" if check.holds else "does not hold", f"({check.verdict})")
    return 0 if cert.certified and check.holds else 1


if __name__ == "__main__":
    sys.exit(main())
