#!/usr/bin/env python3
"""Env-steps/s from Python against `flotilla bench sim` in the same sitting, and the
per-step cost of ParallelEnv over the core Env.

VecEnv with E envs on one thread, uniform random actions drawn in numpy (the draw is timed,
as bench sim times its own): once per step, and once per block of 16 steps (numpy's fixed
cost per call then counts once for 16 steps), with a 1-env VecEnv's step for the call's own
cost. Prints one JSON line.

    PYTHONPATH=build/python python3 python/examples/bench_vec_env.py --flotilla build/bin/flotilla
"""

import argparse
import json
import os
import subprocess
import time

import numpy as np

import flotilla

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_SCENARIO = os.path.normpath(
    os.path.join(HERE, "..", "..", "deploy", "configs", "paper_2usv.textproto"))


def vec_env_rate(scenario, envs, seconds, seed, block):
    """Env steps/s with the actions of `block` steps drawn by one numpy call."""
    env = flotilla.VecEnv(scenario, num_envs=envs, seed=seed)
    env.reset()
    rng = np.random.default_rng(seed)
    actions = np.empty((block, envs, env.num_agents, 2), np.float32)
    steps_per_draw = 16 // block

    def run(limit):
        steps, start = 0, time.perf_counter()
        while True:
            for _ in range(steps_per_draw):
                # Uniform in [-1, 1), drawn as float32 into one buffer (no float64 copy).
                rng.random(out=actions, dtype=np.float32)
                np.multiply(actions, 2, out=actions)
                np.subtract(actions, 1, out=actions)
                for b in range(block):
                    env.step(actions[b])
            steps += 16 * envs
            elapsed = time.perf_counter() - start
            if elapsed >= limit:
                return steps / elapsed

    run(min(0.3, seconds / 5))  # warm-up, as bench sim does
    return run(seconds)


def per_step_us(step, reset, seconds):
    reset()
    n, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        if not step():
            reset()
        n += 1
    return (time.perf_counter() - start) / n * 1e6


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default=DEFAULT_SCENARIO)
    p.add_argument("--envs", type=int, default=256)
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--flotilla", default="flotilla", help="the flotilla executable")
    args = p.parse_args()

    cpp = json.loads(subprocess.run(
        [args.flotilla, "bench", "sim", "--config", args.scenario, "--envs", str(args.envs),
         "--seconds", str(args.seconds), "--seed", str(args.seed), "--json"],
        check=True, capture_output=True, text=True).stdout)
    python = vec_env_rate(args.scenario, args.envs, args.seconds, args.seed, block=1)
    python_block = vec_env_rate(args.scenario, args.envs, args.seconds, args.seed, block=16)

    one = flotilla.VecEnv(args.scenario, num_envs=1, seed=args.seed)
    one_actions = np.zeros((1, one.num_agents, 2), np.float32)
    call_us = per_step_us(lambda: one.step(one_actions) is not None, one.reset, args.seconds)

    core = flotilla.Env(args.scenario, seed=args.seed)
    k = core.num_usvs
    zeros = np.zeros((k, 2), np.float32)
    core_us = per_step_us(lambda: not any(core.step(zeros)[2:4]), core.reset, args.seconds)
    par = flotilla.ParallelEnv(args.scenario, seed=args.seed)
    acts = {a: np.zeros(2, np.float32) for a in par.possible_agents}
    par_us = per_step_us(lambda: (par.step(acts), bool(par.agents))[1], par.reset, args.seconds)

    print(json.dumps({
        "bench": "python_vec_env", "scenario": cpp["scenario"], "envs": args.envs,
        "cpp_env_steps_per_s": round(cpp["env_steps_per_s"]),
        "python_env_steps_per_s": round(python),
        "python_share_of_cpp": round(python / cpp["env_steps_per_s"], 3),
        "python_block16_env_steps_per_s": round(python_block),
        "python_block16_share_of_cpp": round(python_block / cpp["env_steps_per_s"], 3),
        "one_env_vec_step_us": round(call_us, 2), "env_step_us": round(core_us, 2), "parallel_env_step_us": round(par_us, 2),
        "parallel_env_overhead_us": round(par_us - core_us, 2)}))


if __name__ == "__main__":
    main()
