#!/bin/bash
# An agent started with another world than fire_server's stops with one error line naming the
# option, and one with the same world takes part (issue 22: the fire alert carries the world the
# agents must share). Run inside a private network namespace (in_netns.sh), on its own domain.
# usage: world_mismatch.sh BIN_DIR DOMAIN
set -u
bin=$1
domain=$2
work=$(mktemp -d /tmp/firefleet-mismatch-XXXXXX)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
  rm -rf "$work"
}
trap cleanup EXIT
world=(--agents 2 --forest 20 --capacity 0)
"$bin/fire_server" "${world[@]}" --fires 2 --u-limit 6 --domain "$domain" --join-timeout 20000 \
  --agent-timeout 3000 --json "$work/server.json" >"$work/server.log" 2>&1 &
server=$!
pids+=("$server")
"$bin/uav_agent" --id 0 "${world[@]}" --domain "$domain" --idle-timeout 30000 \
  >"$work/agent0.log" 2>&1 &
good=$!
pids+=("$good")
# The same world but --u-limit 4: must stop, before its first command, with one error.
timeout 60 "$bin/uav_agent" --id 1 "${world[@]}" --u-limit 4 --domain "$domain" \
  >"$work/agent1.log" 2>&1
bad_rc=$?
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
[ "$bad_rc" -eq 1 ] || fail "the mismatched agent exited $bad_rc, expected 1"
errors=$(grep -c "error" "$work/agent1.log")
[ "$errors" -eq 1 ] || fail "expected one error line, got $errors"
grep -q "fire_server runs --u-limit 6, this agent --u-limit 4" "$work/agent1.log" ||
  fail "the error does not name the option and both values"
if ! wait "$server"; then fail "fire_server failed"; fi
wait "$good" || fail "the matching agent failed"
grep -q '"forest_digest"' "$work/server.json" || fail "fire_server wrote no result"
if [ "$failures" -gt 0 ]; then
  for f in "$work"/*.log; do echo "== $f"; tail -n 20 "$f"; done
  exit 1
fi
echo "PASS"
