"""Runs a firefleet episode inside the Robotarium's own simulator (rps).

    PYTHONPATH=build/python:<robotarium_python_simulator> python3 -m firefleet.robotarium \\
        --agents 4 --forest 10 --fires 2 --u-limit 2 --starts uniform --policy madqn \\
        --model models/madqn_robotarium.ffm --seed 1 --json -

rps owns the poses. An unmodified ``rps.robotarium.Robotarium`` (skip_initialization False, so
rps drives the robots onto the floor as its verifier does) parks the robots at staging poses
(their start slots where those lie far enough apart for rps's own barrier, else free points of a
grid). Then firefleet's C++ core (``firefleet._core.TrackedFleet``) drives them into their start
cells and plays the episode: the brains choose the lattice moves; the slot rule, the controller
and the barrier certificate compute (v, omega) from rps's ``get_poses()``; the script hands them
to ``set_velocities`` and calls ``step()``. A lattice step ends when every robot has arrived in
its commanded cell (or on the arrival timeout), as in ``firefleet sim --arena``.

The world options are those of ``firefleet sim`` (parsed by the same C++ option table). The
JSON document has ``sim``'s fields (``forest_digest`` included) plus rps's error counts
(``robots_too_close``, ``robots_outside_boundaries``, ``exceeded_actuator_limits``), rps's
``iterations`` and ``sim_time_s`` (iterations x its time step, what its report calls the
simulation's duration), ``episode_time_s`` (the lattice steps), and firefleet's own counters over
the same poses (``firefleet_validity``). rps's own ``debug()`` report goes to stderr.

rps draws the robots' charger poses (Python's ``random``) and its deadlock waypoints
(``numpy.random``) from unseeded generators, and its initialisation loop has no time limit: about
one start in a few hundred leaves two robots creeping head-on against each other's barrier
forever. The driver therefore seeds both generators (``--rps-seed``, by default the episode's
seed), so a run is reproducible, and counts rps's steps while it initialises: after
``--init-steps`` of them it says so on stderr and starts rps again with the next seed, up to
``--init-attempts`` times. The JSON reports ``rps_seed`` (the seed of the attempt that played)
and ``init_attempts``. The episode itself does not depend on where rps parked the robots: the
digest equals ``sim``'s whichever attempt played it.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import random
import sys
import time

from . import _core

# Robotarium constants that the arena file must match (rps.robotarium_abc.ARobotarium), keyed by
# the name of the arena value they correspond to.
_RPS_CONSTANTS = {
    "control_period": "TIME_STEP",
    "max_linear": "MAX_LINEAR_VELOCITY",
    "wheel_radius": "WHEEL_RADIUS",
    "base_length": "BASE_LENGTH",
    "diameter": "ROBOT_DIAMETER",
    "collision_diameter": "COLLISION_DIAMETER",
    "collision_offset": "COLLISION_OFFSET",
}

_TREE_COLOURS = {0: (0.18, 0.55, 0.20), 1: (0.95, 0.40, 0.05), 2: (0.25, 0.22, 0.20)}


# rps's initialisation of 4 robots took at most 1,660 of its steps in 800 seeded starts (55 s at
# its 0.033 s time step); the default limit is about 3.6 times that.
INIT_STEPS = 6000
INIT_ATTEMPTS = 3


class DriverError(Exception):
    """One line for the user: a bad option, a missing rps, a floor that does not match."""


class _InitStalled(Exception):
    """rps's initialisation used up its step budget without reaching the staging poses."""


def _watched_robotarium(robotarium, init_steps: int):
    """rps's Robotarium, unmodified except that a step taken while it initialises past
    `init_steps` raises _InitStalled (rps's own loop would run on for ever)."""

    class Watched(robotarium.Robotarium):
        def step(self):
            super().step()
            if getattr(self, "initializing", False) and self._iteration >= init_steps:
                raise _InitStalled(self._poses.copy())

    return Watched


