#!/usr/bin/env python3
"""Agent-steps per second of the same heuristic world through the C++ CLI, ParallelEnv and VecEnv.

    PYTHONPATH=build/python python3 tools/python/scripts/bench.py [--agents 10,50] [--repeats 5]

One run measures, for each fleet size, side by side (medians of --repeats runs):
- cli eval: `firefleet eval --episodes E --threads T`, heuristic, seeds 0..E-1 (the C++ core
  with no Python at all); agent-steps = E x mean t_final x u_limit x agents; time = its wall_s.
- ParallelEnv: the same E episodes played from Python, one dict step per agent step, the moves
  from firefleet.heuristic_actions(env) (per-step dict overhead included).
- VecEnv: N worlds (seeds 0..N-1, auto-reset) for S steps at 1 and 2 threads; the loop is
  `env.step(env.heuristic_actions())` (heuristic rows) or `env.step(fixed random array)`
  (random rows: the cost of the env alone when the policy lives elsewhere).
--conformance measures instead the cost of the Gymnasium layer: the bare engine's step against
VecEnv's next_step, same_step and flat views (random moves, 1 thread, interleaved repeats).
Prints a Markdown table (docs/perf.md) and, with --json FILE, the figures as JSON.
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import numpy as np

import firefleet

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


def cli_eval(exe, agents, episodes, threads):
    out = subprocess.run([exe, "eval", "--agents", str(agents), "--episodes", str(episodes),
                          "--threads", str(threads), "--seed", "0", "--json", "-"],
                         check=True, capture_output=True, text=True)
    r = json.loads(out.stdout)
    return r["agent_steps"], r["wall_s"]


def parallel_env(agents, episodes):
    env = firefleet.ParallelEnv(agents=agents)
    steps = 0
    start = time.perf_counter()
    for seed in range(episodes):
        env.reset(seed=seed)
        while env.agents:
            env.step(firefleet.heuristic_actions(env))
            steps += 1
    return steps * agents, time.perf_counter() - start


def vec_env(agents, num_envs, threads, steps, policy):
    env = firefleet.VecEnv(num_envs=num_envs, agents=agents, threads=threads, seed=0)
    for _ in range(20):  # warm-up: threads started, pages touched
        env.step(env.heuristic_actions())
    env.reset(seed=0)
    fixed = np.random.default_rng(0).integers(0, 9, size=env.action_shape)
    start = time.perf_counter()
    if policy == "heuristic":
        for _ in range(steps):
            env.step(env.heuristic_actions())
    else:
        for _ in range(steps):
            env.step(fixed)
    return steps * num_envs * agents, time.perf_counter() - start


# The conformance layer's cost (--conformance): the same random-move loop at 1 thread through
# the bare engine (BatchedWorlds.step: arrays only, no infos) and through VecEnv's views.
LAYERS = {
    "engine": {},  # _core.BatchedWorlds.step, same-step autoreset, no infos
    "next_step": {},  # VecEnv default: Gymnasium's next-step autoreset, per-world arrays
    "same_step": {"autoreset_mode": "same_step"},  # final_obs / final_info
    "flat": {"flatten_agents": True},  # one sub-environment per agent
}


def layer_rate(layer, agents, num_envs, steps):
    env = firefleet.VecEnv(num_envs=num_envs, agents=agents, threads=1, seed=0, **LAYERS[layer])
    shape = env.action_space.shape
    fixed = np.random.default_rng(0).integers(0, 9, size=shape)
    if layer == "engine":
        worlds = firefleet._core.BatchedWorlds(env.options, num_envs, 1, "same_step", num_envs)
        worlds.reset(np.arange(num_envs, dtype=np.uint64))
        step = lambda: worlds.step(fixed, False)  # noqa: E731
    else:
        step = lambda: env.step(fixed)  # noqa: E731
    for _ in range(20):
        step()
    start = time.perf_counter()
    for _ in range(steps):
        step()
    return steps * num_envs * agents / (time.perf_counter() - start)


def conformance(agents, num_envs, steps, repeats):
    """Median agent-steps/s of each layer, the layers interleaved within every repeat."""
    rates = {layer: [] for layer in LAYERS}
    for _ in range(repeats):
        for layer in LAYERS:
            rates[layer].append(layer_rate(layer, agents, num_envs, steps))
    return {layer: statistics.median(r) for layer, r in rates.items()}


def median_rate(fn, repeats):
    rates = []
    for _ in range(repeats):
        n, s = fn()
        rates.append(n / s)
    return statistics.median(rates)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--agents", default="10,50", help="fleet sizes, comma-separated")
    p.add_argument("--episodes", type=int, default=100, help="episodes for cli and ParallelEnv")
    p.add_argument("--num-envs", type=int, default=64, help="VecEnv worlds")
    p.add_argument("--steps", type=int, default=1000, help="VecEnv steps per run")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "bin", "firefleet"))
    p.add_argument("--json", help="also write the figures to FILE")
    p.add_argument("--conformance", action="store_true",
                   help="only the conformance layer's cost: engine vs VecEnv views, 1 thread")
    a = p.parse_args()

    m = lambda x: f"{x / 1e6:.2f} M"  # noqa: E731
    if a.conformance:
        print(f"Agent-steps/s at 1 thread, random moves, medians of {a.repeats} interleaved runs; "
              f"{a.num_envs} worlds x {a.steps} steps; gymnasium importable: "
              f"{firefleet.spaces.HAVE_GYMNASIUM}.\n")
        print("| agents | engine (no infos) | VecEnv next_step | same_step | flat view "
              "| next_step / engine |")
        print("|---|---|---|---|---|---|")
        out = []
        for agents in [int(x) for x in a.agents.split(",")]:
            r = conformance(agents, a.num_envs, a.steps, a.repeats)
            out.append({"agents": agents, **r})
            print(f"| {agents} | {m(r['engine'])} | {m(r['next_step'])} | {m(r['same_step'])} "
                  f"| {m(r['flat'])} | {r['next_step'] / r['engine']:.2f} |", flush=True)
        if a.json:
            with open(a.json, "w") as f:
                json.dump({"repeats": a.repeats, "conformance": out}, f, indent=2)
        return

    rows = []
    for agents in [int(x) for x in a.agents.split(",")]:
        episodes = max(1, a.episodes * 10 // agents)  # about the same agent-steps per size
        r = {"agents": agents, "episodes": episodes, "num_envs": a.num_envs}
        r["cli_1t"] = median_rate(lambda: cli_eval(a.bin, agents, episodes, 1), a.repeats)
        r["cli_2t"] = median_rate(lambda: cli_eval(a.bin, agents, episodes, 2), a.repeats)
        r["parallel_env"] = median_rate(lambda: parallel_env(agents, episodes), a.repeats)
        for t in (1, 2):
            for policy in ("heuristic", "random"):
                r[f"vec_{policy}_{t}t"] = median_rate(
                    lambda: vec_env(agents, a.num_envs, t, a.steps, policy), a.repeats)
        rows.append(r)
        print(f"agents {agents}: done", file=sys.stderr)

    print(f"Agent-steps/s, medians of {a.repeats} runs; {os.cpu_count()} cores; "
          f"VecEnv {a.num_envs} worlds x {a.steps} steps.\n")
    print("| agents | cli eval 1 thread | cli eval 2 threads | ParallelEnv | CLI / ParallelEnv "
          "| VecEnv heuristic 1 t | VecEnv heuristic 2 t | VecEnv random 1 t | VecEnv random 2 t |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['agents']} | {m(r['cli_1t'])} | {m(r['cli_2t'])} | {m(r['parallel_env'])} "
              f"| {r['cli_1t'] / r['parallel_env']:.1f}x | {m(r['vec_heuristic_1t'])} "
              f"| {m(r['vec_heuristic_2t'])} | {m(r['vec_random_1t'])} "
              f"| {m(r['vec_random_2t'])} |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({"repeats": a.repeats, "rows": rows}, f, indent=2)


if __name__ == "__main__":
    main()
