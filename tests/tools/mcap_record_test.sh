#!/usr/bin/env bash
# A `firefleet launch` recorded as MCAP, checked with Foxglove's own npm readers
# (tests/npm/check_mcap.js): every record and the summary read by @mcap/core, every message of
# every channel decoded with its own OMG IDL schema, and the decoded values equal to what the run
# published and to the in-process `firefleet sim` (forest_digest, final tick, final lattice).
# The same run is recorded as SQLite by a second recorder, and both recordings render and agree;
# the MCAP file replayed into a third recorder draws the same picture.
# Then a recorder killed with SIGKILL mid-run leaves a file those readers open.
# Run inside tests/dds/in_netns.sh. Usage: mcap_record_test.sh FIREFLEET NODE_MODULES DOMAIN
set -euo pipefail
F="$1"
export NODE_PATH="$2"
D="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# The npm readers come from the set-up step; without them this test is skipped (exit 77).
bash "$here/../../deploy/npm-checks.sh" --check "$(dirname "$NODE_PATH")" || exit $?
check="$here/../npm/check_mcap.js"
source "$here/test_lib.sh" mcap
cd "$work"

world=(--forest 20 --fires 2 --agents 4 --seed 5)
"$F" sim "${world[@]}" --json sim.json > sim.log 2>&1 || fail "sim"

# Shared memory here (nothing is killed while these run; the killed recorder is not a DDS
# writer): over the default UDP profile, a recorder on a loaded machine sometimes did not
# discover fire_server before this 2 s episode ended (docs/recordings.md).
P="--profile-name firefleet_shm"

# 1. One launch, two recorders: MCAP (the default) and SQLite.
"$F" record $P --domain "$D" --out run.mcap --until-result --duration 180 > rec_mcap.log 2>&1 &
RM=$!
"$F" record $P --domain "$D" --format sqlite --out run.sqlite --until-result --duration 180 > rec_sqlite.log 2>&1 &
RS=$!
sleep 1
# --wait-for-viewers 2: the first step waits for both recorders (see viewer_test.sh).
"$F" launch $P --domain "$D" "${world[@]}" --wait-for-viewers 2 --json launch.json > launch.log 2>&1 || fail "launch"
wait $RM || fail "mcap recorder"
wait $RS || fail "sqlite recorder"
grep -q '^format: mcap' rec_mcap.log || fail "the default format is not mcap"
grep -q '^format: sqlite' rec_sqlite.log || fail "--format sqlite did not write sqlite"
[ "$(head -c 5 run.mcap | tail -c 4)" = "MCAP" ] || fail "run.mcap has no MCAP magic"

node "$check" run.mcap --idl "$here/../../idl" > report.json 2> check.log || fail "Foxglove's readers rejected run.mcap: $(cat check.log)"

# The decoded values against what the run published and the in-process run.
node - sim.json launch.json report.json <<'JS' || fail "decoded values differ"
const fs = require("fs");
const [sim, launch, report] = process.argv.slice(2).map((f) => JSON.parse(fs.readFileSync(f, "utf8")));
const errors = [];
const expect = (ok, what) => { if (!ok) errors.push(what); };
const result = report.results[report.results.length - 1];
expect(report.results.length === 1, `one result, got ${report.results.length}`);
expect(result && result.forest_digest === sim.forest_digest,
       `result digest ${result && result.forest_digest} != sim ${sim.forest_digest}`);
expect(result && result.forest_digest === launch.forest_digest, "result digest != launch JSON");
expect(result && result.tau_final === sim.tau_final && result.burnt === sim.burnt &&
       result.healthy === sim.healthy, "result counts != sim");
const tick = report.last["firefleet/world/tick"];
expect(tick && tick.tau === sim.tau_final && tick.t === sim.t_final,
       `last tick ${JSON.stringify(tick)} is not the final step ${sim.tau_final}/${sim.t_final}`);
expect(tick && tick.burnt === sim.burnt && tick.healthy === sim.healthy, "last tick counts != sim");
const forest = report.last["firefleet/world/forest"];
expect(forest && forest.width === 20 && forest.height === 20 && forest.cells.length === 400, "forest frame size");
const g = report.last_grid;
expect(g && g.columns === 20 && g.rows === 20 && g.frame_id === "forest", "grid size");
expect(g && g.burnt === sim.burnt && g.healthy === sim.healthy && g.on_fire === sim.on_fire,
       `last grid ${JSON.stringify(g)} != sim's final lattice`);
const agents = ["agent_0", "agent_1", "agent_2", "agent_3", "station"];
expect(JSON.stringify(report.scene_entities) === JSON.stringify(agents),
       `scene entities ${report.scene_entities}`);
