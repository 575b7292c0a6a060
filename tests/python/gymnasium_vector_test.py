"""firefleet.VecEnv against Gymnasium's vector-env contract (gymnasium 1.4, unshimmed).

The reference is Gymnasium's own SyncVectorEnv over one gymnasium.Env per world (WorldEnv
below, a ParallelEnv seen as one env): in next_step and same_step autoreset both must return
the same observations, ends and final observations step by step. Gymnasium is not a Debian
package: the tests import the unmodified copy in ../shared/thirdparty/ and skip, saying so,
when it is absent.
"""

import numpy as np
import pytest

from conftest import use_thirdparty

use_thirdparty("gymnasium")
import gymnasium as gym  # noqa: E402
from gymnasium.vector import AutoresetMode, SyncVectorEnv, VectorEnv  # noqa: E402
from gymnasium.vector.utils import batch_space  # noqa: E402
from gymnasium.wrappers.vector import DictInfoToList, RecordEpisodeStatistics  # noqa: E402

import firefleet  # noqa: E402

OPTIONS = {"agents": 3, "forest": 14, "fires": 2, "t_limit": 6, "starts": "uniform"}


class WorldEnv(gym.Env):
    """One world as a gymnasium.Env: obs (agents, F), a MultiDiscrete move per agent, the
    agents' summed reward; reset() without a seed plays VecEnv's next seed (seed + stride)."""

    def __init__(self, stride, **options):
        self.env = firefleet.ParallelEnv(**options)
        self.stride = stride
        a = self.env.possible_agents
        space = self.env.observation_space(a[0])
        self.observation_space = gym.spaces.Box(space.low[0], space.high[0],
                                                (len(a), space.shape[0]), np.float32)
        self.action_space = gym.spaces.MultiDiscrete([9] * len(a))

    def reset(self, *, seed=None, options=None):
        obs, _ = self.env.reset(seed=self.env.seed + self.stride if seed is None else seed)
        return np.stack(list(obs.values())), {}

    def step(self, action):
        agents = self.env.possible_agents
        obs, rew, term, trunc, infos = self.env.step(dict(zip(agents, action.tolist())))
        info = {}
        if term["uav_0"] or trunc["uav_0"]:
            info = {k: infos["uav_0"][k] for k in ("outcome", "forest_digest", "t_final")}
        return (np.stack(list(obs.values())), float(sum(rew.values())), term["uav_0"],
                trunc["uav_0"], info)


def reference(n, mode):
    return SyncVectorEnv([lambda: WorldEnv(n, **OPTIONS) for _ in range(n)], autoreset_mode=mode)


def test_vec_env_is_a_gymnasium_vector_env_with_batched_spaces():
    for flat in (False, True):
        venv = firefleet.VecEnv(num_envs=4, flatten_agents=flat, **OPTIONS)
        assert isinstance(venv, VectorEnv)
        assert venv.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
        assert venv.num_envs == (12 if flat else 4)
        assert venv.observation_space == batch_space(venv.single_observation_space, venv.num_envs)
        assert venv.action_space == batch_space(venv.single_action_space, venv.num_envs)
        obs, _ = venv.reset(seed=1)
        assert venv.observation_space.contains(obs)
        obs, rew, term, trunc, _ = venv.step(venv.action_space.sample())
        assert venv.observation_space.contains(obs)
        assert term.shape == trunc.shape == (venv.num_envs,)
    flat = firefleet.VecEnv(num_envs=2, flatten_agents=True, **OPTIONS)
    assert flat.single_action_space == gym.spaces.Discrete(9)
    assert flat.single_observation_space.shape == (flat.feature_size,)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP])
