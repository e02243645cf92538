"""The notebook-style example runs and certifies its simulated .npz log."""
import os
import subprocess
import sys

EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python", "certify_npz.py")


def test_certify_npz_example():
    p = subprocess.run([sys.executable, EXAMPLE], capture_output=True, text=True, timeout=600,
                       env=os.environ)
    assert p.returncode == 0, (p.stdout, p.stderr)
    assert "verdict: certified" in p.stdout and "verify: holds" in p.stdout
