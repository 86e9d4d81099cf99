import json
import subprocess

import numpy as np
import pytest

import flotilla
from conftest import scenario


def random_mlp(rng, sizes):
    return [(rng.normal(0, 0.5, (o, i)).astype(np.float32), rng.normal(0, 0.1, o).astype(np.float32))
            for i, o in zip(sizes[:-1], sizes[1:])]


def numpy_forward(layers, x):
    for n, (w, b) in enumerate(layers):
        x = x @ w.T + b
        x = np.tanh(x) if n == len(layers) - 1 else np.maximum(x, 0)
    return x


def flotilla_eval(flotilla_bin, *args):
    out = subprocess.run([str(flotilla_bin), "eval", "--json", *args], check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.splitlines()[0])


@pytest.fixture
def written(tmp_path, paper_2usv):
    env = flotilla.VecEnv(paper_2usv, num_envs=1, seed=1)
    rng = np.random.default_rng(0)
    agents = [random_mlp(rng, [env.obs_dim, 32, 32, 2]) for _ in range(2)]
    path = str(tmp_path / "policy.pb")
    flotilla.write_policy(path, agents, paper_2usv, version=3)
    return path, agents


def test_a_policy_from_numpy_acts_as_its_numpy_forward_pass(written, paper_2usv):
    path, agents = written
    policy = flotilla.Policy(path)
    assert (policy.num_networks, policy.version, policy.scenario_name) == (2, 3, "paper_2usv")
    env = flotilla.VecEnv(paper_2usv, num_envs=16, seed=2)
    obs = env.reset().copy()
    actions = policy.act(obs)
    assert actions.shape == (16, 2, 2) and actions.dtype == np.float32
    for k in range(2):
        np.testing.assert_allclose(actions[:, k], numpy_forward(agents[k], obs[:, k]), atol=1e-5)
    np.testing.assert_allclose(policy.act(obs[3]), actions[3], atol=1e-6)  # E=1: another GEMM path


def test_flotilla_eval_runs_the_written_policy_with_the_same_actions(written, paper_2usv,
                                                                    flotilla_bin):
    path, _ = written
    policy = flotilla.Policy(path)
    cli = flotilla_eval(flotilla_bin, "--config", paper_2usv, "--policy", path,
                        "--episodes", "20", "--seed", "4")
    assert flotilla.evaluate(paper_2usv, policy, episodes=20, seed=4) == cli
    # A Python callable returning the runtime's actions sees and scores the same episodes.
    by_callable = flotilla.evaluate(paper_2usv, lambda obs: policy.act(obs), episodes=20, seed=4)
    assert by_callable["controller"] == "python"
    assert {k: v for k, v in by_callable.items() if k != "controller"} == \
        {k: v for k, v in cli.items() if k != "controller"}


def test_evaluate_apf_equals_flotilla_eval(paper_2usv, flotilla_bin):
    for name in ("paper_2usv", "paper_4usv"):
        path = scenario(name)
        cli = flotilla_eval(flotilla_bin, "--config", path, "--controller", "apf",
                            "--episodes", "10")
        assert flotilla.evaluate(path, "apf", episodes=10, seed=1) == cli


def test_a_shared_network_acts_for_any_number_of_usvs(tmp_path):
    path4 = scenario("fleet_size/slots_4usv")
    env = flotilla.VecEnv(path4, num_envs=2, seed=1)
    net = random_mlp(np.random.default_rng(1), [env.obs_dim, 16, 2])
    out = str(tmp_path / "shared.pb")
    flotilla.write_policy(out, [net], path4)
    policy = flotilla.Policy(out)
    assert policy.shared
    obs = env.reset().copy()
    np.testing.assert_allclose(policy.act(obs), numpy_forward(net, obs), atol=1e-5)
    np.testing.assert_allclose(policy.act(obs[:, :3].copy()), numpy_forward(net, obs[:, :3]),
                               atol=1e-5)


def test_read_metrics_reads_a_runs_columns(tmp_path):
    (tmp_path / "metrics.csv").write_text("wall_s,updates,stage\n5.0,100,open\n10.0,250,open\n")
    m = flotilla.read_metrics(str(tmp_path))
    np.testing.assert_array_equal(m["updates"], [100, 250])
    assert m["wall_s"].dtype == np.float64 and list(m["stage"]) == ["open", "open"]
