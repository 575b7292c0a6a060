"""The Robotarium export (issue 20 part 4): tools/robotarium/main.py replays `firefleet sim`.

Two layers:
- the world port alone (no rps): for many seeds and configurations the script's lattice
  episode ends with the forest digest of `firefleet sim`;
- the whole script inside rps (robotarium_python_simulator v2.1.0 from ../shared/thirdparty):
  the hardware configuration, heuristic and madqn, gives `sim`'s digest and rps reports no
  errors or warnings.

The experiment directory comes from `firefleet robotarium export` when this build has it, else
from the helper below (the same files, built from `firefleet sim --json -` and the preset arena).
"""

import configparser
import json
import os
import shutil
import subprocess
import sys

import pytest

np = pytest.importorskip("numpy", reason="the Robotarium script needs numpy (python3-numpy)")

from conftest import BIN, cli

ROOT = os.environ.get("FIREFLEET_SOURCE_ROOT",
                      os.path.join(os.path.dirname(os.path.abspath(__file__)), "../.."))
SCRIPT = os.path.join(ROOT, "tools/robotarium/main.py")
ARENA_INI = os.path.join(ROOT, "deploy/arenas/robotarium.ini")
RPS = os.path.normpath(os.path.join(ROOT, "../shared/thirdparty/robotarium_python_simulator"))
MODELS = os.path.join(ROOT, "models")
HARDWARE = {"agents": 4, "forest": 10, "fires": 2, "u_limit": 2, "starts": "uniform"}

sys.path.insert(0, os.path.dirname(SCRIPT))
import main as robotarium_main  # noqa: E402  (the script under test, imported without rps)


def sim_args(options, seed):
    args = ["sim", "--seed", seed]
    for name, value in options.items():
        if name == "station":
            args += ["--station-x", value[0], "--station-y", value[1]]
        else:
            args += ["--" + name.replace("_", "-"), value]
    return args


def script_policy(config):
    model = config.get("model") or os.path.join(MODELS, "madqn_default.ffm")
    return robotarium_main.make_policy(config["policy"], model)


# --- the world port ------------------------------------------------------------------------------

WORLD_CASES = [
    ("default heuristic", {}, range(50)),
    ("hardware heuristic", HARDWARE, range(50)),
    ("capacity 10, station", {"capacity": 10, "refill": "station"}, range(12)),
    ("capacity 10, legacy", {"capacity": 10, "refill": "legacy"}, range(12)),
    ("capacity 3, never", {"capacity": 3, "refill": "never", "station": (20, 30)}, range(12)),
    # Seed 51 has a near-tie (top-2 Q gap 5.3e-6) that float32 numpy sums decide otherwise.
    ("madqn default model", {"policy": "madqn"}, [*range(6), 51]),
    ("madqn default, capacity 10 legacy", {"policy": "madqn", "capacity": 10,
                                           "refill": "legacy"}, range(6)),
    ("madqn robotarium model", dict(HARDWARE, policy="madqn",
                                    model=os.path.join(MODELS, "madqn_robotarium.ffm")),
     range(60)),
    # --bounds against the C++ (the hardware commands use rim).
    ("madqn robotarium model, rim", dict(HARDWARE, policy="madqn", bounds="rim",
                                         model=os.path.join(MODELS, "madqn_robotarium.ffm")),
     range(60)),
    ("madqn default model, forest", {"policy": "madqn", "bounds": "forest"}, range(6)),
    ("hardware heuristic, forest", dict(HARDWARE, bounds="forest"), range(30)),
]


@pytest.mark.parametrize("name, options, seeds", WORLD_CASES, ids=[c[0] for c in WORLD_CASES])
def test_world_port_ends_with_the_digest_of_firefleet_sim(name, options, seeds):
    mismatches = []
    for seed in seeds:
        sim = cli(*sim_args(options, seed))
        config = sim["config"]
        got = robotarium_main.run_lattice_episode(config, seed, script_policy(config))
        if (got["forest_digest"], got["t_final"], got["tau_final"]) != (
                sim["forest_digest"], sim["t_final"], sim["tau_final"]):
            mismatches.append(seed)
        assert got["f"] == pytest.approx(sim["f"], abs=1e-12)
    assert mismatches == [], f"{name}: digest differs from firefleet sim for seeds {mismatches}"


