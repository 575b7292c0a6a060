#!/bin/bash
# Lock-step under load (issue 21): N launches with limited tanks (--capacity 10, so agents wait
# for refills) while a CPU and I/O load generator started here runs (two busy loops and a
# writer of 64 MB files with fsync, each bounded by `timeout`): every launch must be exact and
# equal to `sim`, and the agents must have refilled (the waits were exercised). Run inside a
# private network namespace (in_netns.sh), on its own DDS domain.
# usage: load_exact.sh BIN_DIR DOMAIN [N]   (default N: 10)
set -u
bin=$1
domain=$2
n=${3:-10}
work=$(mktemp -d /tmp/firefleet-loadexact-XXXXXX)
load=()
cleanup() {
  for p in "${load[@]}"; do kill "$p" 2>/dev/null; done
  wait 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT
# The load, bounded in time even if this script is killed (timeout ends it).
for _ in 1 2; do
  timeout 600 sh -c 'while :; do :; done' &
  load+=($!)
done
timeout 600 sh -c "while :; do dd if=/dev/zero of='$work/io' bs=1M count=64 conv=fsync 2>/dev/null; done" &
load+=($!)
failures=0
refills=0
for seed in $(seq 1 "$n"); do
  world=(--agents 6 --capacity 10 --seed "$seed")
  ref=$("$bin/firefleet" sim "${world[@]}" --json - 2>/dev/null |
    python3 -c 'import json,sys; print(json.load(sys.stdin)["forest_digest"])')
  run="$work/run$seed"
  start=$(date +%s.%N)
  "$bin/firefleet" launch "${world[@]}" --domain "$domain" --quiet --logs "$run" \
    --json "$run/out.json" >/dev/null 2>"$work/stderr$seed"
  rc=$?
  verdict=$(python3 - "$run/out.json" "$ref" "$rc" "$start" <<'PY'
import json, sys, time
path, ref, rc, start = sys.argv[1], sys.argv[2], int(sys.argv[3]), float(sys.argv[4])
try:
    j = json.load(open(path))
except Exception as e:
    print(f"FAIL 0 no JSON ({e}), exit {rc}"); sys.exit()
ok = rc == 0 and j.get("exact") is True and j.get("forest_digest") == ref
print(("ok" if ok else "FAIL") + f" {j.get('events', {}).get('refilled', 0)} exact {j.get('exact')}"
      f" deviations {json.dumps(j.get('deviations'))} digest {j.get('forest_digest')} (sim {ref})"
      f" {time.time() - start:.1f} s")
PY
)
  set -- $verdict
  refills=$((refills + $2))
  echo "seed $seed: $verdict"
  case $verdict in ok*) ;; *) failures=$((failures + 1)); tail -3 "$work/stderr$seed";; esac
done
echo "load_exact: $n launches under load, $failures failed, $refills refills"
[ "$refills" -gt 0 ] || { echo "load_exact: no agent refilled: the refill waits were not tested"; exit 1; }
exit $(( failures > 0 ))
