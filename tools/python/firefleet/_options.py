"""World and environment options: names, defaults and type checks.

The names are the CLI's world options with underscores (``--p-spread`` is ``p_spread``); value
ranges are checked by the C++ core (``WorldConfig::Validate``), so a bad value gives the same
message as the command line. Every bad option raises ValueError.
"""

import numbers

#: Every option an environment takes, with its default (the CLI's defaults, SPEC §1-2).
DEFAULTS = {
    "agents": 10,  # number of UAVs C
    "forest": 50,  # forest side N (N x N lattice)
    "fires": 4,  # centred F x F initial block, or a list of (row, col) burning cells
    "capacity": 0,  # retardant capacity d; 0 = unlimited
    "refill": "station",  # station | never | legacy (SPEC §2)
    "p_spread": 0.2763,  # P(one burning neighbour ignites a healthy tree)
    "beta": 0.9048,  # P(a burning tree keeps burning)
    "delta_beta": 0.54289,  # reduction of beta by retardant
    "u_limit": 6,  # agent steps per model update
    "station": (5, 5),  # base station cell (x, y), agent frame
    "t_limit": 0,  # end (truncate) after this many model updates; 0 = when no tree burns
    "t_max": 100000,  # hard cap on model updates (truncates), as the core's
    "starts": "reference",  # reference | uniform | a list of (x, y) start cells, one per agent
    "bounds": "none",  # none | rim | forest: where agents may go (the CLI's --bounds)
    "camera": (3, 3),  # camera image h x w (odd)
    "features": "paper",  # observation layout: paper | extended | extended-tank
    "approach": "rule",  # agents with c = false: rule (SPEC's approach rule) | actions (yours)
    "interval_memory": False,  # keep the beacon memory the shipped MADQN's action rule reads
}

_CHOICES = {
    "refill": ("station", "never", "legacy"),
    "bounds": ("none", "rim", "forest"),
    "features": ("paper", "extended", "extended-tank"),
    "approach": ("rule", "actions"),
}


def _is_int(v):
    return isinstance(v, numbers.Integral) and not isinstance(v, bool)


def _int(name, v):
    if not _is_int(v):
        raise ValueError(f"option {name} must be an integer, got {v!r}")
    return int(v)


def _real(name, v):
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise ValueError(f"option {name} must be a number, got {v!r}")
    return float(v)


def _pair(name, v, what):
    try:
        a, b = v
    except (TypeError, ValueError):
        raise ValueError(f"option {name} must be a pair {what}, got {v!r}") from None
    if not (_is_int(a) and _is_int(b)):
        raise ValueError(f"option {name} must be a pair of integers {what}, got {v!r}")
    return (int(a), int(b))


def _pairs(name, v, what):
    if isinstance(v, (str, bytes)):
        raise ValueError(f"option {name}: expected a list of {what}, got {v!r}")
    try:
        items = list(v)
    except TypeError:
        raise ValueError(f"option {name}: expected a list of {what}, got {v!r}") from None
    return [_pair(f"{name}[{i}]", p, what) for i, p in enumerate(items)]


def _check_one(name, v):
    if name in _CHOICES:
        if v not in _CHOICES[name]:
            raise ValueError(
                f"option {name} must be one of {', '.join(_CHOICES[name])}, got {v!r}")
        return v
    if name in ("p_spread", "beta", "delta_beta"):
        return _real(name, v)
    if name in ("station", "camera"):
        return _pair(name, v, "(x, y)" if name == "station" else "(h, w)")
    if name == "fires":
        return _int(name, v) if _is_int(v) else _pairs(name, v, "(row, col) cells")
    if name == "starts":
        if isinstance(v, str):
            if v not in ("reference", "uniform"):
                raise ValueError(
                    f"option starts must be reference, uniform or a list of (x, y), got {v!r}")
            return v
        return _pairs(name, v, "(x, y) start cells")
    if name == "interval_memory":
        if not isinstance(v, bool):
            raise ValueError(f"option interval_memory must be True or False, got {v!r}")
        return v
    return _int(name, v)


def make_options(base=None, **changes):
    """Returns a complete, checked options dict: DEFAULTS (or `base`) updated with `changes`.

    Raises ValueError naming the first unknown option, wrong type or (from the core) bad value.
    """
    from . import _core

    out = dict(DEFAULTS if base is None else base)
    for name, v in changes.items():
        if name not in DEFAULTS:
            raise ValueError(
                f"unknown option {name!r} (expected one of {', '.join(sorted(DEFAULTS))})")
        out[name] = _check_one(name, v)
    _core.check_options(out)
    return out
