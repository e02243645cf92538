#!/usr/bin/env bash
# Side by side: lyapcert vs the reference method in NumPy, one run, same data,
# one thread; default-certify time and 1M-sample peak memory. See compare.py.
#   bench/compare.sh BUILD_DIR [compare.py options]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="${1:-build}"
shift || true
python="${PYTHON:-/usr/bin/python3}"
[ -x "$python" ] || python="$(command -v python3)"
export PYTHON="$python"
exec "$python" "$here/compare.py" "$build" "$@"
