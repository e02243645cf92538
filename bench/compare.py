#!/usr/bin/env python3
"""Side-by-side speed and memory of lyapcert against the reference method
(DESIGN.md) in NumPy, in one run, on the same data, one thread.

  bench/compare.py BUILD_DIR [--runs 5] [--logs DIR] [--loop-epochs 10]

1. Writes seeded logs with bench/reference/make_logs.py (skipped if present):
   error mode (e, e_dot, e_ddot given: lyapcert and NumPy read exactly the
   same numbers) with 2,010 and 10,000 samples, 1 axis; positions mode with
   10,000 samples, 2 axes; positions mode with 1,000,000 samples, 1 and 2 axes.
2. Times, best of --runs wall-clock runs each:
   - the whole `lyapcert certify --method neural --epochs 100 --restarts 1
     --threads 1 --quiet` process (start-up, parsing, learning, verification);
   - the same for `--method paper` (the reference method itself, in C++);
   (lyapcert and NumPy runs are interleaved in rounds, so bursts of other load on
   the machine hit all of them alike; each keeps its best round)
   - paper_vectorized.py: its 100 training epochs alone (no start-up, no loading);
   - paper_loop.py: --loop-epochs epochs on the full 2,010-sample log
     (100 with --loop-epochs 100), extrapolated per sample-epoch to 100
     epochs and to 10,000 samples: its cost per sample-epoch does not depend
     on the epoch or on N (every sample is forwarded and backpropagated).
   Every child runs with OPENBLAS_NUM_THREADS=OMP_NUM_THREADS=1.
3. Checks that the loop and the vectorised NumPy agree on the loss after 100
   epochs from the same initialisation (first 201 samples).
4. A default `lyapcert certify` (all options default) of the 10,000-sample
   2-axis positions log: wall time, target < 1 s.
5. Peak memory (/usr/bin/time -v, "Maximum resident set size") of a default
   certify of the 1,000,000-sample logs, target < 500 MB.
Prints a Markdown table; writes it and a JSON record to --logs DIR.
"""

import argparse
import json
import os
import platform
import re
import resource
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REFERENCE = os.path.join(HERE, "reference")
PYTHON = os.environ.get("PYTHON", "/usr/bin/python3" if os.path.exists("/usr/bin/python3")
                        else sys.executable)
ENV = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
ERROR_COLUMNS = ["--time", "time", "--error", "x_err", "--error-rate", "x_err_rate",
                 "--error-accel", "x_err_accel"]
BENCH_FLAGS = ["--epochs", "100", "--restarts", "1", "--threads", "1", "--quiet"]


def log(msg):
    print(msg, file=sys.stderr, flush=True)


def make_log(logs, name, samples, axes, mode):
    path = os.path.join(logs, name)
    if not os.path.exists(path):
        log(f"writing {path}")
        tmp = path + ".tmp"
        subprocess.run([PYTHON, os.path.join(REFERENCE, "make_logs.py"), "--out", tmp,
                        "--samples", str(samples), "--axes", axes, "--mode", mode, "--seed", "1"],
                       check=True, env=ENV)
        os.replace(tmp, path)
    return path


