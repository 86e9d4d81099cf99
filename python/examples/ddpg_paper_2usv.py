#!/usr/bin/env python3
"""Independent DDPG in PyTorch on Flotilla's paper_2usv, through the Python bindings.

Each USV has its own actor (obs -> 64 -> 64 -> 2, tanh) and critic (obs + action -> 64 -> 64
-> 1), as `experiment_paper_2usv_ddpg` trains them in C++. The script steps a flotilla.VecEnv,
trains for --minutes, writes OUT/policy.pb with flotilla.write_policy, and evaluates it beside
the APF baseline on the same episodes. The file then runs in `flotilla eval --policy` and
`flotilla-actor` like any policy the C++ learner exports.

    PYTHONPATH=build/python python3 python/examples/ddpg_paper_2usv.py --minutes 5
"""

import argparse
import copy
import os
import time

# One BLAS thread: numpy's and torch's OpenBLAS would otherwise spin a thread per core
# beside the training thread.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402 (after the BLAS setting)
import torch  # noqa: E402
from torch import nn  # noqa: E402

import flotilla  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_SCENARIO = os.path.normpath(
    os.path.join(HERE, "..", "..", "deploy", "configs", "paper_2usv.textproto"))


def mlp(sizes, out_act=None):
    layers = []
    for i, (a, b) in enumerate(zip(sizes[:-1], sizes[1:])):
        layers.append(nn.Linear(a, b))
        if i < len(sizes) - 2:
            layers.append(nn.ReLU())
    if out_act is not None:
        layers.append(out_act)
    return nn.Sequential(*layers)


class Agent:
    """One USV's actor and critic with their target copies and Adam optimisers."""

    def __init__(self, obs_dim, lr):
        self.actor = mlp([obs_dim, 64, 64, 2], nn.Tanh())
        self.critic = mlp([obs_dim + 2, 64, 64, 1])
        self.target_actor = copy.deepcopy(self.actor)
        self.target_critic = copy.deepcopy(self.critic)
        self.actor_opt = torch.optim.Adam(self.actor.parameters(), lr=lr)
        self.critic_opt = torch.optim.Adam(self.critic.parameters(), lr=lr)

    def update(self, o, a, r, o2, term, gamma, tau, clip, action_l2):
        with torch.no_grad():
            q2 = self.target_critic(torch.cat([o2, self.target_actor(o2)], 1)).squeeze(1)
            y = r + gamma * (1 - term) * q2
        q = self.critic(torch.cat([o, a], 1)).squeeze(1)
        critic_loss = ((q - y) ** 2).mean()
        self.critic_opt.zero_grad()
        critic_loss.backward()
        nn.utils.clip_grad_norm_(self.critic.parameters(), clip)
        self.critic_opt.step()
        mu = self.actor(o)
        actor_loss = -self.critic(torch.cat([o, mu], 1)).mean() + action_l2 * (mu ** 2).mean()
        self.actor_opt.zero_grad()
        actor_loss.backward()
        nn.utils.clip_grad_norm_(self.actor.parameters(), clip)
        self.actor_opt.step()
        with torch.no_grad():
            for net, target in ((self.actor, self.target_actor), (self.critic, self.target_critic)):
                for p, tp in zip(net.parameters(), target.parameters()):
                    tp.mul_(1 - tau).add_(tau * p)

    def layers(self):
        """The actor as flotilla.write_policy's (W, b) pairs."""
        return [(m.weight.detach().numpy().copy(), m.bias.detach().numpy().copy())
                for m in self.actor if isinstance(m, nn.Linear)]


