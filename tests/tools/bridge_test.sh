#!/usr/bin/env bash
# firefleet bridge --foxglove PORT tested with Foxglove's own client (@foxglove/ws-protocol,
# tests/npm/check_bridge.js), inside tests/dds/in_netns.sh: during a paced launch the client is
# advertised every channel (the DDS topics with ROS 2 .msg schemas over CDR, the Foxglove Grid and
# SceneUpdate as JSON with Foxglove's JSON Schemas), subscribes, and decodes every message it
# receives as a viewer does (the CDR twice: with the .msg and the IDL, equal field for field);
# malformed requests (not
# JSON, an unknown channel, a negative id, a binary frame) get error statuses and change
# nothing; a client that joins after the run gets the kept result and final tick, equal to what
# launch reports (a paced run is not lock-step: under load an agent may miss a step, so the
# digest is the launch's own, not necessarily sim's); a client without the subprotocol is turned away; Ctrl-C stops the bridge
# with status 0. Usage: bridge_test.sh FIREFLEET NODE_MODULES DOMAIN
set -euo pipefail
F="$1"
export NODE_PATH="$2"
D="$3"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# The npm readers come from the set-up step; without them this test is skipped (exit 77).
bash "$here/../../deploy/npm-checks.sh" --check "$(dirname "$NODE_PATH")" || exit $?
check="$here/../npm/check_bridge.js"
source "$here/test_lib.sh" bridge
cd "$work"

world=(--forest 20 --fires 2 --agents 4 --seed 3)
# The namespace is private: a fixed port cannot clash with anything outside it.
"$F" bridge --foxglove 8765 --domain "$D" > bridge.log 2> bridge_err.log &
B=$!
KILL_ON_EXIT="$B"
for _ in $(seq 1 100); do grep -q '^listening: ws://127.0.0.1:8765' bridge.log && break; sleep 0.05; done
grep -q '^listening:' bridge.log || fail "the bridge does not listen"

"$F" launch --domain "$D" "${world[@]}" --tau-period 30 --json launch.json > launch.log 2>&1 &
L=$!
sleep 1.5
node "$check" ws://127.0.0.1:8765 3 "$here/../../idl" > live.json 2> live.log || fail "live client: $(cat live.log)"
wait $L || fail "launch"
node "$check" ws://127.0.0.1:8765 1 > late.json 2> late.log || fail "late client: $(cat late.log)"

node - launch.json live.json late.json <<'JS' || fail "what the clients received"
const fs = require("fs");
const [launch, live, late] = process.argv.slice(2).map((f) => JSON.parse(fs.readFileSync(f, "utf8")));
const errors = [];
const expect = (ok, what) => { if (!ok) errors.push(what); };
expect(live.server === "firefleet bridge" && live.subprotocol === "foxglove.websocket.v1", "serverInfo/subprotocol");
expect(Object.keys(live.channels).length === 15, `${Object.keys(live.channels).length} channels advertised`);
expect(live.channels["firefleet/world/result"].schema === "firefleet_msgs/msg/EpisodeResult", "result schema");
expect(live.encodings["cdr/ros2msg"] === 13 && live.encodings["json/jsonschema"] === 2,
       `encodings ${JSON.stringify(live.encodings)}`);
for (const t of ["firefleet/world/tick", "firefleet/world/forest", "firefleet/sensor/camera",
                 "firefleet/agent/command", "firefleet/foxglove/forest", "firefleet/foxglove/scene"]) {
  expect(live.channels[t].messages > 0, `no live message on ${t}`);
}
// 3 s of a 33 Hz paced run: dozens of ticks, each a step of this 4-agent 20 x 20 world.
expect(live.channels["firefleet/world/tick"].messages >= 20, `only ${live.channels["firefleet/world/tick"].messages} ticks`);
const tick = live.last["firefleet/world/tick"];
expect(tick.agents === 4 && tick.healthy + tick.on_fire + tick.burnt === 400, `tick ${JSON.stringify(tick)}`);
const grid = live.last["firefleet/foxglove/forest"];
expect(grid.column_count === 20 && grid.frame_id === "forest", "grid");
const statuses = live.statuses.map((s) => `${s.level}:${s.message}`).join(" | ");
expect(/2:a client message that is not a JSON object/.test(statuses), `statuses: ${statuses}`);
expect(/2:subscribe: unknown channel 424242/.test(statuses), `statuses: ${statuses}`);
expect(/2:subscribe: each subscription needs unsigned/.test(statuses), `statuses: ${statuses}`);
expect(/2:binary client messages are not supported/.test(statuses), `statuses: ${statuses}`);
// After the run: the kept last messages, among them the result of the in-process episode.
const result = late.last["firefleet/world/result"];
expect(result && result.forest_digest === launch.forest_digest && result.last === true &&
       result.tau_final === launch.tau_final && result.burnt === launch.burnt,
       `late result ${JSON.stringify(result)} vs launch ${launch.forest_digest}`);
expect(late.last["firefleet/world/tick"] && late.last["firefleet/world/tick"].tau === launch.tau_final, "late tick");
if (errors.length) { console.error(errors.join("\n")); process.exit(1); }
JS

# A client that does not speak foxglove.websocket.v1 is refused at the handshake.
node -e '
const WebSocket = require("ws");
const ws = new WebSocket("ws://127.0.0.1:8765", ["something.else"]);
ws.on("open", () => { console.error("opened without the subprotocol"); process.exit(1); });
ws.on("error", () => process.exit(0));
ws.on("unexpected-response", () => process.exit(0));
setTimeout(() => process.exit(1), 3000);' > noproto.log 2>&1 || fail "a client without the subprotocol was served"

kill -INT $B
wait $B || fail "bridge exited with $? after SIGINT"
KILL_ON_EXIT=""
grep -q '^refused client messages: 8$' bridge.log || fail "the bridge did not count the 8 refused requests"
"$F" bridge > noport.log 2>&1 && fail "bridge without --foxglove accepted"
grep -q -- "--foxglove PORT is required" noport.log || fail "bridge without --foxglove: no clear line"
echo "bridge_test: ok"
