#!/usr/bin/env python3
"""Why a set-based policy's fleet fails a layout: which USVs end outside their target, and
which part of their observation holds them there.

Runs E episodes of a SLOTS scenario (one env each, VecEnv seed 1) with the policy. For every
USV outside its matched target at the end of a failed episode ("stalled") it prints where
that target sits in the line of targets (0 = an end), and the policy's action on the USV's
last observation: as observed, then with one kind of input hidden (the other targets, the
obstacles, the other USVs, features 1-2), then with the obstacles hidden beyond a rim
distance; and the success rate of the same episodes with those obstacles hidden from the
policy at every step. "toward" is the action's component along the direction to the
matched target: an action near zero that grows large once a kind is hidden names that kind
as the brake. Prints one JSON line.

    PYTHONPATH=build/python python3 python/examples/stall_attribution.py \\
        --policy RUN_DIR/best_policy.pb --config deploy/configs/any_fleet/side_6usv.textproto
"""

import argparse
import json
import sys

import numpy as np

import flotilla

OWN = 7      # SLOTS features 0-6: flag, position (or walls), velocity, matched target
TARGET = 3   # per other target: relative x, y, mask
OBSTACLE = 6  # per obstacle slot: relative x, y, radius, vx, vy, mask
TARGET_RADIUS_SLACK = 1e-6


def run_episodes(env, policy, episodes, observe=lambda obs: obs, frames=None, max_steps=None):
    """Last observation and success of each env's first episode; the policy sees
    observe(obs). With a list `frames`, every step's observations [E, K, D] are appended to
    it, an ended episode repeating its final one, and the final ones last; max_steps bounds
    the steps."""
    obs = env.reset().copy()
    done = np.zeros(episodes, bool)
    success = np.zeros(episodes, bool)
    last = np.zeros_like(obs)
    step = 0
    while not done.all() and (max_steps is None or step < max_steps):
        if frames is not None:
            frames.append(np.where(done[:, None, None], last, obs))
        actions = np.ascontiguousarray(policy.act(np.ascontiguousarray(observe(obs))),
                                       dtype=np.float32)
        obs_next, _, terminated, truncated, info = env.step(actions)
        finished = (terminated | truncated) & ~done
        last[finished] = info["final_obs"][finished]
        success[finished] = info["episode_success"][finished] > 0
        done |= finished
        obs = obs_next.copy()
        step += 1
    if frames is not None:
        frames.append(np.where(done[:, None, None], last, obs))
    return last, success


def line_position(row, neighbours):
    """0 when the row's matched target is at an end of the line the targets form, else its
    distance in targets from the nearer end."""
    points = [row[5:7]]
    for j in range(neighbours):
        slot = row[OWN + TARGET * j:OWN + TARGET * (j + 1)]
        if slot[2] > 0:
            points.append(slot[:2])
    points = np.array(points)
    centred = points - points.mean(axis=0)
    axis = np.linalg.svd(centred, full_matrices=False)[2][0]
    along = centred @ axis
    rank = int((along < along[0]).sum())
    return min(rank, len(points) - 1 - rank)


def add_run_arguments(ap):
    """The arguments every example of this kind takes: the policy, the scenario, the number
    of episodes and the scenario's slot counts."""
    ap.add_argument("--policy", required=True, help="a set-based policy.pb")
    ap.add_argument("--config", required=True, help="the SLOTS scenario the policy acts in")
    ap.add_argument("--episodes", type=int, default=100)
    ap.add_argument("--neighbours", type=int, default=7,
                    help="the scenario's observed_neighbours")
    ap.add_argument("--obstacles", type=int, default=3, help="the scenario's observed_obstacles")
    ap.add_argument("--target-size", type=float, default=0.1, help="target radius, m")


def open_run(a):
    """The policy and one env per episode (VecEnv seed 1) of parsed arguments a, or exits
    with the error that names what is wrong."""
    if a.episodes < 1:
        sys.exit("--episodes: must be >= 1")
    try:
        return flotilla.Policy(a.policy), flotilla.VecEnv(a.config, num_envs=a.episodes, seed=1)
    except ValueError as e:
        sys.exit(str(e))