// Every DDS topic as ros2msg over CDR, compared with the IDL reader; the two Foxglove channels
// as JSON with Foxglove's JSON Schemas.
const dds = Object.keys(report.channels).filter((t) => !t.startsWith("firefleet/foxglove/")).length;
expect(report.compared_with_idl && dds >= 13 && report.encodings["cdr/ros2msg"] === dds &&
       report.encodings["json/jsonschema"] === 2 && Object.keys(report.encodings).length === 2,
       `encodings ${JSON.stringify(report.encodings)}`);
expect(report.channels["firefleet/foxglove/forest"].schema === "foxglove.Grid" &&
       report.channels["firefleet/foxglove/scene"].schema === "foxglove.SceneUpdate", "foxglove schema names");
const s = report.summary;
expect(s && s.statistics_messages === report.messages && s.indexed_messages === report.messages &&
       s.chunk_indexes === report.records.Chunk && s.summary_channels === Object.keys(report.channels).length,
       `summary ${JSON.stringify(s)}`);
expect(Object.keys(report.channels).some((t) => t.endsWith("result")), "no channel ends in result");
expect(JSON.stringify(report.compression) === '["zstd"]', `chunks compressed ${report.compression}`);
for (const [topic, c] of Object.entries(report.channels)) {
  if (["firefleet/world/tick", "firefleet/world/forest", "firefleet/sensor/camera",
       "firefleet/agent/command", "firefleet/foxglove/forest", "firefleet/foxglove/scene"].includes(topic)) {
    expect(c.messages > 0, `no message on ${topic}`);
  }
}
if (errors.length) { console.error(errors.join("\n")); process.exit(1); }
JS

# Both formats render, to the same picture; replay reads MCAP.
"$F" render --recording run.mcap --png mcap.png > render_mcap.log 2>&1 || fail "render --recording run.mcap"
"$F" render --recording run.sqlite --png sqlite.png > render_sqlite.log 2>&1 || fail "render --recording run.sqlite"
cmp -s mcap.png sqlite.png || fail "the MCAP and SQLite recordings of one run draw different pictures"
# Replay of the MCAP file into a SQLite recorder: the same picture again.
"$F" record $P --domain "$D" --out replayed.db --until-result --duration 60 > rec_replayed.log 2>&1 &
RR=$!
"$F" replay $P --domain "$D" --in run.mcap --speed 1 --wait 10 > replay.log 2>&1 || fail "replay --in run.mcap"
wait $RR || fail "recorder of the replay"
"$F" render --recording replayed.db --png replayed.png > render_replayed.log 2>&1 || fail "render of the replay"
cmp -s mcap.png replayed.png || fail "the replayed MCAP recording draws a different picture"

# 2. A recorder killed with SIGKILL mid-run (lz4 chunks this time): a 50 x 50 episode, killed once
# a few chunks are out.
"$F" record --domain "$D" --out killed.mcap --compression lz4 --commit-ms 100 --schema-encoding omgidl \
  > rec_killed.log 2>&1 &
RK=$!
"$F" launch --domain "$D" --seed 1 --json launch2.json > launch2.log 2>&1 &
L=$!
for _ in $(seq 1 600); do
  [ -s killed.mcap ] && [ "$(stat -c %s killed.mcap)" -gt 60000 ] && break
  sleep 0.05
done
kill -9 $RK
wait $RK 2>/dev/null || true
wait $L || fail "second launch"
node "$check" --partial killed.mcap > killed.json 2> check_killed.log ||
  fail "Foxglove's readers rejected the killed recording: $(cat check_killed.log)"
node - killed.json <<'JS' || fail "killed recording"
const r = JSON.parse(require("fs").readFileSync(process.argv[2], "utf8"));
const errors = [];
if (!(r.records.Chunk >= 1)) errors.push("no complete chunk");
if (r.records.Footer || r.records.DataEnd) errors.push("a killed recorder wrote a footer");
if (JSON.stringify(r.compression) !== '["lz4"]') errors.push(`chunks compressed ${r.compression}`);
if (!(r.channels["firefleet/world/tick"].messages > 0)) errors.push("no tick decoded");
if (!(r.encodings["cdr/omgidl"] >= 13) || r.encodings["cdr/ros2msg"]) errors.push(`--schema-encoding omgidl gave ${JSON.stringify(r.encodings)}`);
if (errors.length) { console.error(errors.join("\n")); process.exit(1); }
JS
"$F" render --recording killed.mcap --png killed.png > render_killed.log 2>&1 || fail "render of the killed recording"
echo "mcap_record_test: ok"
