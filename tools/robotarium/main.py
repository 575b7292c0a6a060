"""firefleet's hardware experiment as a self-contained Robotarium script (issue 20, part 4).

`firefleet robotarium export --out DIR [world options] --policy P [--model F] --seed S` writes
this file into DIR beside `experiment.json` (and, for madqn, `model.ffm`); then

    cd DIR && PYTHONPATH=<robotarium_python_simulator> python3 main.py

replays the episode of `firefleet sim` with the same options inside an unmodified
`rps.robotarium.Robotarium`: the lattice forest, the agents' brains (approach rule, heuristic or
the MADQN network: float32 weights, float64 sums), the slot rule, the unicycle controller and the barrier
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

Options: --no-figure (no window), --fast (do not throttle to real time), --experiment FILE,
--rps-seed N. The defaults (a figure, real time) are what the Robotarium runs.

rps's simulator draws the robots' charger poses and its deadlock waypoints from Python's `random`
and numpy's global generator, unseeded. The script seeds both (with the experiment's seed, or
--rps-seed N) before it constructs the Robotarium, so a simulated run is reproducible. rps's
initialisation can leave two robots creeping head-on against each other's barrier for ever (about
one start in a few hundred); if a simulated run never gets past "Initializing", try another
--rps-seed. (`python3 -m firefleet.robotarium` detects that stall and retries by itself.)
"""

import argparse
import itertools
import json
import math
import os
import random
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
    """A trained Q-network (.ffm, docs/model_format.md): layout, camera, rule and its layers.

    weights[l] is W_l (n_{l+1} x n_l), biases[l] is b_l (n_{l+1} x 1): the file's float32
    values, held as float64 (exactly). The forward pass accumulates in float64 (see forward).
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
            self.weights.append(np.ascontiguousarray(w, dtype=np.float64))
            self.biases.append(b.astype(np.float64))

    def forward(self, x):
        """Q-values (9 x batch, float64) of the features x (n_0 x batch, float32 values).

        The C++ runs Eigen's float32 products; numpy's float32 products sum in another order,
        and the two disagree on near-ties (measured: default model, 10 agents, seed 51: a top-2
        gap of 5.3e-6 flipped, one digest in 100 differed). The network's exact value (float64
        over the same float32 weights and features) carries only Eigen's own rounding error:
        seeds 0-199 of the default model (unlimited and capacity 10) and of the robotarium model
        in the hardware configuration gave sim's digest every time, seed 51 included.
        """
        a = x.astype(np.float64)
        last = len(self.weights) - 1
        for l, (w, b) in enumerate(zip(self.weights, self.biases)):
            a = w @ a + b
            if l < last:
                np.maximum(a, 0.0, out=a)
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
    """Greedy moves of the shared Q-network: one batched forward pass per step (float64 sums)."""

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


# ------------------------------------------------------------------------------------------------
# The arena: the lattice on the floor, in metres (runtime/core/robots/arena.cc).
# ------------------------------------------------------------------------------------------------

SLOT_SLACK_M = 0.003  # how far inside the arrival square a sub-cell slot sits
WALL_SLACK_M = 0.005  # goal clearance from the walls beyond body radius + collision offset

# The arena keys of deploy/arenas/robotarium.ini and their preset values.
ARENA_DEFAULTS = {
    "arena.x_min": -1.6, "arena.x_max": 1.6, "arena.y_min": -1.0, "arena.y_max": 1.0,
    "lattice.cell_size": 1.0 / 6.0, "lattice.centred": True, "lattice.origin_x": 0.0,
    "lattice.origin_y": 0.0, "lattice.rotation_deg": 0.0,
    "vehicle.diameter": 0.11, "vehicle.max_linear": 0.2, "vehicle.max_angular": 3.6,
    "vehicle.control_period": 0.033, "vehicle.wheel_radius": 0.016, "vehicle.base_length": 0.11,
    "safety.collision_diameter": 0.135, "safety.collision_offset": 0.025,
    "safety.safety_distance": 0.14, "safety.barrier_gain": 10.0,
    "arrival.margin": 0.01, "arrival.timeout": 30.0,
}


class Arena:
    """Floor bounds, lattice placement, vehicle limits and safety distances (metres, s, rad)."""

    def __init__(self, keys, side):
        unknown = sorted(set(keys) - set(ARENA_DEFAULTS))
        if unknown:
            raise ValueError(f"experiment.json arena: unknown key {unknown[0]}")
        a = dict(ARENA_DEFAULTS, **keys)
        self.side = side
        self.x_min, self.x_max = float(a["arena.x_min"]), float(a["arena.x_max"])
        self.y_min, self.y_max = float(a["arena.y_min"]), float(a["arena.y_max"])
        self.cell = float(a["lattice.cell_size"])
        self.rotation = math.radians(float(a["lattice.rotation_deg"]))
        self.cos, self.sin = math.cos(self.rotation), math.sin(self.rotation)
        self.diameter = float(a["vehicle.diameter"])
        self.max_linear = float(a["vehicle.max_linear"])
        self.max_angular = float(a["vehicle.max_angular"])
        self.period = float(a["vehicle.control_period"])
        self.wheel_radius = float(a["vehicle.wheel_radius"])
        self.base_length = float(a["vehicle.base_length"])
        self.collision_diameter = float(a["safety.collision_diameter"])
        self.offset = float(a["safety.collision_offset"])
        self.safety_distance = float(a["safety.safety_distance"])
        self.gain = float(a["safety.barrier_gain"])
        self.margin = float(a["arrival.margin"])
        self.timeout = float(a["arrival.timeout"])
        if a["lattice.centred"]:
            half = (side + 1) * self.cell / 2  # the frame's centre, agent-frame metres
            rx, ry = self.rotate(half, half)
            self.origin = ((self.x_min + self.x_max) / 2 - rx, (self.y_min + self.y_max) / 2 - ry)
        else:
            self.origin = (float(a["lattice.origin_x"]), float(a["lattice.origin_y"]))
        if self.offset <= 0:
            raise ValueError("the unicycle controller needs safety.collision_offset > 0")

    def rotate(self, x, y):
        """R(rotation) (x, y)."""
        return self.cos * x - self.sin * y, self.sin * x + self.cos * y

    def unrotate(self, x, y):
        return self.cos * x + self.sin * y, -self.sin * x + self.cos * y

    def cell_centre(self, c):
        """Metres of agent-frame cell c's centre."""
        rx, ry = self.rotate(c[0] * self.cell, c[1] * self.cell)
        return self.origin[0] + rx, self.origin[1] + ry

    def cell_of(self, p):
        """The agent-frame cell whose square contains p (metres); rounds half away from zero."""
        qx, qy = self.unrotate(p[0] - self.origin[0], p[1] - self.origin[1])
        return _lround(qx / self.cell), _lround(qy / self.cell)

    def arrived(self, p, c):
        """True when p lies inside cell c's square shrunk by the arrival margin."""
        cx, cy = self.cell_centre(c)
        qx, qy = self.unrotate(p[0] - cx, p[1] - cy)
        half = self.cell / 2 - self.margin
        return abs(qx) <= half and abs(qy) <= half

    def cell_inside(self, c):
        """True when a robot centred in cell c stays inside the bounds (by its radius)."""
        x, y = self.cell_centre(c)
        r = self.diameter / 2
        return x - r >= self.x_min and x + r <= self.x_max and y - r >= self.y_min and \
            y + r <= self.y_max

    def slot_offset(self):
        return self.cell / 2 - self.margin - SLOT_SLACK_M

    def wall_clearance(self):
        return self.diameter / 2 + self.offset

    def clamp_inside(self, p):
        """The nearest point whose distance from every wall is at least the goal clearance."""
        m = self.wall_clearance() + WALL_SLACK_M
        return (min(max(p[0], self.x_min + m), self.x_max - m),
                min(max(p[1], self.y_min + m), self.y_max - m))


