#include "tools/cli/controller_flag.h"

#include "policy/policy_controller.h"
#include "sim/apf_controller.h"

namespace flotilla::tools {

Result<std::unique_ptr<sim::Controller>> MakeController(const std::string& name, uint64_t seed) {
  if (name == "apf") return std::unique_ptr<sim::Controller>(new sim::ApfController());
  if (name == "random") return std::unique_ptr<sim::Controller>(new sim::RandomController(seed));
  return Status::BadInput("--controller: unknown controller '" + name + "' (choose " +
                          kControllerNames + ")");
}

void AddControllerFlags(CLI::App* cmd, ControllerFlags* flags, const std::string& seed_help,
                        size_t max_policies) {
  cmd->add_option("--controller", flags->controller, std::string("controller: ") + kControllerNames)
      ->capture_default_str();
  CLI::Option* policy = cmd->add_option(
      "--policy", flags->policies,
      max_policies == 1
          ? "a learned policy (RUN_DIR/policy.pb); replaces --controller"
          : "learned policies (RUN_DIR/policy.pb), e.g. one per training seed, all on "
            "the same episodes; replaces --controller");
  if (max_policies > 0) policy->expected(1, static_cast<int>(max_policies));
  cmd->add_option("--config", flags->config, "scenario .textproto (see deploy/configs/)")
      ->required();
  cmd->add_option("--seed", flags->seed, seed_help)->capture_default_str();
}

Result<ControlledScenario> LoadControlled(const ControllerFlags& f, size_t i) {
  Result<sim::ScenarioConfig> cfg = sim::LoadScenario(f.config);
  if (!cfg.ok()) return cfg.status();
  if (f.policies.empty() && f.controller == "apf" && cfg.value().residual_apf) {
    return Status::BadInput(f.config +
                            ": action_base: APF adds APF's action to every action, so APF would "
                            "act twice; run --controller apf on the scenario without it");
  }
  Result<std::unique_ptr<sim::Controller>> made =
      f.policies.empty() ? MakeController(f.controller, f.seed)
                         : policy::LoadPolicyController(f.policies.at(i), cfg.value());
  if (!made.ok()) return made.status();
  return ControlledScenario{std::move(cfg).value(), std::move(made).value()};
}

}  // namespace flotilla::tools
