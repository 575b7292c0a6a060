"""The tracked hardware launch judged as an outside check judges it: every `firefleet/robot/pose`
sample the robots publish (read with `firefleet topic echo`) goes, control step by control
step, to the Robotarium simulator's own `ARobotarium._validate` (rps 2.1.0 from
../shared/thirdparty/); it must find no error, and the launch's digest must be `sim`'s.

Each launch runs inside a private network namespace (tests/dds/in_netns.sh) on its own DDS
domain (160-163).
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import BIN, cli

from rps_judge import HARDWARE, ROBOTARIUM_MODEL as MODEL, ROOT, Judge  # skips without rps

if not os.path.exists(os.path.join(BIN, "fire_server")):
    pytest.skip("built without DDS (no fire_server)", allow_module_level=True)
AGENTS = 4

# Echo the pose topic, then the launch; the echo stops a second after the launch has ended.
_SCRIPT = """
"$1" topic echo firefleet/robot/pose --domain "$2" --duration 240 > "$3" 2>/dev/null &
echo_pid=$!
sleep 1.5
shift 3
"$@"
status=$?
sleep 1
kill $echo_pid 2>/dev/null
wait $echo_pid 2>/dev/null
exit $status
"""


def _judge(samples_path):
    """rps's _validate over every control step, on the robots whose sample the echo caught
    (all four almost always; a best-effort sample the echo missed leaves that robot out of
    that step's check, so whatever is found is an error of the robots present)."""
    steps = {}
    with open(samples_path) as f:
        for line in f:
            s = json.loads(line)
            steps.setdefault((s["episode"], s["step"]), {})[s["agent_id"]] = s
    judges = {}
    errors = {}
    samples = 0
    for key in sorted(steps):
        ordered = [steps[key][k] for k in sorted(steps[key])]
        samples += len(ordered)
        judge = judges.get(len(ordered))
        if judge is None:
            judge = judges[len(ordered)] = Judge(number_of_robots=len(ordered))
        judge._poses = np.array([[s["x"] for s in ordered], [s["y"] for s in ordered],
                                 [s["theta"] for s in ordered]])
        judge._velocities = np.array([[s["v"] for s in ordered], [s["omega"] for s in ordered]])
        errors = judge._validate(errors)
    return len(steps), samples, errors


@pytest.mark.parametrize("policy, seed, domain", [
    ("heuristic", 1, 160), ("heuristic", 2, 161), ("madqn", 1, 162), ("madqn", 2, 163)])
def test_rps_finds_no_error_on_the_poses_of_a_tracked_launch(tmp_path, policy, seed, domain):
    world = [*HARDWARE, "--policy", policy, "--model", MODEL, "--seed", str(seed)]
    samples = tmp_path / "poses.jsonl"
    result = tmp_path / "launch.json"
    exe = os.path.join(BIN, "firefleet")
    launch = [exe, "launch", *world, "--arena", os.path.join(ROOT, "deploy", "arenas", "robotarium.ini"),
              "--vehicle", "unicycle", "--time-scale", "20", "--domain", str(domain), "--quiet",
              "--json", str(result)]
    run = subprocess.run(["sh", os.path.join(ROOT, "tests", "dds", "in_netns.sh"), "sh", "-c", _SCRIPT,
                          "sh", exe, str(domain), str(samples), *launch],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    doc = json.loads(result.read_text())
    assert doc["forest_digest"] == cli("sim", *world)["forest_digest"]
    seen, caught, errors = _judge(samples)
    # The launch's own counters (firefleet's, over every control step) say the same as rps.
    assert doc["collisions"] == doc["boundary_violations"] == doc["actuator_violations"] == 0
    assert errors == {}, errors
    # The echo (best effort, like the pose topic) caught most samples: 77-100 % in the runs
    # measured.
    wanted = AGENTS * doc["checked_control_steps"]
    assert caught >= 0.5 * wanted, (seen, caught, wanted)
