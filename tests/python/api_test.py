"""ParallelEnv: the PettingZoo Parallel API shape, seeding, spaces, infos and bad input."""

import numpy as np
import pytest

import firefleet


def play(env, seed, steps):
    """Observations and rewards of `steps` heuristic steps from reset(seed)."""
    obs, _ = env.reset(seed=seed)
    trace = [np.stack(list(obs.values()))]
    for _ in range(steps):
        if not env.agents:
            break
        obs, rewards, _, _, _ = env.step(firefleet.heuristic_actions(env))
        trace.append(np.stack(list(obs.values())))
        trace.append(np.array(list(rewards.values())))
    return trace


def test_import_names_the_nine_moves_in_core_order():
    assert firefleet.MOVES == ("up-left", "up", "up-right", "left", "stay", "right", "down-left",
                               "down", "down-right")
    assert isinstance(firefleet.__version__, str)


def test_reset_returns_one_float32_feature_vector_and_one_info_per_agent():
    env = firefleet.ParallelEnv(agents=4, seed=3)
    obs, infos = env.reset(seed=3)
    assert env.agents == env.possible_agents == ["uav_0", "uav_1", "uav_2", "uav_3"]
    assert set(obs) == set(infos) == set(env.agents)
    for a in env.agents:
        assert obs[a].dtype == np.float32 and obs[a].shape == (14,)
        assert env.observation_space(a).shape == (14,)
        assert obs[a] in env.observation_space(a)
        assert set(infos[a]) >= {"f", "outcome", "tank", "memory"}
        assert infos[a]["tank"] == -1  # unlimited capacity
        assert infos[a]["outcome"] == "running"


def test_action_space_has_nine_moves_and_samples_valid_ones():
    env = firefleet.ParallelEnv(agents=2)
    space = env.action_space("uav_1")
    assert space.n == 9
    samples = {int(space.sample()) for _ in range(300)}
    assert samples <= set(range(9)) and len(samples) > 5
    assert space.contains(8) and not space.contains(9) and not space.contains(-1)


def test_extended_layouts_have_the_model_sizes():
    assert firefleet.ParallelEnv(agents=2, features="extended").observation_space(
        "uav_0").shape == (35,)
    env = firefleet.ParallelEnv(agents=2, features="extended-tank", capacity=5)
    obs, _ = env.reset(seed=1)
    assert obs["uav_0"].shape == (37,)
    assert obs["uav_0"][-2:].tolist() == [1.0, 1.0]  # limited, full tank


def test_same_seed_replays_the_same_episode_and_another_seed_differs():
    env = firefleet.ParallelEnv(agents=5)
    a = play(env, 7, 200)
    b = play(firefleet.ParallelEnv(agents=5), 7, 200)
    c = play(env, 8, 200)
    assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b))
    assert not all(x.shape == y.shape and np.array_equal(x, y) for x, y in zip(a, c))


def test_reset_without_seed_continues_with_the_next_seed():
    env = firefleet.ParallelEnv(agents=3, seed=11)
    env.reset()
    assert env.seed == 12
    env.reset(seed=40)
    env.reset()
    assert env.seed == 41


def test_an_episode_ends_with_empty_agents_and_the_result_in_infos():
    env = firefleet.ParallelEnv(agents=10, seed=2)
    env.reset(seed=2)
    steps = 0
    while env.agents:
        _, rewards, terms, truncs, infos = env.step(firefleet.heuristic_actions(env))
        steps += 1
    assert all(terms.values()) and not any(truncs.values())
    info = infos["uav_0"]
    assert info["outcome"] in ("loss", "limited", "win")
    assert info["tau_final"] == steps and info["t_final"] * 6 == steps
    assert info["f"] == env.result()["f"]
    assert len(info["forest_digest"]) == 16
    with pytest.raises(ValueError, match="reset"):
        env.step({a: 4 for a in env.possible_agents})


def test_t_limit_truncates_the_episode():
    env = firefleet.ParallelEnv(agents=2, t_limit=3, seed=0)
    steps = 0
    while env.agents:
        _, _, terms, truncs, infos = env.step(firefleet.heuristic_actions(env))
        steps += 1
    assert steps == 18 and all(truncs.values()) and not any(terms.values())
    assert infos["uav_1"]["truncated"]


def test_rewards_are_zero_until_an_agent_reached_the_fire():
    env = firefleet.ParallelEnv(agents=10, seed=5)
    obs, infos = env.reset(seed=5)
    seen_active_reward = False
    while env.agents:
        before = {a: infos[a]["memory"] for a in env.agents}
        _, rewards, _, _, infos = env.step(firefleet.heuristic_actions(env))
        for a, r in rewards.items():
            if not before[a]:
                assert r == 0.0
            elif r != 0.0:
                seen_active_reward = True
    assert seen_active_reward


def test_limited_tank_is_reported_and_drains():
    env = firefleet.ParallelEnv(agents=10, capacity=3, refill="never", seed=1)
    _, infos = env.reset(seed=1)
    tanks = [[i["tank"] for i in infos.values()]]
    while env.agents:
        _, _, _, _, infos = env.step(firefleet.heuristic_actions(env))
        tanks.append([i["tank"] for i in infos.values()])
    tanks = np.array(tanks)
    assert (tanks[0] == 3).all() and tanks.min() < 3 and ((tanks >= 0) & (tanks <= 3)).all()
    assert (np.diff(tanks, axis=0) <= 0).all()  # never refilled


