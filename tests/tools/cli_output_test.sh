#!/usr/bin/env bash
# Clean output and configuration of the firefleet tool and the nodes (issue 12), without DDS:
# `--json -` leaves stdout to one JSON document; every binary answers --version; --quiet silences
# the progress lines; a JSON result's `config` block and a --dump-config file read back through
# --config give the same episode; the nodes take --log-level and refuse a bad one in one line.
# Usage: cli_output_test.sh FIREFLEET (the node binaries beside it)
set -euo pipefail
F="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
BIN="$(dirname "$F")"
PY=/usr/bin/python3
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/test_lib.sh" cli_output
cd "$work"
W=(--forest 20 --fires 2 --agents 3)

# --json -: stdout parses as JSON, the text summary is on stderr.
"$F" sim "${W[@]}" --seed 4 --json - > sim.json 2> sim.txt || fail "sim --json -"
$PY -m json.tool sim.json > /dev/null || fail "sim --json - wrote more than JSON to stdout"
grep -q '^forest_digest: ' sim.txt || fail "sim's text summary is not on stderr"
"$F" eval "${W[@]}" -n 5 --json - > eval.json 2> eval.log || fail "eval --json -"
"$F" render "${W[@]}" --png a.png --json - > render.json 2> render.log || fail "render --json -"
"$F" table2 -n 1 --json - > table2.json 2> table2.log || fail "table2 --json -"
for j in eval render table2; do
  $PY -m json.tool "$j.json" > /dev/null || fail "$j --json - wrote more than JSON to stdout"
done

# --version on every binary.
for b in firefleet fire_server uav_agent base_station; do
  "$BIN/$b" --version > version.txt 2>&1 || fail "$b --version"
  # The nodes say whose program they are ("NAME (firefleet) X", as help2man wants); firefleet
  # says just "firefleet X".
  want="$b \(firefleet\)"
  [ "$b" = firefleet ] && want=firefleet
  grep -qxE "$want [0-9][0-9.]*" version.txt || fail "$b --version printed: $(cat version.txt)"
done

# --quiet: the progress lines of eval are gone, the result is still printed.
"$F" eval "${W[@]}" -n 20 > loud.txt 2> loud.log || fail "eval"
grep -q '^\[eval\]' loud.log || fail "eval printed no progress line (the --quiet check would be empty)"
"$F" eval "${W[@]}" -n 20 --quiet > quiet.txt 2> quiet.log || fail "eval --quiet"
[ ! -s quiet.log ] || fail "eval --quiet still wrote to stderr: $(head -3 quiet.log)"
cmp -s <(grep -v '^wall_s\|_per_s' loud.txt) <(grep -v '^wall_s\|_per_s' quiet.txt) ||
  fail "eval --quiet changed the result"

# A JSON result's config block read back: the same episode (digest) and the same config.
OPTS=(--agents 4 --forest 25 --fires 3 --seed 9 --beta 0.91234567890123 --station-x 7 --station-y 3
      --capacity 6 --refill legacy)
"$F" sim "${OPTS[@]}" --json first.json > /dev/null 2>&1 || fail "sim with options"
"$F" sim --config first.json --json again.json > /dev/null 2>&1 || fail "sim --config RESULT.json"
"$F" sim --dump-config "${OPTS[@]}" > dumped.ini || fail "sim --dump-config"
"$F" sim --config dumped.ini --json ini.json > /dev/null 2>&1 || fail "sim --config DUMPED.ini"
"$F" sim --json default.json > /dev/null 2>&1 || fail "sim with the defaults"
# eval takes the same config (seed = its first seed): its first episode is that episode.
"$F" eval --config first.json -n 1 --quiet --json eval1.json > /dev/null || fail "eval --config RESULT.json"
$PY - <<'EOF' || fail "the config did not read back to the same episode"
import json
a, b, c, d, e = (json.load(open(f + ".json")) for f in ("first", "again", "ini", "default", "eval1"))
assert a["forest_digest"] == b["forest_digest"] == c["forest_digest"], (a, b, c)
assert a["config"] == b["config"] == c["config"], (a["config"], b["config"], c["config"])
assert a["config"]["beta"] == 0.91234567890123 and a["config"]["station"] == [7, 3]
assert d["forest_digest"] != a["forest_digest"], "the options made no difference: a weak test"
assert e["f"] == [a["f"]] and e["config"] == a["config"], (e["f"], a["f"])
EOF

