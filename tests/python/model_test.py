"""Model files from Python: load_model, save_model, and the same moves in numpy and in C++."""

import os

import numpy as np
import pytest

import firefleet
from conftest import cli


def random_model(rng, sizes, layout="paper"):
    weights = [rng.normal(0, 1 / np.sqrt(n_in), size=(n_out, n_in)).astype(np.float32)
               for n_in, n_out in zip(sizes[:-1], sizes[1:])]
    biases = [rng.normal(0, 0.1, size=n_out).astype(np.float32) for n_out in sizes[1:]]
    return weights, biases


def test_shipped_model_loads_as_numpy_weights_matching_its_sizes():
    m = firefleet.load_model()
    assert m["sizes"][-1] == 9 and m["sizes"][0] == firefleet.feature_size(m["layout"])
    for l, (w, b) in enumerate(zip(m["weights"], m["biases"])):
        assert w.dtype == np.float32 and w.shape == (m["sizes"][l + 1], m["sizes"][l])
        assert b.shape == (m["sizes"][l + 1],)
    assert m["action_rule"] in ("argmax", "tank-economy", "beacon-economy", "fire-first")


def test_numpy_forward_pass_equals_the_cpp_forward_pass():
    m = firefleet.load_model()
    venv = firefleet.VecEnv(num_envs=8, agents=10, features=m["layout"], seed=3)
    for _ in range(60):
        venv.step(venv.heuristic_actions())
    feats = venv.reset(seed=50)[0].reshape(-1, venv.feature_size)
    feats = np.concatenate([feats, venv.step(venv.heuristic_actions())[0].reshape(
        -1, venv.feature_size)])
    np.testing.assert_allclose(firefleet.q_values(m, feats), firefleet.Madqn().q_values(feats),
                               rtol=1e-4, atol=1e-4)


def test_save_then_load_gives_back_the_same_weights(tmp_path):
    rng = np.random.default_rng(0)
    w, b = random_model(rng, [35, 8, 6, 9])
    path = tmp_path / "m.ffm"
    firefleet.save_model(path, w, b, layout="extended", action_rule="tank-economy",
                         notes="test model")
    m = firefleet.load_model(path)
    assert (m["layout"], m["action_rule"], m["notes"], m["sizes"]) == (
        "extended", "tank-economy", "test model", [35, 8, 6, 9])
    for x, y in zip(m["weights"] + m["biases"], w + b):
        assert np.array_equal(x, y)
    firefleet.save_model(tmp_path / "copy.ffm", m)  # load_model's dict saves as it is
    assert (tmp_path / "copy.ffm").read_bytes() == path.read_bytes()


def numpy_moves(model, env, obs, memory, heuristic):
    """Greedy numpy moves for agents with c = true, the approach rule (heuristic's) otherwise."""
    feats = np.stack([obs[a] for a in env.agents])
    q = firefleet.q_values(model, feats)
    top2 = np.sort(q, axis=1)[:, -2:]
    active = np.array([memory[a] for a in env.agents])
    assert (top2[active, 1] - top2[active, 0] > 1e-5).all(), "a near tie; pick another seed"
    return {a: int(np.argmax(q[k])) if memory[a] else heuristic[a]
            for k, a in enumerate(env.agents)}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_numpy_argmax_rollout_is_the_cpp_madqn_episode_of_the_saved_file(tmp_path, seed):
    rng = np.random.default_rng(seed)
    w, b = random_model(rng, [14, 16, 16, 9])
    path = str(tmp_path / "numpy.ffm")
    firefleet.save_model(path, w, b, layout="paper", action_rule="argmax")
    model = firefleet.load_model(path)
    cpp = firefleet.Madqn(path)

    env = firefleet.ParallelEnv(agents=10, seed=seed)
    obs, infos = env.reset(seed=seed)
    compared = 0
    while env.agents:
        memory = {a: infos[a]["memory"] for a in env.agents}
        mine = numpy_moves(model, env, obs, memory, firefleet.heuristic_actions(env))
        assert mine == cpp(env)
        compared += sum(memory.values())
        obs, _, _, _, infos = env.step(mine)
    assert compared > 100
    sim = cli("sim", "--policy", "madqn", "--model", path, "--seed", seed)
    assert infos["uav_0"]["forest_digest"] == sim["forest_digest"]


def test_firefleet_eval_scores_a_saved_model(tmp_path):
    rng = np.random.default_rng(7)
    path = str(tmp_path / "e.ffm")
    firefleet.save_model(path, *random_model(rng, [14, 12, 9]))
    ev = cli("eval", "--policy", "madqn", "--model", path, "--episodes", 4, "--seed", 20)
    venv = firefleet.VecEnv(num_envs=4, agents=10, seed=20)
    policy = firefleet.Madqn(path)
    f = [None] * 4
    while any(x is None for x in f):
        _, _, _, _, infos = venv.step(policy(venv))
        for i in np.flatnonzero(infos.get("_outcome", [])):  # next_step: f is the final f
            f[i] = infos["f"][i] if f[i] is None else f[i]
    np.testing.assert_allclose(f, ev["f"], rtol=0, atol=1e-12)


@pytest.mark.parametrize("change, message", [
    (lambda w, b: ([w[0][:, :13]] + w[1:], b), "14 features"),
    (lambda w, b: (w[:-1], b[:-1]), "9 Q-values"),
    (lambda w, b: (w, b[:-1]), "bias vectors"),
    (lambda w, b: ([w[0], w[1][:, :5]], b), "inputs"),
    (lambda w, b: ([np.full_like(w[0], np.nan), w[1]], b), "not finite"),
    (lambda w, b: ([w[0], w[1]], [b[0], b[0]]), "bias 1"),
])
def test_bad_weights_raise_value_error(tmp_path, change, message):
    w, b = random_model(np.random.default_rng(0), [14, 10, 9])
    with pytest.raises(ValueError, match=message):
        firefleet.save_model(tmp_path / "bad.ffm", *change(w, b))
    assert not os.path.exists(tmp_path / "bad.ffm")


def test_bad_model_files_raise_clear_errors(tmp_path):
    with pytest.raises(FileNotFoundError, match="no such file"):
        firefleet.load_model(tmp_path / "missing.ffm")
    junk = tmp_path / "junk.ffm"
    junk.write_bytes(b"not a model at all")
    with pytest.raises(ValueError, match="model file"):
        firefleet.load_model(junk)
    w, b = random_model(np.random.default_rng(0), [14, 10, 9])
    with pytest.raises(ValueError, match="action rule"):
        firefleet.save_model(tmp_path / "r.ffm", w, b, action_rule="greedy")
