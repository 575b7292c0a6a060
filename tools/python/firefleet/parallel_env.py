"""ParallelEnv: one firefleet world with the PettingZoo Parallel API shape.

Every agent acts at every step. Agents are named ``uav_0`` .. ``uav_{C-1}``; actions are the
core's nine moves (``firefleet.MOVES``: 0 up-left, 1 up, 2 up-right, 3 left, 4 stay, 5 right,
6 down-left, 7 down, 8 down-right). Observations are float32 feature vectors (``features``
option: paper = SPEC §2's 14 floats, extended / extended-tank = the layouts the shipped models
read). Rewards are SPEC §3's (Alg. 2) for agents whose memory c is true, 0 for the others (with
``approach="rule"`` those agents follow the approach rule and their actions are ignored).
"""

import numbers
import sys

import numpy as np

from . import _core, spaces
from ._options import DEFAULTS, make_options

try:  # pragma: no cover - depends on the machine
    from pettingzoo import ParallelEnv as _PettingZooParallelEnv
except ImportError:
    _PettingZooParallelEnv = object

#: True when ParallelEnv is a pettingzoo.ParallelEnv (PettingZoo importable).
HAVE_PETTINGZOO = _PettingZooParallelEnv is not object

RENDER_MODES = ("ansi", "human", "rgb_array")


def check_seed(seed, what="seed"):
    """`seed` as an int in [0, 2**64), or ValueError."""
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or not (
            0 <= int(seed) < 2**64):
        raise ValueError(f"{what} must be an integer in [0, 2**64), got {seed!r}")
    return int(seed)


def agent_names(n):
    return [f"uav_{k}" for k in range(n)]


def world_options(options):
    """The world options in a reset(options=) dict: options["world"] (a dict), or {}.

    Other keys are ignored, as Gymnasium and PettingZoo expect of reset(options=). A world option
    name at the top level raises ValueError (it would otherwise be ignored silently).
    """
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise ValueError(f"options must be a dict, got {type(options).__name__}")
    misplaced = sorted(k for k in options if k in DEFAULTS)
    if misplaced:
        raise ValueError(f"reset(options=): world options go under the key 'world', e.g. "
                         f"options={{'world': {{{misplaced[0]!r}: ...}}}}; got {misplaced[0]!r} "
                         "at the top level")
    world = options.get("world", {})
    if not isinstance(world, dict):
        raise ValueError(f"options['world'] must be a dict of world options, got {world!r}")
    return world