@pytest.mark.parametrize("bounds, lo, hi", [("forest", 1, 10), ("rim", 0, 11)])
@pytest.mark.parametrize("policy", ["heuristic", "madqn"])
def test_bounded_agents_never_leave_the_allowed_frame(bounds, lo, hi, policy):
    config = dict(forest=10, fires=2, agents=4, u_limit=2, starts="uniform", p_spread=0.2763,
                  beta=0.9048, delta_beta=0.54289, capacity=0, refill="station", station=[5, 5],
                  t_limit=0, policy=policy, bounds=bounds,
                  model=os.path.join(MODELS, "madqn_robotarium.ffm"))
    for seed in range(20):
        sim = robotarium_main.Simulation(config, seed)
        policy_ = script_policy(config)
        while not sim.done():
            sim.sense(policy_.needs_interval_memory)
            sim.commit(sim.choose(policy_))
            sim.apply()
            for x, y in sim.poses:
                assert lo <= x <= hi and lo <= y <= hi, (seed, sim.poses)


def test_a_move_out_of_the_frame_is_clamped_to_the_nearest_allowed_one():
    frame = robotarium_main.bounds_frame("forest", 10, 10)
    m = robotarium_main
    assert m.clamp_move((1, 5), m.UP_LEFT, frame) == m.UP
    assert m.clamp_move((1, 1), m.DOWN_LEFT, frame) == m.STAY
    assert m.clamp_move((10, 10), m.RIGHT, frame) == m.STAY
    assert m.clamp_move((0, 5), m.LEFT, frame) == m.RIGHT  # outside: back in
    assert m.clamp_move((4, 4), m.DOWN_LEFT, frame) == m.DOWN_LEFT
    assert m.allowed_mask((1, 1), frame) == sum(1 << k for k in (m.UP, m.UP_RIGHT, m.STAY,
                                                                 m.RIGHT))


def test_the_wheel_limit_scales_v_and_omega_together():
    arena = robotarium_main.Arena({}, 10)
    for v, omega in [(-0.09, 3.6), (0.2, 1.0), (0.05, -3.0), (0.0, 3.6), (0.1, 0.0)]:
        sv, so = robotarium_main.scale_to_limits(v, omega, arena)
        assert sv * omega == pytest.approx(so * v)  # the same direction
        for wheel in (sv - so * 0.11 / 2, sv + so * 0.11 / 2):
            assert abs(wheel) / 0.016 <= 0.2 / 0.016  # rps's MAX_WHEEL_VELOCITY


def test_a_corrupted_model_file_is_one_clear_error(tmp_path):
    data = bytearray(open(os.path.join(MODELS, "madqn_robotarium.ffm"), "rb").read())
    data[200] ^= 1
    path = tmp_path / "bad.ffm"
    path.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="checksum mismatch"):
        robotarium_main.QModel(str(path))


# --- the script inside rps -----------------------------------------------------------------------

def rps_missing():
    if not os.path.isdir(os.path.join(RPS, "rps")):
        return f"the Robotarium simulator is not at {RPS}"
    for module in ("matplotlib", "cvxopt"):
        try:
            __import__(module)
        except ImportError:
            return f"rps needs {module} (apt-get install python3-{module})"
    return None


needs_rps = pytest.mark.skipif(rps_missing() is not None, reason=str(rps_missing()))


def arena_keys(path):
    """Every key of an arena INI as 'section.key': value (numbers as floats, bools as bools)."""
    parser = configparser.ConfigParser()
    parser.read(path)
    keys = {}
    for section in parser.sections():
        for key, value in parser.items(section):
            keys[f"{section}.{key}"] = value == "true" if value in ("true", "false") else float(value)
    return keys


def has_export_command():
    exe = os.path.join(BIN, "firefleet")
    return subprocess.run([exe, "robotarium", "export", "--help"],
                          capture_output=True).returncode == 0


