#!/usr/bin/env python3
"""The policies in issue 25's new worlds: wind, several ignitions, a hill, limited tanks.

Runs `firefleet eval` for every condition x fleet size x policy (one factor changed at a time
from the paper's 4 x 4 cell, 50 x 50 forest) and prints a markdown table of win / limited / loss
percentages, with the 95 % half-width of the win rate. The JSON of every run goes to --json.

    python3 tools/python/scripts/new_worlds.py --episodes 1000 --json out/new_worlds.json
    python3 tools/python/scripts/new_worlds.py --policies madqn --model models/madqn_wind.ffm

Only the standard library; the firefleet binary is build/bin/firefleet unless --firefleet.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))

CONDITIONS = [
    ("calm", []),
    ("wind 3 m/s (to +x)", ["--wind-speed", "3"]),
    ("wind 8 m/s (to +x)", ["--wind-speed", "8"]),
    ("3 ignitions", ["--ignitions", "3"]),
    ("hill (hill_valley.csv)", ["--terrain", os.path.join(ROOT, "deploy", "terrains",
                                                          "hill_valley.csv")]),
    ("capacity 10, station", ["--capacity", "10", "--refill", "station"]),
]


def run_eval(firefleet, args):
    out = subprocess.run([firefleet, "eval", "--quiet", "--json", "-", *args], check=True,
                         capture_output=True, text=True)
    return json.loads(out.stdout)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=1000)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--agents", default="10,50,100")
    p.add_argument("--policies", default="heuristic,madqn,central")
    p.add_argument("--threads", type=int, default=0)
    p.add_argument("--model", help="model file of the madqn policy (default: the shipped default)")
    p.add_argument("--firefleet", default=os.path.join(ROOT, "build", "bin", "firefleet"))
    p.add_argument("--json", help="write every run's summary to FILE")
    a = p.parse_args()
    sizes = [int(s) for s in a.agents.split(",")]
    policies = a.policies.split(",")
    rows = []
    total = len(CONDITIONS) * len(sizes) * len(policies)
    start = time.monotonic()
    print("| world | agents | " + " | ".join(f"{q} win / lim / loss %" for q in policies) + " |")
    print("|---|---|" + "---|" * len(policies))
    for name, extra in CONDITIONS:
        for c in sizes:
            cells = []
            for q in policies:
                model = ["--model", a.model] if q == "madqn" and a.model else []
                r = run_eval(a.firefleet, ["--episodes", str(a.episodes), "--seed", str(a.seed),
                                           "--agents", str(c), "--policy", q,
                                           "--threads", str(a.threads), *model, *extra])
                half = 196 * math.sqrt(r["win"] * (1 - r["win"]) / r["episodes"])
                cells.append(f"{100 * r['win']:.1f} ± {half:.1f} / {100 * r['limited']:.1f} / "
                             f"{100 * r['loss']:.1f}")
                rows.append({"world": name, "agents": c, "policy": q, "options": extra,
                             "episodes": r["episodes"], "win": r["win"],
                             "limited": r["limited"], "loss": r["loss"], "mean_f": r["mean_f"],
                             "wall_s": r["wall_s"], "config": r["config"]})
                print(f"[new_worlds] {len(rows)}/{total} {name}, {c} agents, {q}: "
                      f"{time.monotonic() - start:.0f} s", file=sys.stderr)
            print(f"| {name} | {c} | " + " | ".join(cells) + " |", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"episodes": a.episodes, "seed": a.seed, "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
