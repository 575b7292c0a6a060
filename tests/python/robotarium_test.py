"""The Robotarium's own simulator (rps, robotarium_python_simulator 2.1.0) as the judge.

rps is not a Debian package: the tests import the unmodified copy in ../shared/thirdparty/ (next
to the checkout) and skip, saying so, when it is absent (a user's plain clone).
"""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from conftest import cli

from rps_judge import HARDWARE, RPS, ROBOTARIUM_MODEL, ARobotarium, Judge  # skips without rps

import firefleet  # noqa: E402,F401  (build/python on PYTHONPATH)
from firefleet import _core  # noqa: E402


def driver(*args, check=True):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([env.get("PYTHONPATH", ""), RPS])
    env["MPLBACKEND"] = "Agg"
    return subprocess.run([sys.executable, "-m", "firefleet.robotarium", *map(str, args)],
                          capture_output=True, text=True, env=env, check=check, timeout=600)


def test_the_validity_counters_count_what_rps_validate_counts():
    # Random control steps of 5 robots crowded on and around the floor, with commands near and
    # over the wheel limits: every counter equals rps's after every step.
    rng = np.random.default_rng(7)
    judge = Judge(number_of_robots=5)
    ours = _core.ValidityMonitor()
    errors = {}
    for step in range(3000):
        poses = np.vstack([rng.uniform(-1.7, 1.7, 5) * rng.choice([0.1, 1.0]),
                           rng.uniform(-1.1, 1.1, 5) * rng.choice([0.1, 1.0]),
                           rng.uniform(-np.pi, np.pi, 5)])
        commands = np.vstack([rng.uniform(-0.25, 0.25, 5), rng.uniform(-4.5, 4.5, 5)])
        if step % 3 == 0:
            commands *= 0.4  # often inside the limits
        judge._poses = poses
        judge._velocities = commands
        errors = judge._validate(errors)
        ours.check(poses, commands)
        c = ours.counts()
        assert c["collisions"] == errors.get("robots_too_close", 0), step
        assert c["boundary_violations"] == errors.get("robots_outside_boundaries", 0), step
        assert c["actuator_violations"] == errors.get("exceeded_actuator_limits", 0), step
    # Enough of each kind happened for the comparison to mean something.
    assert min(errors.get(k, 0) for k in
               ("robots_too_close", "robots_outside_boundaries", "exceeded_actuator_limits")) > 100
    assert errors["exceeded_actuator_limits"] < 3000


@pytest.mark.parametrize("policy", ["heuristic", "madqn"])
def test_hardware_episodes_in_rps_have_no_errors_and_the_digest_of_sim(policy):
    model = ["--model", ROBOTARIUM_MODEL] if policy == "madqn" else []
    for seed in range(1, 11):
        world = [*HARDWARE, "--policy", policy, *model, "--seed", str(seed)]
        run = driver(*world, "--json", "-")
        doc = json.loads(run.stdout)
        expected = cli("sim", *world)
        assert doc["forest_digest"] == expected["forest_digest"], (seed, run.stderr[-2000:])
        assert "No errors or warnings in your simulation!" in run.stderr, (seed, run.stderr[-2000:])
        assert doc["robots_too_close"] == 0
        assert doc["robots_outside_boundaries"] == 0
        assert doc["exceeded_actuator_limits"] == 0
        # firefleet's own counters over the same poses say the same.
        own = doc["firefleet_validity"]
        assert own["collisions"] == own["boundary_violations"] == own["actuator_violations"] == 0
        assert own["control_steps"] == doc["iterations"] - doc["init_iterations"]
        assert doc["iterations"] > doc["init_iterations"] > 0
        assert doc["sim_time_s"] == pytest.approx(doc["iterations"] * ARobotarium.TIME_STEP)
        assert doc["episode_time_s"] + doc["placement_time_s"] <= doc["sim_time_s"]
        assert doc["lattice_steps"] == expected["tau_final"]
        # rps's generators were seeded with the episode's seed (then the next, per retry).
        assert doc["rps_seed"] == seed + doc["init_attempts"] - 1