def test_approach_actions_lets_the_caller_move_every_agent():
    env = firefleet.ParallelEnv(agents=1, approach="actions", starts=[(3, 3)], seed=0)
    env.step({"uav_0": firefleet.MOVES.index("stay")})
    assert env.positions().tolist() == [[3, 3]]
    env.step({"uav_0": firefleet.MOVES.index("down-left")})
    assert env.positions().tolist() == [[2, 2]]
    ruled = firefleet.ParallelEnv(agents=1, starts=[(3, 3)], seed=0)
    ruled.step({"uav_0": firefleet.MOVES.index("stay")})
    assert ruled.positions().tolist() != [[3, 3]]  # the approach rule moved it anyway


def test_state_is_the_lattice_with_the_initial_fire_block():
    env = firefleet.ParallelEnv(agents=1, forest=10, fires=2, seed=0)
    s = env.state()
    assert s.shape == (10, 10) and s.dtype == np.uint8
    assert np.argwhere(s == 1).tolist() == [[4, 4], [4, 5], [5, 4], [5, 5]]
    assert "*" in firefleet.ParallelEnv(agents=1, render_mode="ansi").render()


@pytest.mark.parametrize("bad, message", [
    ({"uav_0": 9, "uav_1": 0}, "0..8"),
    ({"uav_0": -1, "uav_1": 0}, "0..8"),
    ({"uav_0": 1.5, "uav_1": 0}, "0..8"),
    ({"uav_0": True, "uav_1": 0}, "0..8"),
    ({"uav_0": 1}, "no action for agent 'uav_1'"),
    ({"uav_0": 1, "uav_1": 1, "uav_7": 1}, "unknown agents: uav_7"),
    ([1, 1], "dict"),
])
def test_bad_actions_raise_value_error_and_change_nothing(bad, message):
    env = firefleet.ParallelEnv(agents=2, seed=4)
    good = firefleet.ParallelEnv(agents=2, seed=4)
    with pytest.raises(ValueError, match=message):
        env.step(bad)
    a = firefleet.heuristic_actions(env)
    assert env.clock == (0, 0)
    o1 = env.step(a)[0]
    o2 = good.step(a)[0]
    assert all(np.array_equal(o1[k], o2[k]) for k in o1)


@pytest.mark.parametrize("options, message", [
    ({"agents": -1}, "agents"),
    ({"agents": 0}, "agents must be >= 1"),
    ({"agents": "ten"}, "agents must be an integer"),
    ({"forest": 3, "fires": 4}, "does not fit"),
    ({"refill": "sometimes"}, "refill must be one of station, never, legacy"),
    ({"p_spread": 1.5}, "p.spread"),
    ({"u_limit": 0}, "u.limit"),
    ({"station": 5}, "station must be a pair"),
    ({"starts": [(1, 1)], "agents": 2}, "2 agents"),
    ({"starts": "corner"}, "starts must be reference, uniform"),
    ({"fires": [(60, 0)]}, "outside"),
    ({"features": "pixels"}, "features must be one of"),
    ({"camera": (2, 2)}, "odd"),
    ({"colour": "red"}, "unknown option 'colour'"),
])
def test_bad_options_raise_value_error_naming_the_option(options, message):
    with pytest.raises(ValueError, match=message):
        firefleet.ParallelEnv(**options)
    env = firefleet.ParallelEnv(agents=3, seed=1)
    with pytest.raises(ValueError, match=message):
        env.reset(seed=2, options={"world": options})
    assert env.max_num_agents == 3 and env.seed == 1  # unchanged and still usable
    env.step(firefleet.heuristic_actions(env))
    assert env.clock == (0, 1)


def test_reset_options_change_the_world():
    env = firefleet.ParallelEnv(agents=3)
    obs, _ = env.reset(seed=0, options={"world": {"agents": 5, "features": "extended"}})
    assert env.possible_agents == [f"uav_{k}" for k in range(5)] and obs["uav_4"].shape == (35,)


@pytest.mark.parametrize("seed", [-1, 2**64, 1.0, "1"])
def test_bad_seeds_raise_value_error(seed):
    with pytest.raises(ValueError, match="seed"):
        firefleet.ParallelEnv(agents=1).reset(seed=seed)


def test_unknown_agent_space_raises_value_error():
    with pytest.raises(ValueError, match="unknown agent"):
        firefleet.ParallelEnv(agents=2).action_space("uav_2")


def test_defaults_are_the_command_lines_own():
    """DEFAULTS come from the C++ world-option table, so they are what `firefleet sim
    --dump-config` prints for every shared key; the environment-only keys are the rest."""
    import os
    import subprocess
    from conftest import BIN
    out = subprocess.run([os.path.join(BIN, "firefleet"), "sim", "--dump-config"], check=True,
                         capture_output=True, text=True).stdout
    dumped = dict(line.split(" = ", 1) for line in out.splitlines() if " = " in line)
    table = {row["name"] for row in firefleet._options.WORLD_OPTIONS}
    assert table == set(firefleet.DEFAULTS) - {"t_max", "camera", "features", "approach",
                                               "interval_memory"}
    for name in table:
        value = firefleet.DEFAULTS[name]
        if name == "station":
            assert (int(dumped["station-x"]), int(dumped["station-y"])) == value
            continue
        if name.replace("_", "-") not in dumped:  # a file option left unset (--terrain, --fuel)
            assert value == "", (name, value)
            continue
        text = dumped[name.replace("_", "-")]
        assert type(value)(text) == value, (name, text, value)
    # The table's choices are the ones the environment checks.
    with pytest.raises(ValueError, match="bounds must be one of none, rim, forest"):
        firefleet.ParallelEnv(bounds="moat")
