#!/usr/bin/env bash
# Runs every Google Benchmark of bench/ and the side-by-side comparison.
#   bench/run_all.sh BUILD_DIR        (called by `make bench`)
# Environment: MIN_TIME (seconds per benchmark, default 0.05),
# FILTER (a --benchmark_filter regex), SKIP_COMPARE=1, COMPARE_ARGS.
# Results: BUILD_DIR/bench-results/<name>.json and .txt, and the comparison
# in BUILD_DIR/bench-logs/compare.md. Benchmarks report; they never gate.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
build="$(cd "${1:-build}" && pwd)"
min_time="${MIN_TIME:-0.05}"
results="$build/bench-results"
mkdir -p "$results"
export OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1

echo "== machine"
grep -m1 'model name' /proc/cpuinfo || true
echo "cores: $(nproc), load: $(cut -d' ' -f1-3 /proc/loadavg)"

shopt -s nullglob
for exe in "$build"/bench/*_bench "$build"/bin/*_bench; do
  [ -x "$exe" ] || continue
  name="$(basename "$exe")"
  echo "== $name"
  args=(--benchmark_min_time="$min_time" --benchmark_out="$results/$name.json"
        --benchmark_out_format=json --benchmark_counters_tabular=false)
  [ -n "${FILTER:-}" ] && args+=(--benchmark_filter="$FILTER")
  "$exe" "${args[@]}" | tee "$results/$name.txt"
done

if [ "${SKIP_COMPARE:-0}" != 1 ]; then
  echo "== side by side (bench/compare.sh)"
  # shellcheck disable=SC2086
  "$here/compare.sh" "$build" ${COMPARE_ARGS:-}
fi
