"""A Python rollout ends where `firefleet sim` ends: same options and seed, same forest_digest."""

import os
import tempfile

import pytest

import firefleet
from conftest import cli

CASES = [
    ({}, 0),
    ({}, 17),
    ({"agents": 50}, 3),
    ({"capacity": 10, "refill": "legacy"}, 5),
    ({"capacity": 10, "refill": "station", "p_spread": 0.3, "beta": 0.92}, 6),
    ({"capacity": 2, "refill": "never", "station": (20, 30)}, 1),
    ({"forest": 20, "fires": 2, "agents": 4, "u_limit": 2, "starts": "uniform"}, 9),
    ({"forest": 30, "fires": 3, "agents": 6, "delta_beta": 0.7, "t_limit": 12}, 2),
    ({"agents": 3, "starts": [(1, 1), (50, 50), (25, 0)]}, 4),
    ({"forest": 10, "fires": 2, "agents": 4, "u_limit": 2, "starts": "uniform", "bounds": "rim"}, 9),
    ({"forest": 10, "fires": 1, "agents": 4, "u_limit": 2, "starts": "uniform",
      "bounds": "forest"}, 3),
    # Issue 25's world options, from the C++ option table with no Python edit.
    ({"wind_speed": 8.0, "wind_direction": 45.0, "ignitions": 3, "fires": 2}, 7),
    ({"terrain": os.path.join(os.environ.get("FIREFLEET_SOURCE_ROOT", os.path.join(
        os.path.dirname(__file__), "../..")), "deploy", "terrains", "ridge.pgm"),
      "wind_speed": 3.0}, 8),
]

HARDWARE = {"forest": 10, "fires": 2, "agents": 4, "u_limit": 2, "starts": "uniform"}
ROBOTARIUM_MODEL = os.path.join(
    os.environ.get("FIREFLEET_SOURCE_ROOT", os.path.join(os.path.dirname(__file__), "../..")),
    "models", "madqn_robotarium.ffm")


def cli_args(options, seed, tmp):
    args = ["sim", "--seed", seed]
    for name, v in options.items():
        if name == "station":
            args += ["--station-x", v[0], "--station-y", v[1]]
        elif name == "starts" and not isinstance(v, str):
            path = os.path.join(tmp, "starts.txt")
            with open(path, "w") as f:
                f.writelines(f"{x} {y}\n" for x, y in v)
            args += ["--starts", path]
        else:
            args += ["--" + name.replace("_", "-"), v]
    return args


def rollout(env, seed, policy):
    env.reset(seed=seed)
    steps = 0
    while env.agents:
        _, _, _, _, infos = env.step(policy(env))
        steps += 1
    return infos["uav_0"], steps


@pytest.mark.parametrize("options, seed", CASES)
def test_heuristic_rollout_digest_equals_firefleet_sim(options, seed):
    info, steps = rollout(firefleet.ParallelEnv(**options), seed, firefleet.heuristic_actions)
    with tempfile.TemporaryDirectory() as tmp:
        sim = cli(*cli_args(options, seed, tmp))
    assert info["forest_digest"] == sim["forest_digest"]
    assert (info["t_final"], info["tau_final"], steps) == (sim["t_final"], sim["tau_final"],
                                                          sim["tau_final"])
    assert info["f"] == pytest.approx(sim["f"], abs=1e-12)


def test_python_moves_change_the_digest():
    # Staying put (the approach rule still brings agents to the fire) is another episode.
    stay = lambda env: {a: 4 for a in env.agents}  # noqa: E731
    info, _ = rollout(firefleet.ParallelEnv(agents=10), 0, stay)
    assert info["forest_digest"] != cli("sim", "--seed", 0)["forest_digest"]


@pytest.mark.parametrize("seed", [0, 1])
def test_shipped_madqn_rollout_digest_equals_firefleet_sim(seed):
    env = firefleet.ParallelEnv(agents=10, interval_memory=True)
    info, _ = rollout(env, seed, firefleet.Madqn())
    assert info["forest_digest"] == cli("sim", "--policy", "madqn", "--seed", seed)["forest_digest"]


WIND_MODEL = os.path.join(os.path.dirname(ROBOTARIUM_MODEL), "madqn_wind.ffm")


@pytest.mark.parametrize("options, seed", [({"wind_speed": 8.0, "wind_direction": 45.0}, 5),
                                           ({"wind_speed": 3.0, "ignitions": 3, "agents": 50}, 6)])
def test_wind_model_rollout_digest_equals_firefleet_sim(options, seed):
    # The wind-aware model reads the wind of the world's options in Python as in `firefleet sim`.
    policy = firefleet.Madqn(WIND_MODEL)
    assert policy.layout == "extended-wind"
    info, _ = rollout(firefleet.ParallelEnv(interval_memory=True, **options), seed, policy)
    with tempfile.TemporaryDirectory() as tmp:
        sim = cli(*cli_args(options, seed, tmp), "--policy", "madqn", "--model", WIND_MODEL)
        calm = cli(*cli_args({k: v for k, v in options.items() if not k.startswith("wind")},
                             seed, tmp), "--policy", "madqn", "--model", WIND_MODEL)
    assert info["forest_digest"] == sim["forest_digest"]
    assert calm["forest_digest"] != sim["forest_digest"]


def test_madqn_with_a_memory_rule_needs_interval_memory():
    env = firefleet.ParallelEnv(agents=2)
    policy = firefleet.Madqn()
    assert policy.needs_interval_memory
    with pytest.raises(ValueError, match="interval_memory=True"):
        policy(env)


def test_run_episode_is_firefleet_sim():
    r = firefleet.run_episode(seed=3, agents=7, capacity=4)
    assert r["forest_digest"] == cli("sim", "--seed", 3, "--agents", 7, "--capacity",
                                     4)["forest_digest"]


@pytest.mark.parametrize("bounds", ["rim", "forest"])
def test_bounded_robotarium_madqn_rollout_digest_equals_firefleet_sim(bounds):
    # The robotarium model drives out of the frame without bounds; with them the brains keep
    # every move inside, in Python as in `firefleet sim`.
    options = dict(HARDWARE, bounds=bounds)
    policy = firefleet.Madqn(ROBOTARIUM_MODEL)
    changed = 0
    for seed in (11, 19, 23):  # seeds whose unbounded episode leaves the rim
        info, _ = rollout(firefleet.ParallelEnv(interval_memory=True, **options), seed, policy)
        with tempfile.TemporaryDirectory() as tmp:
            args = cli_args(options, seed, tmp) + ["--policy", "madqn", "--model", ROBOTARIUM_MODEL]
            sim = cli(*args)
            free = cli(*cli_args(HARDWARE, seed, tmp), "--policy", "madqn", "--model",
                       ROBOTARIUM_MODEL)
        assert info["forest_digest"] == sim["forest_digest"], seed
        changed += free["forest_digest"] != sim["forest_digest"]
    assert changed > 0, "the bounds changed no episode"


def test_bounds_must_be_none_rim_or_forest():
    with pytest.raises(ValueError, match="bounds must be one of none, rim, forest"):
        firefleet.ParallelEnv(bounds="foo")
