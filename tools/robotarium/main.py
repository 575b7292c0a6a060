"""firefleet's hardware experiment as a self-contained Robotarium script (issue 20, part 4).

`firefleet robotarium export --out DIR [world options] --policy P [--model F] --seed S` writes
this file into DIR beside `experiment.json` (and, for madqn, `model.ffm`); then

    cd DIR && PYTHONPATH=<robotarium_python_simulator> python3 main.py

replays the episode of `firefleet sim` with the same options inside an unmodified
`rps.robotarium.Robotarium`: the lattice forest, the agents' brains (approach rule, heuristic or
the MADQN network in float32), the slot rule, the unicycle controller and the barrier
certificate are ports of firefleet's C++ core (runtime/core/{rng.h, forest.cc, world.cc,
agent.cc, simulator.cc}, runtime/core/learning/{features.cc, madqn_policy.cc, model_file.cc,
mlp.cc}, runtime/core/robots/{arena.cc, fleet.cc, vehicle.cc, qp.cc, tracked_episode.cc}). rps
owns the poses: every control step reads `get_poses()`, computes (v, omega) for every robot and
calls `set_velocities` + `step()`. A lattice step ends when every robot has arrived in its
commanded cell (or on the arrival timeout), as in firefleet's tracked episode.

The script needs only numpy, the standard library and rps (the libraries a Robotarium
submission gets). It prints rps's `debug()` report on stdout and, as its last line starting with
`{`, one JSON object with the episode's result (`forest_digest` equals `firefleet sim`'s) and
rps's error counters. Everything else it logs goes to stderr.

experiment.json:
    {"format": 1,
     "world": the `config` object of `firefleet sim --json -` (forest, fires, agents, policy,
              capacity, refill, p_spread, beta, delta_beta, u_limit, station, t_limit, starts,
              seed, optional model, optional bounds "none" | "rim" | "forest"),
     "arena": every key of the arena INI as "section.key": value (deploy/arenas/robotarium.ini),
     "policy": "heuristic" | "madqn", "model": "model.ffm" | null, "seed": S,
     "starts": [[x, y], ...] (every agent's start cell, agent frame, as the C++ world drew it)}

Options: --no-figure (no window), --fast (do not throttle to real time), --experiment FILE.
The defaults (a figure, real time) are what the Robotarium runs.
"""

import argparse
import itertools
import json
import math
import os
import struct
import sys
import time

import numpy as np

# ------------------------------------------------------------------------------------------------
# The world's random generator (runtime/core/rng.h): xoshiro256++ seeded through splitmix64.
# ------------------------------------------------------------------------------------------------

_MASK64 = (1 << 64) - 1


def _splitmix64(x):
    """One splitmix64 step from state x: returns (new state, output), all uint64."""
    x = (x + 0x9E3779B97F4A7C15) & _MASK64
    z = x
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & _MASK64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & _MASK64
    return x, z ^ (z >> 31)


class Rng:
    """xoshiro256++ with the C++ core's integer -> double and bounded-integer conversions."""

    def __init__(self, seed):
        x = seed & _MASK64
        self.s = []
        for _ in range(4):
            x, word = _splitmix64(x)
            self.s.append(word)

    def next(self):
        """The next 64-bit output."""
        s0, s1, s2, s3 = self.s
        t = (s0 + s3) & _MASK64
        result = ((((t << 23) | (t >> 41)) & _MASK64) + s0) & _MASK64
        shifted = (s1 << 17) & _MASK64
        s2 ^= s0
        s3 ^= s1
        s1 ^= s2
        s0 ^= s3
        s2 ^= shifted
        s3 = ((s3 << 45) | (s3 >> 19)) & _MASK64
        self.s = [s0, s1, s2, s3]
        return result

    def uniform_double(self):
        """Uniform in [0, 1) with 53 random bits (exact in a Python float)."""
        return (self.next() >> 11) * 1.1102230246251565e-16  # 2^-53

    def uniform_int(self, n):
        """Uniform integer in [0, n), n > 0, by Lemire's method (the C++ draws, bit for bit)."""
        m = self.next() * n
        low = m & _MASK64
        if low < n:
            threshold = ((1 << 64) - n) % n
            while low < threshold:
                m = self.next() * n
                low = m & _MASK64
        return m >> 64


# ------------------------------------------------------------------------------------------------
# Lattice geometry (runtime/core/geometry.h): agent frame x = col + 1, y = H - row (y up).
# ------------------------------------------------------------------------------------------------