def _lround(v):
    return int(math.floor(v + 0.5)) if v >= 0 else -int(math.floor(-v + 0.5))


# ------------------------------------------------------------------------------------------------
# Where each robot parks and the deadlock fallback (runtime/core/robots/fleet.cc).
# ------------------------------------------------------------------------------------------------

SLOT_RELAX_ITERATIONS = 30
ROOM_RADIUS_M = 0.3
SEQUENCE_AFTER_S = 4.5
TURN_S = 8.0
WAIT_RADIUS_M = 0.35
_TAN15 = 0.26794919243112270


def _triangle(sx, sy):
    return [(sx, sy), (-sx, sy * (1 - 2 * _TAN15)), (sx * (1 - 2 * _TAN15), -sy)]


# Slot sets in cell axes, in units of the slot offset (the slot box is [-1, 1]^2).
PAIRS = [[(1, 1), (-1, -1)], [(-1, 1), (1, -1)]]
TRIPLES = [_triangle(-1, -1), _triangle(1, -1), _triangle(1, 1), _triangle(-1, 1)]
QUADS = [[(1, 1), (-1, 1), (-1, -1), (1, -1)]]


class Peer:
    """What a robot hears of another: id, pose, commanded cell and where it stood (`from`)."""

    __slots__ = ("id", "pose", "goal_cell", "origin")

    def __init__(self, pid, pose, goal_cell, origin):
        self.id, self.pose, self.goal_cell, self.origin = pid, pose, tuple(goal_cell), origin


def _slot(arena, centre, u):
    a = arena.slot_offset()
    rx, ry = arena.rotate(a * u[0], a * u[1])
    return arena.clamp_inside((centre[0] + rx, centre[1] + ry))