def test_the_same_rps_seed_is_the_same_initialisation():
    # rps draws its charger poses unseeded; the driver seeds them, so a run repeats exactly.
    runs = [json.loads(driver(*HARDWARE, "--seed", "5", "--rps-seed", rps_seed, "--t-limit", "1",
                              "--json", "-").stdout) for rps_seed in (5, 5, 6)]
    assert runs[0]["init_iterations"] == runs[1]["init_iterations"]
    assert runs[0]["iterations"] == runs[1]["iterations"]
    assert runs[0]["init_iterations"] != runs[2]["init_iterations"]
    assert runs[0]["forest_digest"] == runs[2]["forest_digest"]


# With the episode of --seed 1, rps seed 460 leaves robots 0 and 1 creeping head-on against each
# other's barrier near the top chargers: rps's own loop never ends (found in 800 seeded starts).
STALLING = [*HARDWARE, "--policy", "heuristic", "--seed", "1", "--rps-seed", "460",
            "--init-steps", "3000"]


def test_a_stalled_rps_initialisation_is_retried_with_the_next_seed_and_said():
    run = driver(*STALLING, "--json", "-")
    doc = json.loads(run.stdout)
    assert (doc["init_attempts"], doc["rps_seed"]) == (2, 461)
    stalls = [line for line in run.stderr.splitlines() if "did not reach the staging poses" in line]
    assert len(stalls) == 1 and "rps seed 460" in stalls[0], run.stderr[-2000:]
    assert doc["forest_digest"] == cli("sim", *HARDWARE, "--policy", "heuristic", "--seed", "1")[
        "forest_digest"]
    assert doc["exceeded_actuator_limits"] == doc["robots_too_close"] == 0


def test_an_initialisation_that_stalls_every_time_is_one_error_not_a_hang():
    run = driver(*STALLING, "--init-attempts", "1", check=False)
    assert run.returncode == 2, run.stderr[-2000:]
    errors = [line for line in run.stderr.splitlines() if line.startswith("firefleet.robotarium:")]
    assert "stalled with every rps seed tried (460" in errors[-1], run.stderr[-2000:]


def test_the_figure_draws_the_forest_on_rps_axes(tmp_path):
    png = tmp_path / "floor.png"
    run = driver(*HARDWARE, "--policy", "heuristic", "--seed", "3", "--t-limit", "2",
                 "--show-figure", "--save-figure", png, "--json", "-")
    doc = json.loads(run.stdout)
    assert doc["t_final"] <= 2
    import matplotlib.image
    image = matplotlib.image.imread(str(png))
    rgb = image[..., :3]
    # Healthy trees (green) cover most of the frame; fire (orange) or burnt trees (dark) are there.
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    green = (g > r + 0.2) & (g > b + 0.2)
    orange = (r > g + 0.3) & (g > b + 0.2)
    dark = (r < 0.45) & (g < 0.45) & (b < 0.45) & (abs(r - g) < 0.1)
    assert green.sum() > 20000
    assert orange.sum() + dark.sum() > 100


@pytest.mark.parametrize("args, words", [
    (["--agents", "60", "--forest", "10", "--starts", "uniform"], "1 to 50 robots"),
    (["--forest", "ten"], "forest"),
    (["--policy", "madqn", "--model", "/nonexistent.ffm"], "nonexistent.ffm"),
    (["--arena", "/nonexistent.ini"], "nonexistent.ini"),
    (["--init-steps", "0"], "--init-steps"),
    (["--rps-seed", "-3"], "--rps-seed"),
])
def test_bad_options_give_one_error_line(args, words):
    run = driver(*args, check=False)
    assert run.returncode == 2, run.stderr
    lines = [line for line in run.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, run.stderr
    assert words in lines[0]
