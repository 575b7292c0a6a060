#!/bin/bash
# The stop-and-continue check of issue 21: a lock-step launch whose base_station, fire_server or
# one uav_agent is stopped (SIGSTOP) 1.5 s in and continued (SIGCONT) STOP seconds later must end
# with `exact: true` and `sim`'s digest -- a slow process slows the fleet, it does not change the
# episode. Run inside a private network namespace (in_netns.sh), on its own DDS domain.
# usage: stop_continue.sh BIN_DIR DOMAIN [STOP_S...]   (default stops: 1 3)
set -u
bin=$1
domain=$2
shift 2
stops=("$@")
[ ${#stops[@]} -gt 0 ] || stops=(1 3)
world=(--agents 10 --seed 2 --capacity 10)
work=$(mktemp -d /tmp/firefleet-stopcont-XXXXXX)
trap 'rm -rf "$work"' EXIT
ref=$("$bin/firefleet" sim "${world[@]}" --json - 2>/dev/null |
  python3 -c 'import json,sys; print(json.load(sys.stdin)["forest_digest"])')
echo "sim digest $ref"
failures=0
for role in base_station fire_server uav_agent; do
  for s in "${stops[@]}"; do
    run="$work/$role-$s"
    mkdir -p "$run"
    start=$(date +%s.%N)
    "$bin/firefleet" launch "${world[@]}" --domain "$domain" --quiet --logs "$run/logs" \
      --json "$run/out.json" >"$run/stdout" 2>"$run/stderr" &
    launch=$!
    sleep 1.5
    # The role's pid: launch's child of that name (for the agents: the first one).
    pid=""
    for child in $(pgrep -P "$launch"); do
      if [ "$(cat "/proc/$child/comm" 2>/dev/null)" = "$role" ]; then pid=$child; break; fi
    done
    if [ -z "$pid" ]; then
      echo "FAIL $role stop $s: no $role child of launch $launch"
      failures=$((failures + 1))
      wait "$launch"
      continue
    fi
    kill -STOP "$pid"
    sleep "$s"
    kill -CONT "$pid"
    wait "$launch"
    rc=$?
    wall=$(python3 -c "import time; print(round(time.time() - $start, 1))")
    verdict=$(python3 - "$run/out.json" "$ref" "$rc" <<'PY'
import json, sys
path, ref, rc = sys.argv[1], sys.argv[2], int(sys.argv[3])
try:
    j = json.load(open(path))
except Exception as e:
    print(f"FAIL no JSON ({e}), exit {rc}"); sys.exit()
d = j.get("forest_digest")
ok = rc == 0 and j.get("exact") is True and d == ref
print(("ok" if ok else "FAIL") + f" exact {j.get('exact')} deviations {json.dumps(j.get('deviations'))}"
      f" digest {d} t_final {j.get('t_final')} exit {rc}")
PY
)
    echo "$role stop ${s}s (pid $pid): $verdict, ${wall} s"
    case $verdict in ok*) ;; *) failures=$((failures + 1)); tail -5 "$run/stderr";; esac
  done
done
[ "$failures" -eq 0 ] && echo "stop_continue: all exact and equal to sim" || echo "stop_continue: $failures failed"
exit $(( failures > 0 ))
