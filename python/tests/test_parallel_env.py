import numpy as np
import pytest

import flotilla


def run_episode(env, policy):
    obs, infos = env.reset()
    steps, rewards = 0, {a: 0.0 for a in env.possible_agents}
    while env.agents:
        obs, r, terms, truncs, infos = env.step(policy(env, obs))
        for a, v in r.items():
            rewards[a] += v
        steps += 1
    return steps, rewards, infos


def test_the_parallel_api(paper_2usv):
    env = flotilla.ParallelEnv(paper_2usv, seed=1)
    assert env.possible_agents == ["usv_0", "usv_1"]
    assert env.agents == []
    obs, infos = env.reset(seed=4)
    assert env.agents == env.possible_agents and set(infos) == set(env.agents)
    for a in env.agents:
        space = env.observation_space(a)
        assert obs[a].dtype == np.float32 and obs[a].shape == space.shape
        assert env.action_space(a).shape == (2,)
        assert env.action_space(a).contains(env.action_space(a).sample())
    obs, rewards, terms, truncs, infos = env.step(
        {a: env.action_space(a).sample() for a in env.agents})
    for d in (obs, rewards, terms, truncs, infos):
        assert set(d) == set(env.possible_agents)
    assert isinstance(rewards["usv_0"], float) and isinstance(terms["usv_0"], bool)
    assert set(infos["usv_0"]) >= {"success", "usv_collisions", "obstacle_collisions", "threat",
                                   "disconnected"}
    assert env.state().shape == (2 * env.observation_space("usv_0").shape[0],)
    assert env.metadata["render_modes"] == ["rgb_array"] and env.render_mode is None
    env.close()


def test_done_agents_leave_and_step_then_needs_reset(paper_2usv):
    env = flotilla.ParallelEnv(paper_2usv, seed=1)
    zero = lambda env, obs: {a: np.zeros(2, np.float32) for a in env.agents}  # noqa: E731
    steps, _, _ = run_episode(env, zero)
    assert steps == 50  # paper_2usv's max_steps: truncated
    assert env.agents == []
    with pytest.raises(RuntimeError, match="call reset"):
        env.step({})


def test_apf_episodes_match_flotilla_eval(paper_2usv):
    # ParallelEnv(seed) runs the episodes `flotilla eval --seed` runs.
    env = flotilla.ParallelEnv(paper_2usv, seed=1)
    apf = lambda env, obs: env.apf_actions()  # noqa: E731
    successes = 0
    for _ in range(10):
        _, _, infos = run_episode(env, apf)
        successes += infos["usv_0"]["success"]
    expected = flotilla.evaluate(paper_2usv, "apf", episodes=10, seed=1)
    assert successes / 10 == expected["success_rate"]


def test_reset_with_a_seed_repeats_the_episode(paper_2usv):
    env = flotilla.ParallelEnv(paper_2usv)
    first, _ = env.reset(seed=9)
    env.step({a: np.ones(2, np.float32) for a in env.agents})
    again, _ = env.reset(seed=9)
    for a in env.agents:
        np.testing.assert_array_equal(first[a], again[a])
    other, _ = env.reset()
    assert any(not np.array_equal(first[a], other[a]) for a in env.agents)


def test_render_draws_the_episode_so_far(paper_2usv):
    env = flotilla.ParallelEnv(paper_2usv, seed=1, render_mode="rgb_array", render_size=200)
    env.reset()
    start = env.render()
    assert start.shape == (200, 200, 3) and start.dtype == np.uint8
    for _ in range(20):
        env.step(env.apf_actions())
    later = env.render()
    assert len(np.unique(later.reshape(-1, 3), axis=0)) > 5
    assert not np.array_equal(start, later)  # the paths grew
    assert flotilla.ParallelEnv(paper_2usv).render() is None


def test_a_mixed_fleet_is_refused_with_its_name():
    from conftest import scenario
    with pytest.raises(ValueError, match="mixed fleet"):
        flotilla.ParallelEnv(scenario("fleet_size/mixed_2_4usv"))
