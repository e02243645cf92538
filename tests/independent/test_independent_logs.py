"""The verdict on logs of an independent simulator (independent_logs.py), through the
CLI and its CSV reader, from positions and from errors alone: each class on two draws.

From positions every stable class is certified and every unstable one not certified;
the noise floor is inconclusive. Two classes are only asked never to alarm: a sparse
ADS-B capture (9 of 10 draws certified, the other with too few independent samples) and
a disturbance-dominated joint (8 of 10: DESIGN.md trap 14). From errors alone an
unstable log is never certified and a stable one never not_certified; the classes whose
reference steps (or moves slowly against the loop) are certified. A certified linear
loop's lambda_max is at most 5 % above its best quadratic rate, the 1 kHz quantised
encoder's at most 20 % (114 % on one draw of an earlier version of the generator); filtered
steps read at least half of it.
Measured on other draws (tests/independent/sweep.py; docs/labelled-suite.md), the
weakly excited coupled loop read above 105 % on 2 of 50 (108 %, 114 %): a stated miss
these two draws do not hit. A loss of altitude at a constant setpoint is not certified from either: its
error grows without bound while a learned V with a large cross term falls along it.
"""
import json
import os
import re
import subprocess

import pytest

import independent_logs

SEEDS = (1, 2)
# The monitor replays these (an evaluation every 2 s; the window given, or None: the
# default): no alert on a stable loop or the noise floor, an alert on each unstable one.
# Seed 101's 1 Hz altitude hold alerted three times in a 30 s window that ended soon after
# a setpoint step (the step's jump read as growth); seed 6's once in the then default 30 s
# window, a seventh of its period (the default is now 100 sample intervals if longer).
MONITORED = [("altitude_hold_1hz", 101, 30), ("altitude_hold_1hz", 6, None),
             ("smoothed_steps", 1, None), ("minimum_jerk_joints", 1, None),
             ("coupled_weak_axis", 1, None), ("disturbance_dominated_joint", 1, None),
             ("noise_floor_only", 1, None), ("loss_of_damping", 1, None),
             ("loss_of_altitude", 1, None), ("slow_early_loss_of_altitude", 1, None),
             ("altitude_climb_1hz", 1, None), ("altitude_climb_1hz", 2, None),
             ("growing_oscillation", 1, None), ("one_axis_unstable", 1, None),
             ("limit_cycle", 1, None)]
NAMES = [c.name for c in independent_logs.cases(0)]
RATE_MARGIN = {"encoder_joint_1khz": 1.20}
# Filtered steps read 59-83 % of the best rate on seeds 101-110 since the reference's kinks
# split the fits (12-43 % with fits across each step's start; docs/data.md, "Kinks").
RATE_FLOOR = {"smoothed_steps": 0.5}


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("LYAPCERT_CLI")
    if not path:
        pytest.skip("LYAPCERT_CLI is not set (run through ctest)")
    return path


@pytest.fixture(scope="session")
def logs(tmp_path_factory):
    """Simulates each (seed, class) once, on first use: {(seed, name): (case, path)}."""
    folder = tmp_path_factory.mktemp("independent")
    made = {}

    def log(seed, name):
        if (seed, name) not in made:
            case = next(c for c in independent_logs.cases(seed) if c.name == name)
            path = str(folder / f"{name}_{seed}.csv")
            independent_logs.write_log(path, *independent_logs.simulate(case, seed))
            made[(seed, name)] = (case, path)
        return made[(seed, name)]
    return log


def certify(cli, path, tmp_dir, columns):
    out = os.path.join(tmp_dir, os.path.basename(path) + "." + columns[0].lstrip("-") + ".json")
    run = subprocess.run([cli, "certify", path, *columns, "--json", out, "--quiet"],
                         capture_output=True, text=True, check=False)
    assert run.returncode in (0, 1), run.stderr
    with open(out, encoding="utf-8") as f:
        return json.load(f)


def check(verdict, expected, label):
    if expected == "not_alarm":
        assert verdict != "not_certified"
    elif expected is None:  # only safe
        assert verdict != ("certified" if label == "unstable" else "not_certified")
    else:
        assert verdict == expected


def axes(prefix, m):
    return ",".join(f"{prefix}{k}" for k in range(m))


@pytest.mark.parametrize("name,seed,window", MONITORED)
def test_monitor_replay(cli, logs, name, seed, window):
    case, path = logs(seed, name)
    command = [cli, "monitor", path, "--reference", axes("r", case.axes), "--state",
               axes("x", case.axes), "--replay", "max"]
    if window is not None:
        command += ["--window", str(window)]
    run = subprocess.run(command, capture_output=True, text=True, check=False)
    alerts = re.search(r"(\d+) alerts", run.stdout + run.stderr)
    assert alerts, run.stdout[-2000:] + run.stderr[-2000:]
    if case.label == "unstable":
        assert int(alerts.group(1)) >= 1
    else:
        assert int(alerts.group(1)) == 0, [
            line for line in run.stdout.splitlines() if "not_certified" in line][:3]


@pytest.mark.parametrize("seed", SEEDS)
@pytest.mark.parametrize("name", NAMES)
def test_verdict(cli, logs, tmp_path, name, seed):
    case, path = logs(seed, name)
    m = case.axes
    from_positions = certify(cli, path, str(tmp_path),
                             ["--reference", axes("r", m), "--state", axes("x", m)])
    from_errors = certify(cli, path, str(tmp_path), ["--error", axes("e", m)])
    check(from_positions["verdict"], case.expect, case.label)
    check(from_errors["verdict"], case.expect_errors, case.label)
    if from_positions["verdict"] == "certified" and case.best > 0:
        margin = RATE_MARGIN.get(name, 1.05)
        assert from_positions["lambda_max"] <= margin * case.best, (
            from_positions["lambda_max"], case.best)
        assert from_positions["lambda_max"] >= RATE_FLOOR.get(name, 0) * case.best, (
            from_positions["lambda_max"], case.best)
