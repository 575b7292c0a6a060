#!/usr/bin/env bash
# The hardware configuration (4 agents, 10 x 10, u_limit 2, uniform starts, --bounds rim: no
# agent leaves the forest and its rim, the lattice the Robotarium arena shows; docs/results.md):
# the heuristic, the shipped default model and the robotarium model side by side on the same
# seeds, 1,000 episodes per cell, then the occupancy counts (shared cells, leaving 0..11).
# usage: deploy/hardware_eval.sh [FIREFLEET_BINARY] [OUT_DIR] [FIRST_SEED] [BOUNDS]
#   BOUNDS: rim (default) | forest | none (SPEC §2's unbounded agents, for comparison)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
bin="${1:-$root/build/bin/firefleet}"
out="${2:-out/hardware}"
seed="${3:-0}"
bounds="${4:-rim}"
mkdir -p "$out"
hw=(--agents 4 --forest 10 --u-limit 2 --starts uniform --bounds "$bounds" --seed "$seed")
declare -A model=([heuristic]="" [default]="$root/models/madqn_default.ffm"
                  [robotarium]="$root/models/madqn_robotarium.ffm")
printf '| fire | policy | loss / limited / win %% | mean f | 2 in a cell (steps) | 3 | 4 | steps with an agent outside 0..11 |\n'
printf '|---|---|---|---|---|---|---|---|\n'
for f in 1 2 3; do
  for p in heuristic default robotarium; do
    args=(--policy heuristic)
    [[ -n "${model[$p]}" ]] && args=(--policy madqn --model "${model[$p]}")
    "$bin" eval --episodes 1000 --threads 2 "${hw[@]}" --fires "$f" "${args[@]}" \
      --json "$out/eval_${p}_F$f.json" > /dev/null 2>&1
    "$bin" occupancy --episodes 1000 "${hw[@]}" --fires "$f" "${args[@]}" \
      --json "$out/occupancy_${p}_F$f.json" > /dev/null 2>&1
    python3 - "$out/eval_${p}_F$f.json" "$out/occupancy_${p}_F$f.json" "$f" "$p" <<'PY'
import json, sys
e = json.load(open(sys.argv[1])); o = json.load(open(sys.argv[2]))
c = o["fullest_cell"]; n = o["steps"]
print(f"| {sys.argv[3]}x{sys.argv[3]} | {sys.argv[4]} | {100*e['loss']:.1f} / {100*e['limited']:.1f} / "
      f"{100*e['win']:.1f} | {e['mean_f']:.4f} | {100*c['2']['step_fraction']:.2f}% | "
      f"{100*c['3']['step_fraction']:.2f}% | {100*c['4']['step_fraction']:.3f}% | "
      f"{100*o['steps_with_an_agent_outside']/n:.3f}% |")
PY
  done
done