def test_vec_env_steps_as_gymnasium_sync_vector_env(mode):
    n, seed, steps = 3, 40, 60
    venv = firefleet.VecEnv(num_envs=n, autoreset_mode=mode, **OPTIONS)
    ref = reference(n, mode)
    assert venv.metadata["autoreset_mode"] == ref.metadata["autoreset_mode"]
    obs, _ = venv.reset(seed=seed)
    want, _ = ref.reset(seed=seed)
    assert np.array_equal(obs, want)
    rng = np.random.default_rng(0)
    ended = 0
    for t in range(steps):
        a = rng.integers(0, 9, size=venv.action_shape)
        obs, rew, term, trunc, infos = venv.step(a)
        w_obs, w_rew, w_term, w_trunc, w_infos = ref.step(a)
        assert np.array_equal(obs, w_obs), f"step {t}"
        assert np.allclose(rew.sum(axis=1), w_rew, atol=1e-5)
        assert np.array_equal(term, w_term) and np.array_equal(trunc, w_trunc)
        if mode == AutoresetMode.SAME_STEP and "_final_obs" in w_infos:
            assert np.array_equal(infos["_final_obs"], w_infos["_final_obs"])
            assert np.array_equal(infos["_final_info"], w_infos["_final_info"])
            for i in np.flatnonzero(w_infos["_final_obs"]):
                assert np.array_equal(infos["final_obs"][i], w_infos["final_obs"][i])
                for key in ("outcome", "forest_digest", "t_final"):
                    assert infos["final_info"][key][i] == w_infos["final_info"][key][i]
        elif mode == AutoresetMode.NEXT_STEP and (term | trunc).any():
            for i in np.flatnonzero(term | trunc):
                assert infos["forest_digest"][i] == w_infos["forest_digest"][i]
        ended += int((term | trunc).sum())
    assert ended >= n  # crossed episode boundaries


def test_record_episode_statistics_on_the_flat_view_counts_whole_episodes():
    venv = RecordEpisodeStatistics(
        firefleet.VecEnv(num_envs=2, seed=7, flatten_agents=True, **OPTIONS))
    venv.reset(seed=7)
    seen = 0
    for _ in range(40):
        _, _, _, _, infos = venv.step(venv.env.heuristic_actions())
        if "_episode" in infos:
            mask = infos["_episode"]
            # an episode of t_limit 6 updates is 6 * u_limit agent steps long
            assert np.all(infos["episode"]["l"][mask] == infos["tau_final"][mask])
            seen += int(mask.sum())
    assert seen >= 2 * OPTIONS["agents"]


@pytest.mark.parametrize("mode", ["next_step", "same_step"])
def test_dict_info_to_list_gives_each_sub_environment_its_episode_result(mode):
    venv = DictInfoToList(firefleet.VecEnv(num_envs=2, seed=0, flatten_agents=True,
                                           autoreset_mode=mode, **OPTIONS))
    venv.reset(seed=0)
    while True:
        _, _, term, trunc, infos = venv.step(venv.env.heuristic_actions())
        assert isinstance(infos, list) and len(infos) == 6
        if (term | trunc).any():
            break
    for j in np.flatnonzero(term | trunc):
        world = j // OPTIONS["agents"]
        result = infos[j]["final_info"] if mode == "same_step" else infos[j]
        assert result["forest_digest"] == venv.env.result(world)["forest_digest"]
        assert ("final_obs" in infos[j]) == (mode == "same_step")


def test_the_flat_view_is_the_per_world_view_reshaped():
    per_world = firefleet.VecEnv(num_envs=3, seed=2, **OPTIONS)
    flat = firefleet.VecEnv(num_envs=3, seed=2, flatten_agents=True, **OPTIONS)
    rng = np.random.default_rng(3)
    for _ in range(30):
        a = rng.integers(0, 9, size=per_world.action_shape)
        o, r, term, trunc, infos = per_world.step(a)
        fo, fr, fterm, ftrunc, finfos = flat.step(a.reshape(-1))
        assert np.array_equal(fo, o.reshape(-1, o.shape[-1])) and np.array_equal(fr, r.reshape(-1))
        assert np.array_equal(fterm, np.repeat(term, 3))
        assert np.array_equal(ftrunc, np.repeat(trunc, 3))
        assert np.array_equal(finfos["memory"], infos["memory"].reshape(-1))
    with pytest.raises(ValueError, match="shape"):
        flat.step(np.zeros(per_world.action_shape, dtype=np.int64))


