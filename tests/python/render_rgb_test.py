"""render_mode="rgb_array": frames from the project's own renderer, `firefleet render`'s picture."""

import numpy as np
import pytest

import firefleet
from conftest import cli

Image = pytest.importorskip("PIL.Image", reason="reading the PNG needs python3-pil")


def png_pixels(path):
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


@pytest.mark.parametrize("seed, options", [
    (3, {}),
    (1, {"agents": 4, "forest": 20, "capacity": 3}),
    (2, {"t_limit": 5, "fires": 2}),
])
def test_the_last_frame_equals_firefleet_render_png(tmp_path, seed, options):
    env = firefleet.ParallelEnv(render_mode="rgb_array", **options)
    env.reset(seed=seed)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    while env.agents:
        env.step(firefleet.heuristic_actions(env))
    frame = env.render()
    assert frame.shape == first.shape  # one layout for the whole episode
    assert not np.array_equal(frame, first)

    args = [f"--{k.replace('_', '-')}={v}" for k, v in options.items()]
    png = tmp_path / "end.png"
    out = cli("render", "--seed", seed, "--png", png, "--title", env.title(), *args)
    assert out["forest_digest"] == env.result()["forest_digest"]
    assert np.array_equal(frame, png_pixels(png))


def test_the_default_title_is_the_settings_line_of_firefleet_render():
    env = firefleet.ParallelEnv(agents=4, forest=20, seed=7, render_mode="rgb_array")
    assert env.title() == "python, 4 UAVs, seed 7, forest 20x20, fire 4x4"
    env.render_title = "mine"
    assert env.title() == "mine"


def test_vec_env_renders_one_frame_per_world_equal_to_parallel_env_frames():
    venv = firefleet.VecEnv(num_envs=2, agents=3, forest=16, seed=5, render_mode="rgb_array")
    envs = [firefleet.ParallelEnv(agents=3, forest=16, seed=5 + i, render_mode="rgb_array")
            for i in range(2)]
    for _ in range(10):
        a = venv.heuristic_actions()
        venv.step(a)
        for i, e in enumerate(envs):
            e.step(dict(zip(e.agents, a[i].tolist())))
    frames = venv.render()
    assert len(frames) == 2
    for frame, e in zip(frames, envs):
        assert np.array_equal(frame, e.render())


def test_rendering_needs_rgb_array_mode():
    venv = firefleet.VecEnv(num_envs=1, agents=2)
    assert venv.render() is None
    with pytest.raises(ValueError, match="render_mode"):
        firefleet.ParallelEnv(render_mode="pixels")
    assert firefleet.ParallelEnv(agents=1).render() is None