def _neighbour_clearance(arena, cell, slot_set, goals):
    """Smallest distance of a slot of the set to the centre of a neighbouring goal cell."""
    centre = arena.cell_centre(cell)
    score = 1e9
    for u in slot_set:
        q = _slot(arena, centre, u)
        for g in goals:
            gc = g["cell"]
            if gc == cell or abs(gc[0] - cell[0]) > 1 or abs(gc[1] - cell[1]) > 1:
                continue
            c = arena.cell_centre(gc)
            score = min(score, math.hypot(q[0] - c[0], q[1] - c[1]))
    return score


def _initial_slots(arena, cell, members, goals):
    """First guess of the goals of the robots commanded into `cell` (fleet.cc InitialSlots)."""
    centre = arena.cell_centre(cell)
    n = len(members)
    if n == 1:
        goals[members[0]]["p"] = arena.clamp_inside(centre)
        return
    sets = PAIRS if n == 2 else (TRIPLES if n == 3 else QUADS)
    directed = n <= 4
    best, best_order, best_cost, best_clearance = sets[0], list(range(4)), 1e18, -1.0
    for slot_set in sets:
        clearance = _neighbour_clearance(arena, cell, slot_set, goals)
        if not directed:
            if clearance > best_clearance:
                best_clearance, best = clearance, slot_set
            continue
        for order in itertools.permutations(range(n)):  # std::next_permutation's order
            cost = 0.0
            for i in range(n):
                q = _slot(arena, centre, slot_set[order[i]])
                f = goals[members[i]]["from"]
                cost += math.hypot(q[0] - f[0], q[1] - f[1])
            if n == 2:
                better = clearance > best_clearance + 1e-9 or (
                    clearance > best_clearance - 1e-9 and cost < best_cost - 1e-9)
            else:
                better = cost < best_cost - 1e-9 or (
                    cost < best_cost + 1e-9 and clearance > best_clearance + 1e-9)
            if better:
                best_cost, best_clearance, best, best_order = cost, clearance, slot_set, order
    for i in range(n):
        slot = best_order[i] if directed else i % len(best)
        goals[members[i]]["p"] = _slot(arena, centre, best[slot])


def _clamp_to_slot_box(arena, cell, p):
    centre = arena.cell_centre(cell)
    h = arena.slot_offset()
    u, v = arena.unrotate(p[0] - centre[0], p[1] - centre[1])
    u, v = min(max(u, -h), h), min(max(v, -h), h)
    rx, ry = arena.rotate(u, v)
    return arena.clamp_inside((centre[0] + rx, centre[1] + ry))


def slot_goals(arena, peers):
    """Every robot's goal point in its commanded cell (SlotGoal for every id at once).

    `peers` holds every robot (its `origin` is where it stood when commanded). Alone: the cell
    centre; shared: the slot set and assignment of least summed travel; then 30 Jacobi rounds
    push goals of different cells apart. Returns {id: (x, y)}.
    """
    goals = [{"id": p.id, "cell": p.goal_cell, "p": None, "from": p.origin}
             for p in sorted(peers, key=lambda p: p.id)]
    done = [False] * len(goals)
    for i, g in enumerate(goals):
        if done[i]:
            continue
        members = [j for j in range(i, len(goals)) if goals[j]["cell"] == g["cell"]]
        for j in members:
            done[j] = True
        _initial_slots(arena, g["cell"], members, goals)
    spacing = arena.safety_distance + 2 * arena.offset + SLOT_SLACK_M
    reach = 2.5 * arena.cell
    initial = [g["p"] for g in goals]
    for _ in range(SLOT_RELAX_ITERATIONS):
        moved = False
        push = [[0.0, 0.0] for _ in goals]
        for i in range(len(goals)):
            for j in range(i + 1, len(goals)):
                dx = goals[i]["p"][0] - goals[j]["p"][0]
                dy = goals[i]["p"][1] - goals[j]["p"][1]
                d = math.hypot(dx, dy)
                if goals[i]["cell"] == goals[j]["cell"]:
                    want = math.hypot(initial[i][0] - initial[j][0], initial[i][1] - initial[j][1])
                else:
                    want = spacing
                if d >= want - 1e-12 or d > reach or d < 1e-12:
                    continue
                k = (want - d) / 2 / d
                push[i][0] += k * dx
                push[i][1] += k * dy
                push[j][0] -= k * dx
                push[j][1] -= k * dy
                moved = True
        if not moved:
            break
        for i, g in enumerate(goals):
            g["p"] = _clamp_to_slot_box(arena, g["cell"], (g["p"][0] + push[i][0],
                                                           g["p"][1] + push[i][1]))
    return {g["id"]: g["p"] for g in goals}


