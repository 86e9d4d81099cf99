#include "tools/controller_flag.h"

#include "policy/policy_controller.h"
#include "sim/apf_controller.h"

namespace flotilla::tools {

Result<std::unique_ptr<sim::Controller>> MakeController(const std::string& name, uint64_t seed) {
  if (name == "apf") return std::unique_ptr<sim::Controller>(new sim::ApfController());
  if (name == "random") return std::unique_ptr<sim::Controller>(new sim::RandomController(seed));
  return Status::BadInput("--controller: unknown controller '" + name + "' (choose " +
                          kControllerNames + ")");
}

Result<ControlledScenario> LoadControlled(const std::string& config_path,
                                          const std::string& controller, uint64_t seed,
                                          const std::string& policy) {
  Result<sim::ScenarioConfig> cfg = sim::LoadScenario(config_path);
  if (!cfg.ok()) return cfg.status();
  Result<std::unique_ptr<sim::Controller>> made =
      policy.empty() ? MakeController(controller, seed)
                     : policy::LoadPolicyController(policy, cfg.value());
  if (!made.ok()) return made.status();
  return ControlledScenario{std::move(cfg).value(), std::move(made).value()};
}

}  // namespace flotilla::tools