def slot_offsets(a, env):
    """Where the obstacle slots and the other USVs' slots start in a row, or exits when
    --neighbours and --obstacles do not give the scenario's row size."""
    m, o = a.neighbours, a.obstacles
    first_obstacle = OWN + TARGET * m
    first_usv = first_obstacle + OBSTACLE * o
    if first_usv + 6 * m != env.obs_dim:
        sys.exit("--neighbours %d and --obstacles %d give %d values per USV; %s has %d (a SLOTS "
                 "scenario: set them to its observed_neighbours and observed_obstacles)"
                 % (m, o, first_usv + 6 * m, a.config, env.obs_dim))
    return first_obstacle, first_usv


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_run_arguments(ap)
    ap.add_argument("--ranges", default="0.3,0.5",
                    help="rim distances (m) beyond which obstacles are hidden")
    a = ap.parse_args()
    policy, env = open_run(a)
    m, o = a.neighbours, a.obstacles
    first_obstacle, first_usv = slot_offsets(a, env)
    def hide_far_obstacles(reach):
        """Empties the obstacle slots farther than reach (m) from their rim, in place."""
        def hide(x):
            for j in range(o):
                s = x[..., first_obstacle + OBSTACLE * j:first_obstacle + OBSTACLE * (j + 1)]
                far = (np.hypot(s[..., 0], s[..., 1]) - s[..., 2] > reach) & (s[..., 5] > 0)
                s[far] = 0
        return hide

    ranges = [float(r) for r in a.ranges.split(",")]
    last, success = run_episodes(env, policy, a.episodes)
    distance = np.linalg.norm(last[:, :, 5:7], axis=2)
    present = last[:, :, 0] > 0
    outside = present & (distance > a.target_size + TARGET_RADIUS_SLACK)
    stalled = [(e, i) for e in np.where(~success)[0] for i in np.where(outside[e])[0]]
    report = {"policy": a.policy, "config": a.config, "episodes": a.episodes,
              "success_rate": float(success.mean()), "stalled_usvs": len(stalled)}
    if stalled:
        rows = np.array([last[e, i] for e, i in stalled])
        to_target = rows[:, 5:7] / np.linalg.norm(rows[:, 5:7], axis=1, keepdims=True)

        def action_with(hide):
            x = rows.copy()
            hide(x)
            act = policy.act(np.ascontiguousarray(x[:, None, :]))[:, 0, :]
            return {"toward": round(float((act * to_target).sum(axis=1).mean()), 3),
                    "size": round(float(np.linalg.norm(act, axis=1).mean()), 3)}

        def hide_columns(lo, hi):
            def hide(x):
                x[:, lo:hi] = 0
            return hide


        positions = np.bincount([line_position(r, m) for r in rows]).tolist()
        report.update({
            "distance_to_target_m": round(float(distance[tuple(np.array(stalled).T)].mean()), 3),
            "position_in_target_line": positions,
            "as_observed": action_with(lambda x: None),
            "other_targets_hidden": action_with(hide_columns(OWN, first_obstacle)),
            "obstacles_hidden": action_with(hide_columns(first_obstacle, first_usv)),
            "other_usvs_hidden": action_with(hide_columns(first_usv, env.obs_dim)),
            "own_position_features_hidden": action_with(hide_columns(1, 3)),
        })
        for reach in ranges:
            report["obstacles_beyond_%gm_hidden" % reach] = action_with(hide_far_obstacles(reach))
    # The same episodes with the far obstacles hidden from the policy at every step.
    for reach in ranges:
        def observe(obs, hide=hide_far_obstacles(reach)):
            x = obs.copy()
            hide(x)
            return x
        again = flotilla.VecEnv(a.config, num_envs=a.episodes, seed=1)
        report["success_rate_obstacles_beyond_%gm_hidden" % reach] = float(
            run_episodes(again, policy, a.episodes, observe)[1].mean())
    print(json.dumps(report))


if __name__ == "__main__":
    main()
