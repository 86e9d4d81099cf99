#pragma once

#include <memory>
#include <string>

#include "policy/policy_runtime.h"
#include "sim/controller.h"

namespace flotilla::policy {

// A learned policy as a Controller: the actor's Eigen runtime on the env's observations,
// deterministic (no exploration noise), so it is compared with the APF baseline on the
// same episodes and metrics.
class PolicyController : public sim::Controller {
 public:
  explicit PolicyController(std::unique_ptr<PolicyRuntime> runtime)
      : runtime_(std::move(runtime)) {}
  void Act(const sim::Env& env, const float* obs, float* actions) override {
    runtime_->Act(obs, 1, actions, env.num_usvs());
  }

 private:
  std::unique_ptr<PolicyRuntime> runtime_;
};

// Loads RUN_DIR/policy.pb for `scenario`: the file's sizes must match the scenario's K,
// observation size and action size; errors name the file and the mismatch.
Result<std::unique_ptr<sim::Controller>> LoadPolicyController(const std::string& path,
                                                              const sim::ScenarioConfig& scenario);

}  // namespace flotilla::policy