def slot_heading(arena, cell, slot):
    """Parking heading: facing away from the cell's centre, pi/2 at the centre."""
    c = arena.cell_centre(cell)
    if math.hypot(slot[0] - c[0], slot[1] - c[1]) < 0.01:
        return math.pi / 2
    return math.atan2(slot[1] - c[1], slot[0] - c[0])


def room_goal(arena, cell, slot, me, self_id, peers):
    """An arrived robot's goal while it makes room for the robots in `peers` (RoomGoal)."""
    if not arena.arrived(me, cell):
        return slot
    gx, gy = slot
    for p in peers:
        if p.id == self_id or p.goal_cell == cell:
            continue
        if arena.arrived(p.pose, p.goal_cell):
            continue
        dx, dy = me[0] - p.pose[0], me[1] - p.pose[1]
        d = math.hypot(dx, dy)
        if d >= ROOM_RADIUS_M or d < 1e-9:
            continue
        gx += dx / d * (ROOM_RADIUS_M - d)
        gy += dy / d * (ROOM_RADIUS_M - d)
    return _clamp_to_slot_box(arena, cell, (gx, gy))


def step_goal(arena, cell, slot, me, self_id, peers, t):
    """The goal point at t seconds into a lattice step: the slot, or the deadlock fallback."""
    if t < SEQUENCE_AFTER_S:
        return slot
    out = []  # (id, peer or None) of the robots still out that can arrive
    self_out = not arena.arrived(me, cell)
    if self_out and arena.cell_inside(cell):
        out.append((self_id, None))
    for p in peers:
        if p.id == self_id or len(out) == 64:
            continue
        if arena.arrived(p.pose, p.goal_cell) or not arena.cell_inside(p.goal_cell):
            continue
        out.append((p.id, p))
    if not out:
        return slot
    out.sort(key=lambda e: e[0])
    turn = int((t - SEQUENCE_AFTER_S) / TURN_S) % len(out)
    if out[turn][0] == self_id:
        return slot
    mover = out[turn][1]
    walled_in = cell != mover.goal_cell and arena.cell_of(mover.pose) == cell
    if not self_out and not walled_in:
        return room_goal(arena, cell, slot, me, self_id, [mover])
    dx, dy = me[0] - mover.pose[0], me[1] - mover.pose[1]
    d = math.hypot(dx, dy)
    gx, gy = me[0], me[1]
    if 1e-9 < d < WAIT_RADIUS_M:
        gx += dx / d * (WAIT_RADIUS_M - d)
        gy += dy / d * (WAIT_RADIUS_M - d)
    return arena.clamp_inside((gx, gy))


# ------------------------------------------------------------------------------------------------
# The unicycle controller and the barrier certificate (runtime/core/robots/{vehicle,qp}.cc).
# ------------------------------------------------------------------------------------------------

GO_TO_GAIN = 4.0      # u_nom = gain (goal - centre), capped at max_linear
ALIGN_RADIUS_M = 0.05  # within this of the goal the parking controller runs
PARK_RHO, PARK_ALPHA, PARK_BETA = 3.0, 8.0, -2.0
QP_TOLERANCE = 1e-9


def solve_qp2(u_nom, constraints):
    """min |u - u_nom|^2 s.t. a . u >= b for every (a, b): exact enumeration of active sets.

    Returns (u, feasible); u = (0, 0) when no candidate is feasible (stop).
    """
    tol = [QP_TOLERANCE * max(1.0, math.hypot(a[0], a[1])) for a, _ in constraints]

    def feasible(u):
        for (a, b), t in zip(constraints, tol):
            if a[0] * u[0] + a[1] * u[1] < b - t:
                return False
        return True

    if feasible(u_nom):
        return u_nom, True
    best, best_cost = None, math.inf

    def consider(u):
        nonlocal best, best_cost
        cost = (u[0] - u_nom[0]) ** 2 + (u[1] - u_nom[1]) ** 2
        if cost < best_cost and feasible(u):
            best, best_cost = u, cost

    for a, b in constraints:  # one active constraint: project u_nom on its line
        n2 = a[0] * a[0] + a[1] * a[1]
        if n2 == 0.0:
            continue
        k = (b - (a[0] * u_nom[0] + a[1] * u_nom[1])) / n2
        consider((u_nom[0] + k * a[0], u_nom[1] + k * a[1]))
    m = len(constraints)
    for i in range(m):  # two active constraints: the lines' intersection
        (a1, b1) = constraints[i]
        n1 = math.hypot(a1[0], a1[1])
        for j in range(i + 1, m):
            (a2, b2) = constraints[j]
            det = a1[0] * a2[1] - a1[1] * a2[0]
            if abs(det) <= 1e-12 * n1 * math.hypot(a2[0], a2[1]):
                continue
            consider(((b1 * a2[1] - b2 * a1[1]) / det, (a1[0] * b2 - a2[0] * b1) / det))
    if best is None:
        return (0.0, 0.0), False
    return best, True


