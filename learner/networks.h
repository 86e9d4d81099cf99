#pragma once

#include <torch/torch.h>

#include <vector>

#include "common/policy_codec.h"

namespace flotilla::learner {

// Sizes of a multilayer perceptron: in -> hidden... -> out, ReLU between layers.
struct MlpOptions {
  int64_t in = 0;
  int64_t out = 0;
  std::vector<int64_t> hidden;
  bool tanh_output = false;  // actors squash to the action range [-1, 1]
};

// A plain MLP (the paper's actor obs -> 64 -> 64 -> action with tanh, critic
// joint obs+actions -> 64 -> 52 -> 30 -> 1); layers registered as layer0, layer1, ...
struct MlpImpl : torch::nn::Module {
  explicit MlpImpl(const MlpOptions& options);
  torch::Tensor forward(torch::Tensor x);

  MlpOptions options;
  std::vector<torch::nn::Linear> layers;
};
TORCH_MODULE(Mlp);

// The MLP's layers as plain arrays (y = W x + b, W row-major rows = outputs), for the
// PolicyWeights the actors run with Eigen.
std::vector<DenseLayer> ToDense(Mlp& mlp);

// theta' <- tau * theta + (1 - tau) * theta' for every parameter (the paper's text; its
// Algorithm 1 prints it the wrong way round).
void SoftUpdate(torch::nn::Module& target, const torch::nn::Module& source, double tau);
// Copies every parameter of source into target (target networks start as copies).
void HardUpdate(torch::nn::Module& target, const torch::nn::Module& source);

// The critic's target y = r + gamma * (1 - terminal) * Q'(s', a'): it bootstraps through a
// truncation (time limit) but not through a terminal state.
torch::Tensor TdTarget(const torch::Tensor& reward, const torch::Tensor& terminal,
                       const torch::Tensor& next_q, double gamma);

}  // namespace flotilla::learner
