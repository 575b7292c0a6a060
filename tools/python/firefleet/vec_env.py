"""VecEnv: N independent firefleet worlds stepped in one C++ call on numpy arrays.

A ``gymnasium.vector.VectorEnv`` when Gymnasium is importable (spaces.HAVE_GYMNASIUM). Two
views of the same worlds:

- per world (default): observations (N, agents, features) float32; actions (N, agents)
  integers 0..8 (the core's nine moves); rewards (N, agents) float32; terminations and
  truncations (N,) bool (all agents of a world end together). single_observation_space is one
  world's Box (agents, features), single_action_space MultiDiscrete([9] * agents).
- flat (``flatten_agents=True``): N * agents sub-environments, one per agent, as a
  single-agent learner expects: observations (N * agents, features), actions (N * agents,),
  rewards (N * agents,), terminations and truncations repeated per agent; single spaces
  Box (features,) and Discrete(9). Sub-environment j is agent j % agents of world j // agents.

Autoreset (``autoreset_mode``): "next_step" (Gymnasium's default): the step that ends a world's
episode returns its last observation, and the next step starts the next episode (that world's
actions are ignored, its rewards are 0, it is not ended). "same_step": the next episode starts
in the ending step; infos carry ``final_obs`` / ``_final_obs`` and ``final_info`` /
``_final_info`` (Gymnasium's names). "disabled": an ended world must be reset. World i's
seeds are seed + i, then + N per episode, so world i replays ``ParallelEnv`` episodes seed + i,
seed + i + N, ... The GIL is released while the worlds step, on `threads` threads.
"""

import numbers

import numpy as np

from . import _core, spaces
from ._options import DEFAULTS, make_options
from .parallel_env import check_seed, world_options

try:  # pragma: no cover - depends on the machine
    from gymnasium.vector import AutoresetMode as _AutoresetMode
    from gymnasium.vector import VectorEnv as _GymnasiumVectorEnv
except ImportError:
    _AutoresetMode = None
    _GymnasiumVectorEnv = object

_AUTORESET = {"next_step": "NextStep", "same_step": "SameStep", "disabled": "Disabled"}
# The episode's result fields that infos carry for the worlds whose episode ended.
_RESULT_FIELDS = ("outcome", "forest_digest", "t_final", "tau_final")


def _autoreset_name(mode):
    """"next_step" / "same_step" / "disabled" from that name or a gymnasium AutoresetMode."""
    value = getattr(mode, "value", mode)
    for name, gym_value in _AUTORESET.items():
        if value in (name, gym_value):
            return name
    raise ValueError(f"autoreset_mode must be one of {', '.join(_AUTORESET)} (or a "
                     f"gymnasium.vector.AutoresetMode), got {mode!r}")


def _positive(name, v):
    if isinstance(v, bool) or not isinstance(v, numbers.Integral) or v < 1:
        raise ValueError(f"{name} must be a positive integer, got {v!r}")
    return int(v)