HEALTHY, ON_FIRE, BURNT = 0, 1, 2
NUM_MOVES = 9
STAY = 4
# Move index -> (dx, dy): row-major over the 3 x 3 neighbourhood, the top row (dy = +1) first.
DELTAS = [(i % 3 - 1, 1 - i // 3) for i in range(NUM_MOVES)]
(UP_LEFT, UP, UP_RIGHT, LEFT, _, RIGHT, DOWN_LEFT, DOWN, DOWN_RIGHT) = range(NUM_MOVES)
_INV_SQRT2 = 0.70710678118654752440
UNIT_MOVES = [(-_INV_SQRT2, _INV_SQRT2), (0.0, 1.0), (_INV_SQRT2, _INV_SQRT2), (-1.0, 0.0),
              (0.0, 0.0), (1.0, 0.0), (-_INV_SQRT2, -_INV_SQRT2), (0.0, -1.0),
              (_INV_SQRT2, -_INV_SQRT2)]
TIE_EPS = 1e-12  # values closer than this are ties (agent.cc)


def unit(x, y):
    """Unit vector of (x, y); (0, 0) for the zero vector."""
    n = math.sqrt(x * x + y * y)
    if n == 0.0:
        return 0.0, 0.0
    return x / n, y / n


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


def distance_squared(a, b):
    return (a[0] - b[0]) ** 2 + (a[1] - b[1]) ** 2


# ------------------------------------------------------------------------------------------------
# The forest (runtime/core/forest.cc).
# ------------------------------------------------------------------------------------------------

class Forest:
    """H x W lattice of Healthy / OnFire / Burnt trees, row-major, row 0 at the top."""

    def __init__(self, height, width, p_spread, beta, delta_beta, initial_fire):
        self.height, self.width = height, width
        self.beta, self.delta_beta = beta, delta_beta
        self.cells = bytearray(height * width)
        self.retardant = bytearray(height * width)
        burning = set()
        for r, c in initial_fire:
            if not (0 <= r < height and 0 <= c < width):
                raise ValueError(f"initial fire cell ({r}, {c}) is outside the forest")
            burning.add(r * width + c)
            self.cells[r * width + c] = ON_FIRE
        self.burning = sorted(burning)
        self.healthy = height * width - len(self.burning)
        self.t = 0
        # P(ignite | n burning neighbours), n = 0..4, as the C++ computes it (std::pow).
        self.ignite = [1.0 - math.pow(1.0 - p_spread, n) for n in range(5)]

    def inside(self, row, col):
        return 0 <= row < self.height and 0 <= col < self.width

    def at(self, row, col):
        """State of (row, col); cells outside the lattice read Healthy."""
        if 0 <= row < self.height and 0 <= col < self.width:
            return self.cells[row * self.width + col]
        return HEALTHY

    def drop_retardant(self, row, col):
        """Marks a drop on (row, col); True when it lands on a burning tree."""
        if not self.inside(row, col):
            return False
        i = row * self.width + col
        if self.cells[i] != ON_FIRE:
            return False
        self.retardant[i] = 1
        return True

    def neighbours(self, i):
        """Inside 4-neighbours of cell i in the C++ order: above, below, left, right."""
        w = self.width
        r, c = divmod(i, w)
        out = []
        if r > 0:
            out.append(i - w)
        if r + 1 < self.height:
            out.append(i + w)
        if c > 0:
            out.append(i - 1)
        if c + 1 < w:
            out.append(i + 1)
        return out

    def update(self, rng):
        """One synchronous model update (the C++ draw order); clears the retardant marks."""
        cells = self.cells
        stay, stay_treated = self.beta, self.beta - self.delta_beta
        next_burning, newly_burnt, candidates, seen = [], [], [], set()
        for i in self.burning:
            p_stay = stay_treated if self.retardant[i] else stay
            if rng.uniform_double() < p_stay:
                next_burning.append(i)
            else:
                newly_burnt.append(i)
            self.retardant[i] = 0
            for j in self.neighbours(i):
                if cells[j] == HEALTHY and j not in seen:
                    seen.add(j)
                    candidates.append(j)
        still_burning = len(next_burning)
        for j in candidates:  # ignition from the pre-update states
            n = sum(1 for k in self.neighbours(j) if cells[k] == ON_FIRE)
            if rng.uniform_double() < self.ignite[n]:
                next_burning.append(j)
        for i in newly_burnt:
            cells[i] = BURNT
        for i in next_burning[still_burning:]:
            cells[i] = ON_FIRE
        self.healthy -= len(next_burning) - still_burning
        self.burning = sorted(next_burning)
        self.t += 1

    def digest(self):
        """FNV-1a 64 over (height, width as 4 little-endian bytes each, cells): 16 hex digits."""
        h = 0xCBF29CE484222325
        for byte in struct.pack("<ii", self.height, self.width) + bytes(self.cells):
            h = ((h ^ byte) * 0x100000001B3) & _MASK64
        return f"{h:016x}"


def centred_block(height, width, f):
    """The F x F block centred in the lattice, as (row, col) cells."""
    r0, c0 = (height - f) // 2, (width - f) // 2
    return [(r, c) for r in range(r0, r0 + f) for c in range(c0, c0 + f)]


def cell_to_agent(height, row, col):
    return col + 1, height - row


def agent_to_cell(height, p):
    return height - p[1], p[0] - 1


# ------------------------------------------------------------------------------------------------
# What one agent senses and how it decides (runtime/core/agent.cc).
# ------------------------------------------------------------------------------------------------

class Observation:
    """Everything one agent knows when it decides (the C++ Observation)."""

    __slots__ = ("id", "p", "image", "q_fire", "nearest", "memory", "tank", "capacity", "tau",
                 "treated", "allowed")

    def at_offset(self, dx, dy):
        """Camera pixel at offset (dx, dy), agent frame; outside the 3 x 3 image reads Healthy."""
        if -1 <= dx <= 1 and -1 <= dy <= 1:
            return self.image[(1 - dy) * 3 + dx + 1]
        return HEALTHY

    def centre(self):
        return self.image[4]


def take_image(forest, p):
    """The 3 x 3 camera image at agent-frame p, row-major, top row = highest y."""
    h = forest.height
    return [forest.at(h - (p[1] + 1 - r), p[0] + c - 1 - 1) for r in range(3) for c in range(3)]


def rotation_vector(p, q_fire):
    """v: the unit vector of p - q_fire rotated by -90 degrees, (dy, -dx)."""
    ux, uy = unit(p[0] - q_fire[0], p[1] - q_fire[1])
    return uy, -ux


def must_yield(obs):
    """e: 1 when this agent's id is greater than its nearest agent's."""
    return obs.nearest is not None and obs.id > obs.nearest[0]


def approach_move(p, q_fire):
    """The non-stay move nearest q_fire in L1 (ties: up, right, down, left, diagonals)."""
    best, best_d = None, 0.0
    for m in (UP, RIGHT, DOWN, LEFT, UP_LEFT, UP_RIGHT, DOWN_RIGHT, DOWN_LEFT):
        dx, dy = DELTAS[m]
        dist = abs(p[0] + dx - q_fire[0]) + abs(p[1] + dy - q_fire[1])
        if best is None or dist < best_d - TIE_EPS:
            best, best_d = m, dist
    return best


def clockwise_proposal(p, q_fire):
    """The most clockwise non-stay move about q_fire (SPEC §3 heuristic step 1)."""
    r = unit(p[0] - q_fire[0], p[1] - q_fire[1])
    best, best_v = None, 0.0
    for m in (UP_LEFT, UP, UP_RIGHT, LEFT, RIGHT, DOWN_LEFT, DOWN, DOWN_RIGHT):
        v = cross(r, UNIT_MOVES[m])
        if best is None or v < best_v - TIE_EPS:
            best, best_v = m, v
    return best


# Heuristic step 2: the two "left" moves and the "right" move of each proposal.
LEFT_MOVES = {UP_LEFT: (DOWN_LEFT, LEFT), UP: (LEFT, UP_LEFT), UP_RIGHT: (UP_LEFT, UP),
              RIGHT: (UP, UP_RIGHT), DOWN_RIGHT: (UP_RIGHT, RIGHT), DOWN: (RIGHT, DOWN_RIGHT),
              DOWN_LEFT: (DOWN_RIGHT, DOWN), LEFT: (DOWN, DOWN_LEFT)}
RIGHT_MOVE = {UP_LEFT: UP, UP: UP_RIGHT, UP_RIGHT: RIGHT, RIGHT: DOWN_RIGHT, DOWN_RIGHT: DOWN,
              DOWN: DOWN_LEFT, DOWN_LEFT: LEFT, LEFT: UP_LEFT}


def heuristic_move(obs):
    """The paper's hand-tuned heuristic for c = true (SPEC §3 steps 1-5)."""
    proposal = clockwise_proposal(obs.p, obs.q_fire)
    chosen = proposal
    turned_left = False
    for wanted in (ON_FIRE, BURNT):  # step 3: a burning tree to the left, else a burnt one
        for m in LEFT_MOVES[proposal]:
            if obs.at_offset(*DELTAS[m]) == wanted:
                chosen, turned_left = m, True
                break
        if turned_left:
            break
    dx, dy = DELTAS[proposal]
    if not turned_left and obs.at_offset(dx, dy) == HEALTHY:  # step 4: turn right
        healthy = sum(1 for a in (-1, 0, 1) for b in (-1, 0, 1)
                      if (a, b) != (0, 0) and obs.at_offset(dx + a, dy + b) == HEALTHY)
        if healthy >= 6:
            chosen = RIGHT_MOVE[proposal]
    if must_yield(obs):  # step 5: yield to the nearest agent
        cx, cy = DELTAS[chosen]
        if distance_squared((obs.p[0] + cx, obs.p[1] + cy), obs.nearest[1]) <= 1:
            chosen = STAY
    return chosen


# World option `bounds`: the frame an agent may move in (agent frame), None when unbounded.
def bounds_frame(bounds, side_w, side_h):
    if bounds in (None, "none"):
        return None
    if bounds == "rim":
        return 0, side_w + 1, 0, side_h + 1
    if bounds == "forest":
        return 1, side_w, 1, side_h
    raise ValueError(f"unknown bounds '{bounds}' (expected none, rim or forest)")


def allowed_mask(p, frame):
    """Bit m set when move m's target lies inside `frame` (every move when unbounded)."""
    if frame is None:
        return (1 << NUM_MOVES) - 1
    x0, x1, y0, y1 = frame
    mask = 0
    for m, (dx, dy) in enumerate(DELTAS):
        if x0 <= p[0] + dx <= x1 and y0 <= p[1] + dy <= y1:
            mask |= 1 << m
    return mask


def clamp_move(p, m, frame):
    """The move made allowed: its target clamped into `frame`, each component into [-1, 1]."""
    if frame is None:
        return m
    x0, x1, y0, y1 = frame
    dx, dy = DELTAS[m]
    tx = min(max(p[0] + dx, x0), x1)
    ty = min(max(p[1] + dy, y0), y1)
    mx = min(max(tx - p[0], -1), 1)
    my = min(max(ty - p[1], -1), 1)
    return (1 - my) * 3 + mx + 1


class Decision:
    __slots__ = ("move", "drop", "to_station")

    def __init__(self, move=STAY, drop=False, to_station=False):
        self.move, self.drop, self.to_station = move, drop, to_station


class AgentBrain:
    """An agent's onboard state: memory c, the tank and the interval memory (`treated`)."""

    def __init__(self, agent_id, capacity, refill, u_limit, frame):
        self.id, self.capacity, self.refill, self.u_limit = agent_id, capacity, refill, u_limit
        self.frame = frame
        self.tank = capacity
        self.memory = False
        self.parked = False        # never mode: empty for good
        self.legacy_empty = False  # legacy mode: tank hit 0, waiting at the station
        self.needs_refill = False  # station mode: waits for the refill
        self.treated = set()       # cells stood on since the model-update interval began

    def unlimited(self):
        return self.capacity == 0 or self.tank < 0

    def sense(self, obs, heard):
        """Memory c from the image, then (heard not None) the interval memory and obs.treated."""
        if not self.parked and not self.needs_refill and obs.centre() != HEALTHY:
            self.memory = True
        obs.memory = self.memory
        obs.tank = -1 if self.unlimited() else self.tank
        obs.capacity = self.capacity
        obs.treated = 0
        if heard is None:
            return
        if obs.tau % self.u_limit == 0:
            self.treated.clear()  # a model update came after the previous step
        else:
            # The positions after the previous step, which was in this interval; only cells
            # this agent can still reach in the interval.
            reach = self.u_limit + 1
            px, py = obs.p
            self.treated.add(obs.p)
            for bid, q in heard:
                if bid != self.id and max(abs(q[0] - px), abs(q[1] - py)) <= reach:
                    self.treated.add(q)
        for m, (dx, dy) in enumerate(DELTAS):
            if (obs.p[0] + dx, obs.p[1] + dy) in self.treated:
                obs.treated |= 1 << m

    def commit(self, obs, move):
        """The policy's move -> the step's decision: bounds, retardant, tank and refill."""
        if self.parked or self.needs_refill:
            return Decision()
        move = clamp_move(obs.p, move, self.frame)
        dec = Decision(move)
        if obs.at_offset(*DELTAS[move]) == ON_FIRE:
            dec.drop = True
            if self.capacity == 0:
                return dec
            if self.legacy_empty:
                # The reference code: a dump from an "empty" tank drives it negative for good.
                self.legacy_empty = False
                self.tank = -1
                return dec
            self.tank -= 1
            if self.tank == 0:
                dec.to_station = True
                self.memory = False
                if self.refill == "station":
                    self.needs_refill = True
                elif self.refill == "never":
                    self.parked = True
                else:
                    self.legacy_empty = True
        elif self.legacy_empty:
            dec.to_station = True  # put back at the station
            self.memory = False
        return dec

    def grant_refill(self):
        self.tank = self.capacity
        self.needs_refill = False
        self.memory = False


# ------------------------------------------------------------------------------------------------
# MADQN (runtime/core/learning/{model_file,mlp,features,madqn_policy}.cc).
# ------------------------------------------------------------------------------------------------

MODEL_MAGIC = b"FFMADQN\x1a"
LAYOUT_PAPER, LAYOUT_EXTENDED, LAYOUT_EXTENDED_TANK = 1, 2, 3
RULE_ARGMAX, RULE_TANK_ECONOMY, RULE_BEACON_ECONOMY, RULE_FIRE_FIRST = 0, 1, 2, 3
ALL_MOVES = (1 << NUM_MOVES) - 1


def feature_size(layout, h=3, w=3):
    return {LAYOUT_PAPER: h * w + 5, LAYOUT_EXTENDED: 2 * h * w + 17,
            LAYOUT_EXTENDED_TANK: 2 * h * w + 19}[layout]


def fnv1a64(data):
    h = 0xCBF29CE484222325
    for byte in data:
        h = ((h ^ byte) * 0x100000001B3) & _MASK64
    return h


class QModel:
    """A trained Q-network (.ffm, docs/model_format.md): layout, camera, rule and float32 layers.

    weights[l] is W_l (n_{l+1} x n_l), biases[l] is b_l (n_{l+1} x 1), both float32.
    """

    def __init__(self, path):
        with open(path, "rb") as f:
            data = f.read()
        name = path

        def fail(why):
            raise ValueError(f"model file {name}: {why}")

        pos = 0

        def take(fmt, what):
            nonlocal pos
            size = struct.calcsize(fmt)
            if pos + size > len(data):
                fail(f"truncated ({len(data)} bytes) while reading {what} at byte {pos}")
            values = struct.unpack_from(fmt, data, pos)
            pos += size
            return values

        if len(data) < 8 or data[:8] != MODEL_MAGIC:
            fail("not a firefleet model (bad magic number)")
        pos = 8
        (version,) = take("<I", "the version")
        if not 1 <= version <= 3:
            fail(f"format version {version} is not supported (this script reads versions 1 to 3)")
        layout, features, cam_h, cam_w, actions, activation = take("<6I", "the header")
        rule = take("<I", "the action rule")[0] if version >= 2 else RULE_ARGMAX
        (num_sizes,) = take("<I", "the layer count")
        if not 2 <= num_sizes <= 17:
            fail(f"bad layer count {num_sizes}")
        sizes = list(take(f"<{num_sizes}I", "the layer sizes"))
        if any(not 1 <= s <= 65536 for s in sizes):
            fail(f"bad layer sizes {sizes}")
        (num_params,) = take("<Q", "the parameter count")
        (notes_size,) = take("<I", "the notes length")
        if notes_size > 65536:
            fail(f"notes length {notes_size} exceeds 65536")
        expected = pos + notes_size + 4 * num_params + 8
        if len(data) < expected:
            fail(f"truncated ({len(data)} bytes, the header announces {expected})")
        if len(data) != expected:
            fail(f"{len(data) - expected} unexpected bytes after the checksum")
        (stored,) = struct.unpack_from("<Q", data, expected - 8)
        if stored != fnv1a64(data[:expected - 8]):
            fail("checksum mismatch (the file is corrupted)")
        if layout not in (LAYOUT_PAPER, LAYOUT_EXTENDED, LAYOUT_EXTENDED_TANK):
            fail(f"unknown feature layout id {layout}")
        if (cam_h, cam_w) != (3, 3):
            fail(f"camera {cam_h} x {cam_w}: this script flies the 3 x 3 camera only")
        if features != feature_size(layout) or sizes[0] != features:
            fail(f"feature size {features} / network input {sizes[0]} does not match layout "
                 f"{layout} ({feature_size(layout)})")
        if actions != NUM_MOVES or sizes[-1] != NUM_MOVES:
            fail(f"network has {sizes[-1]} outputs for {actions} actions, expected 9")
        if activation != 1:
            fail(f"unknown activation id {activation}")
        if rule > RULE_FIRE_FIRST:
            fail(f"unknown action rule id {rule}")
        if (rule >= RULE_BEACON_ECONOMY) != (version == 3):
            fail(f"action rule id {rule} does not belong in format version {version}")
        need = sum(sizes[l + 1] * (sizes[l] + 1) for l in range(num_sizes - 1))
        if need != num_params:
            fail(f"{num_params} parameters stored, the architecture needs {need}")
        params = np.frombuffer(data, dtype="<f4", count=num_params, offset=pos + notes_size)
        if not np.all(np.isfinite(params)):
            fail("non-finite weight")
        self.layout, self.rule, self.sizes = layout, rule, sizes
        self.weights, self.biases = [], []
        offset = 0
        for l in range(num_sizes - 1):
            n_in, n_out = sizes[l], sizes[l + 1]
            w = params[offset:offset + n_in * n_out].reshape(n_in, n_out).T  # column-major
            offset += n_in * n_out
            b = params[offset:offset + n_out].reshape(n_out, 1)
            offset += n_out
            self.weights.append(np.ascontiguousarray(w, dtype=np.float32))
            self.biases.append(b.astype(np.float32))

    def forward(self, x):
        """Q-values (9 x batch, float32) of the features x (n_0 x batch, float32)."""
        a = x
        last = len(self.weights) - 1
        for l, (w, b) in enumerate(zip(self.weights, self.biases)):
            a = w @ a + b
            if l < last:
                np.maximum(a, np.float32(0.0), out=a)
        return a


def write_features(layout, obs, out):
    """The feature vector of `obs` into `out` (a float32 array of feature_size(layout))."""
    img = obs.image
    vx, vy = rotation_vector(obs.p, obs.q_fire)
    e = 1.0 if must_yield(obs) else 0.0
    wx = wy = 0.0
    if obs.nearest is not None:
        np_ = obs.nearest[1]
        wx, wy = unit(obs.p[0] - np_[0], obs.p[1] - np_[1])
    if layout == LAYOUT_PAPER:
        out[:9] = img
        out[9:14] = (vx, vy, e, wx, wy)
        return
    out[:9] = [1.0 if s == ON_FIRE else 0.0 for s in img]
    out[9:18] = [1.0 if s == BURNT else 0.0 for s in img]
    djx = djy = 0.0
    if obs.nearest is not None:
        np_ = obs.nearest[1]
        djx = min(max((np_[0] - obs.p[0]) / 2.0, -1.0), 1.0)  # exact in float32
        djy = min(max((np_[1] - obs.p[1]) / 2.0, -1.0), 1.0)
    dqx, dqy = obs.p[0] - obs.q_fire[0], obs.p[1] - obs.q_fire[1]
    r = math.sqrt(dqx * dqx + dqy * dqy) / 25.0
    out[18:26] = (vx, vy, e, wx, wy, djx, djy, r)
    out[26:35] = 0.0
    out[26 + heuristic_move(obs)] = 1.0
    if layout == LAYOUT_EXTENDED_TANK:
        limited = obs.capacity > 0 and obs.tank >= 0
        out[35] = 1.0 if limited else 0.0
        out[36] = (np.float32(obs.tank) / np.float32(obs.capacity)) if limited else 1.0


def _finite(obs):
    return obs.capacity > 0 and obs.tank >= 0


def _target_burns(obs, m):
    return obs.at_offset(*DELTAS[m]) == ON_FIRE


def _excluded(obs, treated):
    """Moves onto a burning tree excluded by `treated(m, gap)` or by the finite-tank yield."""
    excluded = 0
    for m in range(NUM_MOVES):
        if not _target_burns(obs, m):
            continue
        gap = -1
        if obs.nearest is not None:
            dx, dy = DELTAS[m]
            q = obs.nearest[1]
            gap = max(abs(q[0] - obs.p[0] - dx), abs(q[1] - obs.p[1] - dy))
        yield_ = _finite(obs) and 0 <= gap <= 1 and must_yield(obs)
        if treated(m, gap) or yield_:
            excluded |= 1 << m
    return excluded


def tank_economy_allows(obs):
    if not _finite(obs):
        return ALL_MOVES
    return ALL_MOVES & ~_excluded(obs, lambda m, gap: m == STAY or gap == 0)


def beacon_economy_allows(obs):
    return ALL_MOVES & ~_excluded(obs, lambda m, gap: (obs.treated >> m) & 1 != 0)


def fire_first_allows(obs):
    return ALL_MOVES & ~_excluded(
        obs, lambda m, gap: (obs.treated >> m) & 1 != 0 or (0 <= gap <= 1 and must_yield(obs)))


def _argmax(q):
    best = 0
    for i in range(1, NUM_MOVES):
        if q[i] > q[best]:
            best = i
    return best


def _best_of(q, mask):
    """The best of q over the moves in mask (ties to the lower index), -1 for an empty mask."""
    best = -1
    for m in range(NUM_MOVES):
        if (mask >> m) & 1 and (best < 0 or q[m] > q[best]):
            best = m
    return best


def choose_move(rule, obs, q):
    """The move `rule` takes given the Q-values q (9 floats; madqn_policy.cc ChooseMove)."""
    argmax = _argmax(q)
    if rule == RULE_ARGMAX:
        return argmax
    if rule == RULE_TANK_ECONOMY:
        best = _best_of(q, tank_economy_allows(obs))
        return best if best >= 0 else argmax
    allowed = fire_first_allows(obs) if rule == RULE_FIRE_FIRST else beacon_economy_allows(obs)
    burning = 0
    for m in range(NUM_MOVES):
        if _target_burns(obs, m):
            burning |= 1 << m
    if rule == RULE_FIRE_FIRST:
        fire = _best_of(q, allowed & burning)
        if fire >= 0:
            return fire
    if (allowed >> argmax) & 1:
        return argmax
    best = _best_of(q, allowed & burning)
    if best < 0:
        best = _best_of(q, allowed)
    return best if best >= 0 else argmax


class HeuristicPolicy:
    needs_interval_memory = False

    def act(self, obs_list):
        return [heuristic_move(o) for o in obs_list]


class MadqnPolicy:
    """Greedy moves of the shared Q-network: one batched float32 forward pass per step."""

    def __init__(self, model):
        self.model = model
        self.needs_interval_memory = model.rule in (RULE_BEACON_ECONOMY, RULE_FIRE_FIRST)
        self.size = feature_size(model.layout)

    def act(self, obs_list):
        x = np.zeros((self.size, len(obs_list)), dtype=np.float32)
        column = np.zeros(self.size, dtype=np.float32)
        for i, o in enumerate(obs_list):
            write_features(self.model.layout, o, column)
            x[:, i] = column
        q = self.model.forward(x)
        moves = []
        for i, o in enumerate(obs_list):
            qi = [float(v) for v in q[:, i]]
            for m in range(NUM_MOVES):  # the bounds: moves that leave the frame never win
                if not (o.allowed >> m) & 1:
                    qi[m] = -math.inf
            moves.append(choose_move(self.model.rule, o, qi))
        return moves


# ------------------------------------------------------------------------------------------------
# The world and the in-process episode (runtime/core/{world,simulator}.cc).
# ------------------------------------------------------------------------------------------------

T_MAX = 100000  # hard safety cap on model updates (WorldConfig::t_max)


class Simulation:
    """World + one AgentBrain per agent, stepped as firefleet's Simulation (Sense/Commit/Apply)."""

    def __init__(self, world, seed, starts=None):
        side = int(world["forest"])
        self.height = self.width = side
        self.seed = seed
        self.u_limit = int(world["u_limit"])
        self.t_limit = int(world.get("t_limit", 0))
        self.agents = int(world["agents"])
        self.station = tuple(world.get("station", (5, 5)))
        self.rng = Rng(seed)
        fire = centred_block(side, side, int(world["fires"]))
        self.forest = Forest(side, side, float(world["p_spread"]), float(world["beta"]),
                             float(world["delta_beta"]), fire)
        pts = [cell_to_agent(side, r, c) for r, c in fire]
        self.q_fire = (sum(p[0] for p in pts) / len(pts), sum(p[1] for p in pts) / len(pts))
        mode = world.get("starts", "reference")
        self.poses = []
        for _ in range(self.agents):
            if mode == "uniform":
                x = 1 + self.rng.uniform_int(side)
                y = 1 + self.rng.uniform_int(side)
            elif mode == "reference":
                x = (8, 24, 40)[self.rng.uniform_int(3)]
                x += self.rng.uniform_int(17) - 8
                y = (8, 24, 40)[self.rng.uniform_int(3)]
                y += self.rng.uniform_int(17) - 8
            else:  # a file of start cells: the experiment's list
                if starts is None:
                    raise ValueError(f"starts '{mode}' needs the experiment's start list")
                x, y = starts[len(self.poses)]
            self.poses.append((x, y))
        self.frame = bounds_frame(world.get("bounds", "none"), side, side)
        self.brains = [AgentBrain(k, int(world.get("capacity", 0)),
                                  world.get("refill", "station"), self.u_limit, self.frame)
                       for k in range(self.agents)]
        self.tau = 0
        self.drops = 0
        self.obs = []
        self.decisions = []

    def done(self):
        f = self.forest
        return (not f.burning or (self.t_limit > 0 and f.t >= self.t_limit) or f.t >= T_MAX)

    def sense(self, interval_memory):
        """Every agent's observation of this step (camera, alert, nearest beacon, memories)."""
        beacons = list(enumerate(self.poses))
        memory_step = interval_memory and self.tau % self.u_limit != 0
        self.obs = []
        for k, p in enumerate(self.poses):
            o = Observation()
            o.id, o.p, o.q_fire, o.tau = k, p, self.q_fire, self.tau
            o.image = take_image(self.forest, p)
            best = None
            for j, q in beacons:  # nearest other agent: least distance, then lower id
                if j != k:
                    d2 = distance_squared(p, q)
                    if best is None or d2 < best[0]:
                        best = (d2, j, q)
            o.nearest = None if best is None else (best[1], best[2])
            o.allowed = allowed_mask(p, self.frame)
            heard = beacons if interval_memory else None
            self.brains[k].sense(o, heard)
            if interval_memory and not memory_step:
                pass  # the brain cleared its memory at the interval's start
            self.obs.append(o)
        return self.obs

    def choose(self, policy):
        """The approach rule while c is false, the policy once c is true (MoveChooser)."""
        moves = [None] * len(self.obs)
        active = [k for k, o in enumerate(self.obs) if o.memory]
        for k, o in enumerate(self.obs):
            if not o.memory:
                moves[k] = approach_move(o.p, o.q_fire)
        if active:
            for k, m in zip(active, policy.act([self.obs[k] for k in active])):
                moves[k] = m
        return moves

    def commit(self, moves):
        self.decisions = [b.commit(o, m) for b, o, m in zip(self.brains, self.obs, moves)]
        return self.decisions

    def target(self, k):
        """Where agent k is commanded to: the station, or its pose plus the move."""
        d = self.decisions[k]
        if d.to_station:
            return self.station
        dx, dy = DELTAS[d.move]
        return self.poses[k][0] + dx, self.poses[k][1] + dy

    def apply(self, final_cells=None):
        """Moves the world one step (World::Step, tracked when final_cells is given)."""
        h = self.height
        for k, d in enumerate(self.decisions):
            dx, dy = DELTAS[d.move]
            moved = (self.poses[k][0] + dx, self.poses[k][1] + dy)
            if final_cells is None:
                self.poses[k] = moved
                if d.drop:
                    self.drops += self.forest.drop_retardant(*agent_to_cell(h, moved))
                if d.to_station:
                    self.poses[k] = self.station
            else:
                if d.drop and tuple(final_cells[k]) == self.target(k):
                    self.drops += self.forest.drop_retardant(*agent_to_cell(h, moved))
                self.poses[k] = tuple(final_cells[k])
        self.tau += 1
        if self.tau % self.u_limit == 0:
            self.forest.update(self.rng)
        for b in self.brains:  # the in-process station grants every refill at once
            if b.needs_refill:
                b.grant_refill()

    def result(self):
        f = self.forest
        frac = f.healthy / (f.height * f.width)
        outcome = "loss" if frac <= 0.2 else ("limited" if frac <= 0.8 else "win")
        on_fire = len(f.burning)
        return {"forest_digest": f.digest(), "seed": self.seed, "f": frac, "outcome": outcome,
                "healthy": f.healthy, "on_fire": on_fire,
                "burnt": f.height * f.width - f.healthy - on_fire, "t_final": f.t,
                "tau_final": self.tau, "drops": self.drops}


def make_policy(policy, model_path):
    if policy == "heuristic":
        return HeuristicPolicy()
    if policy == "madqn":
        return MadqnPolicy(QModel(model_path))
    raise ValueError(f"unknown policy '{policy}' (expected heuristic or madqn)")


def run_lattice_episode(world, seed, policy, starts=None):
    """The untracked episode (RunEpisode): the result dict of the final world."""
    sim = Simulation(world, seed, starts)
    while not sim.done():
        if sim.agents == 0:
            sim.decisions = []
            sim.apply()
            continue
        sim.sense(policy.needs_interval_memory)
        sim.commit(sim.choose(policy))
        sim.apply()
    return sim.result()
