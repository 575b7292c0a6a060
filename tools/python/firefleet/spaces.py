"""Observation and action spaces.

Gymnasium's spaces when Gymnasium is importable; otherwise small stand-ins with the parts
PettingZoo-style code uses: ``n`` (Discrete), ``shape``, ``dtype``, ``low``/``high`` (Box),
``sample()``, ``contains(x)`` (also ``x in space``) and ``seed(s)``; MultiDiscrete for VecEnv.
"""

import numbers

import numpy as np

try:  # pragma: no cover - depends on the machine
    import gymnasium as _gym
except ImportError:
    _gym = None

HAVE_GYMNASIUM = _gym is not None


class _Space:
    """What the stand-ins share: shape, dtype, a seeded generator, `x in space`."""

    def __init__(self, shape, dtype, seed):
        self.shape = tuple(shape)
        self.dtype = np.dtype(dtype)
        self._rng = np.random.default_rng(seed)

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def __contains__(self, x):
        return self.contains(x)


class Discrete(_Space):
    """The integers 0 .. n-1 (here: the nine moves, numbered as the core's)."""

    def __init__(self, n, seed=None):
        super().__init__((), np.int64, seed)
        self.n = int(n)

    def sample(self):
        return np.int64(self._rng.integers(self.n))

    def contains(self, x):
        if isinstance(x, np.ndarray):
            if x.shape != () or x.dtype.kind not in "iu":
                return False
            x = x.item()
        if isinstance(x, bool) or not isinstance(x, numbers.Integral):
            return False
        return 0 <= int(x) < self.n


    def __repr__(self):
        return f"Discrete({self.n})"

    def __eq__(self, other):
        return isinstance(other, Discrete) and other.n == self.n


class Box(_Space):
    """Arrays of a fixed shape between `low` and `high` (element-wise; float32 by default)."""

    def __init__(self, low, high, shape, dtype=np.float32, seed=None):
        super().__init__(shape, dtype, seed)
        self.low = np.full(self.shape, low, dtype=self.dtype)
        self.high = np.full(self.shape, high, dtype=self.dtype)

    def sample(self):
        # Unbounded sides are sampled from a normal around the finite bound (as Gymnasium does).
        lo = np.where(np.isfinite(self.low), self.low, -1.0)
        hi = np.where(np.isfinite(self.high), self.high, lo + 1.0)
        x = self._rng.uniform(lo, hi)
        x = np.where(np.isfinite(self.high), x, lo + np.abs(self._rng.normal(size=self.shape)))
        return x.astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        if x.shape != self.shape or x.dtype.kind not in "fiu":
            return False
        return bool(np.all(x >= self.low) and np.all(x <= self.high))


    def __repr__(self):
        return f"Box({self.low.min()}, {self.high.max()}, {self.shape}, {self.dtype})"


class MultiDiscrete(_Space):
    """Arrays of integers, element i in 0 .. nvec[i]-1 (here: moves, one per agent or world)."""

    def __init__(self, nvec, seed=None):
        self.nvec = np.asarray(nvec, dtype=np.int64)
        super().__init__(self.nvec.shape, np.int64, seed)

    def sample(self):
        return self._rng.integers(self.nvec).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        if x.shape != self.shape or x.dtype.kind not in "iu":
            return False
        return bool(np.all(x >= 0) and np.all(x < self.nvec))


    def __repr__(self):
        return f"MultiDiscrete({self.nvec})"


def multi_discrete(nvec):
    """A MultiDiscrete space of int64 moves (Gymnasium's when available)."""
    if _gym:
        return _gym.spaces.MultiDiscrete(np.asarray(nvec, dtype=np.int64))
    return MultiDiscrete(nvec)


def discrete(n):
    """A Discrete(n) space (Gymnasium's when available)."""
    return _gym.spaces.Discrete(n) if _gym else Discrete(n)


def box(low, high, shape, dtype=np.float32):
    """A Box space of `dtype` (float32 by default; Gymnasium's when available)."""
    if _gym:
        return _gym.spaces.Box(low=low, high=high, shape=tuple(shape), dtype=dtype)
    return Box(low, high, shape, dtype)


def batch(space, n):
    """The space of n stacked samples of `space`: Gymnasium's batch_space when available (a
    Box for a Box or MultiDiscrete, a MultiDiscrete for a Discrete), else a stand-in of that."""
    if _gym:
        from gymnasium.vector.utils import batch_space
        return batch_space(space, n)
    if isinstance(space, Discrete):
        return MultiDiscrete([space.n] * n)
    if isinstance(space, MultiDiscrete):
        return Box(0, space.nvec.max() - 1, (n, *space.shape), np.int64)
    return Box(space.low.min(), space.high.max(), (n, *space.shape), space.dtype)


def observation_bounds(layout):
    """(low, high) of every feature of `layout` (features.h)."""
    if layout == "paper":
        return -1.0, 2.0  # image codes 0..2, unit vectors, e in {0, 1}
    if layout == "extended-wind":
        return -np.inf, np.inf  # the wind vector (V / 10) (cos, sin) grows with any speed V
    return -1.0, np.inf  # one-hots, unit vectors, clipped d_j; r = |p - q_fire| / 25 >= 0
