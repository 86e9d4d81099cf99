import os

import numpy as np
import pytest

import flotilla


def test_a_bad_scenario_names_its_file_and_line(tmp_path):
    bad = tmp_path / "bad.textproto"
    bad.write_text('name: "x"\nnum_usvs: 2\nnot_a_field: 3\n')
    with pytest.raises(ValueError, match=r"bad\.textproto:3"):
        flotilla.VecEnv(str(bad), 4, 1)


def test_a_missing_scenario_names_the_file(tmp_path):
    missing = str(tmp_path / "nope.textproto")
    with pytest.raises((OSError, ValueError), match="nope.textproto"):
        flotilla.ParallelEnv(missing)


def test_actions_of_the_wrong_shape_dtype_or_value_are_refused(paper_2usv):
    env = flotilla.VecEnv(paper_2usv, 4, 1)
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros((4, 2, 2), np.float32))
    env.reset()
    with pytest.raises(ValueError, match=r"shape \[4, 2\], expected \[4, 2, 2\]"):
        env.step(np.zeros((4, 2), np.float32))
    with pytest.raises(TypeError, match="float64.*expected float32"):
        env.step(np.zeros((4, 2, 2)))
    nan = np.zeros((4, 2, 2), np.float32)
    nan[2, 1, 0] = np.nan
    with pytest.raises(ValueError, match="element 10 is nan"):
        env.step(nan)
    with pytest.raises(ValueError, match="C-contiguous"):
        env.step(np.zeros((4, 2, 4), np.float32)[:, :, ::2])
    with pytest.raises(ValueError, match="num_envs"):
        flotilla.VecEnv(paper_2usv, 0, 1)


def test_parallel_env_actions_are_checked_per_agent(paper_2usv):
    env = flotilla.ParallelEnv(paper_2usv)
    env.reset()
    with pytest.raises(ValueError, match="none for agent 'usv_1'"):
        env.step({"usv_0": np.zeros(2, np.float32)})
    with pytest.raises(ValueError, match="no active agent named 'usv_9'"):
        env.step({"usv_0": np.zeros(2), "usv_1": np.zeros(2), "usv_9": np.zeros(2)})
    with pytest.raises(TypeError, match="dtype int64"):
        env.step({"usv_0": np.zeros(2, np.int64), "usv_1": np.zeros(2, np.float32)})
    with pytest.raises(ValueError, match=r"shape \[3\]"):
        env.step({"usv_0": np.zeros(3, np.float32), "usv_1": np.zeros(2, np.float32)})
    with pytest.raises(ValueError, match="non-finite"):
        env.step({"usv_0": np.array([np.inf, 0], np.float32), "usv_1": np.zeros(2, np.float32)})


def test_write_policy_refuses_what_does_not_fit(tmp_path, paper_2usv):
    d = flotilla.VecEnv(paper_2usv, 1, 1).obs_dim
    good = [(np.zeros((8, d), np.float32), np.zeros(8, np.float32)),
            (np.zeros((2, 8), np.float32), np.zeros(2, np.float32))]
    path = str(tmp_path / "p.pb")
    with pytest.raises(ValueError, match="does not fit scenario 'paper_2usv'"):
        flotilla.write_policy(path, [good, good, good], paper_2usv)
    assert not os.path.exists(path)
    wrong_width = [(np.zeros((8, d), np.float32), np.zeros(8, np.float32)),
                   (np.zeros((2, 7), np.float32), np.zeros(2, np.float32))]
    with pytest.raises(ValueError, match=r"agents\[0\]"):
        flotilla.write_policy(path, [wrong_width, wrong_width], paper_2usv)
    with pytest.raises(ValueError, match="b must be 1-D"):
        flotilla.write_policy(path, [[(good[0][0], np.zeros(3, np.float32)), good[1]]] * 2,
                              paper_2usv)
    nan = np.full((2, 8), np.nan, np.float32)
    with pytest.raises(ValueError, match="non-finite"):
        flotilla.write_policy(path, [[good[0], (nan, good[1][1])]] * 2, paper_2usv)
    with pytest.raises(ValueError, match="activation 'gelu'"):
        flotilla.write_policy(path, [good, good], paper_2usv, hidden_activation="gelu")


def test_a_corrupt_policy_file_is_named(tmp_path, paper_2usv):
    bad = tmp_path / "policy.pb"
    bad.write_bytes(b"\x08\x96\x01 not a policy")
    with pytest.raises(ValueError, match="policy.pb"):
        flotilla.Policy(str(bad))
    with pytest.raises((OSError, ValueError), match="cannot open"):
        flotilla.Policy(str(tmp_path / "missing.pb"))


def test_a_controller_that_returns_nonsense_is_named(paper_2usv):
    with pytest.raises(ValueError, match="controller's actions: shape"):
        flotilla.evaluate(paper_2usv, lambda obs: np.zeros((2, 3), np.float32), episodes=1)
    with pytest.raises(ValueError, match="none of apf, random"):
        flotilla.evaluate(paper_2usv, "pid", episodes=1)


def test_render_without_rgb_array_mode_says_so(paper_2usv):
    env = flotilla.Env(paper_2usv)
    env.reset()
    with pytest.raises(RuntimeError, match="rgb_array"):
        env.render()
    with pytest.raises(ValueError, match="render_mode"):
        flotilla.ParallelEnv(paper_2usv, render_mode="human")
