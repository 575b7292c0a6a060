#!/usr/bin/env bash
# firefleet topic list | echo | hz against a short paced launch, inside tests/dds/in_netns.sh:
# list shows the launch's topics with their types and numbers of writers and readers, echo
# prints the ticks as JSON lines that go up step by step, hz measures the paced rate, Ctrl-C
# ends echo at once with status 0, and a bad topic or verb is one error line with a non-zero
# status. Usage: topic_test.sh FIREFLEET DOMAIN
set -euo pipefail
F="$1"
D="$2"
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/test_lib.sh" topic
cd "$work"
# Shared memory (nothing is killed here): over the default UDP profile the tool's participant
# sometimes took more than two seconds to discover all four agents on a loaded machine.
P="--profile-name firefleet_shm"

# Nothing on the domain yet: no topic, status 0, a note on stderr.
"$F" topic list --domain "$D" $P --wait 0.5 > empty.txt 2> empty.log || fail "list on an empty domain"
[ ! -s empty.txt ] || fail "topics listed on an empty domain"

# 4 agents, one step every 40 ms: two episodes, about 20 s of ticks (one, about 10 s, sometimes
# ended before the last echo on a loaded machine). Relayed radio: the agents send the beacons
# echoed below (with the default, fused, they send none).
"$F" launch --domain "$D" $P --forest 20 --fires 2 --agents 4 --seed 3 --tau-period 40 --episodes 2 --radio relay \
  --json launch.json > launch.log 2>&1 &
L=$!
KILL_ON_EXIT="$L"
"$F" topic echo firefleet/world/tick --domain "$D" $P --count 1 --duration 20 > first.txt 2>&1 ||
  fail "echo of the first tick"
[ -s first.txt ] || fail "no tick within 20 s"

"$F" topic list --domain "$D" $P --wait 2 > list.txt 2>&1 || fail "list"
line() { grep "^$1 " list.txt || fail "topic $1 not listed"; }
line firefleet/world/tick | grep -q 'firefleet::msg::WorldTick *writers: 1 ' || fail "tick: type or writers"
line firefleet/agent/command | grep -q 'firefleet::msg::AgentCommand *writers: 4  readers: 1$' ||
  fail "command: 4 agents write it, the server reads it"
line firefleet/radio/fire_alert | grep -q 'writers: 1  readers: 4$' || fail "fire alert: 1 writer, 4 readers"
# One line per topic, the name first.
[ "$(cut -d' ' -f1 list.txt | sort | uniq -d | wc -l)" -eq 0 ] || fail "a topic listed twice"
# (Once more if a participant was not discovered within the second: a loaded machine.)
listed() { grep -q 'writers in: uav_agent_0, uav_agent_1, uav_agent_2, uav_agent_3' list_v.txt; }
"$F" topic list --domain "$D" $P --wait 1 -v > list_v.txt 2>&1 || fail "list -v"
listed || { "$F" topic list --domain "$D" $P --wait 1 -v > list_v.txt 2>&1 || fail "list -v"; }
listed || fail "list -v participants"

"$F" topic echo firefleet/world/tick --domain "$D" $P --count 5 > echo.txt 2> echo.log || fail "echo"
[ "$(wc -l < echo.txt)" -eq 5 ] || fail "echo --count 5 printed $(wc -l < echo.txt) lines"
node - echo.txt <<'JS' || fail "echo lines"
const lines = require("fs").readFileSync(process.argv[2], "utf8").trim().split("\n");
const ticks = lines.map((l) => JSON.parse(l));
for (const k of ["episode", "t", "tau", "u_limit", "agents", "healthy", "on_fire", "burnt"]) {
  if (!ticks.every((t) => typeof t[k] === "number")) throw new Error(`field ${k}`);
}
for (let i = 1; i < ticks.length; i++) {
  if (ticks[i].tau !== ticks[i - 1].tau + 1) throw new Error(`tau ${ticks[i - 1].tau} -> ${ticks[i].tau}`);
}
if (ticks[0].agents !== 4 || ticks[0].healthy + ticks[0].on_fire + ticks[0].burnt !== 400) throw new Error("counts");
JS

# 4 s: the first report or two may come before discovery has matched on a loaded machine.
"$F" topic hz firefleet/world/tick --domain "$D" $P --duration 4 > hz.txt 2> hz.log || fail "hz"
rate="$( (grep -o 'average rate [0-9.]*' hz.txt || true) | tail -1 | cut -d' ' -f3)"
[ -n "$rate" ] || fail "hz printed no rate"
# 40 ms per step is 25 Hz; the paced server's ticks stay within a wide band of it.
node -e "const r = Number(process.argv[1]); if (!(r > 15 && r < 35)) process.exit(1)" "$rate" ||
  fail "hz measured $rate Hz for a 25 Hz topic"

"$F" topic echo firefleet/radio/beacon --domain "$D" $P > sigint.txt 2> sigint.log &
E=$!
# Long enough for discovery on a loaded machine (UDP initial peers), then Ctrl-C.
for _ in $(seq 1 60); do [ -s sigint.txt ] && break; sleep 0.1; done
sleep 0.5
kill -INT $E
start=$(date +%s%N)
wait $E || fail "echo after Ctrl-C exited with $?"
[ $(( ($(date +%s%N) - start) / 1000000 )) -lt 3000 ] || fail "echo took more than 3 s to stop"
[ -s sigint.txt ] || fail "echo of beacons printed nothing"

if "$F" topic echo no/such/topic --domain "$D" $P > bad.txt 2> bad.log; then fail "unknown topic accepted"; fi
[ "$(wc -l < bad.log)" -eq 1 ] && grep -q "unknown topic 'no/such/topic'" bad.log || fail "unknown topic: one line"
if "$F" topic frobnicate > bad2.txt 2> bad2.log; then fail "unknown verb accepted"; fi
grep -q "unknown topic command 'frobnicate'" bad2.log || fail "unknown verb: one line"
"$F" topic echo --help | grep -q -- '--count' || fail "echo --help"
wait $L || fail "launch"
KILL_ON_EXIT=""
echo "topic_test: ok"