def children_cpu():
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def wall(cmd, runs):
    """Best and median wall time of `runs` runs of a process, its least CPU
    time (user + system, all threads) and its exit code."""
    times = []
    cpus = []
    code = None
    for _ in range(runs):
        cpu0 = children_cpu()
        start = time.perf_counter()
        proc = subprocess.run(cmd, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        times.append(time.perf_counter() - start)
        cpus.append(children_cpu() - cpu0)
        code = proc.returncode
        if code not in (0, 1):
            raise RuntimeError(f"{' '.join(cmd)} failed ({code}): {proc.stderr.decode()}")
    times.sort()
    return times[0], times[len(times) // 2], min(cpus), code


def reference(script, path, runs, extra=()):
    """Best training time of a NumPy baseline, with its report line."""
    best = None
    for _ in range(runs):
        out = subprocess.run([PYTHON, os.path.join(REFERENCE, script), path, *extra], env=ENV,
                             check=True, capture_output=True, text=True).stdout
        fields = dict(kv.split("=", 1) for kv in out.split())
        record = {k: (float(v) if k != "method" else v) for k, v in fields.items()}
        if best is None or record["train_seconds"] < best["train_seconds"]:
            best = record
    return best


def peak_memory(cmd):
    """Maximum resident set size (MB) and wall time of one run, via /usr/bin/time -v."""
    proc = subprocess.run(["/usr/bin/time", "-v", *cmd], env=ENV, stdout=subprocess.DEVNULL,
                          stderr=subprocess.PIPE, text=True)
    rss = re.search(r"Maximum resident set size \(kbytes\): (\d+)", proc.stderr)
    elapsed = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", proc.stderr)
    seconds = 0.0
    if elapsed:
        for part in elapsed.group(1).split(":"):
            seconds = 60 * seconds + float(part)
    if not rss:
        raise RuntimeError(f"no RSS from /usr/bin/time: {proc.stderr[-500:]}")
    return int(rss.group(1)) / 1024.0, seconds, proc.returncode


def verdict_of(code):
    return {0: "certified", 1: "not certified / inconclusive"}.get(code, f"exit {code}")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("build", help="build directory holding bin/lyapcert")
    p.add_argument("--runs", type=int, default=5, help="wall-clock runs per lyapcert figure")
    p.add_argument("--numpy-runs", type=int, default=5, help="runs per vectorised NumPy figure")
    p.add_argument("--loop-epochs", type=int, default=10,
                   help="epochs of the per-sample loop on the 2,010-sample log (100: no extrapolation)")
    p.add_argument("--logs", default=None, help="where the logs go (default BUILD/bench-logs)")
    p.add_argument("--skip-1m", action="store_true", help="skip the 1,000,000-sample memory runs")
    args = p.parse_args()

    cli = os.path.join(args.build, "bin", "lyapcert")
    if not os.access(cli, os.X_OK):
        sys.exit(f"compare: {cli} not found: build it first (make build)")
    if not os.path.exists("/usr/bin/time"):
        sys.exit("compare: /usr/bin/time missing: apt-get install time")
    logs = args.logs or os.path.join(args.build, "bench-logs")
    os.makedirs(logs, exist_ok=True)

    side = {n: make_log(logs, f"side_{n}.csv", n, "x", "error") for n in (2010, 10000)}
    pos2 = make_log(logs, "pos2_10000.csv", 10000, "x,y", "positions")
    big = {} if args.skip_1m else {
        m: make_log(logs, f"pos{m}_1M.csv", 1000000, ",".join("xy"[:m]), "positions")
        for m in (1, 2)}

    load_before = os.getloadavg()
    rows = []
    record = {"machine": platform.platform(), "loadavg_before": load_before, "logs": {}}
    loop = None
    for n, path in side.items():
        log(f"side by side on {path}")
        neural_cmd = [cli, "certify", path, *ERROR_COLUMNS, "--method", "neural", *BENCH_FLAGS]
        paper_cmd = [cli, "certify", path, *ERROR_COLUMNS, "--method", "paper", *BENCH_FLAGS]
        # Interleaved rounds, so a burst of other load on the machine hits every
        # contender alike; each keeps its best round.
        neural, paper, vec = [], [], None
        for k in range(max(args.runs, args.numpy_runs)):
            if k < args.runs:
                neural.append(wall(neural_cmd, 1))
                paper.append(wall(paper_cmd, 1))
            if k < args.numpy_runs:
                v = reference("paper_vectorized.py", path, 1)
                best_cpu = min(v["train_cpu_seconds"], vec["train_cpu_seconds"] if vec else 1e300)
                if vec is None or v["train_seconds"] < vec["train_seconds"]:
                    vec = v
                vec["train_cpu_seconds"] = best_cpu
        neural_times = sorted(r[0] for r in neural)
        lc_best, lc_median = neural_times[0], neural_times[len(neural_times) // 2]
        lc_cpu, lc_code = min(r[2] for r in neural), neural[-1][3]
        lp_best, lp_cpu = min(r[0] for r in paper), min(r[2] for r in paper)
        if loop is None:
            loop = reference("paper_loop.py", side[2010], 1,
                             ["--epochs", str(args.loop_epochs)])
        loop_seconds = loop["us_per_sample_epoch"] * 1e-6 * n * 100
        loop_cpu = loop["train_cpu_seconds"] / (loop["samples"] * loop["epochs"]) * n * 100
        rows.append({
            "samples": n, "lyapcert_neural_s": lc_best, "lyapcert_neural_median_s": lc_median,
            "lyapcert_neural_cpu_s": lc_cpu, "lyapcert_verdict": verdict_of(lc_code),
            "lyapcert_paper_s": lp_best, "lyapcert_paper_cpu_s": lp_cpu,
            "numpy_vectorized_s": vec["train_seconds"],
            "numpy_vectorized_cpu_s": vec["train_cpu_seconds"], "numpy_final_loss": vec["final_loss"],
            "loop_s": loop_seconds, "loop_cpu_s": loop_cpu,
            "loop_measured": n == 2010 and args.loop_epochs == 100,
            "ratio_vectorized": vec["train_seconds"] / lc_best, "ratio_loop": loop_seconds / lc_best,
            "ratio_vectorized_cpu": vec["train_cpu_seconds"] / lc_cpu,
            "ratio_loop_cpu": loop_cpu / lc_cpu,
        })

    log("loop vs vectorised: 100 epochs on the first 201 samples, same initialisation")
    check_loop = reference("paper_loop.py", side[2010], 1, ["--samples", "201"])
    check_vec = reference("paper_vectorized.py", side[2010], 1, ["--samples", "201"])
    loss_diff = abs(check_loop["final_loss"] - check_vec["final_loss"])
    loss_rel = loss_diff / max(abs(check_vec["final_loss"]), 1e-300)

    log(f"default certify on {pos2}")
    d_best, d_median, d_cpu, d_code = wall([cli, "certify", pos2, "--time", "time", "--reference",
                                     "x_ref,y_ref", "--state", "x,y", "--quiet"], args.runs)
    memory = []
    for m, path in big.items():
        log(f"peak memory on {path}")
        cols = ["--reference", ",".join(a + "_ref" for a in "xy"[:m]), "--state", ",".join("xy"[:m])]
        rss, seconds, code = peak_memory([cli, "certify", path, "--time", "time", *cols, "--quiet"])
        memory.append({"axes": m, "samples": 1000000, "peak_rss_mb": rss, "wall_s": seconds,
                       "verdict": verdict_of(code)})
    load_after = os.getloadavg()

    out = []
    out.append(f"lyapcert vs the reference method in NumPy (one thread; best of {args.runs} "
               f"lyapcert runs, best of {args.numpy_runs} NumPy runs, interleaved)")
    out.append(f"load average before {load_before[0]:.2f}, after {load_after[0]:.2f} "
               f"({os.cpu_count()} cores)")
    out.append("")
    out.append("| samples | lyapcert neural, whole process | lyapcert paper (C++), whole process "
               "| NumPy vectorised, training only | NumPy per-sample loop, training only "
               "| vectorised / lyapcert (target >= 5) | loop / lyapcert (target >= 200) |")
    out.append("|---:|---:|---:|---:|---:|---:|---:|")
    cpu_rows = []
    for r in rows:
        cpu_rows.append(f"| {r['samples']:,} | {r['lyapcert_neural_cpu_s'] * 1e3:.1f} ms "
                        f"| {r['lyapcert_paper_cpu_s'] * 1e3:.1f} ms "
                        f"| {r['numpy_vectorized_cpu_s'] * 1e3:.1f} ms | {r['loop_cpu_s']:.2f} s "
                        f"| {r['ratio_vectorized_cpu']:.1f}x | {r['ratio_loop_cpu']:.0f}x |")
    for r in rows:
        loop_note = "" if r["loop_measured"] else " (extrapolated)"
        out.append(f"| {r['samples']:,} | {r['lyapcert_neural_s'] * 1e3:.1f} ms "
                   f"| {r['lyapcert_paper_s'] * 1e3:.1f} ms | {r['numpy_vectorized_s'] * 1e3:.1f} ms "
                   f"| {r['loop_s']:.2f} s{loop_note} | {r['ratio_vectorized']:.1f}x "
                   f"{'PASS' if r['ratio_vectorized'] >= 5 else 'MISS'} | {r['ratio_loop']:.0f}x "
                   f"{'PASS' if r['ratio_loop'] >= 200 else 'MISS'} |")
    out.append("")
    out.append("The same in CPU time (user + system; less sensitive to other load on the machine):")
    out.append("")
    out.append("| samples | lyapcert neural | lyapcert paper | NumPy vectorised | NumPy loop "
               "| vectorised / lyapcert | loop / lyapcert |")
    out.append("|---:|---:|---:|---:|---:|---:|---:|")
    out.extend(cpu_rows)
    out.append("")
    out.append(f"per-sample loop: {loop['us_per_sample_epoch']:.1f} us per sample-epoch "
               f"({int(loop['epochs'])} epochs x {int(loop['samples'])} samples, "
               f"{loop['train_seconds']:.2f} s; DESIGN.md's predecessor: 77 us)")
    out.append(f"vectorised NumPy: {rows[0]['numpy_vectorized_s'] / (2010 * 100) * 1e6:.2f} us "
               f"per sample-epoch at 2,010 samples")
    out.append(f"loop vs vectorised final loss after 100 epochs (201 samples, same init): "
               f"{check_loop['final_loss']!r} vs {check_vec['final_loss']!r}, "
               f"|diff| {loss_diff:.2e} (relative {loss_rel:.2e}) "
               f"{'PASS' if loss_rel <= 1e-10 else 'MISS'}")
    out.append("")
    out.append("| check | measured | target |")
    out.append("|---|---:|---:|")
    out.append(f"| default certify, 10,000 samples, 2 axes from positions ({verdict_of(d_code)}) "
               f"| {d_best:.3f} s wall (median {d_median:.3f} s; CPU {d_cpu:.3f} s) | < 1 s "
               f"{'PASS' if d_best < 1 else 'MISS'} |")
    for mem in memory:
        out.append(f"| default certify, 1,000,000 samples, {mem['axes']} "
                   f"{'axes' if mem['axes'] > 1 else 'axis'} from positions ({mem['verdict']}, "
                   f"{mem['wall_s']:.1f} s) | {mem['peak_rss_mb']:.0f} MB peak RSS | < 500 MB "
                   f"{'PASS' if mem['peak_rss_mb'] < 500 else 'MISS'} |")
    table = "\n".join(out)
    print(table)

    record.update({"side_by_side": rows, "loop": loop, "loss_check": {
        "loop": check_loop["final_loss"], "vectorized": check_vec["final_loss"],
        "relative": loss_rel}, "default_certify_10k_2axes": {"best_s": d_best,
                                                              "median_s": d_median, "cpu_s": d_cpu,
                                                              "verdict": verdict_of(d_code)},
        "memory_1m": memory, "loadavg_after": load_after})
    with open(os.path.join(logs, "compare.md"), "w", encoding="utf-8") as f:
        f.write(table + "\n")
    with open(os.path.join(logs, "compare.json"), "w", encoding="utf-8") as f:
        json.dump(record, f, indent=2)


if __name__ == "__main__":
    main()
