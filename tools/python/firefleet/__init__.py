"""firefleet: Haksar & Schwager's forest-fire UAV world (the C++ core) from Python.

    import firefleet
    env = firefleet.ParallelEnv(agents=10, seed=0)       # PettingZoo Parallel API shape
    obs, infos = env.reset(seed=1)
    while env.agents:
        obs, rewards, terms, truncs, infos = env.step(firefleet.heuristic_actions(env))

    venv = firefleet.VecEnv(num_envs=64, agents=10, threads=2)   # gymnasium.vector API
    aec = firefleet.aec_env(agents=10)                  # PettingZoo's AEC form (needs PettingZoo)

Actions are the core's nine moves, numbered as MOVES. Options and defaults: DEFAULTS.
"""

from ._core import MOVES, __version__, feature_size

try:
    import numpy as _numpy  # noqa: F401
except ImportError as _error:  # pragma: no cover - only without numpy
    _NUMPY_ERROR = _error

    def __getattr__(name):
        raise ImportError(f"firefleet.{name} needs numpy (Debian: apt-get install python3-numpy): "
                          f"{_NUMPY_ERROR}")
else:
    from . import spaces
    from ._options import DEFAULTS
    from .models import (Madqn, default_model_path, heuristic_actions, load_model, q_values,
                         save_model)
    from .parallel_env import HAVE_PETTINGZOO, ParallelEnv
    from .vec_env import VecEnv

    def aec_env(*, seed=None, render_mode=None, **options):
        """ParallelEnv(seed=, render_mode=, **options) in PettingZoo's AEC form (agents act one
        after the other; PettingZoo's parallel_to_aec). Needs PettingZoo."""
        try:
            from pettingzoo.utils.conversions import parallel_to_aec
        except ImportError as error:
            raise ImportError(f"firefleet.aec_env needs PettingZoo (pip install pettingzoo): "
                              f"{error}") from None
        return parallel_to_aec(ParallelEnv(seed=seed, render_mode=render_mode, **options))

    def run_episode(seed=0, policy="heuristic", **options):
        """One episode through the C++ core's RunEpisode (what `firefleet sim` runs).

        `policy`: "heuristic" or a Madqn. Returns the result dict (f, outcome, forest_digest...).
        """
        from . import _core
        from ._options import make_options
        from .parallel_env import check_seed
        model = policy._model if isinstance(policy, Madqn) else policy
        return _core.run_episode(make_options(**options), check_seed(seed), model)

__all__ = ["DEFAULTS", "HAVE_PETTINGZOO", "MOVES", "Madqn", "ParallelEnv", "VecEnv", "__version__",
           "aec_env",
           "default_model_path", "feature_size", "heuristic_actions", "load_model", "q_values",
           "run_episode", "save_model", "spaces"]