# Issue 25's options and the burnt centroid (CONTRACT "Added for round 4"): a terrain file, wind
# and ignitions change the episode and read back through --config.
WIND=(--agents 0 --fires 2 --seed 4 --wind-speed 8 --wind-direction 0 --ignitions 2
      --terrain "$ROOT/deploy/terrains/hill_valley.csv")
"$F" sim "${WIND[@]}" --json wind.json > /dev/null 2>&1 || fail "sim with wind and terrain"
"$F" sim --config wind.json --json wind2.json > /dev/null 2>&1 || fail "sim --config WIND.json"
"$F" sim --agents 0 --fires 2 --seed 4 --ignitions 2 --json calm.json > /dev/null 2>&1 ||
  fail "sim with ignitions"
$PY - <<'EOF' || fail "the wind and terrain options did not work as the contract says"
import json
w, w2, c = (json.load(open(f + ".json")) for f in ("wind", "wind2", "calm"))
assert w["forest_digest"] == w2["forest_digest"] and w["config"] == w2["config"], (w, w2)
assert w["config"]["wind_speed"] == 8.0 and w["config"]["ignitions"] == 2
assert w["config"]["terrain"].endswith("deploy/terrains/hill_valley.csv")
assert len(w["burnt_centroid"]) == 2 and len(c["burnt_centroid"]) == 2
assert w["forest_digest"] != c["forest_digest"], "the wind made no difference"
EOF
"$F" sim --terrain /nonexistent.pgm > bad.txt 2> bad.log && fail "sim accepted a missing terrain"
[ "$(wc -l < bad.log)" -eq 1 ] || fail "a missing terrain gave $(wc -l < bad.log) lines: $(cat bad.log)"
"$F" launch --policy central > bad.txt 2> bad.log && fail "launch accepted --policy central"
grep -q "in-process only" bad.log || fail "launch --policy central: $(cat bad.log)"

# --dump-config prints even before a required option is given (train's --out, uav_agent's --id).
"$F" train --dump-config > train.ini || fail "train --dump-config without --out"
grep -q '^algo = madqn-plus$' train.ini || fail "train --dump-config lacks algo = madqn-plus"
"$BIN/uav_agent" --dump-config > agent.ini || fail "uav_agent --dump-config without --id"

# The nodes: --log-level is an option (dumped like the others); a bad level is one error line.
"$BIN/uav_agent" --id 0 --log-level warn --dump-config > node.ini || fail "uav_agent --dump-config"
grep -qx 'log-level = warn' node.ini || fail "uav_agent --dump-config has no log-level = warn"
for b in fire_server base_station; do
  "$BIN/$b" --dump-config | grep -qx 'log-level = info' || fail "$b: log-level is not info by default"
  if "$BIN/$b" --log-level loud > bad.txt 2> bad.log; then fail "$b accepted --log-level loud"; fi
  [ "$(wc -l < bad.log)" -eq 1 ] || fail "$b: a bad --log-level gave $(wc -l < bad.log) lines"
  grep -q "unknown --log-level 'loud'" bad.log || fail "$b: $(cat bad.log)"
done

# --discovery-server HOST:PORT: a bad address is one error line before anything joins DDS.
for addr in nonsense 127.0.0.1:0 127.0.0.1:99999 example.org:11811 127.0.0.1:12x; do
  if "$BIN/uav_agent" --id 0 --discovery-server "$addr" --join-timeout 100 > bad.txt 2> bad.log; then
    fail "uav_agent accepted --discovery-server $addr"
  fi
  [ "$(grep -c . bad.log)" -eq 1 ] && grep -q -- "--discovery-server" bad.log ||
    fail "--discovery-server $addr: $(cat bad.log)"
done
if "$F" launch --discovery sometimes > bad.txt 2> bad.log; then fail "launch accepted --discovery sometimes"; fi
[ "$(grep -c . bad.log)" -eq 1 ] && grep -q "simple, server or auto" bad.log || fail "launch --discovery: $(cat bad.log)"
if "$F" launch --wait-for-viewers -1 > bad.txt 2> bad.log; then fail "launch accepted --wait-for-viewers -1"; fi
[ "$(grep -c . bad.log)" -eq 1 ] && grep -q -- "--wait-for-viewers must be in" bad.log ||
  fail "launch --wait-for-viewers: $(cat bad.log)"
if "$F" launch --radio mesh > bad.txt 2> bad.log; then fail "launch accepted --radio mesh"; fi
[ "$(grep -c . bad.log)" -eq 1 ] && grep -q "direct, relay or fused" bad.log || fail "launch --radio: $(cat bad.log)"
echo "cli_output: ok"
