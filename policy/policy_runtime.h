#pragma once

#include <Eigen/Dense>

#include <cstdint>
#include <vector>

#include "common/policy_params.h"

namespace flotilla::policy {

// The K decentralised actor MLPs, evaluated with Eigen for all E envs at once: per agent and
// layer one matrix product over an (inputs x E) block, not E small ones. Data path:
// obs [E][K][obs_dim] -> per agent k, strided view (obs_dim x E) -> layers -> actions
// [E][K][action_dim]. Buffers are sized for max_envs in the constructor; Act() never allocates.
class PolicyRuntime {
 public:
  // params must be valid (ValidatePolicy); max_envs >= 1.
  PolicyRuntime(const PolicyParams& params, uint64_t version, int max_envs);

  uint64_t version() const { return version_; }
  int num_agents() const { return static_cast<int>(agents_.size()); }
  // obs: num_envs * K * obs_dim floats; actions: num_envs * K * action_dim. num_envs <= max.
  void Act(const float* obs, int num_envs, float* actions);
  // Whether `name` is an activation the runtime implements (relu, tanh, linear).
  static bool KnownActivation(const std::string& name);

 private:
  struct Layer {
    Eigen::MatrixXf weight;  // rows = outputs
    Eigen::VectorXf bias;
  };
  enum class Activation { kRelu, kTanh, kLinear };
  static Activation Parse(const std::string& name);

  uint64_t version_;
  int obs_dim_, action_dim_, max_envs_;
  Activation hidden_, output_;
  std::vector<std::vector<Layer>> agents_;
  Eigen::MatrixXf a_, b_;  // ping-pong activations, (widest layer x max_envs)
};

}  // namespace flotilla::policy
