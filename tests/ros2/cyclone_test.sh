#!/usr/bin/env bash
# Another vendor reads a --ros2-names fleet, inside tests/dds/in_netns.sh: during a paced
# `launch --ros2-names` (relayed radio, limited tanks: every topic but the fused step input and
# the robots' poses is written) a Cyclone DDS participant (cyclone_reader.c, types from idlc)
# subscribes to every topic under its ROS 2 name and type, as discovered (rt/firefleet/...,
# firefleet_msgs::msg::dds_::<Type>_), and receives samples on each; the result it decodes has the
# launch's forest_digest and the last tick it decodes is the final step.
# Usage: cyclone_test.sh FIREFLEET CYCLONE_READER DOMAIN
set -euo pipefail
F="$1"
READER="$2"
D="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
source "$here/../tools/test_lib.sh" cyclone
cd "$work"
# Cyclone on loopback only, no multicast, unicast discovery to 127.0.0.1: the default firefleet
# profile's side of the same (docs/topics.md).
export CYCLONEDDS_URI='<CycloneDDS><Domain id="any"><General><Interfaces><NetworkInterface name="lo"/></Interfaces><AllowMulticast>false</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>160</MaxAutoParticipantIndex><Peers><Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'

"$F" launch --domain "$D" --ros2-names --forest 20 --fires 2 --agents 4 --seed 5 --tau-period 20 \
  --radio relay --capacity 3 --json launch.json > launch.log 2>&1 &
L=$!
KILL_ON_EXIT="$L"
# What the fleet has on the wire, as discovered (UDP discovery on a loaded machine: a few tries).
specs=()
for _ in 1 2 3 4 5; do
  "$F" topic list --domain "$D" --wait 3 > list.txt 2>&1 || fail "topic list"
  specs=()
  while read -r name type _; do
    [[ "$name" == rt/firefleet/* && "$type" =~ ^firefleet_msgs::msg::dds_::([A-Za-z]+)_$ ]] &&
      specs+=("$name=${BASH_REMATCH[1]}")
  done < list.txt
  [ ${#specs[@]} -ge 12 ] && break
done
[ ${#specs[@]} -ge 12 ] || fail "only ${#specs[@]} topics under ROS 2 names: $(cat list.txt)"
"$READER" "$D" 40 "${specs[@]}" > cyclone.json 2> cyclone.log || fail "cyclone reader"
wait $L || fail "launch --ros2-names"
KILL_ON_EXIT=""
node - launch.json cyclone.json <<'JS' || fail "what Cyclone read"
const fs = require("fs");
const [launch, got] = process.argv.slice(2).map((f) => JSON.parse(fs.readFileSync(f, "utf8")));
const errors = [];
for (const t of ["world/tick", "world/forest", "world/result", "sensor/camera", "radio/fire_alert",
                 "radio/beacon", "radio/frame", "agent/command", "agent/status", "station/info",
                 "station/refill_request", "station/refill_grant"]) {
  if (!(got.topics[`rt/firefleet/${t}`] > 0)) errors.push(`no sample on rt/firefleet/${t}`);
}
if (got.result_digest !== launch.forest_digest) errors.push(`result ${got.result_digest} != launch ${launch.forest_digest}`);
if (got.last_tick_tau !== launch.tau_final) errors.push(`last tick ${got.last_tick_tau} != tau_final ${launch.tau_final}`);
if (errors.length) { console.error(errors.join("\n")); process.exit(1); }
JS
echo "cyclone_test: ok"