def export(out_dir, options, seed):
    """The experiment directory of `options` and `seed`; returns firefleet sim's JSON."""
    sim = cli(*sim_args(options, seed))
    if has_export_command():
        subprocess.run([os.path.join(BIN, "firefleet"), "robotarium", "export", "--out",
                        str(out_dir), *map(str, sim_args(options, seed)[1:])], check=True)
        return sim
    # Until the C++ command exists: the same files, by hand.
    os.makedirs(out_dir, exist_ok=True)
    shutil.copy(SCRIPT, out_dir)
    config = sim["config"]
    model = None
    if config["policy"] == "madqn":
        shutil.copy(config.get("model") or os.path.join(MODELS, "madqn_default.ffm"),
                    os.path.join(out_dir, "model.ffm"))
        model = "model.ffm"
    starts = robotarium_main.Simulation(config, seed).poses
    experiment = {"format": 1, "world": config, "arena": arena_keys(ARENA_INI),
                  "policy": config["policy"], "model": model, "seed": seed,
                  "starts": [list(p) for p in starts]}
    with open(os.path.join(out_dir, "experiment.json"), "w") as f:
        json.dump(experiment, f, indent=1)
    return sim


def run_script(out_dir, *args):
    """Runs DIR/main.py as the Robotarium would (fast, no window); (stdout, stderr, JSON)."""
    env = dict(os.environ, PYTHONPATH=RPS, MPLBACKEND="Agg")
    run = subprocess.run([sys.executable, "main.py", *args], cwd=out_dir, env=env,
                         capture_output=True, text=True, timeout=240)
    assert run.returncode == 0, run.stderr
    last = [line for line in run.stdout.splitlines() if line.startswith("{")][-1]
    return run.stdout, run.stderr, json.loads(last)


RPS_CASES = [("heuristic", {"bounds": "rim"}, 1), ("heuristic", {"bounds": "rim"}, 2),
             ("madqn", {"model": os.path.join(MODELS, "madqn_robotarium.ffm"), "bounds": "rim"}, 1),
             ("madqn", {"model": os.path.join(MODELS, "madqn_robotarium.ffm"), "bounds": "rim"}, 2)]


@needs_rps
@pytest.mark.parametrize("policy, extra, seed", RPS_CASES)
def test_exported_script_replays_sim_and_rps_reports_no_errors(tmp_path, policy, extra, seed):
    sim = export(tmp_path, dict(HARDWARE, policy=policy, **extra), seed)
    stdout, stderr, result = run_script(tmp_path, "--no-figure", "--fast")
    assert "No errors or warnings" in stdout, stdout + stderr
    assert (result["robots_too_close"], result["robots_outside_boundaries"],
            result["exceeded_actuator_limits"]) == (0, 0, 0)
    assert result["forest_digest"] == sim["forest_digest"]
    assert (result["t_final"], result["tau_final"], result["lattice_steps"]) == (
        sim["t_final"], sim["tau_final"], sim["tau_final"])
    assert result["sim_time_s"] == pytest.approx(result["iterations"] * 0.033)
    assert result["episode_time_s"] <= result["sim_time_s"]


@needs_rps
def test_script_draws_the_forest_on_the_rps_figure(tmp_path):
    export(tmp_path, dict(HARDWARE, t_limit=3), 4)
    stdout, _, result = run_script(tmp_path, "--fast")  # the figure on (Agg: no window)
    assert "No errors or warnings" in stdout
    assert result["t_final"] == 3


@needs_rps
def test_start_cells_that_differ_from_the_experiment_are_one_clear_error(tmp_path):
    export(tmp_path, HARDWARE, 3)
    path = tmp_path / "experiment.json"
    experiment = json.loads(path.read_text())
    experiment["starts"][0] = [experiment["starts"][0][0] % 10 + 1, experiment["starts"][0][1]]
    path.write_text(json.dumps(experiment))
    run = subprocess.run([sys.executable, "main.py", "--no-figure", "--fast"], cwd=tmp_path,
                         env=dict(os.environ, PYTHONPATH=RPS), capture_output=True, text=True)
    assert run.returncode != 0
    assert "start cells" in run.stderr and len(run.stderr.strip().splitlines()) == 1