class ParallelEnv(_PettingZooParallelEnv):
    """One world. ``ParallelEnv(agents=10, seed=0, fires=4, ...)``; options in firefleet.DEFAULTS.

    A ``pettingzoo.ParallelEnv`` when PettingZoo is importable (HAVE_PETTINGZOO); the same
    attributes either way. render_mode: None, "ansi" (text), "human" (the text view printed at
    every reset and step) or "rgb_array" (H x W x 3 uint8 frames, `firefleet render`'s picture).
    """

    metadata = {"name": "firefleet_v0", "render_modes": list(RENDER_MODES),
                "is_parallelizable": True, "render_fps": 8}

    def __init__(self, *, seed=None, render_mode=None, **options):
        if render_mode is not None and render_mode not in RENDER_MODES:
            raise ValueError(f"render_mode must be None or one of {', '.join(RENDER_MODES)}, "
                             f"got {render_mode!r}")
        self.render_mode = render_mode
        #: The header of rgb_array frames; None = the settings, as `firefleet render` titles them.
        self.render_title = None
        self._configure(make_options(**options))
        self._seed = None
        self.reset(seed=0 if seed is None else seed)

    # ---- configuration ------------------------------------------------------------------------
    def _configure(self, options):
        self._options = options
        self._worlds = _core.BatchedWorlds(options, 1, 1, "disabled", 1)
        self._worlds.set_record_traces(self.render_mode == "rgb_array")
        n = self._worlds.num_agents
        self.possible_agents = agent_names(n)
        self.agents = []
        self._index = {a: k for k, a in enumerate(self.possible_agents)}
        low, high = spaces.observation_bounds(options["features"])
        shape = (self._worlds.feature_size,)
        self.observation_spaces = {a: spaces.box(low, high, shape) for a in self.possible_agents}
        self.action_spaces = {a: spaces.discrete(9) for a in self.possible_agents}
        side = options["forest"]
        #: The space of state(): the H x W lattice codes 0..2 (uint8).
        self.state_space = spaces.box(0, 2, (side, side), np.uint8)

    @property
    def options(self):
        """The complete options of this env (a copy)."""
        return dict(self._options)

    @property
    def unwrapped(self):
        return self

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    def _space_of(self, table, agent):
        try:
            return table[agent]
        except KeyError:
            raise ValueError(f"unknown agent {agent!r} (agents are uav_0 .. "
                             f"uav_{self.max_num_agents - 1})") from None

    def observation_space(self, agent):
        return self._space_of(self.observation_spaces, agent)

    def action_space(self, agent):
        return self._space_of(self.action_spaces, agent)

    # ---- the episode --------------------------------------------------------------------------
    def reset(self, seed=None, options=None):
        """Starts an episode. `seed` None continues with the previous seed + 1 (0 at first).

        `options["world"]` (a dict of option names, see firefleet.DEFAULTS) changes the world for
        this and later episodes; other keys of `options` are ignored. A bad option raises
        ValueError and leaves the env as it was. Returns (observations, infos).
        """
        if seed is None:
            seed = 0 if self._seed is None else (self._seed + 1) % 2**64
        seed = check_seed(seed)
        world = world_options(options)
        if world:
            self._configure(make_options(self._options, **world))
        obs = self._worlds.reset(np.array([seed], dtype=np.uint64))
        self._seed = seed
        self.agents = list(self.possible_agents)
        if self.render_mode == "human":
            self.render()
        return self._observations(obs), self._infos()

    def step(self, actions):
        """One agent step for every live agent: actions = {agent: move 0..8}.

        Returns (observations, rewards, terminations, truncations, infos). When the episode ends
        (no tree burns: terminations; t_limit / t_max reached: truncations) `agents` becomes
        empty and infos carry the result (forest_digest, t_final, tau_final). Bad actions raise
        ValueError and change nothing.
        """
        if not self.agents:
            raise ValueError("the episode has ended (agents is empty); call reset() first")
        if not isinstance(actions, dict):
            raise ValueError(f"actions must be a dict {{agent: move}}, got {type(actions).__name__}")
        out = self._worlds.parallel_step(actions, self.agents)
        if out[2]["uav_0"] or out[3]["uav_0"]:
            self.agents = []
        if self.render_mode == "human":
            self.render()
        return out

    def _observations(self, obs):
        return dict(zip(self.possible_agents, obs[0]))

    def _infos(self):
        return self._worlds.parallel_infos(self.possible_agents, False)

    # ---- looking at the world -----------------------------------------------------------------
    def state(self):
        """The forest lattice, H x W uint8 codes (0 healthy, 1 on fire, 2 burnt), row 0 on top."""
        return self._worlds.lattice(0)

    def positions(self):
        """Agent positions, agents x 2 int32 (x, y) in the agent frame (x = col + 1, y = H - row)."""
        return self._worlds.positions()[0]

    @property
    def seed(self):
        """The seed of the current episode."""
        return self._seed

    @property
    def clock(self):
        """(t, tau): model updates and agent steps so far."""
        return tuple(self._worlds.clock(0))

    def result(self):
        """The last finished episode's result dict (as `firefleet sim`'s JSON), or None."""
        return self._worlds.result(0)

    def render(self):
        """The picture of render_mode: "ansi" returns the text view ('.' healthy, '*' on fire,
        '#' burnt, 'A' an agent); "human" prints it with a clock line and returns None;
        "rgb_array" returns the episode so far as `firefleet render --png` draws it (H x W x 3
        uint8: the lattice, the station, the agents and their recent paths, a header with
        render_title); None returns None.
        """
        if self.render_mode == "rgb_array":
            return self._worlds.render_rgb(0, self.title())
        if self.render_mode not in ("ansi", "human"):
            return None
        grid = [list(".*#"[c] for c in row) for row in self.state().tolist()]
        h = len(grid)
        for x, y in self.positions().tolist():
            r, c = h - y, x - 1
            if 0 <= r < h and 0 <= c < len(grid[0]):
                grid[r][c] = "A"
        text = "\n".join("".join(row) for row in grid)
        if self.render_mode == "ansi":
            return text
        t, tau = self.clock
        clear = "\x1b[H\x1b[2J" if sys.stdout.isatty() else ""
        print(f"{clear}{self.title()}  t {t}  tau {tau}\n{text}", flush=True)
        return None

    def title(self):
        """render_title, or the settings as `firefleet render` titles them (policy "python")."""
        if self.render_title is not None:
            return str(self.render_title)
        o = self._options
        fires = o["fires"] if isinstance(o["fires"], int) else 0
        return _core.settings_title("python", o["agents"], self._seed, o["forest"], fires)

    def close(self):
        pass

    def __repr__(self):
        changed = {k: v for k, v in self._options.items() if DEFAULTS[k] != v}
        return f"ParallelEnv({', '.join(f'{k}={v!r}' for k, v in changed.items())})"