class Replay:
    """A ring of (obs, action, reward, next obs, terminated) rows of the whole fleet."""

    def __init__(self, capacity, k, obs_dim, rng):
        self.o = np.zeros((capacity, k, obs_dim), np.float32)
        self.a = np.zeros((capacity, k, 2), np.float32)
        self.r = np.zeros((capacity, k), np.float32)
        self.o2 = np.zeros((capacity, k, obs_dim), np.float32)
        self.term = np.zeros(capacity, np.float32)
        self.size, self.at, self.rng = 0, 0, rng

    def add(self, o, a, r, o2, term):
        n = len(o)
        idx = (self.at + np.arange(n)) % len(self.o)
        self.o[idx], self.a[idx], self.r[idx], self.o2[idx], self.term[idx] = o, a, r, o2, term
        self.at = (self.at + n) % len(self.o)
        self.size = min(self.size + n, len(self.o))

    def sample(self, batch):
        i = self.rng.integers(0, self.size, batch)
        return [torch.from_numpy(x[i]) for x in (self.o, self.a, self.r, self.o2, self.term)]


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default=DEFAULT_SCENARIO, help="scenario .textproto")
    p.add_argument("--out", default="runs/python-ddpg", help="folder for policy.pb")
    p.add_argument("--minutes", type=float, default=5.0, help="training wall time")
    p.add_argument("--seed", type=int, default=1, help="env and network seed")
    p.add_argument("--envs", type=int, default=16, help="envs stepped together")
    p.add_argument("--batch", type=int, default=256)
    p.add_argument("--samples-per-insert", type=float, default=32.0,
                   help="sampled rows per stored row (sets the updates per env step)")
    p.add_argument("--eval-episodes", type=int, default=500)
    args = p.parse_args()

    torch.set_num_threads(1)
    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    env = flotilla.VecEnv(args.scenario, num_envs=args.envs, seed=args.seed)
    k, d = env.num_agents, env.obs_dim
    agents = [Agent(d, 1e-3) for _ in range(k)]
    replay = Replay(1_000_000, k, d, rng)
    warmup, sigma_start, sigma_end, decay = 3000, 0.3, 0.05, 300_000
    updates_per_step = args.envs * args.samples_per_insert / args.batch

    obs = env.reset().copy()
    start = time.monotonic()
    last_print, steps, updates, owed = start, 0, 0, 0.0
    episodes, recent = 0, []
    while time.monotonic() - start < args.minutes * 60:
        if steps < warmup:
            act = rng.uniform(-1, 1, (args.envs, k, 2)).astype(np.float32)
        else:
            with torch.no_grad():
                t = torch.from_numpy(obs)
                act = np.stack([agents[i].actor(t[:, i]).numpy() for i in range(k)], 1)
            sigma = sigma_end + (sigma_start - sigma_end) * max(0.0, 1 - steps / decay)
            act = np.clip(act + rng.normal(0, sigma, act.shape), -1, 1).astype(np.float32)
        next_obs, rew, term, trunc, info = env.step(act)
        done = term | trunc
        final = np.where(done[:, None, None], info["final_obs"], next_obs)
        replay.add(obs, act, rew, final, term.astype(np.float32))
        obs = next_obs.copy()
        steps += args.envs
        for e in np.flatnonzero(done):
            episodes += 1
            recent = (recent + [bool(info["episode_success"][e])])[-100:]
        if replay.size >= warmup:
            owed += updates_per_step
            while owed >= 1:
                o, a, r, o2, tm = replay.sample(args.batch)
                for i, agent in enumerate(agents):
                    agent.update(o[:, i], a[:, i], r[:, i], o2[:, i], tm, 0.95, 0.01, 0.5, 1e-3)
                updates += 1
                owed -= 1
        now = time.monotonic()
        if now - last_print >= 10:
            last_print = now
            share = np.mean(recent) if recent else 0.0
            print(f"{now - start:6.0f} s | env steps {steps:8d} | updates {updates:6d} | "
                  f"episodes {episodes:6d} | training success (last 100) {share:.2f}", flush=True)

    os.makedirs(args.out, exist_ok=True)
    path = os.path.join(args.out, "policy.pb")
    flotilla.write_policy(path, [a.layers() for a in agents], args.scenario, version=updates)
    wall = time.monotonic() - start
    print(f"trained {wall:.0f} s: {steps} env steps, {updates} updates; wrote {path}")
    for name, controller in (("DDPG (PyTorch)", flotilla.Policy(path)), ("APF", "apf")):
        m = flotilla.evaluate(args.scenario, controller, episodes=args.eval_episodes, seed=1)
        print(f"{name:15s} success {m['success_rate']:.3f}  USV collisions "
              f"{m['usv_collision_rate']:.3f}  obstacle collisions "
              f"{m['obstacle_collision_rate']:.3f}  return {m['mean_return']:.2f}  "
              f"({args.eval_episodes} episodes from seed 1)")
    print(f"the same with the CLI: flotilla eval --config {args.scenario} --policy {path} "
          f"--episodes {args.eval_episodes} --json")


if __name__ == "__main__":
    main()
