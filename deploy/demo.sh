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
if [ -x build/bin/fire_server ] && build/bin/firefleet --help | grep -q '^  launch'; then
  build/bin/firefleet launch --agents 10 --seed "$seed" --json out/demo/result.json
else
  # Until the DDS processes exist: the same episode in-process.
  build/bin/firefleet sim --agents 10 --seed "$seed" --json out/demo/result.json
fi
build/bin/firefleet render --agents 10 --seed "$seed" --png out/demo/final.png --gif out/demo/episode.gif
echo "demo: wrote out/demo/result.json"
