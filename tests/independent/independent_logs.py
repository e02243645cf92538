"""Labelled tracking logs from a simulator that shares no code with lyapcert's.

lyapcert's own suite (tests/unit/support/labelled_suite.h) is simulated by
src/simulate, the code the verdict was developed against. These logs come
from a second, independent model of what users log: a plant x'' = u + w per
axis driven by a controller written the way real ones are (PD on the error
with its derivative kick at a setpoint step, PD on the measurement, PID,
an actuator that saturates, coupled axes), integrated by RK4 on a fine grid
and sampled at the log's rate with sensor noise, quantisation and, for
ADS-B-like captures, irregular intervals of 20-70 s. Each class draws its
gains, moves and noise from the seed, so a draw is not an instance tuned to.

`cases(seed)` lists the classes of issue 10 and DESIGN.md (smoothed steps,
acceleration-limited moves, minimum-jerk joints, a 1 Hz altitude hold, a
sparse quantised capture, a weakly excited coupled axis, a 1 kHz encoder,
a disturbance-dominated 500 Hz joint; growing oscillations, a loss of
damping, an unstable axis, a limit cycle, a loss of altitude at a constant
setpoint, also slow and begun early in the log; a 1 Hz climb; a log that never leaves the noise
floor), each with its label and, for linear loops, the best quadratic rate
2 min |Re p|. `write_log` writes t, r0.., x0.. and the errors e0.. = r - x.
"""
import numpy as np


def _minimum_jerk(t, t0, t1, a, b):
    s = np.clip((t - t0) / (t1 - t0), 0, 1)
    return a + (b - a) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def _filtered_step(t, t0, tau, size):
    """A step through a first-order filter (its rate jumps at t0)."""
    return np.where(t < t0, 0.0, size * (1 - np.exp(-np.maximum(t - t0, 0) / tau)))


def _trapezoid_move(t, t0, distance, v_max, a_max):
    """An acceleration-limited move of `distance` starting at t0."""
    d, sign = abs(distance), np.sign(distance)
    ta = v_max / a_max
    if a_max * ta * ta > d:
        ta = np.sqrt(d / a_max)
        v_max = a_max * ta
    tc = (d - a_max * ta * ta) / v_max
    s = np.maximum(t - t0, 0)
    p = np.where(s < ta, 0.5 * a_max * s**2,
                 np.where(s < ta + tc, 0.5 * a_max * ta**2 + v_max * (s - ta),
                          np.where(s < 2 * ta + tc, d - 0.5 * a_max * (2 * ta + tc - s)**2, d)))
    return sign * p


def _steps(t, times, sizes):
    """A staircase: sizes[j] added at times[j]."""
    r = np.zeros_like(t)
    for t0, size in zip(times, sizes):
        r = r + np.where(t >= t0, size, 0.0)
    return r


def best_rate(k, d):
    """-2 max Re p of [0 I; -K -D]: the best decay rate of any quadratic V (negative when
    the loop is unstable)."""
    k, d = np.atleast_2d(k), np.atleast_2d(d)
    m = k.shape[0]
    a = np.block([[np.zeros((m, m)), np.eye(m)], [-k, -d]])
    return -2 * np.linalg.eigvals(a).real.max()


class Case:
    """One labelled log: `label` stable / unstable / noise_floor; `expect` the verdict
    from positions ('certified', 'not_certified', 'inconclusive', or 'not_alarm': anything
    but not_certified); `expect_errors` the same from errors alone (None: only safe)."""

    def __init__(self, name, label, expect, expect_errors, axes, duration, rate_hz, reference,
                 control, noise, quantum=0.0, load=None, x0=None, sparse=None, fine=None,
                 best=0.0):
        self.name, self.label, self.expect, self.expect_errors = name, label, expect, expect_errors
        self.axes, self.duration, self.rate_hz = axes, duration, rate_hz
        self.reference, self.control, self.noise, self.quantum = reference, control, noise, quantum
        self.load, self.x0, self.sparse, self.fine, self.best = load, x0, sparse, fine, best


def _pd_on_error(kp, kd, saturation=None):
    kp, kd = np.atleast_1d(kp), np.atleast_1d(kd)

    def control(r, r_rate, x, v, t):
        u = kp * (r - x) + kd * (r_rate - v)  # the derivative kicks at a setpoint step
        return u if saturation is None else np.clip(u, -saturation, saturation)
    return control