def test_reset_without_a_seed_draws_fresh_entropy_and_a_seed_reproduces():
    a = firefleet.VecEnv(num_envs=2, **OPTIONS)
    b = firefleet.VecEnv(num_envs=2, **OPTIONS)
    assert a.seeds.tolist() != b.seeds.tolist()
    assert a.seeds[1] == a.seeds[0] + 1
    next_seeds = a.seeds + 2
    a.reset()  # later resets without a seed continue each world's seeds
    assert a.seeds.tolist() == next_seeds.tolist()
    oa, _ = a.reset(seed=11)
    ob, _ = b.reset(seed=11)
    assert np.array_equal(oa, ob) and a.seeds.tolist() == [11, 12]


def test_call_get_attr_and_set_attr():
    venv = firefleet.VecEnv(num_envs=2, seed=4, **OPTIONS)
    assert venv.get_attr("seed") == (4, 5)
    assert venv.get_attr("t_limit") == (6, 6)
    assert len(venv.call("state")) == 2 and venv.call("state")[1].shape == (14, 14)
    flat = firefleet.VecEnv(num_envs=2, seed=4, flatten_agents=True, **OPTIONS)
    assert flat.get_attr("seed") == (4, 4, 4, 5, 5, 5)
    venv.set_attr("t_limit", [3, 3])
    assert venv.options["t_limit"] == 3
    with pytest.raises(ValueError, match="reset"):
        venv.step(np.zeros(venv.action_shape, dtype=np.int64))
    venv.reset(seed=0)
    with pytest.raises(ValueError, match="one configuration"):
        venv.set_attr("t_limit", [3, 4])
    with pytest.raises(ValueError, match="not a world option"):
        venv.set_attr("colour", 1)
    with pytest.raises(AttributeError):
        venv.get_attr("colour")


def test_reset_options_ignore_unknown_keys():
    venv = firefleet.VecEnv(num_envs=2, seed=0, **OPTIONS)
    venv.reset(seed=0, options={"something": 1})
    obs, _ = venv.reset(seed=0, options={"world": {"agents": 2}})
    assert obs.shape[1] == 2 and venv.single_action_space == gym.spaces.MultiDiscrete([9, 9])


def test_bad_autoreset_mode_raises_value_error():
    with pytest.raises(ValueError, match="autoreset_mode"):
        firefleet.VecEnv(num_envs=1, autoreset_mode="sometimes")


def plain_vector_dqn(envs, steps, seed=0, gamma=0.95, lr=0.01, eps=0.3):
    """A DQN loop as written for any gymnasium.vector env with a Box observation and a Discrete
    action (linear Q in numpy instead of a network): only the Gymnasium API is used."""
    assert isinstance(envs.single_action_space, gym.spaces.Discrete)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    rng = np.random.default_rng(seed)
    features = envs.single_observation_space.shape[0]
    w = np.zeros((features, envs.single_action_space.n))
    obs, _ = envs.reset(seed=seed)
    restarted = np.zeros(envs.num_envs, dtype=bool)
    learned = 0
    for _ in range(steps):
        greedy = (obs @ w).argmax(axis=1)
        actions = np.where(rng.random(envs.num_envs) < eps, envs.action_space.sample(), greedy)
        next_obs, rewards, terms, truncs, _ = envs.step(actions)
        keep = ~restarted  # next-step autoreset: that step only started a new episode
        target = rewards + gamma * (1.0 - terms) * (next_obs @ w).max(axis=1)
        error = target - (obs @ w)[np.arange(envs.num_envs), actions]
        for j in np.flatnonzero(keep):
            w[:, actions[j]] += lr * error[j] * obs[j]
        learned += int(keep.sum())
        obs, restarted = next_obs, terms | truncs
    return w, learned


def test_a_plain_gymnasium_vector_dqn_loop_runs_on_the_flat_view():
    envs = firefleet.VecEnv(num_envs=4, seed=0, flatten_agents=True, **OPTIONS)
    envs.action_space.seed(0)
    before = envs.get_attr("episodes")[::OPTIONS["agents"]]
    w, learned = plain_vector_dqn(envs, 80)
    assert np.all(np.isfinite(w)) and np.any(w != 0)
    # every step of the 12 sub-environments learned except those that started a new episode
    # (episodes started by autoreset: all but the loop's own reset)
    after = envs.get_attr("episodes")[::OPTIONS["agents"]]
    restarts = sum(e - b - 1 for b, e in zip(before, after))
    assert restarts >= 4
    assert learned == 80 * 12 - restarts * OPTIONS["agents"]
