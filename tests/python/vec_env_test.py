"""VecEnv: N worlds in one call equal N separate ParallelEnvs, at any thread count."""

import threading

import numpy as np
import pytest

import firefleet


def random_policy(rng, shape):
    return rng.integers(0, 9, size=shape)


def run_parallel_envs(n, seed, steps, options, actions_of):
    """N ParallelEnvs played as VecEnv plays them: world i seeds seed + i, + n per episode."""
    envs = [firefleet.ParallelEnv(seed=seed + i, **options) for i in range(n)]
    obs, rewards, ended, digests = [], [], [], []
    current = np.stack([np.stack(list(e.reset(seed=seed + i)[0].values()))
                        for i, e in enumerate(envs)])
    obs.append(current)
    for t in range(steps):
        a = actions_of(t, envs)
        step_obs, step_rew, step_end, step_digest = [], [], [], []
        for i, e in enumerate(envs):
            o, r, term, trunc, info = e.step(dict(zip(e.agents, a[i].tolist())))
            done = term["uav_0"] or trunc["uav_0"]
            step_end.append(done)
            step_digest.append(info["uav_0"]["forest_digest"] if done else None)
            if done:
                o, _ = e.reset(seed=e.seed + n)
            step_obs.append(np.stack(list(o.values())))
            step_rew.append(list(r.values()))
        obs.append(np.stack(step_obs))
        rewards.append(np.array(step_rew, dtype=np.float32))
        ended.append(np.array(step_end))
        digests.append(step_digest)
    return obs, rewards, ended, digests


@pytest.mark.parametrize("threads", [1, 2, 3])
@pytest.mark.parametrize("options", [
    {"agents": 4, "forest": 16, "fires": 2, "t_limit": 15, "starts": "uniform"},
    {"agents": 3, "forest": 12, "fires": 2, "capacity": 2, "refill": "legacy",
     "approach": "actions", "features": "extended-tank", "t_limit": 10},
])
def test_vec_env_equals_separate_parallel_envs_across_auto_resets(options, threads):
    n, seed, steps = 5, 100, 240
    rng = np.random.default_rng(1)
    plan = [random_policy(rng, (n, options["agents"])) for _ in range(steps)]
    want_obs, want_rew, want_end, want_digest = run_parallel_envs(
        n, seed, steps, options, lambda t, envs: plan[t])

    venv = firefleet.VecEnv(num_envs=n, seed=seed, threads=threads, autoreset_mode="same_step",
                            **options)
    obs, _ = venv.reset(seed=seed)
    assert obs.shape == (n, options["agents"], venv.feature_size) and obs.dtype == np.float32
    assert np.array_equal(obs, want_obs[0])
    episodes_ended = 0
    for t in range(steps):
        obs, rew, term, trunc, infos = venv.step(plan[t])
        assert np.array_equal(obs, want_obs[t + 1]), f"step {t}"
        assert np.array_equal(rew, want_rew[t])
        assert np.array_equal(term | trunc, want_end[t])
        mask = infos.get("_final_info", np.zeros(n, dtype=bool))
        assert np.array_equal(mask, want_end[t])
        digests = infos["final_info"]["forest_digest"].tolist() if mask.any() else [None] * n
        assert digests == want_digest[t]
        episodes_ended += int(want_end[t].sum())
    assert episodes_ended >= n  # the plan crossed episode boundaries in every world


def test_heuristic_vec_env_ends_each_world_with_the_parallel_env_digest():
    n, seed = 4, 30
    venv = firefleet.VecEnv(num_envs=n, seed=seed, threads=2, agents=10,
                            autoreset_mode="same_step")
    first = [None] * n
    while any(d is None for d in first):
        _, _, term, trunc, infos = venv.step(firefleet.heuristic_actions(venv))
        for i in np.flatnonzero(infos.get("_final_obs", [])):
            if first[i] is None:
                first[i] = infos["final_info"]["forest_digest"][i]
                assert infos["final_obs"][i].any()
    for i in range(n):
        want = firefleet.run_episode(seed=seed + i, agents=10)["forest_digest"]
        assert first[i] == want


def test_reset_takes_one_seed_per_world_and_none_continues():
    venv = firefleet.VecEnv(num_envs=3, agents=2, seed=10)
    assert venv.seeds.tolist() == [10, 11, 12]
    venv.reset(seed=[5, 9, 1])
    assert venv.seeds.tolist() == [5, 9, 1]
    venv.reset()
    assert venv.seeds.tolist() == [8, 12, 4]
    one = firefleet.ParallelEnv(agents=2, seed=9)
    o, _ = venv.reset(seed=[0, 9, 0])
    assert np.array_equal(o[1], np.stack(list(one.reset(seed=9)[0].values())))


@pytest.mark.parametrize("bad, message", [
    (np.zeros((3, 2), dtype=np.int64), "shape"),
    (np.zeros((2, 3), dtype=np.int64), "shape"),
    (np.full((2, 2), 0.5), "integers"),
    (np.full((2, 2), 9), "action 9 for agent 0 of environment 0"),
    (np.array([[0, 1], [2, -3]]), "action -3 for agent 1 of environment 1"),
])
def test_bad_actions_raise_value_error_and_change_nothing(bad, message):
    venv = firefleet.VecEnv(num_envs=2, agents=2, seed=1)
    twin = firefleet.VecEnv(num_envs=2, agents=2, seed=1)
    with pytest.raises(ValueError, match=message):
        venv.step(bad)
    a = np.full((2, 2), 4)
    assert np.array_equal(venv.step(a)[0], twin.step(a)[0])


@pytest.mark.parametrize("kwargs, message", [
    ({"num_envs": 0}, "num_envs"),
    ({"num_envs": 2, "threads": 0}, "threads"),
    ({"num_envs": 2, "beta": 2.0}, "beta"),
    ({"num_envs": 2, "seed": -5}, "seed"),
])
def test_bad_construction_raises_value_error(kwargs, message):
    with pytest.raises(ValueError, match=message):
        firefleet.VecEnv(**kwargs)


def test_stepping_releases_the_gil():
    venv = firefleet.VecEnv(num_envs=3000, agents=10, threads=1)
    actions = np.full(venv.action_shape, 4)
    state = {"inside": False, "done": False}

    def work():
        state["inside"] = True
        venv.step(actions)
        state["done"] = True

    t = threading.Thread(target=work)
    t.start()
    count = 0
    while not state["done"]:
        if state["inside"]:
            count += 1
    t.join()
    assert count > 100, "the main thread did not run while the worlds stepped"