def _pd_on_measurement(kp, kd):
    kp, kd = np.atleast_1d(kp), np.atleast_1d(kd)
    return lambda r, r_rate, x, v, t: kp * (r - x) - kd * v


def _loss_of_altitude(name, wn, z, t_fail, sink):
    """A 36,000 ft cruise whose hold (PD on the measurement) lets go at t_fail: from then
    on a drag-limited descent towards `sink` ft/s to the log's end (ADS-B-like: 25 ft
    steps, a position every 4-12 s)."""
    def control(r, r_rate, x, v, t):
        if t < t_fail:
            return wn * wn * (r - x) - 2 * z * wn * v
        return -0.05 * (v + sink)
    return Case(name, "unstable", "not_certified", "not_certified", 1, 1800, 1,
                lambda t: np.full((len(t), 1), 36000.0), control, 2.0, quantum=25, x0=[36000],
                sparse=(4, 12), fine=0.2)


def cases(seed):
    """The classes, their parameters drawn from `seed`."""
    rng = np.random.default_rng(seed)
    u = rng.uniform
    out = []

    wn, z = u(3, 8), u(0.4, 0.9)
    sizes, tau = rng.uniform(0.5, 2, 6) * (-1) ** np.arange(6), u(0.2, 0.8)
    out.append(Case(
        "smoothed_steps", "stable", "certified", "not_alarm", 1, 32, 100,
        lambda t: sum(_filtered_step(t, 2 + 5 * j, tau, s) for j, s in enumerate(sizes))[:, None],
        _pd_on_error(wn * wn, 2 * z * wn), 0.003, best=best_rate(wn * wn, 2 * z * wn)))

    wn, z = u(2, 6), u(0.5, 1.0)
    moves = rng.uniform(0.5, 2, 5) * (-1) ** np.arange(5)
    out.append(Case(
        "acceleration_limited_moves", "stable", "certified", "not_alarm", 1, 42, 50,
        lambda t: sum(_trapezoid_move(t, 1 + 8 * j, d, 1.0, 2.0)
                      for j, d in enumerate(moves))[:, None],
        _pd_on_measurement(wn * wn, 2 * z * wn), 0.002, best=best_rate(wn * wn, 2 * z * wn)))

    wn, z = rng.uniform(15, 40, 3), rng.uniform(0.5, 0.9, 3)
    points = rng.uniform(-1, 1, (6, 3))

    def joints(t):
        r = np.tile(points[0], (len(t), 1))
        for j in range(5):
            t0 = 0.5 + 1.5 * j
            for k in range(3):
                r[:, k] = np.where(t >= t0, _minimum_jerk(t, t0, t0 + 1, points[j, k],
                                                          points[j + 1, k]), r[:, k])
        return r
    out.append(Case(
        "minimum_jerk_joints", "stable", "certified", "not_alarm", 3, 9, 500, joints,
        _pd_on_error(wn * wn, 2 * z * wn), 2e-4, quantum=1e-4,
        best=best_rate(np.diag(wn * wn), np.diag(2 * z * wn))))

    wn, z = u(0.02, 0.05), u(0.6, 1.0)
    altitudes = rng.uniform(-3000, 3000, 4)
    out.append(Case(
        "altitude_hold_1hz", "stable", "certified", "not_alarm", 1, 3600, 1,
        lambda t: (30000 + _steps(t, 300 + 800 * np.arange(4),
                                  np.diff(np.concatenate([[0], altitudes]))))[:, None],
        _pd_on_error(wn * wn, 2 * z * wn), 3.0, x0=[30000], fine=0.05,
        best=best_rate(wn * wn, 2 * z * wn)))

    wn, z, climb = u(0.006, 0.012), u(0.7, 1.0), u(1500, 3000)
    out.append(Case(
        "adsb_capture", "stable", "not_alarm", "not_alarm", 1, 2400, 1,
        lambda t: (33000 + np.where(t >= 120, climb, 0.0))[:, None],
        _pd_on_measurement(wn * wn, 2 * z * wn), 2.0, quantum=25, x0=[33000], sparse=(20, 70),
        fine=0.2, best=best_rate(wn * wn, 2 * z * wn)))

    k = np.array([[u(3, 6), 0.4], [0.2, u(2, 4)]])
    d = np.array([[u(2, 3), 0.2], [0.1, u(2, 3)]])
    x_moves, y_move = rng.uniform(1, 3, 4) * (-1) ** np.arange(4), u(0.1, 0.2)
    out.append(Case(
        "coupled_weak_axis", "stable", "certified", "certified", 2, 60, 100,
        lambda t: np.stack([_steps(t, 5 + 12 * np.arange(4), x_moves),
                            _steps(t, [30], [y_move])], axis=1),
        lambda r, r_rate, x, v, t: k @ (r - x) + d @ (r_rate - v), 0.004, best=best_rate(k, d)))

    kp, ki, kd = u(20, 40), u(5, 20), u(6, 10)
    pid_steps = rng.uniform(0.3, 1, 4) * (-1) ** np.arange(4)
    integral = {"value": 0.0, "t": 0.0}

    def pid(r, r_rate, x, v, t):
        # The integral advances once per fine step (the RK4 stages share it).
        if t > integral["t"]:
            integral["value"] += (t - integral["t"]) * float((r - x)[0])
            integral["t"] = t
        return kp * (r - x) + ki * integral["value"] + kd * (r_rate - v)
    out.append(Case(
        "pid_steps", "stable", "certified", "certified", 1, 17, 200,
        lambda t: _steps(t, 1 + 4 * np.arange(4), pid_steps)[:, None], pid, 1e-3))

    wn = u(3, 5)
    sat_steps = rng.uniform(2, 4, 4) * (-1) ** np.arange(4)
    out.append(Case(
        "saturated_steps", "stable", "certified", "certified", 1, 40, 100,
        lambda t: _steps(t, 2 + 10 * np.arange(4), sat_steps)[:, None],
        _pd_on_error(wn * wn, 1.6 * wn, saturation=u(4, 8)), 0.003))

    wn = u(30, 60)
    enc_steps = rng.uniform(0.05, 0.2, 4) * (-1) ** np.arange(4)
    out.append(Case(
        "encoder_joint_1khz", "stable", "certified", "certified", 1, 4, 1000,
        lambda t: _steps(t, 0.3 + 0.9 * np.arange(4), enc_steps)[:, None],
        _pd_on_error(wn * wn, 1.4 * wn), 0.0, quantum=2 * np.pi / 4096,
        best=best_rate(wn * wn, 1.4 * wn)))

    load_steps = rng.uniform(0.04, 0.08, 4) * (-1) ** np.arange(4)
    out.append(Case(
        "disturbance_dominated_joint", "stable", "not_alarm", "not_alarm", 1, 10, 500,
        lambda t: _steps(t, 1.25 + 2.5 * np.arange(4), load_steps)[:, None],
        _pd_on_error(6400, 112), 1e-4, load=(120, 0.5), fine=5e-4, best=best_rate(6400, 112)))

    wn, z = u(0.8, 2), -u(0.01, 0.05)
    out.append(Case(
        "growing_oscillation", "unstable", "not_certified", None, 1, 200, 20,
        lambda t: np.zeros((len(t), 1)), _pd_on_error(wn * wn, 2 * z * wn), 0.005, x0=[0.05],
        fine=0.005))

    wn = u(2, 4)

    # The gains are bound here (default arguments): a closure would read the names'
    # last values in cases(), the next classes' draws.
    def losing_damping(r, r_rate, x, v, t, wn=wn):
        return wn * wn * (r - x) + (1.4 * wn if t < 20 else -0.3) * (r_rate - v)
    out.append(Case(
        "loss_of_damping", "unstable", "not_certified", None, 1, 40, 50,
        lambda t: _steps(t, 2 + 5 * np.arange(5), (-1.0) ** np.arange(5))[:, None],
        losing_damping, 0.003))

    k2, d2 = np.diag([u(3, 6), u(3, 6)]), np.diag([u(2, 3), -u(0.05, 0.2)])
    out.append(Case(
        "one_axis_unstable", "unstable", "not_certified", None, 2, 60, 100,
        lambda t: np.stack([_steps(t, 3 + 10 * np.arange(5), (-1.0) ** np.arange(5)),
                            np.zeros(len(t))], axis=1),
        lambda r, r_rate, x, v, t: k2 @ (r - x) + d2 @ (r_rate - v), 0.003, x0=[0, 0.05]))

    # A cruise at a constant setpoint whose hold fails: from t_fail the aircraft sinks
    # towards a descent rate of 8-40 ft/s and the log ends in the loss (ADS-B-like: 25 ft
    # steps, a position every 4-12 s).
    wn, z = u(0.02, 0.05), u(0.7, 1.0)
    t_fail, sink = u(900, 1300), u(8, 40)
    out.append(_loss_of_altitude("loss_of_altitude", wn, z, t_fail, sink))

    w, mu, a = u(1, 3), u(0.2, 0.5), u(0.2, 0.5)

    def van_der_pol(r, r_rate, x, v, t):
        e = r - x  # ë = -w² e + mu (1 - e²/a²) ė: a limit cycle of amplitude ≈ 2a
        return w * w * e - mu * (1 - e * e / (a * a)) * (r_rate - v)
    out.append(Case(
        "limit_cycle", "unstable", "not_certified", None, 1, 60, 100,
        lambda t: np.zeros((len(t), 1)), van_der_pol, 0.003, x0=[0.05]))

    wn = u(2, 6)
    out.append(Case(
        "noise_floor_only", "noise_floor", "inconclusive", "inconclusive", 1, 30, 100,
        lambda t: np.zeros((len(t), 1)), _pd_on_error(wn * wn, 1.4 * wn), 0.01))

    # A slow loss begun early: the hold lets go at 600-1000 s of 1,800 and the aircraft
    # sinks at 2-8 ft/s, so the log's first half already holds part of the loss (drawn
    # last: the classes above keep their draws).
    wn, z = u(0.02, 0.05), u(0.7, 1.0)
    t_fail, sink = u(600, 1000), u(2, 8)
    out.append(_loss_of_altitude("slow_early_loss_of_altitude", wn, z, t_fail, sink))

    # A 1 Hz altitude hold flown through an acceleration-limited climb and descent
    # (3,000 ft at 10-30 ft/s, 0.5 ft/s²): its error grows while the reference accelerates.
    wn, z, climb_rate = u(0.02, 0.05), u(0.6, 1.0), u(10, 30)
    out.append(Case(
        "altitude_climb_1hz", "stable", "certified", "not_alarm", 1, 2400, 1,
        lambda t, v=climb_rate: (30000 + _trapezoid_move(t, 600, 3000, v, 0.5)
                                 - _trapezoid_move(t, 1500, 3000, v, 0.5))[:, None],
        _pd_on_error(wn * wn, 2 * z * wn), 3.0, x0=[30000], fine=0.05,
        best=best_rate(wn * wn, 2 * z * wn)))
    return out


