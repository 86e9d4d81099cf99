"""One Flotilla env behind PettingZoo's parallel API (pettingzoo.ParallelEnv's methods and
attributes, without depending on pettingzoo)."""

import numpy as np

from flotilla._core import Env
from flotilla.spaces import Box


class ParallelEnv:
    """A fleet of K USVs as K PettingZoo agents, "usv_0" ... "usv_{K-1}".

    ParallelEnv(scenario_file, seed=1, render_mode=None). Episodes follow seed's stream, as in
    `flotilla eval --seed`; reset(seed=s) starts the stream of s. The episode ends for the
    whole fleet at once (success, or max_steps): then every agent leaves `agents`, and
    reset() starts the next episode. Observations and actions are float32; actions are in
    [-1, 1] (thrust along x and y, clipped).
    """

    metadata = {"render_modes": ["rgb_array"], "name": "flotilla_v0", "is_parallelizable": True}

    def __init__(self, scenario_file, seed=1, render_mode=None, render_size=400):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode: {render_mode!r}, expected None or 'rgb_array'")
        self.render_mode = render_mode
        self._size = int(render_size)
        self._env = Env(scenario_file, seed, render_mode == "rgb_array")
        k, d = self._env.num_usvs, self._env.obs_dim
        self.possible_agents = [f"usv_{i}" for i in range(k)]
        self.agents = []
        self._index = {a: i for i, a in enumerate(self.possible_agents)}
        self.observation_spaces = {a: Box(-np.inf, np.inf, (d,), np.float32)
                                   for a in self.possible_agents}
        self.action_spaces = {a: Box(-1.0, 1.0, (2,), np.float32) for a in self.possible_agents}
        self._actions = np.zeros((k, 2), dtype=np.float32)
        self._obs = None

    @property
    def num_agents(self):
        return len(self.agents)

    @property
    def max_num_agents(self):
        return len(self.possible_agents)

    @property
    def scenario_name(self):
        return self._env.scenario_name

    def observation_space(self, agent):
        return self.observation_spaces[self._known(agent)]

    def action_space(self, agent):
        return self.action_spaces[self._known(agent)]

    def reset(self, seed=None, options=None):
        if seed is not None:
            self._env.seed(int(seed))
            for i, a in enumerate(self.possible_agents):
                self.action_spaces[a].seed(int(seed) + i)
        obs = self._env.reset()
        self._obs = obs
        self.agents = list(self.possible_agents)
        return self._per_agent(obs), {a: {} for a in self.agents}

    def step(self, actions):
        if not self.agents:
            raise RuntimeError("step() after the episode ended (no agents left): call reset()")
        unknown = set(actions) - set(self.agents)
        if unknown:
            raise ValueError(f"actions: no active agent named {sorted(unknown)[0]!r}")
        for a in self.agents:
            if a not in actions:
                raise ValueError(f"actions: none for agent {a!r} (every active agent acts)")
            x = np.asarray(actions[a])
            if x.dtype.kind != "f":
                raise TypeError(f"actions[{a!r}]: dtype {x.dtype}, expected float32")
            if x.shape != (2,):
                raise ValueError(f"actions[{a!r}]: shape {list(x.shape)}, expected [2]")
            self._actions[self._index[a]] = x
        obs, rewards, terminated, truncated, info = self._env.step(self._actions)
        self._obs = obs
        agents = self.agents
        if terminated or truncated:
            self.agents = []
        return (self._per_agent(obs, agents),
                {a: float(rewards[self._index[a]]) for a in agents},
                {a: bool(terminated) for a in agents},
                {a: bool(truncated) for a in agents},
                {a: dict(info) for a in agents})

    def apf_actions(self):
        """The APF baseline's actions for the current state, keyed by agent."""
        return self._per_agent(self._env.apf_actions())

    def render(self):
        if self.render_mode is None:
            return None
        return self._env.render(self._size)

    def close(self):
        pass

    def state(self):
        """Every USV's latest observation, concatenated: float32 [K * obs_dim]."""
        if self._obs is None:
            raise RuntimeError("state() before reset(): call reset() first")
        return self._obs.reshape(-1)

    def _per_agent(self, array, agents=None):
        return {a: array[self._index[a]] for a in (self.agents if agents is None else agents)}

    def _known(self, agent):
        if agent not in self._index:
            raise KeyError(f"no agent named {agent!r}; agents are {self.possible_agents}")
        return agent
