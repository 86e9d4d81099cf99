#include "policy/policy_controller.h"

#include <algorithm>

#include "common/policy_structure.h"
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
  // One network is a shared actor: it acts for any number of USVs whose observation has its
  // layout. Otherwise there is one network per USV. The controller sees the env's K rows
  // (no padding: sim::Env writes exactly K).
  const bool shared = p.value().agents.size() == 1;
  int most = 0;  // USVs of the largest member (a mix's members differ in K)
  bool same_k = true;
  for (size_t m = 0; m < std::max<size_t>(1, scenario.mix.size()); ++m) {
    most = std::max(most, scenario.Member(m).num_usvs);
    same_k = same_k && scenario.Member(m).num_usvs == scenario.num_usvs;
  }
  const std::string layout = sim::ObservationName(scenario.observation);
  const bool same_layout = meta.observation.empty() || meta.observation == layout;
  if ((!shared && (!same_k || p.value().agents.size() != static_cast<size_t>(scenario.num_usvs))) ||
      p.value().obs_dim != obs_dim || !same_layout ||
      p.value().action_dim != static_cast<uint32_t>(spec.action_dim)) {
    return Status::BadInput(
        path + ": policy for " +
        (shared ? std::string("any number of") : std::to_string(p.value().agents.size())) +
        " agents with " + (meta.observation.empty() ? "" : meta.observation + " ") +
        "observation size " + std::to_string(p.value().obs_dim) + " (scenario '" +
        meta.scenario_name + "') does not fit scenario '" + scenario.name + "' (" +
        std::to_string(scenario.num_usvs) + " USVs, " + layout + " observation size " +
        std::to_string(obs_dim) + ")");
  }
  if (IsSetNetwork(p.value().agents[0])) {
    // Same size is not same layout: 9M + 6O features fit several slot counts.
    const EntityLayout want = sim::MakeEntityLayout(scenario);
    std::vector<EntityLayout::Group> got;
    for (const DenseLayer& d : p.value().agents[0]) {
      if (d.kind == DenseLayer::kEntities) got.push_back({d.offset, d.count, d.cols});
    }
    if (got != want.groups || p.value().agents[0][0].cols != want.self_dim) {
      return Status::BadInput(path +
                              ": a set-based policy whose entity slots (observed_neighbours, "
                              "observed_obstacles) differ from scenario '" +
                              scenario.name + "'s");
    }
  }
  return std::unique_ptr<sim::Controller>(
      new PolicyController(std::make_unique<PolicyRuntime>(p.value(), meta.version, 1, most)));
}

}  // namespace flotilla::policy