class SafetyFilter:
    """Decentralised barrier certificate of one robot plus the right-hand rule (vehicle.cc)."""

    def __init__(self, arena):
        self.arena = arena
        self.infeasible = 0

    def filter(self, u_nom, p_self, peer_points):
        a = self.arena
        gamma, ds2, c = a.gain, a.safety_distance ** 2, a.wall_clearance()
        cons = []
        for q in peer_points:  # half the responsibility: 2 d . u >= -gamma / 2 h
            dx, dy = p_self[0] - q[0], p_self[1] - q[1]
            cons.append(((2.0 * dx, 2.0 * dy), -gamma / 2.0 * (dx * dx + dy * dy - ds2)))
        cons.append(((1.0, 0.0), -gamma * (p_self[0] - (a.x_min + c))))
        cons.append(((-1.0, 0.0), -gamma * ((a.x_max - c) - p_self[0])))
        cons.append(((0.0, 1.0), -gamma * (p_self[1] - (a.y_min + c))))
        cons.append(((0.0, -1.0), -gamma * ((a.y_max - c) - p_self[1])))
        u = self._solve(u_nom, cons)
        norm_nom = math.hypot(*u_nom)
        wanted = 0.5 * norm_nom
        if math.hypot(*u) >= wanted or norm_nom < 1e-6:
            return u
        best = u
        for k in range(1, 5):  # right-hand rule: turn clockwise by 20 degrees at a time
            ang = -k * 20.0 * math.pi / 180.0
            turned = (math.cos(ang) * u_nom[0] - math.sin(ang) * u_nom[1],
                      math.sin(ang) * u_nom[0] + math.cos(ang) * u_nom[1])
            v = self._solve(turned, cons)
            if math.hypot(*v) >= wanted:
                return v
            if math.hypot(*v) > math.hypot(*best):
                best = v
        return best

    def _solve(self, u_nom, cons):
        u, ok = solve_qp2(u_nom, cons)
        if not ok:
            self.infeasible += 1
        return u


def si_to_unicycle(u, theta, offset):
    """(v, omega) that moves the point `offset` ahead of the centre with velocity u."""
    c, s = math.cos(theta), math.sin(theta)
    return c * u[0] + s * u[1], (-s * u[0] + c * u[1]) / offset


def scale_to_limits(v, omega, arena):
    """(v, omega) scaled by one factor into |v|, |omega| and both wheel-speed limits."""
    wheel = (abs(v) + abs(omega) * arena.base_length / 2) / arena.wheel_radius
    max_wheel = arena.max_linear / arena.wheel_radius
    scale = max(1.0, abs(v) / arena.max_linear, abs(omega) / arena.max_angular,
                wheel / (max_wheel * (1 - 1e-6)))
    return v / scale, omega / scale


def control_point(pose, l):
    return pose[0] + l * math.cos(pose[2]), pose[1] + l * math.sin(pose[2])


def park_velocity(me, to_goal, l, park_heading):
    """Polar pose controller near the goal (Aicardi et al. 1995), forwards or backwards."""
    rho = math.hypot(*to_goal)
    bearing = math.atan2(to_goal[1], to_goal[0])
    heading, direction = me[2], 1.0
    alpha = math.remainder(bearing - heading, 2 * math.pi)
    target = park_heading
    if abs(alpha) > math.pi / 2:  # closer backwards: the rear is the front
        direction = -1.0
        heading += math.pi
        target += math.pi
        alpha = math.remainder(bearing - heading, 2 * math.pi)
    beta = math.remainder(target - heading - alpha, 2 * math.pi)
    v = direction * PARK_RHO * rho
    omega = PARK_ALPHA * alpha + PARK_BETA * beta
    ex, ey = math.cos(me[2]), math.sin(me[2])
    return v * ex - l * omega * ey, v * ey + l * omega * ex


class UnicycleController:
    """UnicycleVehicle::Tick without the plant: (v, omega) from a pose, a goal and the peers."""

    def __init__(self, arena, self_id):
        self.arena, self.id = arena, self_id
        self.filter = SafetyFilter(arena)
        self.park_heading = math.pi / 2

    def command(self, me, goal, peer_points):
        a = self.arena
        l = a.offset
        to_goal = (goal[0] - me[0], goal[1] - me[1])
        distance = math.hypot(*to_goal)
        if distance < ALIGN_RADIUS_M:
            u_nom = park_velocity(me, to_goal, l, self.park_heading)
        else:
            u_nom = (GO_TO_GAIN * to_goal[0], GO_TO_GAIN * to_goal[1])
        norm = math.hypot(*u_nom)
        if norm > a.max_linear:
            u_nom = (u_nom[0] * a.max_linear / norm, u_nom[1] * a.max_linear / norm)
        cp = control_point(me, l)
        u = self.filter.filter(u_nom, cp, peer_points)
        if distance < ALIGN_RADIUS_M and math.hypot(*u) < 0.5 * math.hypot(*u_nom):
            # Blocked next to the goal: turn on the spot towards the parking heading first.
            error = math.remainder(self.park_heading - me[2], 2 * math.pi)
            omega = min(max(PARK_ALPHA * error, -a.max_angular), a.max_angular)
            turn = (-l * omega * math.sin(me[2]), l * omega * math.cos(me[2]))
            if math.hypot(*turn) > 1e-6:
                ut = self.filter.filter(turn, cp, peer_points)
                if math.hypot(*ut) >= 0.5 * math.hypot(*turn):
                    u = ut
        v, omega = si_to_unicycle(u, me[2], l)
        return scale_to_limits(v, omega, a)


