#pragma once

#include <torch/torch.h>

#include <vector>

#include <string>

#include "common/atomic_file.h"
#include "common/dds/weights_codec.h"
#include "common/env_spec.h"
#include "common/status.h"
#include "learner/mlp_pass.h"

namespace flotilla::learner {

// Sizes of K multilayer perceptrons of one shape: in -> hidden... -> out, ReLU between.
struct MlpOptions {
  int64_t agents = 1;  // K: one network per agent, stacked
  int64_t in = 0;
  int64_t out = 0;
  std::vector<int64_t> hidden;
  bool tanh_output = false;  // actors squash to the action range [-1, 1]
  // Agent k draws its initial weights from Rng(seed, NetworkInit(init_stream + k)), so the
  // parts of one run that share a seed start apart.
  uint64_t init_stream = 0;
};

// The one network stack of every trainer. K same-shaped MLPs (the paper's actor obs -> 64 -> 64 ->
// action with tanh, critic joint obs+actions -> 64 -> 52 -> 30 -> 1) whose layers are stacked along
// a leading agent axis, so one batched matmul runs a layer of all K agents: one op where K modules
// need K, the same arithmetic. Parameters weight<l> [K, in, out] and bias<l> [K, 1, out]; agent k
// starts from PyTorch's Linear initialisation drawn from Rng(seed, rng_stream::NetworkInit(k)), so
// it does not depend on K. forward: [K, B, in] (or [B, in], shared by all agents) -> [K, B, out];
// Shared: one network (K = 1) on rows of any leading shape, [..., in] -> [..., out]. A fleet's
// shared actor, its set-based layers and its pooled critic are built of K = 1 stacks.
// All parameters live in one array `flat` [K, layout.per_agent] (the MlpPass layout); the
// parameters are views into it, so an optimiser or a target update can treat a whole network
// as one tensor.
struct StackedMlpImpl : torch::nn::Module {
  StackedMlpImpl(const MlpOptions& options, uint64_t seed);
  torch::Tensor forward(torch::Tensor x);
  torch::Tensor Shared(const torch::Tensor& x);

  MlpOptions options;
  MlpLayout layout;
  torch::Tensor flat;
  std::vector<torch::Tensor> weights, biases;
};
TORCH_MODULE(StackedMlp);

// Agent k's layers as plain arrays (y = W x + b, W row-major rows = outputs), for the
// PolicyWeights the actors run with Eigen.
std::vector<DenseLayer> ToDense(const StackedMlp& mlp, int64_t agent);

// The K actors as the arrays of PolicyWeights and policy.pb (ReLU hidden, tanh output).
PolicyParams ActorsAsPolicy(const StackedMlp& actors, const EnvSpec& spec);

// A trainer file: `archive` written to `path` atomically; errors name the file.
Status SaveArchive(torch::serialize::OutputArchive& archive, const std::string& path,
                   FileDigest* digest);
// Reads network `name` of a trainer file (as Module::save wrote it: parameters by name, each
// submodule in an archive of its own) into `net`'s parameters, refusing a missing network
// and other layer shapes or agent counts, and changing nothing then (Module::load would adopt
// whatever the file has, and would detach a stack's parameters from `flat`). Torch's own
// errors propagate.
// `missing` says what a file without the network is.
Status LoadShapeChecked(torch::serialize::InputArchive& archive, const std::string& name,
                        torch::nn::Module& net, const std::string& path,
                        const std::string& missing = "a checkpoint of another kind of run");

// Scales each agent's gradients so that their norm over all of its network's parameters
// is at most max_norm (torch's clip_grad_norm_, per agent). grads[i] is [K, ...].
void ClipGradNormPerAgent(std::vector<torch::Tensor>& grads, double max_norm);

// One Adam step of `opt` on its only parameter, the [K, P] tensor `params`, whose gradient
// is the sum of `grads` (each [K][P], added in order) with each agent's row scaled as
// ClipGradNormPerAgent does. One loop instead of torch's sum, clip and step, about twenty
// small tensor ops that ran serially between the parallel phases of an update. The moments
// stay in `opt`'s state, so its checkpoints are unchanged. Refuses weight decay and amsgrad.
void ClippedAdamStep(torch::optim::Adam& opt, const torch::Tensor& params,
                     const std::vector<const float*>& grads, double max_norm);

// theta' <- tau * theta + (1 - tau) * theta' for every parameter of two modules of one shape
// (the paper's text; its Algorithm 1 prints it the wrong way round). A stack is one tensor op.
void SoftUpdate(torch::nn::Module& target, const torch::nn::Module& source, double tau);
// Copies every parameter of source into target (target networks start as copies).
void HardUpdate(torch::nn::Module& target, const torch::nn::Module& source);

// The critic's target y = r + gamma * (1 - terminal) * Q'(s', a'): it bootstraps through a
// truncation (time limit) but not through a terminal state.
torch::Tensor TdTarget(const torch::Tensor& reward, const torch::Tensor& terminal,
                       const torch::Tensor& next_q, double gamma);
// The same for one entry, as the trainer's hand-written passes compute it.
inline float TdTarget(float reward, float terminal, float next_q, float gamma) {
  return reward + gamma * (1.0f - terminal) * next_q;
}

}  // namespace flotilla::learner
