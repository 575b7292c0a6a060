"""World and environment options: names, defaults and type checks.

The world options come from the C++ table every command and node is built from
(runtime/cli/world_option_table.h, through ``_core.world_options()``): their names are the CLI's
with underscores (``--p-spread`` is ``p_spread``, ``--station-x``/``-y`` are ``station``), their
defaults, types and choices are the table's. Four keys only an environment has follow them.
Value ranges are checked by the C++ core (``WorldConfig::Validate``), so a bad value gives the
same message as the command line. Every bad option raises ValueError.
"""

import numbers

from . import _core

#: The rows of the C++ world-option table that an environment takes (name, type, default, unit,
#: help, choices), in the table's order.
WORLD_OPTIONS = tuple(_core.world_options())

#: Options only an environment has (not world options of the command line).
_ENV_ONLY = {
    "t_max": 100000,  # hard cap on model updates (truncates), as the core's
    "camera": (3, 3),  # camera image h x w (odd)
    "features": "paper",  # observation layout: paper | extended | extended-tank | extended-wind
    "approach": "rule",  # agents with c = false: rule (SPEC's approach rule) | actions (yours)
    "interval_memory": False,  # keep the beacon memory the shipped MADQN's action rule reads
}


def _default(row):
    return tuple(row["default"]) if row["type"] == "pair" else row["default"]


#: Every option an environment takes, with its default (the CLI's defaults, SPEC §1-2).
#: ``fires`` may also be a list of (row, col) burning cells and ``starts`` a list of (x, y)
#: start cells, one per agent.
DEFAULTS = {**{row["name"]: _default(row) for row in WORLD_OPTIONS}, **_ENV_ONLY}

_TYPES = {row["name"]: row["type"] for row in WORLD_OPTIONS}

_CHOICES = {
    **{row["name"]: tuple(row["choices"]) for row in WORLD_OPTIONS if row["choices"]},
    "features": ("paper", "extended", "extended-tank", "extended-wind"),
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
    if name == "fires":
        return _int(name, v) if _is_int(v) else _pairs(name, v, "(row, col) cells")
    if name == "starts":
        if isinstance(v, str):
            if v not in ("reference", "uniform"):
                raise ValueError(
                    f"option starts must be reference, uniform or a list of (x, y), got {v!r}")
            return v
        return _pairs(name, v, "(x, y) start cells")
    if name == "camera":
        return _pair(name, v, "(h, w)")
    if name == "interval_memory":
        if not isinstance(v, bool):
            raise ValueError(f"option interval_memory must be True or False, got {v!r}")
        return v
    kind = _TYPES.get(name, "int")
    if kind == "pair":
        return _pair(name, v, "(x, y)")
    if kind == "real":
        return _real(name, v)
    if kind == "text":
        if not isinstance(v, str):
            raise ValueError(f"option {name} must be a string, got {v!r}")
        return v
    return _int(name, v)


def make_options(base=None, **changes):
    """Returns a complete, checked options dict: DEFAULTS (or `base`) updated with `changes`.

    Raises ValueError naming the first unknown option, wrong type or (from the core) bad value.
    """
    out = dict(DEFAULTS if base is None else base)
    for name, v in changes.items():
        if name not in DEFAULTS:
            raise ValueError(
                f"unknown option {name!r} (expected one of {', '.join(sorted(DEFAULTS))})")
        out[name] = _check_one(name, v)
    _core.check_options(out)
    return out