# ------------------------------------------------------------------------------------------------
# The experiment file.
# ------------------------------------------------------------------------------------------------

# World keys of `firefleet sim`'s config this script plays, and keys it accepts only at the
# value that leaves the world unchanged (newer options it does not implement).
WORLD_KEYS = {"forest", "fires", "agents", "policy", "capacity", "refill", "p_spread", "beta",
              "delta_beta", "u_limit", "station", "t_limit", "starts", "seed", "model", "bounds"}
NEUTRAL_WORLD_KEYS = {"wind_speed": (0, 0.0), "ignitions": (1,), "terrain": (None, ""),
                      "wind_direction": None, "terrain_cell": None, "terrain_level": None,
                      "fuel": (None, "")}


class ExperimentError(Exception):
    """A bad or inconsistent experiment.json (one line for the user)."""


def load_experiment(path):
    """experiment.json as a dict, checked; the model path made absolute."""
    try:
        with open(path) as f:
            exp = json.load(f)
    except (OSError, ValueError) as e:
        raise ExperimentError(f"{path}: {e}") from e
    if exp.get("format") != 1:
        raise ExperimentError(f"{path}: format {exp.get('format')!r}, this script reads format 1")
    for key in ("world", "arena", "policy", "seed", "starts"):
        if key not in exp:
            raise ExperimentError(f"{path}: no '{key}'")
    world = exp["world"]
    for key, value in world.items():
        if key in WORLD_KEYS:
            continue
        neutral = NEUTRAL_WORLD_KEYS.get(key, ())
        if key not in NEUTRAL_WORLD_KEYS or (neutral is not None and value not in neutral):
            raise ExperimentError(f"{path}: world option {key} = {value!r} is not supported here")
    if exp["policy"] not in ("heuristic", "madqn"):
        raise ExperimentError(f"{path}: policy '{exp['policy']}' (expected heuristic or madqn)")
    if int(world["forest"]) < 1 or int(world["agents"]) < 1:
        raise ExperimentError(f"{path}: the experiment needs a forest and at least one agent")
    if exp["policy"] == "madqn":
        if not exp.get("model"):
            raise ExperimentError(f"{path}: policy madqn needs 'model'")
        exp["model"] = os.path.join(os.path.dirname(os.path.abspath(path)), exp["model"])
    return exp


# ------------------------------------------------------------------------------------------------
# The episode inside rps.
# ------------------------------------------------------------------------------------------------

STAGING_SPACING_M = 0.5  # rps's initial conditions: at least this far apart
STAGING_INSET_M = 0.25   # the fallback grid's distance from the walls
STAGING_GRID_M = 0.5


def staging_points(arena, slots):
    """rps's initial conditions (x, y per robot): each start slot, or the nearest free grid point.

    In id order, robot k keeps its start slot if that is at least STAGING_SPACING_M from every
    staging point chosen so far and from the start slots of every robot j > k; else it takes the
    nearest point of the grid x_min + 0.25 + 0.5 i, y_min + 0.25 + 0.5 j (ties: the first in
    order of i, then j) that is that far from them.
    """
    chosen = []
    n = len(slots)
    grid = []
    i = 0
    while arena.x_min + STAGING_INSET_M + STAGING_GRID_M * i <= arena.x_max - STAGING_INSET_M:
        j = 0
        while arena.y_min + STAGING_INSET_M + STAGING_GRID_M * j <= arena.y_max - STAGING_INSET_M:
            grid.append((arena.x_min + STAGING_INSET_M + STAGING_GRID_M * i,
                         arena.y_min + STAGING_INSET_M + STAGING_GRID_M * j))
            j += 1
        i += 1

    for k in range(n):
        others = chosen + slots[k + 1:]

        def free(p):
            return all(math.hypot(p[0] - q[0], p[1] - q[1]) >= STAGING_SPACING_M for q in others)

        if free(slots[k]):
            chosen.append(slots[k])
            continue
        best, best_d = None, math.inf
        for g in grid:
            d = math.hypot(g[0] - slots[k][0], g[1] - slots[k][1])
            if d < best_d and free(g):
                best, best_d = g, d
        if best is None:
            raise ExperimentError(f"no free staging point for robot {k}")
        chosen.append(best)
    return chosen


