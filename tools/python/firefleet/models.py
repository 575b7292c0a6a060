"""Policies and model files from Python.

- ``heuristic_actions(env)``: the paper's heuristic (SPEC §3) for every agent of a ParallelEnv
  (dict) or VecEnv (array N x agents), with the approach rule for agents whose c is false.
- ``Madqn(path=None)``: a MADQN policy (the shipped model by default) as a callable on an env.
- ``load_model(path)`` -> dict of numpy weights; ``save_model(path, weights, biases, ...)`` writes
  a ``.ffm`` (docs/model_format.md) that ``firefleet eval --policy madqn --model FILE`` and
  ``uav_agent --policy madqn --model FILE`` load.
- ``q_values(model, features)``: the network's forward pass in numpy, the reference the C++
  forward pass is tested against.
"""

import os

import numpy as np

from . import _core


def _worlds_of(env):
    worlds = getattr(env, "_worlds", None)
    if worlds is None:
        raise ValueError(f"expected a firefleet ParallelEnv or VecEnv, got {type(env).__name__}")
    return worlds


def _as_env_actions(env, actions):
    # ParallelEnv wants a dict of its live agents; VecEnv its action shape ((N, agents) or flat).
    if hasattr(env, "possible_agents"):
        if not env.agents:
            raise ValueError("the episode has ended; call reset() first")
        return dict(zip(env.agents, actions[0].tolist()))
    return env.as_actions(actions)


def heuristic_actions(env):
    """The heuristic's move for every agent of `env`'s current observations."""
    return _as_env_actions(env, _worlds_of(env).heuristic_actions())


def default_model_path():
    """Path of the shipped MADQN model (models/madqn_default.ffm)."""
    return _core.default_model_path()


def _load_core_model(path):
    path = os.fspath(path)
    if not os.path.exists(path):
        raise FileNotFoundError(f"model file {path}: no such file")
    return _core.load_model(path)


def load_model(path=None):
    """Reads a ``.ffm`` model file (default: the shipped model) into a dict:

    ``weights`` (list of float32 arrays W_l, outputs x inputs, the torch.nn.Linear layout),
    ``biases`` (list of float32 vectors), ``layout`` (paper | extended | extended-tank),
    ``action_rule``, ``camera`` (h, w), ``sizes`` (layer widths) and ``notes``.
    Raises FileNotFoundError for a missing file and ValueError for a bad one.
    """
    m = _load_core_model(default_model_path() if path is None else path)
    weights, biases = m.weights()
    return {
        "weights": list(weights),
        "biases": list(biases),
        "layout": m.layout,
        "action_rule": m.action_rule,
        "camera": tuple(m.camera),
        "sizes": list(m.sizes),
        "notes": m.notes,
    }


def _core_model(weights, biases=None, layout="paper", action_rule="argmax", camera=(3, 3),
                notes=""):
    if isinstance(weights, dict):  # load_model's dict
        d = weights
        return _core_model(d["weights"], d["biases"], d.get("layout", layout),
                           d.get("action_rule", action_rule), d.get("camera", camera),
                           d.get("notes", notes))
    if biases is None:
        raise ValueError("save_model: give the biases (one vector per weight matrix)")
    ws = [np.ascontiguousarray(np.asarray(w, dtype=np.float32)) for w in weights]
    bs = [np.ascontiguousarray(np.asarray(b, dtype=np.float32)) for b in biases]
    return _core.make_model(ws, bs, str(layout), str(action_rule), tuple(camera), str(notes))


def save_model(path, weights, biases=None, *, layout="paper", action_rule="argmax",
               camera=(3, 3), notes=""):
    """Writes a ``.ffm`` model file (atomically).

    `weights`: W_0 .. W_{L-1}, each (outputs x inputs) as torch.nn.Linear.weight; `biases`: b_l.
    The first layer must take the layout's features (14 for paper with a 3 x 3 camera, 35 for
    extended, 37 for extended-tank) and the last give 9 Q-values, one per move. `weights` may
    also be a dict as returned by load_model. `action_rule`: argmax | tank-economy |
    beacon-economy | fire-first (docs/model_format.md). Raises ValueError on a bad shape.
    """
    _core.save_model(os.fspath(path), _core_model(weights, biases, layout, action_rule, camera,
                                                  notes))


def q_values(model, features):
    """numpy forward pass of a load_model dict: features (batch x F) -> Q (batch x 9), float32."""
    a = np.asarray(features, dtype=np.float32)
    layers = list(zip(model["weights"], model["biases"]))
    for i, (w, b) in enumerate(layers):
        a = a @ np.asarray(w, dtype=np.float32).T + np.asarray(b, dtype=np.float32)
        if i + 1 < len(layers):
            a = np.maximum(a, 0.0)
    return a


class Madqn:
    """A MADQN policy: greedy moves of a Q-network under the model's action rule (C++).

    ``policy(env)`` returns the moves for `env`'s current observations (dict for a ParallelEnv,
    array N x agents for a VecEnv), with the approach rule for agents whose c is false, exactly
    as ``firefleet eval --policy madqn`` chooses. ``policy.q_values(features)`` is the C++ forward
    pass over features of the model's layout (batch x F -> batch x 9).
    """

    def __init__(self, path=None, *, weights=None):
        if weights is not None:
            self._model = _core_model(weights)
            self.path = None
        else:
            self.path = os.fspath(default_model_path() if path is None else path)
            self._model = _load_core_model(self.path)

    layout = property(lambda self: self._model.layout)
    action_rule = property(lambda self: self._model.action_rule)
    sizes = property(lambda self: list(self._model.sizes))
    #: True when the action rule reads the interval memory (make the env with
    #: interval_memory=True).
    needs_interval_memory = property(lambda self: self._model.needs_interval_memory)

    def q_values(self, features):
        f = np.ascontiguousarray(np.asarray(features, dtype=np.float32))
        if f.ndim == 1:
            return self._model.q_values(f[None, :])[0]
        return self._model.q_values(f)

    def __call__(self, env):
        return _as_env_actions(env, _worlds_of(env).policy_actions(self._model))

    def __repr__(self):
        return f"Madqn({self.path!r}, layout={self.layout}, rule={self.action_rule})"
