"""Flotilla from Python: the USV fleet simulator, its scenarios, the APF baseline and the
onboard policy runtime, with PettingZoo's parallel API.

    import flotilla
    env = flotilla.VecEnv("deploy/configs/paper_2usv.textproto", num_envs=256, seed=1)
    obs = env.reset()                      # float32 [E, K, obs_dim]
    obs, rew, term, trunc, info = env.step(actions)   # actions float32 [E, K, 2]

See docs/python.md for the whole interface.
"""

from flotilla._core import Env, Policy, VecEnv, evaluate, write_policy
from flotilla.metrics import read_metrics
from flotilla.parallel_env import ParallelEnv
from flotilla.spaces import Box

__all__ = [
    "Box",
    "Env",
    "ParallelEnv",
    "Policy",
    "VecEnv",
    "apf_actions",
    "evaluate",
    "read_metrics",
    "write_policy",
]


def apf_actions(env):
    """The APF baseline's actions for the current state of a VecEnv ([E, K, 2]), an Env or a
    ParallelEnv ([K, 2]; for a ParallelEnv a dict keyed by agent)."""
    return env.apf_actions()
