#!/usr/bin/env bash
# Foxglove Studio 1.48 (@foxglove/studio-base, in headless Chromium: tests/npm/viewer_check.js)
# opens what a user opens, inside tests/dds/in_netns.sh:
# 1. the MCAP recording of a lock-step launch (4 agents, 20 x 20), at its last message: every
#    channel is listed with its schema, the Problems tab says "No problems found", and the 3D
#    panel draws the final forest (its healthy share of the drawn cells is sim's within 5 %, no
#    cell on fire) and the UAVs;
# 2. a live bridge beside a paced launch: the same list, no problem, the forest and the UAVs.
# The screenshots are kept in OUTDIR. Skips (77) when chromium is not installed.
# Usage: viewer_test.sh FIREFLEET NODE_MODULES DOMAIN OUTDIR
set -euo pipefail
F="$1"
export NODE_PATH="$2"
D="$3"
OUT="$4"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
check="$here/../npm/viewer_check.js"
source "$here/test_lib.sh" viewer
command -v chromium > /dev/null || { echo "viewer_test: skipped: chromium is not installed (deploy/install-deps.sh)"; exit 77; }
mkdir -p "$OUT"
cd "$work"
P="--profile-name firefleet_shm"
world=(--forest 20 --fires 2 --agents 4 --seed 5)

# 1. A recording.
"$F" sim "${world[@]}" --json sim.json > sim.log 2>&1 || fail "sim"
"$F" record $P --domain "$D" --out run.mcap --until-result --duration 180 > rec.log 2>&1 &
R=$!
KILL_ON_EXIT="$R"
sleep 1
# --wait-for-viewers 1: fire_server holds the first step until the recorder has matched. Without
# it the recorder missed fire_server altogether in about one fresh namespace in ten, even over
# shared memory, and this 4 s episode ended before discovery (docs/recordings.md).
"$F" launch $P --domain "$D" "${world[@]}" --wait-for-viewers 1 --json launch.json > launch.log 2>&1 || fail "launch"
wait $R || fail "recorder"
KILL_ON_EXIT=""
node "$check" --mcap run.mcap --at-end --topics 15 --out "$OUT/recording.png" > recording.json 2> viewer.log ||
  fail "viewer on the recording: $(cat viewer.log)"

# 2. The live bridge.
"$F" bridge $P --foxglove 8765 --domain "$D" > bridge.log 2> bridge_err.log &
B=$!
KILL_ON_EXIT="$B"
for _ in $(seq 1 100); do grep -q '^listening:' bridge.log && break; sleep 0.05; done
"$F" launch $P --domain "$D" "${world[@]}" --tau-period 40 --json paced.json > paced.log 2>&1 &
L=$!
KILL_ON_EXIT="$B $L"
sleep 2
node "$check" --ws ws://127.0.0.1:8765 --topics 15 --seconds 30 --out "$OUT/live.png" > live.json 2> viewer_live.log ||
  fail "viewer on the bridge: $(cat viewer_live.log)"
wait $L || fail "paced launch"
kill -INT $B
wait $B || fail "bridge"
KILL_ON_EXIT=""

node - sim.json recording.json live.json <<'JS' || fail "what Foxglove Studio showed"
const fs = require("fs");
const [sim, rec, live] = process.argv.slice(2).map((f) => JSON.parse(fs.readFileSync(f, "utf8")));
const errors = [];
const expect = (ok, what) => { if (!ok) errors.push(what); };
for (const [name, r] of [["recording", rec], ["live", live]]) {
  const schemas = Object.fromEntries(r.topics.map((t) => [t.topic, t.schema]));
  expect(Object.keys(schemas).length === 15, `${name}: ${Object.keys(schemas).length} topics listed`);
  expect(schemas["firefleet/world/tick"] === "firefleet_msgs/msg/WorldTick", `${name}: tick schema ${schemas["firefleet/world/tick"]}`);
  expect(schemas["firefleet/foxglove/forest"] === "foxglove.Grid", `${name}: grid schema`);
  expect(schemas["firefleet/foxglove/scene"] === "foxglove.SceneUpdate", `${name}: scene schema`);
  expect(Object.entries(schemas).every(([t, s]) => t.startsWith("firefleet/foxglove/") || s.startsWith("firefleet_msgs/msg/")),
         `${name}: schemas ${JSON.stringify(schemas)}`);
  expect(r.problems === "No problems found", `${name}: problems: ${r.problems}`);
  const p = r.pixels;
  const cells = p.healthy + p.on_fire + p.burnt;
  // 400 cells of about 20 x 20 pixels each at this zoom.
  expect(cells > 100000, `${name}: forest not drawn (${JSON.stringify(p)})`);
  // Four spheres of 0.7 cells, mostly under their labels.
  expect(p.uav > 40, `${name}: no UAV drawn (${JSON.stringify(p)})`);
}
const drawn = rec.pixels.healthy / (rec.pixels.healthy + rec.pixels.burnt);
const truth = sim.healthy / (sim.healthy + sim.burnt);
expect(Math.abs(drawn - truth) < 0.05, `recording: healthy share drawn ${drawn.toFixed(3)}, sim ${truth.toFixed(3)}`);
expect(rec.pixels.on_fire === 0, `recording: cells on fire at the end (${rec.pixels.on_fire} pixels)`);
if (errors.length) { console.error(errors.join("\n")); process.exit(1); }
JS
echo "viewer_test: ok (screenshots in $OUT)"