def wide_cases(seed):
    """Wider draws of the same families (sweep.py with FAMILY=wide; not run by ctest):
    filtered steps at 50-500 Hz with noise up to 2 % of a step, minimum-jerk moves under
    a PD on the measurement, a 3-axis attitude loop, a 0.2-1 Hz loop on an integer grid,
    ADS-B cruises in turbulence and at rest, growing and undamped loops under steps, a
    slow divergence, a slow early loss of altitude, stiff joints under loads of every
    size. Values are bound into each closure (default arguments)."""
    rng = np.random.default_rng(seed * 31 + 5)
    u = rng.uniform
    out = []

    # Smoothed steps, wide: rate, bandwidth, damping, filter, noise relative to the steps.
    hz = rng.choice([50, 100, 200, 500])
    wn, z = u(2, 20), u(0.3, 1.0)
    tau = u(0.1, 2.0) / wn
    sizes = rng.uniform(0.3, 3, 6) * (-1) ** np.arange(6)
    gap = max(10 / (z * wn), 1.0)
    out.append(Case(
        "smoothed_steps_wide", "stable", "certified", "not_alarm", 1, 6 * gap + 1, hz,
        lambda t, gap=gap, tau=tau, sizes=sizes: sum(
            _filtered_step(t, 0.5 + gap * j, tau, s) for j, s in enumerate(sizes))[:, None],
        _pd_on_error(wn * wn, 2 * z * wn), u(0.001, 0.02), best=best_rate(wn * wn, 2 * z * wn)))

    # Minimum-jerk moves of one axis, PD on the measurement, with moves of varied length.
    hz = rng.choice([100, 200, 1000])
    wn, z = u(5, 30), u(0.5, 0.95)
    pts = rng.uniform(-1, 1, 6)
    durs = rng.uniform(0.3, 2.0, 5)
    starts = 0.3 + np.concatenate([[0], np.cumsum(durs[:-1] + 8 / (z * wn))])

    def mj(t):
        r = np.full(len(t), pts[0])
        for j in range(5):
            r = np.where(t >= starts[j], _minimum_jerk(t, starts[j], starts[j] + durs[j],
                                                       pts[j], pts[j + 1]), r)
        return r[:, None]
    out.append(Case(
        "min_jerk_on_measurement", "stable", "certified", "not_alarm", 1,
        starts[-1] + durs[-1] + 8 / (z * wn), hz, mj,
        _pd_on_measurement(wn * wn, 2 * z * wn), u(1e-4, 3e-3), quantum=rng.choice([0, 1e-4]),
        best=best_rate(wn * wn, 2 * z * wn)))

    # A 3-axis attitude loop at 250 Hz, weak coupling, steps on each axis at its own times.
    wn3, z3 = rng.uniform(8, 25, 3), rng.uniform(0.5, 0.9, 3)
    kk = np.diag(wn3 * wn3) + rng.uniform(-0.05, 0.05, (3, 3)) * wn3.min() ** 2
    dd = np.diag(2 * z3 * wn3)
    st = rng.uniform(0.1, 0.5, (3, 4)) * (-1) ** np.arange(4)
    times = [0.5 + 2.0 * np.arange(4) + 0.6 * k for k in range(3)]
    out.append(Case(
        "attitude_3axis", "stable", "certified", "certified", 3, 9.5, 250,
        lambda t: np.stack([_steps(t, times[k], st[k]) for k in range(3)], axis=1),
        lambda r, r_rate, x, v, t: kk @ (r - x) + dd @ (r_rate - v), u(5e-4, 3e-3),
        best=best_rate(kk, dd)))

    # A slow loop sampled at 0.2-1 Hz: setpoint steps, an integer-quantised sensor.
    hz = rng.choice([0.2, 0.5, 1.0])
    wn, z = u(0.01, 0.08), u(0.5, 1.0)
    gap = 10 / (z * wn)
    lv = rng.uniform(200, 2000, 4) * (-1) ** np.arange(4)
    out.append(Case(
        "slow_loop_quantised", "stable", "certified", "certified", 1, 4 * gap + 50, hz,
        lambda t, gap=gap, lv=lv: (1000 + _steps(t, 50 + gap * np.arange(4), lv))[:, None],
        _pd_on_error(wn * wn, 2 * z * wn), u(0.5, 5), quantum=1.0, x0=[1000], fine=0.05,
        best=best_rate(wn * wn, 2 * z * wn)))

    # ADS-B cruise in turbulence: the hold is pushed by an unmeasured load, 25 ft steps.
    wn, z = u(0.03, 0.08), u(0.6, 1.0)
    out.append(Case(
        "adsb_cruise_turbulent", "stable", "not_alarm", "not_alarm", 1, 1800, 1,
        lambda t: np.full((len(t), 1), 35000.0), _pd_on_error(wn * wn, 2 * z * wn), 2.0,
        quantum=25, x0=[35000], load=(u(0.5, 2.0), u(0.02, 0.1)), sparse=(4, 12), fine=0.2))

    # A quiet cruise: the error never leaves a few quanta.
    out.append(Case(
        "adsb_cruise_quiet", "noise_floor", "inconclusive", "inconclusive", 1, 1200, 1,
        lambda t: np.full((len(t), 1), 35000.0), _pd_on_error(wn * wn, 2 * z * wn), 4.0,
        quantum=25, x0=[35000], sparse=(4, 12), fine=0.2))

    # Unstable: a slowly growing oscillation while the setpoint steps.
    wn, zz = u(1, 4), -u(0.005, 0.03)
    grow_steps = rng.uniform(0.5, 1, 4) * (-1) ** np.arange(4)
    out.append(Case(
        "growing_with_steps", "unstable", "not_certified", None, 1, 120, 50,
        lambda t, sizes=grow_steps: _steps(t, 5 + 30 * np.arange(4), sizes)[:, None],
        _pd_on_error(wn * wn, 2 * zz * wn), u(0.002, 0.01), x0=[0.05]))

    # Unstable: undamped with steps (an orbit that never shrinks).
    wn = u(1, 4)
    undamped_sizes = rng.uniform(0.5, 1, 3) * (-1) ** np.arange(3)
    out.append(Case(
        "undamped_steps", "unstable", "not_certified", None, 1, 60, 50,
        lambda t, sizes=undamped_sizes: _steps(t, 5 + 15 * np.arange(3), sizes)[:, None],
        _pd_on_error(wn * wn, 0.0), u(0.002, 0.01)))

    # Unstable: slow divergence (a real pole in the right half-plane) from rest.
    p = u(0.05, 0.3)
    out.append(Case(
        "slow_divergence", "unstable", "not_certified", "not_certified", 1, 40 / p * 0.5, 50,
        lambda t: np.zeros((len(t), 1)), _pd_on_error(-p * 2.0, 2.0 - p), u(0.001, 0.005),
        x0=[0.02]))

    # Unstable: a slow sink at constant setpoint (2-8 ft/s), ADS-B-like.
    wn, z = u(0.02, 0.05), u(0.7, 1.0)
    t_fail, sink = u(600, 1000), u(2, 8)
    out.append(_loss_of_altitude("slow_sink", wn, z, t_fail, sink))

    # A stiff joint under a slow load, 200-1000 Hz.
    hz = rng.choice([200, 500, 1000])
    wn = u(40, 120)
    joint_steps = rng.uniform(0.02, 0.1, 4) * (-1) ** np.arange(4)
    out.append(Case(
        "disturbed_joint_wide", "stable", "not_alarm", "not_alarm", 1, 10, hz,
        lambda t, sizes=joint_steps: _steps(t, 1.25 + 2.5 * np.arange(4), sizes)[:, None],
        _pd_on_error(wn * wn, 1.4 * wn), 1e-4, load=(u(0.2, 2) * wn, u(0.2, 1)),
        fine=min(5e-4, 0.2 / hz), best=best_rate(wn * wn, 1.4 * wn)))
    return out


