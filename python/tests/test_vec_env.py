import subprocess

import numpy as np
import pytest

import flotilla
from conftest import BIN, scenario


def random_actions(rng, env, steps):
    return rng.uniform(-1, 1, (steps, env.num_envs, env.num_agents, 2)).astype(np.float32)


def test_shapes_and_dtypes(paper_2usv):
    env = flotilla.VecEnv(paper_2usv, num_envs=8, seed=1)
    assert (env.num_envs, env.num_agents, env.action_dim) == (8, 2, 2)
    obs = env.reset()
    assert obs.dtype == np.float32 and obs.shape == (8, 2, env.obs_dim)
    assert not obs.flags.writeable
    actions = np.zeros((8, 2, 2), dtype=np.float32)
    obs, rewards, terminated, truncated, info = env.step(actions)
    assert obs.shape == (8, 2, env.obs_dim) and obs.dtype == np.float32
    assert rewards.shape == (8, 2) and rewards.dtype == np.float32
    assert terminated.shape == (8,) and terminated.dtype == np.bool_
    assert truncated.shape == (8,) and truncated.dtype == np.bool_
    for key, dtype in [("success", np.bool_), ("usv_collisions", np.int32),
                       ("obstacle_collisions", np.int32), ("threat", np.int32),
                       ("disconnected", np.bool_), ("episode_success", np.bool_),
                       ("episode_return", np.float32)]:
        assert info[key].shape == (8,) and info[key].dtype == dtype, key
    assert info["final_obs"].shape == obs.shape


@pytest.mark.parametrize("name,num_envs", [("paper_2usv", 3), ("paper_4usv", 2),
                                           ("mpe_simple_spread", 4)])
def test_seeded_trace_equals_the_cpp_vec_env(tmp_path, name, num_envs):
    path = scenario(name)
    env = flotilla.VecEnv(path, num_envs=num_envs, seed=7)
    # Long enough that every env finishes and auto-resets at least once.
    actions = random_actions(np.random.default_rng(11), env, 130)
    (tmp_path / "actions.bin").write_bytes(actions.tobytes())
    subprocess.run([str(BIN / "flotilla-vec-env-trace"), path, str(num_envs), "7",
                    str(tmp_path / "actions.bin"), str(tmp_path / "trace.bin")], check=True)
    cpp = np.fromfile(tmp_path / "trace.bin", dtype=np.float32)
    ours = [env.reset().copy().ravel()]
    ended = 0
    for a in actions:
        obs, rewards, terminated, truncated, _ = env.step(a)
        ended += int(np.sum(terminated | truncated))
        ours += [obs.ravel().copy(), rewards.ravel().copy(),
                 terminated.astype(np.float32), truncated.astype(np.float32)]
    ours = np.concatenate(ours)
    assert ended >= num_envs
    assert cpp.shape == ours.shape
    np.testing.assert_array_equal(cpp, ours)


def test_env_e_does_not_depend_on_the_number_of_envs(paper_2usv):
    one = flotilla.VecEnv(paper_2usv, num_envs=1, seed=5)
    four = flotilla.VecEnv(paper_2usv, num_envs=4, seed=5, threads=2)
    np.testing.assert_array_equal(one.reset()[0], four.reset()[0])
    rng = np.random.default_rng(2)
    for _ in range(60):
        a = rng.uniform(-1, 1, (4, 2, 2)).astype(np.float32)
        o1 = one.step(np.ascontiguousarray(a[:1]))[0]
        o4 = four.step(a)[0]
        np.testing.assert_array_equal(o1[0], o4[0])


def test_a_finished_env_reports_its_last_observation_and_episode(paper_2usv):
    env = flotilla.VecEnv(paper_2usv, num_envs=2, seed=3)
    env.reset()
    zero = np.zeros((2, 2, 2), dtype=np.float32)
    for _ in range(200):
        obs, _, terminated, truncated, info = env.step(zero)
        done = terminated | truncated
        if done.any():
            # The auto-reset's first observation differs from the episode's last.
            assert not np.array_equal(info["final_obs"][done], obs[done])
            return
    pytest.fail("no episode ended in 200 steps of paper_2usv (max_steps 50)")


def test_apf_actions_steer_every_env_to_success(paper_2usv):
    env = flotilla.VecEnv(paper_2usv, num_envs=4, seed=1)
    env.reset()
    successes = 0
    for _ in range(50):
        _, _, _, _, info = env.step(flotilla.apf_actions(env))
        successes += int(info["episode_success"].sum())
    assert successes >= 4
