#include "policy/policy_controller.h"

#include "policy/policy_file.h"
#include "sim/env_spec.h"

namespace flotilla::policy {

Result<std::unique_ptr<sim::Controller>> LoadPolicyController(const std::string& path,
                                                              const sim::ScenarioConfig& scenario) {
  PolicyMeta meta;
  Result<PolicyParams> p = LoadPolicy(path, &meta);
  if (!p.ok()) return p.status();
  const EnvSpec spec = sim::MakeEnvSpec(scenario);
  const uint32_t obs_dim = static_cast<uint32_t>(spec.obs_dim);
  if (p.value().agents.size() != static_cast<size_t>(spec.num_agents) ||
      p.value().obs_dim != obs_dim ||
      p.value().action_dim != static_cast<uint32_t>(spec.action_dim)) {
    return Status::BadInput(path + ": policy for " + std::to_string(p.value().agents.size()) +
                            " agents with observation size " + std::to_string(p.value().obs_dim) +
                            " (scenario '" + meta.scenario_name + "') does not fit scenario '" +
                            scenario.name + "' (" + std::to_string(scenario.num_usvs) +
                            " USVs, observation size " + std::to_string(obs_dim) + ")");
  }
  return std::unique_ptr<sim::Controller>(
      new PolicyController(std::make_unique<PolicyRuntime>(p.value(), meta.version, 1)));
}

}  // namespace flotilla::policy