class ForestView:
    """The forest on rps's axes as the projector shows it: one mesh of the (N+2)^2 frame."""

    COLOURS = {HEALTHY: (0.30, 0.65, 0.25, 0.85), ON_FIRE: (0.95, 0.35, 0.05, 0.95),
               BURNT: (0.25, 0.25, 0.25, 0.85)}
    RIM = (0.85, 0.80, 0.65, 0.5)  # the rim around the forest, where agents may stand

    def __init__(self, axes, arena, station):
        side = arena.side
        self.side, self.axes = side, axes
        n = side + 3  # corners of the (N + 2) x (N + 2) cells
        xs = np.empty((n, n))
        ys = np.empty((n, n))
        for j in range(n):
            for i in range(n):  # corner (i - 0.5, j - 0.5) of the agent frame, in metres
                xs[j, i], ys[j, i] = arena.cell_centre((i - 0.5, j - 0.5))
        self.mesh = axes.pcolormesh(xs, ys, np.zeros((n - 1, n - 1)), shading="flat",
                                    zorder=0.5, edgecolors=(0, 0, 0, 0.15), linewidth=0.3)
        self.mesh.set_array(None)
        self.rgba = np.tile(np.array(self.RIM), ((n - 1) * (n - 1), 1))
        sx, sy = arena.cell_centre(station)
        axes.plot([sx], [sy], marker="s", markersize=14, markerfacecolor="none",
                  markeredgecolor="b", markeredgewidth=2, zorder=1)
        axes.text(sx, sy - 0.6 * arena.cell, "station", color="b", fontsize=7,
                  horizontalalignment="center", verticalalignment="top", zorder=1)
        # The episode's clock and score on the free floor left of the frame.
        self.label = axes.text(arena.x_min + 0.05, arena.y_max - 0.05, "", fontsize=10,
                               verticalalignment="top", family="monospace", zorder=3)

    def update(self, forest, tau):
        side = self.side
        for row in range(side):
            for col in range(side):
                x, y = cell_to_agent(side, row, col)
                self.rgba[y * (side + 2) + x] = self.COLOURS[forest.cells[row * side + col]]
        self.mesh.set_facecolor(self.rgba)
        f = forest.healthy / (side * side)
        self.label.set_text(f"tau     {tau}\nt       {forest.t}\nf       {f:.2f}\n"
                            f"burning {len(forest.burning)}")


def log(*args):
    print(*args, file=sys.stderr, flush=True)


