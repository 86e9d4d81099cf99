#!/usr/bin/env python3
"""Which USVs of a failed episode reached their target and then left it, and what was near
them when they left.

Runs E episodes of a SLOTS scenario (one env each, VecEnv seed 1, as stall_attribution.py)
with the policy. A "leaver" is a USV outside its matched target at the end of a failed
episode that was inside it at some earlier step. For each leaver it reports the last step
it was inside, its distance to the target's centre then and at the end, its mean speed
after, and the nearest obstacle rim in its observation at that step, with whether that
obstacle was moving (the dynamic obstacles drift; the static ones do not). Prints one JSON
line.

    PYTHONPATH=build/python python3 python/examples/target_leavers.py \\
        --policy RUN_DIR/best_policy.pb --config deploy/configs/any_fleet/ring_8usv.textproto
"""

import argparse
import json

import numpy as np

from stall_attribution import OBSTACLE, add_run_arguments, open_run, run_episodes, slot_offsets


def nearest_obstacle(row, first_obstacle, slots):
    """(rim distance in m, moving) of the nearest observed obstacle, or None."""
    best = None
    for j in range(slots):
        s = row[first_obstacle + OBSTACLE * j:first_obstacle + OBSTACLE * (j + 1)]
        if s[5] <= 0:
            continue
        rim = float(np.hypot(s[0], s[1]) - s[2])
        if best is None or rim < best[0]:
            best = (round(rim, 3), bool(np.hypot(s[3], s[4]) > 1e-6))
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_run_arguments(ap)
    ap.add_argument("--max-steps", type=int, default=1000,
                    help="a bound on an episode's steps (the scenario's own ends it sooner)")
    a = ap.parse_args()
    policy, env = open_run(a)
    first_obstacle, _ = slot_offsets(a, env)
    recorded = []
    _, success = run_episodes(env, policy, a.episodes, frames=recorded, max_steps=a.max_steps)
    frames = np.stack(recorded)  # [T, E, K, D]
    distance = np.linalg.norm(frames[:, :, :, 5:7], axis=3)  # [T, E, K]
    present = frames[-1, :, :, 0] > 0
    inside = distance <= a.target_size
    leavers, never_reached = [], 0
    for e in np.where(~success)[0]:
        for i in np.where(present[e] & ~inside[-1, e, :])[0]:
            steps_inside = np.where(inside[:-1, e, i])[0]
            if steps_inside.size == 0:
                never_reached += 1
                continue
            t = int(steps_inside[-1])
            speed = np.linalg.norm(frames[t + 1:, e, i, 3:5], axis=1)
            leavers.append({
                "episode": int(e), "usv": int(i), "last_step_inside": t,
                "distance_then_m": round(float(distance[t, e, i]), 3),
                "distance_at_end_m": round(float(distance[-1, e, i]), 3),
                "mean_speed_after": round(float(speed.mean()), 3),
                "nearest_obstacle_then": nearest_obstacle(frames[t, e, i], first_obstacle, a.obstacles),
            })
    moving = sum(1 for r in leavers if r["nearest_obstacle_then"] and r["nearest_obstacle_then"][1])
    print(json.dumps({"policy": a.policy, "config": a.config, "episodes": a.episodes,
                      "success_rate": float(success.mean()), "leavers": len(leavers),
                      "leavers_with_a_moving_obstacle_nearest": moving,
                      "outside_and_never_inside": never_reached, "each": leavers}))


if __name__ == "__main__":
    main()
