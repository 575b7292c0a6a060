#!/usr/bin/env python3
"""Speed guard of the simulation core (run by ctest as CoreSpeed.RatiosWithinTolerance).

Runs a few core_bench benchmarks, interleaved at random, several repetitions each, and divides
each benchmark's median CPU time by the median of a baseline measured in the same run:

  BM_UncontrolledEpisode / BM_RngReference    the forest alone, against fixed RNG work
  BM_HeuristicEpisode/10, /100 / uncontrolled agents, sensing and the heuristic
  BM_MadqnEpisode/50 / uncontrolled           the shipped model with the interval memory on

A ratio above TOLERANCE times the one recorded in docs/perf.md ("Speed guard") fails, naming
the benchmark. Ratios of CPU times from one run survive a loaded machine far better than times
do; a 3x regression of a whole episode (issue 15's was 3-8x) cannot pass. After a deliberate
change of speed, re-record the ratios (this script prints them) here and in docs/perf.md.

usage: core_speed_guard.py CORE_BENCH [--repetitions N]
"""
import argparse
import json
import statistics
import subprocess
import sys

# benchmark: (baseline, ratio of medians recorded in docs/perf.md)
RECORDED = {
    "BM_UncontrolledEpisode": ("BM_RngReference", 0.44),
    "BM_HeuristicEpisode/10": ("BM_UncontrolledEpisode", 2.25),
    "BM_HeuristicEpisode/100": ("BM_UncontrolledEpisode", 45.0),
    "BM_MadqnEpisode/50": ("BM_UncontrolledEpisode", 23.9),
}
TOLERANCE = 2.5
UNIT_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("core_bench")
    parser.add_argument("--repetitions", type=int, default=7)
    args = parser.parse_args()
    names = sorted(set(RECORDED) | {base for base, _ in RECORDED.values()})
    pattern = "^(" + "|".join(names) + ")$"
    cmd = [args.core_bench, "--benchmark_filter=" + pattern,
           "--benchmark_repetitions=%d" % args.repetitions,
           "--benchmark_enable_random_interleaving=true", "--benchmark_min_time=0.05",
           "--benchmark_format=json"]
    try:
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        print("core_speed_guard: cannot run %s: %s" % (args.core_bench, e), file=sys.stderr)
        return 2
    cpu = {}
    for b in json.loads(out)["benchmarks"]:
        if b.get("run_type") == "iteration":
            cpu.setdefault(b["run_name"], []).append(b["cpu_time"] * UNIT_NS[b["time_unit"]])
    missing = [n for n in names if n not in cpu]
    if missing:
        print("core_speed_guard: core_bench did not run " + ", ".join(missing), file=sys.stderr)
        return 2
    median = {n: statistics.median(v) for n, v in cpu.items()}
    failed = []
    print("%-26s %-24s %10s %10s %8s" % ("benchmark", "baseline", "ratio", "recorded", "limit"))
    for name, (base, recorded) in RECORDED.items():
        ratio = median[name] / median[base]
        limit = TOLERANCE * recorded
        ok = ratio <= limit
        print("%-26s %-24s %10.3f %10.3f %8.3f %s" % (name, base, ratio, recorded, limit,
                                                       "ok" if ok else "SLOWER"))
        if not ok:
            failed.append(name)
    if failed:
        print("core_speed_guard: %s more than %.1fx slower relative to its baseline than "
              "recorded in docs/perf.md" % (", ".join(failed), TOLERANCE), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
