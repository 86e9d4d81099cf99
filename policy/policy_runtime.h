#pragma once

#include <Eigen/Dense>

#include <cstdint>
#include <vector>

#include "common/policy_params.h"

namespace flotilla::policy {

// The K decentralised actor MLPs, evaluated with Eigen for all E envs at once: per agent and
// layer one matrix product over an (inputs x E) block, not E small ones. Data path:
// obs [E][K][obs_dim] -> per agent k, strided view (obs_dim x E) -> layers -> actions
// [E][K][action_dim]. A policy of one network is shared: it acts for every one of the K
// rows, whatever K is, as one product over (obs_dim x E*K). Buffers are sized for max_envs
// in the constructor; Act() never allocates.
class PolicyRuntime {
 public:
  // params must be valid (ValidatePolicy); max_envs >= 1. rows: the agent rows per env that
  // Act() gets, K (for a shared network, the most it gets); 0 = one per network. Several
  // networks need rows = their count.
  PolicyRuntime(const PolicyParams& params, uint64_t version, int max_envs, int rows = 0);

  uint64_t version() const { return version_; }
  // Agent rows per env (K).
  int num_agents() const { return rows_; }
  // obs: num_envs * K * obs_dim floats; actions: num_envs * K * action_dim, K = rows or, when
  // 0, the constructor's. num_envs <= max; only a shared network takes another K (<= its).
  void Act(const float* obs, int num_envs, float* actions, int rows = 0);
  // Whether `name` is an activation the runtime implements (relu, tanh, linear).
  static bool KnownActivation(const std::string& name);

 private:
  struct Layer {
    Eigen::MatrixXf weight;  // rows = outputs
    Eigen::VectorXf bias;
    uint32_t kind = DenseLayer::kDense;
    int offset = 0, count = 0;
  };
  enum class Activation { kRelu, kTanh, kLinear };
  static Activation Parse(const std::string& name);
  // One network on `columns` inputs at stride ld_x, outputs at stride ld_y.
  void Forward(const std::vector<Layer>& layers, const float* x, int ld_x, int columns, float* y,
               int ld_y);
  // The set program of a network: writes [s, pool_1, ...] into z_; returns the first dense layer.
  size_t Encode(const std::vector<Layer>& layers, const float* x, int ld_x, int columns);
  // out (rows x columns at stride ld_out) = W in + b.
  static void Affine(const Layer& layer, const float* in, int ld_in, int columns, float* out,
                     int ld_out);

  uint64_t version_;
  int obs_dim_, action_dim_, max_envs_, rows_;
  Activation hidden_, output_;
  std::vector<std::vector<Layer>> agents_;
  Eigen::MatrixXf a_, b_;  // ping-pong activations, (widest layer x max columns)
  // Set program buffers (empty for an MLP): the concatenated pooled features, one query, one
  // entity's embedding, the running pool, and per column the running max and sum of weights.
  Eigen::MatrixXf z_, q_, e_, pool_;
  Eigen::VectorXf max_, sum_, score_;
};

}  // namespace flotilla::policy
