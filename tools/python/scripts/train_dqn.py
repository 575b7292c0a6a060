#!/usr/bin/env python3
"""Trains a small shared DQN (MADQN, SPEC §3) with torch against firefleet.VecEnv, exports it.

    PYTHONPATH=build/python python3 tools/python/scripts/train_dqn.py --seconds 120 \
        --out out/torch_dqn.ffm
    build/bin/firefleet eval --policy madqn --model out/torch_dqn.ffm --episodes 200

Reads top to bottom: hyper-parameters in one dataclass (printed at the start), explicit seeds, a
linear epsilon schedule where exploring means "ask the heuristic" (as the paper's MADQN), one
replay buffer shared by all agents (only agents with c = true add transitions), a target
network synced every `target_sync` updates, one gradient update per VecEnv step. The env is
VecEnv's flat view (`flatten_agents=True`: one gymnasium.vector sub-environment per agent, the
loop of a single-agent DQN written for gymnasium.vector). At the end the
network is written as a .ffm (paper features, argmax rule) and, with --eval-episodes, scored by
`firefleet eval`.
"""

import argparse
import dataclasses
import json
import os
import subprocess
import time

import numpy as np
import torch
from torch import nn

import firefleet

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))


@dataclasses.dataclass
class Config:
    seconds: float = 60.0  # training time budget (wall clock)
    seed: int = 0
    num_envs: int = 16  # VecEnv worlds
    agents: int = 10
    threads: int = 1  # VecEnv threads (torch takes the other core)
    t_limit: int = 100  # training episodes are capped (SPEC §3)
    hidden: tuple = (64, 64)
    replay: int = 200_000
    prefill: int = 5_000  # heuristic transitions before the first update
    batch: int = 64
    lr: float = 5e-4
    gamma: float = 0.95
    target_sync: int = 1_000  # updates between target-network copies
    eps_start: float = 1.0
    eps_end: float = 0.15
    eps_updates: int = 10_000  # linear decay over this many updates
    out: str = "out/torch_dqn.ffm"
    eval_episodes: int = 0  # score the exported model with `firefleet eval` (0 = don't)


def make_net(features, hidden):
    layers, n = [], features
    for h in hidden:
        layers += [nn.Linear(n, h), nn.ReLU()]
        n = h
    layers.append(nn.Linear(n, 9))
    return nn.Sequential(*layers)


class Replay:
    """Uniform replay of (s, a, r, s', done) in preallocated numpy arrays."""

    def __init__(self, capacity, features):
        self.s = np.zeros((capacity, features), np.float32)
        self.s2 = np.zeros((capacity, features), np.float32)
        self.a = np.zeros(capacity, np.int64)
        self.r = np.zeros(capacity, np.float32)
        self.done = np.zeros(capacity, np.float32)
        self.capacity, self.size, self.next = capacity, 0, 0

    def add(self, s, a, r, s2, done):
        for i in range(len(a)):  # a few dozen rows per step
            j = self.next
            self.s[j], self.a[j], self.r[j], self.s2[j], self.done[j] = s[i], a[i], r[i], s2[i], done[i]
            self.next = (j + 1) % self.capacity
            self.size = min(self.size + 1, self.capacity)

    def sample(self, rng, n):
        j = rng.integers(0, self.size, size=n)
        return (torch.from_numpy(self.s[j]), torch.from_numpy(self.a[j]),
                torch.from_numpy(self.r[j]), torch.from_numpy(self.s2[j]),
                torch.from_numpy(self.done[j]))


