#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"
#include "idl/messages.h"

namespace flotilla {

// One dense layer, y = act(W x + b), W row-major rows x cols (rows = outputs).
struct DenseLayer {
  uint32_t rows = 0;
  uint32_t cols = 0;
  std::vector<float> weight;
  std::vector<float> bias;
};

// The decentralised actor networks of all K agents, as plain arrays: what the learner
// publishes and what the actor's Eigen runtime (and an exported policy.pb) is built from.
struct PolicyParams {
  uint32_t obs_dim = 0;
  uint32_t action_dim = 0;
  std::string hidden_activation = "relu";
  std::string output_activation = "tanh";
  std::vector<std::vector<DenseLayer>> agents;  // [agent][layer]
};

// The layer widths a run expects: obs_dim -> hidden... -> action_dim for each of K agents.
struct PolicyShape {
  uint32_t num_agents = 0;
  uint32_t obs_dim = 0;
  uint32_t action_dim = 0;
  std::vector<uint32_t> hidden;
};

// Checksum over version, shapes, activations and parameters.
uint64_t PolicyChecksum(const flotilla_msg_PolicyWeights& w);

// Points `msg` at `params` (no copy: params must outlive msg; msg owns nothing) and stamps
// run, version and checksum. `layers` is scratch storage that must outlive msg too.
void FillPolicyMessage(const PolicyParams& params, const std::string& run, uint64_t version,
                       std::vector<flotilla_msg_AgentPolicy>* agents,
                       std::vector<std::vector<flotilla_msg_Layer>>* layers,
                       flotilla_msg_PolicyWeights* msg);

// Ok when `w` is for `run`, matches `shape`, holds only finite numbers, known activations
// and the right checksum; otherwise the error says which.
Status ValidatePolicy(const flotilla_msg_PolicyWeights& w, const std::string& run,
                      const PolicyShape& shape);

// Copies a validated message into owned arrays.
PolicyParams ParamsFromMessage(const flotilla_msg_PolicyWeights& w);

// Random parameters of the given shape (Glorot-uniform weights, zero biases), seeded.
PolicyParams RandomPolicy(const PolicyShape& shape, uint64_t seed);

}  // namespace flotilla
