"""Fixtures of the lyapcert Python tests (run by CTest: tests/cli/python.cmake sets
LYAPCERT_CLI and LYAPCERT_SUITE; PYTHONPATH points at build/python)."""
import json
import os
import subprocess

import numpy as np
import pytest

SUITE = os.environ.get("LYAPCERT_SUITE",
                       os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data", "suite"))


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("LYAPCERT_CLI")
    if not path:
        pytest.skip("LYAPCERT_CLI is not set (run through ctest)")
    return path


@pytest.fixture(scope="session")
def cli_certificate(cli, tmp_path_factory):
    """A certificate the CLI wrote: `lyapcert certify stable_1axis.csv` (the goldens under
    tests/golden hold only the fields they guard, not whole certificates)."""
    path = str(tmp_path_factory.mktemp("cli") / "stable_1axis.json")
    run_cli(cli, "certify", suite_path("stable_1axis.csv"), "--time", "time", "--reference",
            "x_ref", "--state", "x", "--json", path, "--quiet", expect=0)
    return path


def suite_path(name):
    return os.path.join(SUITE, name)


def read_csv(path):
    """The columns of a CSV log as a dict of float arrays (numpy parses as the CLI does:
    correctly rounded)."""
    table = np.genfromtxt(path, delimiter=",", names=True, dtype=np.float64)
    return {name: np.asarray(table[name]) for name in table.dtype.names}


def run_cli(cli, *args, expect=None):
    """Runs the CLI; returns (exit code, stdout, stderr)."""
    p = subprocess.run([cli, *args], capture_output=True, text=True, timeout=600)
    if expect is not None:
        assert p.returncode == expect, (p.returncode, p.stdout, p.stderr)
    return p.returncode, p.stdout, p.stderr


# Fields that name the run rather than the result: the input file and its
# hash, the columns read, timings, the digest over them.
VOLATILE = {"run_info", "input_sha256", "digest"}


def comparable(doc):
    doc = json.loads(json.dumps(doc))
    for key in VOLATILE:
        doc.pop(key, None)
    doc["input"].pop("file", None)
    doc["input"].pop("sha256", None)
    doc["options"].pop("columns", None)
    return doc


def assert_same(a, b, path="", rtol=0.0):
    """Structural equality; numbers equal up to rtol (0: bit for bit)."""
    if isinstance(a, dict):
        assert isinstance(b, dict) and sorted(a) == sorted(b), (path, sorted(a), sorted(b))
        for k in a:
            assert_same(a[k], b[k], f"{path}.{k}", rtol)
    elif isinstance(a, list):
        assert isinstance(b, list) and len(a) == len(b), (path, a, b)
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]", rtol)
    elif isinstance(a, float) or isinstance(b, float):
        assert isinstance(b, (int, float)) and not isinstance(b, bool), (path, a, b)
        assert abs(a - b) <= rtol * max(abs(a), abs(b)), (path, a, b)
    else:
        assert a == b, (path, a, b)