def start_robotarium(robotarium, n: int, staging, show_figure: bool, real_time: bool,
                     rps_seed: int, init_steps: int = INIT_STEPS,
                     attempts: int = INIT_ATTEMPTS, log=sys.stderr):
    """Constructs rps's Robotarium (which drives the robots to `staging`), seeding rps's random
    generators with `rps_seed`, then rps_seed + 1, ... for each further attempt. Returns
    (robotarium, rps seed used, attempts made); raises DriverError when every attempt stalls."""
    import numpy as np
    cls = _watched_robotarium(robotarium, init_steps)
    for attempt in range(1, attempts + 1):
        seed = rps_seed + attempt - 1
        random.seed(seed)
        np.random.seed(seed % 2**32)
        try:
            with contextlib.redirect_stdout(log):  # rps prints its initialisation progress
                r = cls(number_of_robots=n, show_figure=show_figure, initial_conditions=staging,
                        sim_in_real_time=real_time)
            return r, seed, attempt
        except _InitStalled as stalled:
            if show_figure:
                import matplotlib.pyplot as plt
                plt.close("all")
            where = np.round(stalled.args[0][:2], 3).T.tolist()
            print(f"firefleet.robotarium: rps's initialisation (rps seed {seed}) did not reach "
                  f"the staging poses in {init_steps} steps; the robots are at {where}"
                  + ("; trying the next rps seed" if attempt < attempts else ""),
                  file=log, flush=True)
    seeds = ", ".join(str(rps_seed + k) for k in range(attempts))
    raise DriverError(f"rps's initialisation stalled with every rps seed tried ({seeds}; "
                      f"{init_steps} steps each): try another --rps-seed")


def _import_rps():
    try:
        import numpy  # noqa: F401
        from rps import robotarium  # noqa: F401
        from rps.robotarium_abc import ARobotarium
    except ImportError as e:
        raise DriverError(
            f"cannot import the Robotarium simulator ({e}); put robotarium_python_simulator "
            "on PYTHONPATH (it needs numpy, matplotlib and cvxopt)") from None
    return robotarium, ARobotarium


def check_arena(arena: dict, abc) -> None:
    """Raises DriverError when the arena differs from the floor and robots rps simulates."""
    bounds = tuple(float(b) for b in abc.BOUNDARIES)
    if any(abs(a - b) > 1e-12 for a, b in zip(arena["bounds"], bounds)):
        raise DriverError(f"the arena's bounds {arena['bounds']} are not the Robotarium's {bounds}")
    for key, name in _RPS_CONSTANTS.items():
        if abs(arena[key] - float(getattr(abc, name))) > 1e-12:
            raise DriverError(f"the arena's {key} ({arena[key]}) is not the Robotarium's "
                              f"{name} ({getattr(abc, name)})")


class ForestDrawing:
    """The forest on rps's axes, as the projector shows it on the floor: one image of the
    (N + 2) x (N + 2) frame (the forest and its rim) under the robots, redrawn per lattice step."""

    def __init__(self, fleet, axes):
        import numpy as np
        self._np = np
        self._fleet = fleet
        lattice = fleet.lattice()
        self._side = lattice.shape[0]
        if abs(fleet.arena()["rotation_rad"]) > 1e-12:
            raise DriverError("--show-figure draws axis-aligned lattices only (lattice.rotation_deg 0)")
        half = fleet.arena()["cell_size"] / 2
        x0, y0 = fleet.cell_centre(0, 0)
        x1, y1 = fleet.cell_centre(self._side + 1, self._side + 1)
        self._image = axes.imshow(self._rgba(lattice), extent=(x0 - half, x1 + half, y0 - half, y1 + half),
                                  origin="upper", interpolation="nearest", zorder=0)
        sx, sy = fleet.cell_centre(*fleet.station())
        axes.plot([sx], [sy], marker="s", markersize=9, markerfacecolor="none",
                  markeredgecolor="white", zorder=1)
        self._label = axes.text(x0 - half, y1 + half + 0.02, "", fontsize=9, zorder=3)

    def _rgba(self, lattice):
        np = self._np
        n = self._side
        out = np.zeros((n + 2, n + 2, 4))
        for state, colour in _TREE_COLOURS.items():
            out[1:-1, 1:-1][lattice == state] = (*colour, 0.85)
        return out  # the rim stays transparent: bare floor

    def update(self):
        self._image.set_data(self._rgba(self._fleet.lattice()))
        t, tau = self._fleet.clock()
        self._label.set_text(f"tau {tau}   t {t}   f {self._fleet.healthy_fraction():.3f}")


