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

void AddControllerFlags(CLI::App* cmd, ControllerFlags* flags, const std::string& seed_help) {
  cmd->add_option("--controller", flags->controller, std::string("controller: ") + kControllerNames)
      ->capture_default_str();
  cmd->add_option("--policy", flags->policy,
                  "a learned policy (RUN_DIR/policy.pb); replaces --controller");
  cmd->add_option("--config", flags->config, "scenario .textproto (see deploy/configs/)")
      ->required();
  cmd->add_option("--seed", flags->seed, seed_help)->capture_default_str();
}

Result<ControlledScenario> LoadControlled(const ControllerFlags& f) {
  Result<sim::ScenarioConfig> cfg = sim::LoadScenario(f.config);
  if (!cfg.ok()) return cfg.status();
  Result<std::unique_ptr<sim::Controller>> made =
      f.policy.empty() ? MakeController(f.controller, f.seed)
                       : policy::LoadPolicyController(f.policy, cfg.value());
  if (!made.ok()) return made.status();
  return ControlledScenario{std::move(cfg).value(), std::move(made).value()};
}

}  // namespace flotilla::tools