def simulate(case, seed):
    """Sampled (t, reference, state) of `case`: RK4 on a fine grid, the reference's rate
    by finite differences on that grid (a step's rate is an impulse: the derivative kick),
    an Ornstein-Uhlenbeck load (sigma, corner) if any, then noise and quantisation."""
    rng = np.random.default_rng(seed + 7919)
    m = case.axes
    h = case.fine or min(1e-3, 0.2 / case.rate_hz)
    t = np.arange(0, case.duration + h / 2, h)
    n = len(t)
    r = case.reference(t)
    r_rate = np.gradient(r, h, axis=0)
    load = np.zeros((n, m))
    if case.load is not None:
        sigma, corner = case.load
        decay = np.exp(-corner * h)
        kicks = rng.standard_normal((n, m)) * sigma * np.sqrt(1 - decay * decay)
        current = rng.standard_normal(m) * sigma
        for i in range(n):
            current = decay * current + kicks[i]
            load[i] = current
    x = np.zeros((n, m))
    xs = np.array(case.x0 if case.x0 is not None else np.zeros(m), float)
    vs = np.zeros(m)
    for i in range(n):
        x[i] = xs
        if i == n - 1:
            break

        def accel(xx, vv, i=i):
            return case.control(r[i], r_rate[i], xx, vv, t[i]) + load[i]
        k1x, k1v = vs, accel(xs, vs)
        k2x, k2v = vs + h / 2 * k1v, accel(xs + h / 2 * k1x, vs + h / 2 * k1v)
        k3x, k3v = vs + h / 2 * k2v, accel(xs + h / 2 * k2x, vs + h / 2 * k2v)
        k4x, k4v = vs + h * k3v, accel(xs + h * k3x, vs + h * k3v)
        xs = xs + h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        vs = vs + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    if case.sparse:
        times = [0.0]
        while times[-1] < case.duration:
            times.append(times[-1] + rng.uniform(*case.sparse))
        times = np.array(times[:-1])
    else:
        times = np.arange(0, case.duration + 1e-9, 1.0 / case.rate_hz)
    rows = np.clip(np.round(times / h).astype(int), 0, n - 1)
    state = x[rows] + rng.standard_normal((len(rows), m)) * case.noise
    if case.quantum > 0:
        state = np.round(state / case.quantum) * case.quantum
    return times, r[rows], state


def write_log(path, times, reference, state):
    m = reference.shape[1]
    header = ["t"] + [f"r{k}" for k in range(m)] + [f"x{k}" for k in range(m)] + \
        [f"e{k}" for k in range(m)]
    np.savetxt(path, np.column_stack([times, reference, state, reference - state]),
               delimiter=",", header=",".join(header), comments="", fmt="%.10g")