class VecEnv(_GymnasiumVectorEnv):
    """``VecEnv(num_envs=N, agents=10, seed=0, threads=1, ...)``; options in firefleet.DEFAULTS.

    ``autoreset_mode``: "next_step" (default), "same_step" or "disabled" (or Gymnasium's
    AutoresetMode); ``flatten_agents``: one sub-environment per agent; ``render_mode``: None or
    "rgb_array" (render() returns one `firefleet render` frame per world).
    """

    def __init__(self, num_envs=1, *, seed=None, threads=1, autoreset_mode="next_step",
                 flatten_agents=False, render_mode=None, **options):
        self.num_worlds = _positive("num_envs", num_envs)
        self._threads = _positive("threads", threads)
        self.autoreset_mode = _autoreset_name(autoreset_mode)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.flatten_agents = bool(flatten_agents)
        self.metadata = {
            "autoreset_mode": (_AutoresetMode(_AUTORESET[self.autoreset_mode])
                               if _AutoresetMode else self.autoreset_mode),
            "render_modes": ["rgb_array"],
            "render_fps": 8,
        }
        self.closed = False
        self._configure(make_options(**options))
        self._seeds = None
        self.reset(seed=seed)

    def _configure(self, options):
        self._options = options
        n = self.num_worlds
        self._worlds = _core.BatchedWorlds(options, n, self._threads, self.autoreset_mode, n)
        self._worlds.set_record_traces(self.render_mode == "rgb_array")
        a = self.num_agents = self._worlds.num_agents
        f = self.feature_size = self._worlds.feature_size
        low, high = spaces.observation_bounds(options["features"])
        self.agent_observation_space = spaces.box(low, high, (f,))
        self.agent_action_space = spaces.discrete(9)
        self.action_shape = (n, a)
        if self.flatten_agents:
            self.num_envs = n * a
            self.single_observation_space = self.agent_observation_space
            self.single_action_space = self.agent_action_space
            self.observation_shape = (n * a, f)
        else:
            self.num_envs = n
            self.single_observation_space = spaces.box(low, high, (a, f))
            self.single_action_space = spaces.multi_discrete([9] * a)
            self.observation_shape = (n, a, f)
        self.observation_space = spaces.batch(self.single_observation_space, self.num_envs)
        self.action_space = spaces.batch(self.single_action_space, self.num_envs)

    @property
    def options(self):
        return dict(self._options)

    @property
    def threads(self):
        return self._worlds.threads

    @property
    def seeds(self):
        """The seed of every world's current episode, (N,) uint64."""
        return np.array([self._worlds.seed(i) for i in range(self.num_worlds)], dtype=np.uint64)

    def _seed_array(self, seed):
        n = self.num_worlds
        if seed is None:
            if self._seeds is not None:  # every world continues with its next seed
                return (self.seeds + np.uint64(n)).astype(np.uint64)
            # Fresh entropy, as Gymnasium's reset(seed=None); room left for n seeds.
            seed = int(np.random.SeedSequence().generate_state(1, np.uint64)[0]) % (2**64 - n)
        if isinstance(seed, numbers.Integral) and not isinstance(seed, bool):
            base = check_seed(seed)
            if base + n > 2**64:
                raise ValueError(f"seed {base} + {n} worlds passes 2**64")
            return np.arange(n, dtype=np.uint64) + np.uint64(base)
        if isinstance(seed, (str, bytes)) or not hasattr(seed, "__len__"):
            raise ValueError(f"seed must be an integer, a sequence of {n} integers or None, "
                             f"got {seed!r}")
        seeds = [check_seed(s, "every seed") for s in seed]
        if len(seeds) != n:
            raise ValueError(f"reset: {len(seeds)} seeds for {n} worlds")
        return np.array(seeds, dtype=np.uint64)

    def reset(self, *, seed=None, options=None):
        """Starts a new episode in every world; returns (observations, infos).

        `seed`: an int (world i gets seed + i), a sequence of N ints, or None: fresh entropy at
        the first reset, afterwards each world continues with its next seed (as Gymnasium's
        sub-environments continue their generators). `options["world"]` changes the world
        (checked first; ValueError leaves it as it was); other keys are ignored.
        """
        seeds = self._seed_array(seed)
        world = world_options(options)
        if world:
            self._configure(make_options(self._options, **world))
        obs = self._worlds.reset(seeds)
        self._seeds = seeds
        return obs.reshape(self.observation_shape), self._state_infos()

    def step(self, actions):
        """One agent step in every world: actions of action_space's shape, moves 0..8.

        Returns (observations, rewards, terminations, truncations, infos). Bad actions raise
        ValueError and change nothing.
        """
        a = np.asarray(actions)
        want = self.action_space.shape
        if a.shape != want:
            raise ValueError(f"actions must have shape {want}, got {a.shape}")
        if a.dtype.kind not in "iu":
            raise ValueError(f"actions must be integers (moves 0..8), got dtype {a.dtype}")
        a = np.ascontiguousarray(a, dtype=np.int64)
        same_step = self.autoreset_mode == "same_step"
        obs, rewards, terminated, truncated, final_obs = self._worlds.step(a, same_step)
        ended = terminated | truncated
        infos = self._state_infos()
        if ended.any():
            if same_step:
                infos.update(self._final_infos(ended, final_obs))
            else:
                infos.update(self._result_infos(ended))
        if self.flatten_agents:
            k = self.num_agents
            return (obs.reshape(self.observation_shape), rewards.reshape(-1),
                    np.repeat(terminated, k), np.repeat(truncated, k), infos)
        return obs, rewards, terminated, truncated, infos

    # ---- infos --------------------------------------------------------------------------------
    def _per_env(self, per_world):
        """A per-world array as one value per sub-environment (repeated per agent when flat)."""
        return np.repeat(per_world, self.num_agents, axis=0) if self.flatten_agents else per_world

    def _state_infos(self):
        """f (N,), tank and memory (N, agents) now; (N * agents,) each when flat."""
        w = self._worlds
        infos = {"f": self._per_env(w.healthy_fractions()), "tank": w.tanks(),
                 "memory": w.memories()}
        if self.flatten_agents:
            infos["tank"] = infos["tank"].reshape(-1)
            infos["memory"] = infos["memory"].reshape(-1)
        return infos

    def _result_infos(self, ended, with_f=False):
        """The ended episodes' result fields, each with its `_name` mask (Gymnasium's layout)."""
        n = self.num_worlds
        out = {"outcome": np.full(n, None, dtype=object),
               "forest_digest": np.full(n, None, dtype=object),
               "t_final": np.zeros(n, dtype=np.int64), "tau_final": np.zeros(n, dtype=np.int64)}
        if with_f:
            out["f"] = np.zeros(n)
        for i in np.flatnonzero(ended).tolist():
            r = self._worlds.result(i)
            for key in out:
                out[key][i] = r[key]
        mask = self._per_env(ended)
        infos = {}
        for key, values in out.items():
            infos[key] = self._per_env(values)
            infos[f"_{key}"] = mask
        return infos

    def _final_infos(self, ended, final_obs):
        """same_step: final_obs (object array, the last observation of each ended sub-env or
        None) and final_info (the result fields and final f), each with its mask."""
        mask = self._per_env(ended)
        obs = np.full(self.num_envs, None, dtype=object)
        flat = final_obs.reshape(self.observation_shape)
        for j in np.flatnonzero(mask).tolist():
            obs[j] = flat[j]
        return {"final_obs": obs, "_final_obs": mask,
                "final_info": self._result_infos(ended, with_f=True), "_final_info": mask}

    # ---- policies and looking at the worlds ----------------------------------------------------
    def as_actions(self, per_world):
        """(N, agents) moves in this view's action shape."""
        return per_world.reshape(-1) if self.flatten_agents else per_world

    def heuristic_actions(self):
        """The heuristic's moves for the current observations, in action_space's shape."""
        return self.as_actions(self._worlds.heuristic_actions())

    def state(self, i=0):
        """World i's lattice, H x W uint8 codes."""
        return self._worlds.lattice(i)

    def positions(self):
        """Agent positions (N, agents, 2) int32, agent frame."""
        return self._worlds.positions()

    def result(self, i):
        """World i's last finished episode's result dict, or None."""
        return self._worlds.result(i)

    def render(self):
        """render_mode "rgb_array": one frame per world (H x W x 3 uint8, the episode so far as
        `firefleet render --png` draws it); None otherwise."""
        if self.render_mode != "rgb_array":
            return None
        o = self._options
        fires = o["fires"] if isinstance(o["fires"], int) else 0
        return tuple(self._worlds.render_rgb(
            i, _core.settings_title("python", o["agents"], self._worlds.seed(i), o["forest"],
                                    fires)) for i in range(self.num_worlds))

    # ---- Gymnasium's sub-environment access ----------------------------------------------------
    _WORLD_ATTRS = {
        "seed": lambda env, i: int(env._worlds.seed(i)),
        "clock": lambda env, i: tuple(env._worlds.clock(i)),
        "episodes": lambda env, i: env._worlds.episodes(i),
    }
    _WORLD_CALLS = {
        "state": lambda env, i: env.state(i),
        "result": lambda env, i: env.result(i),
        "positions": lambda env, i: env.positions()[i],
    }

    def _per_sub_env(self, values):
        if not self.flatten_agents:
            return tuple(values)
        return tuple(v for v in values for _ in range(self.num_agents))

    def get_attr(self, name):
        """One value per sub-environment: a world's `seed`, `clock` or `episodes`, or any other
        attribute of this env (the worlds share it: options, num_agents, render_mode, ...)."""
        if name in self._WORLD_ATTRS:
            get = self._WORLD_ATTRS[name]
            return self._per_sub_env(get(self, i) for i in range(self.num_worlds))
        if name in DEFAULTS:
            return (self._options[name],) * self.num_envs
        if not hasattr(self, name):
            raise AttributeError(f"VecEnv has no attribute {name!r}")
        return (getattr(self, name),) * self.num_envs

    def call(self, name, *args, **kwargs):
        """One result per sub-environment: a world's `state()`, `result()`, `positions()` or
        `render()`, or get_attr(name) for a value that is not a method."""
        if name in self._WORLD_CALLS:
            get = self._WORLD_CALLS[name]
            return self._per_sub_env(get(self, i, *args, **kwargs) for i in range(self.num_worlds))
        if name == "render":
            frames = self.render()
            return self._per_sub_env(frames if frames else (None,) * self.num_worlds)
        value = self.get_attr(name)
        if value and callable(value[0]):
            return (getattr(self, name)(*args, **kwargs),) * self.num_envs
        return value

    def set_attr(self, name, values):
        """Sets world option `name` (firefleet.DEFAULTS) for every world: `values` one value or
        one per sub-environment, all equal (the worlds share one configuration). The worlds are
        rebuilt and wait for reset(). Other names raise ValueError."""
        if name not in DEFAULTS:
            raise ValueError(f"set_attr: {name!r} is not a world option (expected one of "
                             f"{', '.join(sorted(DEFAULTS))})")
        if isinstance(values, (list, tuple)):
            if len(values) != self.num_envs:
                raise ValueError(f"set_attr: {len(values)} values for {self.num_envs} "
                                 "sub-environments")
            if any(v != values[0] for v in values):
                raise ValueError(f"set_attr: every world shares one configuration; got "
                                 f"different values of {name}")
            values = values[0]
        self._configure(make_options(self._options, **{name: values}))
        self._seeds = None

    def close_extras(self, **kwargs):
        pass

    def close(self, **kwargs):
        self.closed = True

    def __repr__(self):
        flat = ", flatten_agents=True" if self.flatten_agents else ""
        return (f"VecEnv(num_envs={self.num_worlds}, agents={self.num_agents}, "
                f"threads={self.threads}, autoreset_mode={self.autoreset_mode!r}{flat})")
