#!/usr/bin/env bash
# --ros2-names end to end, inside tests/dds/in_netns.sh: a lock-step `launch --ros2-names` gives
# sim's forest_digest; during a paced --ros2-names launch a plain participant (`topic list`)
# discovers every topic under its ROS 2 name (rt/firefleet/...) with ROS 2's type name
# (firefleet_msgs::msg::dds_::<Type>_) and no writer under firefleet's own names, and a --ros2-names
# recorder reads every topic the launch writes, each message decoded by Foxglove's ROS 2 reader
# and the OMG IDL reader alike (tests/npm/check_mcap.js). Without --ros2-names a tool sees none
# of those topics. Usage: ros2_names_test.sh FIREFLEET NODE_MODULES DOMAIN
set -euo pipefail
F="$1"
export NODE_PATH="$2"
D="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/test_lib.sh" ros2_names
cd "$work"
# Shared memory (nothing is killed here), as the other tool tests: a loaded machine discovers faster.
P="--profile-name firefleet_shm"
world=(--forest 20 --fires 2 --agents 4 --seed 5)

# 1. Lock-step: the same episode as sim.
"$F" sim "${world[@]}" --json sim.json > sim.log 2>&1 || fail "sim"
"$F" launch $P --domain "$D" --ros2-names "${world[@]}" --json launch.json > launch.log 2>&1 || fail "launch --ros2-names"
node -e '
const [s, l] = process.argv.slice(1).map((f) => JSON.parse(require("fs").readFileSync(f, "utf8")));
if (s.forest_digest !== l.forest_digest || s.tau_final !== l.tau_final || s.burnt !== l.burnt) {
  console.error(`launch --ros2-names ${l.forest_digest} tau_final ${l.tau_final} != sim ${s.forest_digest} ${s.tau_final}`);
  process.exit(1);
}' sim.json launch.json || fail "launch --ros2-names differs from sim"

# 2. A paced run (relayed radio: every agent topic is written): listed and recorded.
"$F" record $P --domain "$D" --ros2-names --out run.mcap --until-result --duration 60 > rec.log 2>&1 &
R=$!
"$F" record $P --domain "$D" --out plain.mcap --duration 8 > rec_plain.log 2>&1 &
RP=$!
KILL_ON_EXIT="$R $RP"
sleep 1
"$F" launch $P --domain "$D" --ros2-names "${world[@]}" --tau-period 40 --radio relay --capacity 3 \
  --json paced.json > paced.log 2>&1 &
L=$!
KILL_ON_EXIT="$R $RP $L"
sleep 2
"$F" topic list $P --domain "$D" --wait 2 > list.txt 2>&1 || fail "topic list"
wait $L || fail "paced launch --ros2-names"
wait $R || fail "--ros2-names recorder"
wait $RP || fail "plain recorder"
KILL_ON_EXIT=""
grep -q '^rt/firefleet/world/tick .*firefleet_msgs::msg::dds_::WorldTick_' list.txt || fail "tick not under its ROS 2 names: $(cat list.txt)"
grep -q '^rt/firefleet/agent/command .*firefleet_msgs::msg::dds_::AgentCommand_' list.txt || fail "command not under its ROS 2 names"
# (The plain recorder's readers are there under firefleet's names; no writer is.)
grep -q '^firefleet/.*writers: [1-9]' list.txt && fail "a writer under firefleet's own name: $(grep '^firefleet/' list.txt)"
grep -c '^rt/firefleet/' list.txt > listed.txt
grep -q '^samples: 0$' rec_plain.log || fail "a recorder without --ros2-names heard the --ros2-names fleet"

node "$here/../npm/check_mcap.js" run.mcap --idl "$here/../../idl" > report.json 2> check.log ||
  fail "Foxglove's readers rejected the --ros2-names recording: $(cat check.log)"
node - paced.json report.json listed.txt <<'JS' || fail "what the --ros2-names recorder read"
const fs = require("fs");
const [paced, report] = process.argv.slice(2, 4).map((f) => JSON.parse(fs.readFileSync(f, "utf8")));
const listed = Number(fs.readFileSync(process.argv[4], "utf8"));
const errors = [];
const expect = (ok, what) => { if (!ok) errors.push(what); };
const result = report.results[report.results.length - 1];
expect(result && result.forest_digest === paced.forest_digest, "recorded result != launch's");
// Every topic this fleet writes (a limited tank asks the station; the relay sends frames).
for (const t of ["firefleet/world/tick", "firefleet/world/forest", "firefleet/world/result",
                 "firefleet/sensor/camera", "firefleet/radio/fire_alert", "firefleet/radio/beacon",
                 "firefleet/radio/frame", "firefleet/agent/command", "firefleet/agent/status",
                 "firefleet/station/info", "firefleet/station/refill_request",
                 "firefleet/station/refill_grant"]) {
  expect(report.channels[t] && report.channels[t].messages > 0, `nothing recorded on ${t}`);
}
expect(report.compared_with_idl, "not compared with the IDL reader");
expect(listed >= 12, `only ${listed} rt/ topics listed`);
if (errors.length) { console.error(errors.join("\n")); process.exit(1); }
JS
echo "ros2_names_test: ok"
