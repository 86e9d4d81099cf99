#pragma once

namespace flotilla {

// The shape every transition of a run has: K agents, each with an observation of obs_dim
// floats and an action of action_dim floats. sim/env_spec.h computes it once from a
// scenario; replay, transport, policies and benchmarks all take it from there.
struct EnvSpec {
  int num_agents = 0;
  int obs_dim = 0;
  int action_dim = 0;

  bool operator==(const EnvSpec& o) const {
    return num_agents == o.num_agents && obs_dim == o.obs_dim && action_dim == o.action_dim;
  }
  bool operator!=(const EnvSpec& o) const { return !(*this == o); }
};

}  // namespace flotilla