def export(net, path, notes):
    linears = [m for m in net if isinstance(m, nn.Linear)]
    firefleet.save_model(path, [m.weight.detach().numpy() for m in linears],
                         [m.bias.detach().numpy() for m in linears], layout="paper",
                         action_rule="argmax", notes=notes)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    for f in dataclasses.fields(Config):
        if f.type is not tuple:
            p.add_argument("--" + f.name.replace("_", "-"), type=type(f.default), default=f.default)
    c = Config(**{k: v for k, v in vars(p.parse_args()).items()})
    print("train_dqn:", json.dumps(dataclasses.asdict(c)), flush=True)

    rng = np.random.default_rng(c.seed)
    torch.manual_seed(c.seed)
    # The flat view: one gymnasium.vector sub-environment per agent (num_envs x agents of them),
    # as a single-agent DQN sees them; Gymnasium's default next-step autoreset.
    env = firefleet.VecEnv(num_envs=c.num_envs, agents=c.agents, threads=c.threads, seed=c.seed,
                           t_limit=c.t_limit, flatten_agents=True)
    features = env.single_observation_space.shape[0]
    q, target = make_net(features, c.hidden), make_net(features, c.hidden)
    target.load_state_dict(q.state_dict())
    opt = torch.optim.Adam(q.parameters(), lr=c.lr)
    replay = Replay(c.replay, features)

    obs, infos = env.reset(seed=c.seed)
    restarted = np.zeros(env.num_envs, dtype=bool)  # the last step ended these sub-environments
    updates, steps, episodes, finals = 0, 0, 0, []
    start = time.perf_counter()
    while time.perf_counter() - start < c.seconds:
        eps = c.eps_start + min(1.0, updates / c.eps_updates) * (c.eps_end - c.eps_start)
        if replay.size < c.prefill:
            eps = 1.0
        # Act: greedy Q for agents with c = true, the heuristic with probability eps. Agents
        # with c = false follow the approach rule inside the env whatever we send.
        with torch.no_grad():
            greedy = q(torch.from_numpy(obs)).argmax(1).numpy()
        explore = rng.random(env.num_envs) < eps
        actions = np.where(explore, env.heuristic_actions(), greedy)
        # Only agents with c = true before this step learn from it, and not from the step that
        # starts a new episode (next-step autoreset: its obs is the last episode's end).
        active = infos["memory"] & ~restarted

        next_obs, rewards, term, trunc, infos = env.step(actions)
        # t_limit cuts bootstrap: only terminations end the TD target.
        replay.add(obs[active], actions[active], rewards[active], next_obs[active], term[active])
        obs = next_obs
        restarted = term | trunc
        steps += 1
        ended = infos.get("_outcome", np.zeros(env.num_envs, dtype=bool))[::c.agents]
        episodes += int(ended.sum())
        finals += infos["f"][::c.agents][ended].tolist()

        if replay.size >= c.prefill:
            s, a, r, s_next, d = replay.sample(rng, c.batch)
            with torch.no_grad():
                # TD target: r + gamma * max_a' Q_target(s', a') unless s' is terminal.
                y = r + c.gamma * (1.0 - d) * target(s_next).max(1).values
            pred = q(s).gather(1, a[:, None]).squeeze(1)
            loss = nn.functional.mse_loss(pred, y)
            opt.zero_grad()
            loss.backward()
            opt.step()
            updates += 1
            if updates % c.target_sync == 0:
                target.load_state_dict(q.state_dict())
        if steps % 500 == 0:
            recent = np.mean(finals[-50:]) if finals else float("nan")
            print(f"step {steps} updates {updates} eps {eps:.2f} episodes {episodes} "
                  f"replay {replay.size} mean f (last 50) {recent:.3f}", flush=True)

    wall = time.perf_counter() - start
    os.makedirs(os.path.dirname(os.path.abspath(c.out)), exist_ok=True)
    export(q, c.out, f"tools/python/scripts/train_dqn.py {json.dumps(dataclasses.asdict(c))}; "
                     f"{updates} updates, {steps} VecEnv steps, {wall:.0f} s")
    summary = {"out": c.out, "updates": updates, "env_steps": steps,
               "agent_steps": steps * c.num_envs * c.agents, "episodes": episodes,
               "wall_s": wall}
    if c.eval_episodes > 0:
        exe = os.path.join(os.environ.get("FIREFLEET_BIN", os.path.join(ROOT, "build", "bin")),
                           "firefleet")
        ev = subprocess.run([exe, "eval", "--policy", "madqn", "--model", c.out, "--episodes",
                             str(c.eval_episodes), "--json", "-"], check=True,
                            capture_output=True, text=True)
        r = json.loads(ev.stdout)
        summary["eval"] = {k: r[k] for k in ("episodes", "loss", "limited", "win", "mean_f")}
    print(json.dumps(summary), flush=True)


if __name__ == "__main__":
    main()