def run(world_args: list[str], show_figure: bool = False, real_time: bool = False,
        log=sys.stderr, save_figure: str | None = None, rps_seed: int | None = None,
        init_steps: int = INIT_STEPS, init_attempts: int = INIT_ATTEMPTS) -> dict:
    """Plays one episode inside rps and returns the result document. `rps_seed` (default: the
    episode's seed) seeds rps's random generators; see the module's note on its
    initialisation."""
    import numpy as np
    robotarium, abc = _import_rps()
    try:
        fleet = _core.TrackedFleet(world_args)
    except ValueError as e:
        raise DriverError(str(e)) from None
    check_arena(fleet.arena(), abc)
    n = fleet.agents
    if not 1 <= n <= 50:
        raise DriverError(f"the Robotarium takes 1 to 50 robots, got --agents {n}")
    staging = fleet.staging_poses()
    if rps_seed is None:
        rps_seed = int(fleet.config()["seed"])
    start = time.monotonic()
    r, rps_seed, attempts = start_robotarium(robotarium, n, staging, show_figure, real_time,
                                             rps_seed, init_steps, init_attempts, log)
    init_iterations = r._iteration
    drawing = ForestDrawing(fleet, r._axes_handle) if show_figure else None
    fleet.drive_to_starts()
    ids = np.arange(n)
    x = r.get_poses()
    tau_drawn = -1
    while True:
        commands = fleet.control_step(x)
        if commands is None:
            break
        if drawing is not None and fleet.clock()[1] != tau_drawn:
            tau_drawn = fleet.clock()[1]
            drawing.update()
        r.set_velocities(ids, commands)
        r.step()
        x = r.get_poses()
    if drawing is not None:
        drawing.update()
        if save_figure:
            r._fig.savefig(save_figure, dpi=100)
    with contextlib.redirect_stdout(log):
        r.debug()
    errors = dict(r._errors)
    doc = dict(fleet.result())
    doc.update({
        "robots_too_close": int(errors.get("robots_too_close", 0)),
        "robots_outside_boundaries": int(errors.get("robots_outside_boundaries", 0)),
        "exceeded_actuator_limits": int(errors.get("exceeded_actuator_limits", 0)),
        "iterations": int(r._iteration),
        "init_iterations": int(init_iterations),
        "init_attempts": attempts,
        "rps_seed": rps_seed,
        "sim_time_s": r._iteration * abc.TIME_STEP,
        "wall_s": time.monotonic() - start,
    })
    doc.update(fleet.stats())
    doc["config"] = fleet.config()
    return doc


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python3 -m firefleet.robotarium",
        description="Play one firefleet episode inside the Robotarium's simulator (rps). "
                    "Every other option is a world option of `firefleet sim` (--agents, --forest, "
                    "--fires, --u-limit, --starts, --policy, --model, --seed, --arena, ...).",
        epilog="Example: --agents 4 --forest 10 --fires 2 --u-limit 2 --starts uniform "
               "--policy heuristic --seed 1 --json -")
    parser.add_argument("--json", metavar="FILE",
                        help="write the result as JSON to FILE ('-' = stdout, then alone there)")
    parser.add_argument("--show-figure", action="store_true",
                        help="rps's figure with the forest drawn as the projector shows it")
    parser.add_argument("--save-figure", metavar="PNG",
                        help="with --show-figure: save the figure at the end of the episode")
    parser.add_argument("--real-time", action="store_true",
                        help="pace rps at its time step (sim_in_real_time); default: as fast as it goes")
    parser.add_argument("--rps-seed", type=int, metavar="N",
                        help="seed of rps's random generators (its charger poses and deadlock "
                             "waypoints); default: the episode's --seed")
    parser.add_argument("--init-steps", type=int, default=INIT_STEPS, metavar="N",
                        help=f"rps steps its initialisation may take before the driver starts it "
                             f"again with the next rps seed (default {INIT_STEPS})")
    parser.add_argument("--init-attempts", type=int, default=INIT_ATTEMPTS, metavar="N",
                        help=f"how many rps seeds to try (default {INIT_ATTEMPTS})")
    args, world = parser.parse_known_args(argv)
    world = [a for a in world]
    if "--help" in world or "-h" in world:
        parser.print_help()
        return 0
    log = sys.stderr
    try:
        if args.save_figure and not args.show_figure:
            raise DriverError("--save-figure needs --show-figure")
        if args.init_steps < 1 or args.init_attempts < 1:
            raise DriverError("--init-steps and --init-attempts must be at least 1")
        if args.rps_seed is not None and args.rps_seed < 0:
            raise DriverError(f"--rps-seed must be at least 0, got {args.rps_seed}")
        doc = run(world, show_figure=args.show_figure, real_time=args.real_time, log=log,
                  save_figure=args.save_figure, rps_seed=args.rps_seed,
                  init_steps=args.init_steps, init_attempts=args.init_attempts)
    except DriverError as e:
        print(f"firefleet.robotarium: {e}", file=sys.stderr)
        return 2
    text = json.dumps(doc, indent=2)
    if args.json == "-":
        print(text)
    elif args.json:
        with open(args.json, "w") as f:
            f.write(text + "\n")
    summary = (f"seed {doc['seed']}  outcome {doc['outcome']}  f {doc['f']:.4f}  "
               f"t_final {doc['t_final']}  digest {doc['forest_digest']}  "
               f"rps: too close {doc['robots_too_close']}, outside {doc['robots_outside_boundaries']}, "
               f"actuator {doc['exceeded_actuator_limits']} in {doc['iterations']} iterations")
    print(summary, file=sys.stderr if args.json == "-" else sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