def run_robotarium(exp, show_figure, real_time, snapshot=None, snapshot_step=0, rps_seed=None):
    """Plays the experiment inside rps; returns the result dict (the JSON line). `rps_seed`
    (default: the experiment's seed) seeds the generators rps draws from.

    With show_figure and `snapshot`, the figure is saved to that file (PNG) after lattice step
    `snapshot_step` (or at the end, if the episode is shorter).
    """
    import rps.robotarium  # only the replay needs rps (the world port is usable without it)

    world, seed = exp["world"], int(exp["seed"])
    policy = make_policy(exp["policy"], exp.get("model"))
    sim = Simulation(world, seed, exp["starts"])
    given = [tuple(p) for p in exp["starts"]]
    if sim.poses != given:
        raise ExperimentError(f"the start cells drawn here {sim.poses} differ from "
                              f"experiment.json's {given}: the world options do not match")
    arena = Arena(exp["arena"], sim.height)
    n = sim.agents
    for k, p in enumerate(sim.poses):
        if not arena.cell_inside(p):
            raise ExperimentError(f"agent {k} starts in cell {p}, outside the arena")
    controllers = [UnicycleController(arena, k) for k in range(n)]

    # Start slots: every robot's goal cell is its start cell, `from` its start cell's centre.
    peers = [Peer(k, None, p, arena.cell_centre(p)) for k, p in enumerate(sim.poses)]
    slot_of = slot_goals(arena, peers)
    slots = [slot_of[k] for k in range(n)]
    staging = staging_points(arena, slots)
    initial = np.array([[p[0] for p in staging], [p[1] for p in staging], [math.pi / 2] * n])
    rps_seed = seed if rps_seed is None else rps_seed
    random.seed(rps_seed)
    np.random.seed(rps_seed % 2**32)
    log(f"firefleet: {n} robots, {exp['policy']}, seed {seed}: rps drives them to staging "
        f"(rps seed {rps_seed})")
    r = rps.robotarium.Robotarium(number_of_robots=n, show_figure=show_figure,
                                  initial_conditions=initial, sim_in_real_time=real_time)
    view = None
    axes = getattr(r, "_axes_handle", None)  # rps's axes (absent on a figure-less testbed)
    if show_figure and axes is not None:
        view = ForestView(axes, arena, sim.station)
        view.update(sim.forest, sim.tau)
    ids = np.arange(n)

    def drive(targets, slots, t):
        """One control step from poses x: StepGoal + controller for every robot, rps step."""
        pts = [control_point(p.pose, arena.offset) for p in peers]
        vel = np.zeros((2, n))
        for k in range(n):
            goal = step_goal(arena, targets[k], slots[k], peers[k].pose, k, peers, t)
            vel[:, k] = controllers[k].command(peers[k].pose, goal, pts[:k] + pts[k + 1:])
        r.set_velocities(ids, vel)
        r.step()

    def read_poses():
        x = r.get_poses()
        for k in range(n):
            peers[k].pose = (float(x[0, k]), float(x[1, k]), float(x[2, k]))

    # Placement: from where rps left them into their start cells.
    for k in range(n):
        controllers[k].park_heading = slot_heading(arena, sim.poses[k], slots[k])
    targets = list(sim.poses)
    t = 0.0
    read_poses()
    while not all(arena.arrived(peers[k].pose, targets[k]) for k in range(n)):
        if t >= arena.timeout:
            raise ExperimentError(f"placement: the robots did not reach their start cells in "
                                  f"{arena.timeout} s")
        drive(targets, slots, t)
        t += arena.period
        read_poses()
    placement_s = t
    log(f"firefleet: placed in {placement_s:.1f} s; the episode starts")

    # The episode: one lattice step per move, driven until every robot has arrived.
    episode_s, timeouts, steps = 0.0, 0, 0
    while not sim.done():
        sim.sense(policy.needs_interval_memory)
        sim.commit(sim.choose(policy))
        targets = [sim.target(k) for k in range(n)]
        for k in range(n):
            peers[k].goal_cell = targets[k]
            peers[k].origin = peers[k].pose[:2]
        slot_of = slot_goals(arena, peers)
        slots = [slot_of[k] for k in range(n)]
        for k in range(n):
            controllers[k].park_heading = slot_heading(arena, targets[k], slots[k])
        t = 0.0
        while True:
            arrived = [arena.arrived(peers[k].pose, targets[k]) for k in range(n)]
            if all(arrived) or t >= arena.timeout:
                break
            drive(targets, slots, t)
            t += arena.period
            read_poses()
        if not all(arrived):
            timeouts += 1
            log(f"firefleet: lattice step {steps} timed out after {t:.1f} s")
        final = [targets[k] if arrived[k] else arena.cell_of(peers[k].pose) for k in range(n)]
        sim.apply(final)
        episode_s += t
        steps += 1
        if view is not None:
            view.update(sim.forest, sim.tau)
            if snapshot and steps == snapshot_step:
                r._fig.savefig(snapshot)
                snapshot = None
    if view is not None and snapshot:
        r._fig.savefig(snapshot)
    r.debug()
    errors = getattr(r, "_errors", {})
    iterations = int(getattr(r, "_iteration", 0))
    out = sim.result()
    out.update({
        "policy": exp["policy"],
        "robots_too_close": int(errors.get("robots_too_close", 0)),
        "robots_outside_boundaries": int(errors.get("robots_outside_boundaries", 0)),
        "exceeded_actuator_limits": int(errors.get("exceeded_actuator_limits", 0)),
        "iterations": iterations,
        "sim_time_s": iterations * r.TIME_STEP,
        "placement_time_s": placement_s,
        "episode_time_s": episode_s,
        "arrival_timeouts": timeouts,
        "lattice_steps": steps,
        "infeasible_qp": sum(c.filter.infeasible for c in controllers),
        "rps_seed": rps_seed,
    })
    return out


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--experiment", default=os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "experiment.json"),
        help="the experiment file (default: experiment.json beside this script)")
    parser.add_argument("--no-figure", action="store_true", help="no window (tests)")
    parser.add_argument("--fast", action="store_true",
                        help="do not throttle the simulation to real time (tests)")
    parser.add_argument("--snapshot", metavar="FILE",
                        help="save the figure (PNG) after lattice step --snapshot-step")
    parser.add_argument("--snapshot-step", type=int, default=0, metavar="K")
    parser.add_argument("--rps-seed", type=int, metavar="N",
                        help="seed of the generators rps draws its charger poses from "
                             "(default: the experiment's seed)")
    args = parser.parse_args(argv)
    started = time.monotonic()
    try:
        exp = load_experiment(args.experiment)
        result = run_robotarium(exp, show_figure=not args.no_figure, real_time=not args.fast,
                                snapshot=args.snapshot, snapshot_step=args.snapshot_step,
                                rps_seed=args.rps_seed)
    except (ExperimentError, ValueError, OSError) as e:
        print(f"main.py: {e}", file=sys.stderr)
        return 1
    result["wall_s"] = time.monotonic() - started
    sys.stdout.flush()
    print(json.dumps(result, sort_keys=True), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
