#!/usr/bin/env bash
# The main job: install what is missing, build (Release), then fly the shipped MADQN model
# (models/madqn_default.ffm) as separate processes over DDS, record every topic as MCAP, draw the
# recorded episode, and set the model against the paper's heuristic over 300 in-process episodes.
# Everything lands in out/demo/; the last lines say where and what.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash deploy/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2
out=out/demo
mkdir -p "$out"
rm -f "$out"/recording.mcap "$out"/recording.db "$out"/record.log
ff=build/bin/firefleet
# Seed 2: MADQN contains the 4 x 4 fire in 38 model updates and keeps 97.6 % of the forest (a win;
# the paper's heuristic loses the same seed with f 0.114). SEED=... picks another episode.
seed="${SEED:-2}"
world=(--agents 10 --policy madqn --seed "$seed")
pictures=(--png "$out/final.png" --gif "$out/episode.gif")
source_of_pictures="the recording"
if [ -x build/bin/fire_server ] && "$ff" --help | grep -q '^  launch'; then
  # Record every topic of the run; the pictures are drawn from what the processes published.
  "$ff" record --out "$out/recording.mcap" --overwrite --until-result --duration 900 --quiet \
    >"$out/record.log" 2>&1 &
  recorder=$!
  "$ff" launch "${world[@]}" --quiet --json "$out/result.json" >"$out/launch.log" 2>&1 ||
    { kill "$recorder"; echo "demo: launch failed, see $out/launch.log" >&2; exit 1; }
  wait "$recorder" || true
  if ! "$ff" render --recording "$out/recording.mcap" "${pictures[@]}" >"$out/render.log" 2>&1; then
    "$ff" render "${world[@]}" "${pictures[@]}" >"$out/render.log" 2>&1
    source_of_pictures="the same episode in-process (the recording could not be drawn)"
  fi
else
  # Without the DDS processes: the same episode in-process.
  "$ff" sim "${world[@]}" --json "$out/result.json" >/dev/null
  "$ff" render "${world[@]}" "${pictures[@]}" >"$out/render.log" 2>&1
  source_of_pictures="the same episode in-process"
fi
# MADQN beside the heuristic over the same 300 seeds.
"$ff" eval --agents 10 --policy madqn -n 300 --quiet --json "$out/eval_madqn.json" >/dev/null
"$ff" eval --agents 10 --policy heuristic -n 300 --quiet --json "$out/eval_heuristic.json" >/dev/null
"$ff" plot --eval "$out/eval_madqn.json" --label "MADQN (shipped model)" \
  --eval "$out/eval_heuristic.json" --label "heuristic (paper)" \
  --title "10 UAVs, 50x50 forest, 4x4 fire" --png "$out/f_distribution.png" >/dev/null

# The run's outcome from its JSON (top-level keys, two-space indent; no python needed).
field() { sed -n "s/^  \"$1\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}\$/\1/p" "$out/result.json" | head -1; }
summary="$(field outcome), f $(field f), t_final $(field t_final)"
echo "demo: $out/result.json: the run's JSON result (${summary:-see the file}; seed $seed, MADQN, 10 UAVs)"
if [ -f "$out/recording.mcap" ]; then
  echo "demo: $out/recording.mcap: every topic of that run as MCAP; open it in Foxglove (forest grid, UAVs and station as a 3D scene, every message decoded)"
fi
echo "demo: $out/final.png: the final forest drawn from $source_of_pictures, with its key, cell coordinates, settings and outcome"
echo "demo: $out/episode.gif: the episode step by step, with a clock (t, tau and a progress bar) and each UAV's recent path"
echo "demo: $out/f_distribution.png: f over 300 seeds, MADQN beside the heuristic, with loss / limited / win shares and 95% intervals"
