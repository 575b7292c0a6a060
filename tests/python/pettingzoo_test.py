"""PettingZoo's own test suite, unshimmed, on firefleet.ParallelEnv and its AEC form.

PettingZoo is not a Debian package: the tests import the unmodified copies in
../shared/thirdparty/ (pettingzoo and the gymnasium it needs) and skip, saying so, when they are
absent. firefleet is imported after they are on sys.path, so that ParallelEnv subclasses
pettingzoo.ParallelEnv.
"""

import numpy as np
import pytest

from conftest import use_thirdparty

use_thirdparty("pettingzoo", "gymnasium")
pytest.importorskip("typing_extensions",
                    reason="PettingZoo needs python3-typing-extensions (deploy/install-deps.sh)")
import gymnasium  # noqa: E402
import pettingzoo  # noqa: E402
from pettingzoo.test import (api_test, parallel_api_test, parallel_seed_test,  # noqa: E402
                             render_test, seed_test)
from pettingzoo.test.state_test import test_parallel_env as state_test_parallel  # noqa: E402

import firefleet  # noqa: E402

# The three configurations: the default world; 4 agents on 20 x 20 with capacity 3; a
# world cut at 5 model updates (episodes end within PettingZoo's cycles).
CONFIGS = [
    {},
    {"agents": 4, "forest": 20, "capacity": 3},
    {"t_limit": 5},
]
IDS = ["default", "4-agents-20x20-capacity-3", "t_limit-5"]


@pytest.fixture(params=CONFIGS, ids=IDS)
def options(request):
    return request.param


def test_parallel_env_is_a_pettingzoo_parallel_env():
    env = firefleet.ParallelEnv()
    assert firefleet.HAVE_PETTINGZOO
    assert isinstance(env, pettingzoo.ParallelEnv)
    assert env.unwrapped is env
    assert isinstance(env.state_space, gymnasium.spaces.Box)
    assert env.state_space.shape == (50, 50) and env.state_space.dtype == np.uint8


def test_parallel_api_test(options):
    parallel_api_test(firefleet.ParallelEnv(**options), num_cycles=200)


def test_api_test_on_the_aec_form(options):
    env = firefleet.aec_env(**options)
    assert isinstance(env, pettingzoo.AECEnv)
    api_test(env, num_cycles=200)


def test_parallel_seed_test(options):
    parallel_seed_test(lambda: firefleet.ParallelEnv(**options), num_cycles=200)


def test_seed_test_on_the_aec_form(options):
    seed_test(lambda: firefleet.aec_env(**options), num_cycles=200)


def test_state_test_parallel_env(options):
    env = firefleet.ParallelEnv(**options)
    state_test_parallel(env)
    # and the state stays in its space while the episode runs
    env.reset(seed=3)
    while env.agents:
        env.step(firefleet.heuristic_actions(env))
        assert env.state_space.contains(env.state())


def test_render_test(options, capsys):
    render_test(lambda render_mode=None: firefleet.aec_env(render_mode=render_mode, **options))
    # "human" printed the terminal view: the title and the lattice rows
    shown = capsys.readouterr().out
    assert "python, " in shown and "t 0  tau 0" in shown


def test_reset_ignores_unknown_option_keys_and_takes_world_options_under_world():
    env = firefleet.ParallelEnv(agents=3)
    env.reset(seed=0, options={"options": 1, "anything": "else"})
    assert env.max_num_agents == 3
    obs, _ = env.reset(seed=0, options={"world": {"agents": 5}})
    assert len(obs) == 5 and env.options["agents"] == 5
    with pytest.raises(ValueError, match="under the key 'world'"):
        env.reset(options={"agents": 2})
    with pytest.raises(ValueError, match="unknown option 'agnets'"):
        env.reset(options={"world": {"agnets": 2}})
    assert env.max_num_agents == 5
