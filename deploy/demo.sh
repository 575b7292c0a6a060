#!/usr/bin/env bash
# The main job: install what is missing, build (Release), then run the default deployment and
# write its outcome to out/demo/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
bash deploy/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2
mkdir -p out/demo
seed="${SEED:-1}"
pictures=(--png out/demo/final.png --gif out/demo/episode.gif)
if [ -x build/bin/fire_server ] && build/bin/firefleet --help | grep -q '^  launch'; then
  # Record every topic of the run; the pictures are drawn from what the processes published.
  build/bin/firefleet record --out out/demo/recording.db --overwrite --until-result --duration 900 >out/demo/record.log 2>&1 &
  recorder=$!
  build/bin/firefleet launch --agents 10 --seed "$seed" --json out/demo/result.json || { kill "$recorder"; exit 1; }
  wait "$recorder" || true
  build/bin/firefleet render --recording out/demo/recording.db "${pictures[@]}" ||
    build/bin/firefleet render --agents 10 --seed "$seed" "${pictures[@]}"
else
  # Until the DDS processes exist: the same episode in-process.
  build/bin/firefleet sim --agents 10 --seed "$seed" --json out/demo/result.json
  build/bin/firefleet render --agents 10 --seed "$seed" "${pictures[@]}"
fi
echo "demo: wrote out/demo/result.json"
