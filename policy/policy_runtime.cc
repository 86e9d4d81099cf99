#include "policy/policy_runtime.h"

#include <cblas.h>

#include <algorithm>
#include <stdexcept>
#include <string>

#include "policy/blas_threads.h"

namespace flotilla::policy {

PolicyRuntime::Activation PolicyRuntime::Parse(const std::string& name) {
  if (name == "relu") return Activation::kRelu;
  if (name == "tanh") return Activation::kTanh;
  if (name == "linear") return Activation::kLinear;
  throw std::invalid_argument("PolicyRuntime: unknown activation '" + name + "'");
}

bool PolicyRuntime::KnownActivation(const std::string& name) {
  return name == "relu" || name == "tanh" || name == "linear";
}

PolicyRuntime::PolicyRuntime(const PolicyParams& params, uint64_t version, int max_envs, int rows)
    : version_(version),
      obs_dim_(static_cast<int>(params.obs_dim)),
      action_dim_(static_cast<int>(params.action_dim)),
      max_envs_(max_envs),
      rows_(rows > 0 ? rows : static_cast<int>(params.agents.size())),
      hidden_(Parse(params.hidden_activation)),
      output_(Parse(params.output_activation)) {
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  int widest = 1;
  for (const auto& layers : params.agents) {
    std::vector<Layer> out;
    for (const DenseLayer& d : layers) {
      Layer l;
      l.weight = Eigen::Map<const RowMajor>(d.weight.data(), d.rows, d.cols);
      l.bias = Eigen::Map<const Eigen::VectorXf>(d.bias.data(), d.rows);
      widest = std::max(widest, static_cast<int>(d.rows));
      out.push_back(std::move(l));
    }
    agents_.push_back(std::move(out));
  }
  if (agents_.size() != 1 && static_cast<int>(agents_.size()) != rows_) {
    throw std::invalid_argument("PolicyRuntime: " + std::to_string(agents_.size()) +
                                " networks cannot act for " + std::to_string(rows_) + " agents");
  }
  // A shared network takes all rows of all envs as one block.
  const int columns = agents_.size() == 1 ? max_envs * rows_ : max_envs;
  a_.resize(widest, columns);
  b_.resize(widest, columns);
  // The products run on the caller's thread: an actor or an evaluator is one worker, and
  // OpenBLAS's own threads would oversubscribe the cores.
  SetBlasThreads(1);
}

void PolicyRuntime::Act(const float* obs, int num_envs, float* actions, int rows) {
  if (num_envs > max_envs_) throw std::invalid_argument("PolicyRuntime: too many envs");
  const int k = rows > 0 ? rows : rows_;
  if (k > rows_ || (agents_.size() != 1 && k != rows_)) {
    throw std::invalid_argument("PolicyRuntime: " + std::to_string(k) + " agent rows for a " +
                                "policy made for " + std::to_string(rows_));
  }
  if (agents_.size() == 1) {
    Forward(agents_[0], obs, obs_dim_, num_envs * k, actions, action_dim_);
    return;
  }
  for (int agent = 0; agent < k; ++agent) {
    Forward(agents_[agent], obs + agent * obs_dim_, k * obs_dim_, num_envs,
            actions + agent * action_dim_, k * action_dim_);
  }
}

void PolicyRuntime::Forward(const std::vector<Layer>& layers, const float* x, int ld_x, int columns,
                            float* y, int ld_y) {
  Eigen::MatrixXf* in = &a_;
  Eigen::MatrixXf* out = &b_;
  for (size_t l = 0; l < layers.size(); ++l) {
    const Layer& layer = layers[l];
    const int rows = static_cast<int>(layer.weight.rows());
    const int cols = static_cast<int>(layer.weight.cols());
    auto block = out->topLeftCorner(rows, columns);
    // The bias first, then W x added onto it by OpenBLAS: its kernels are chosen for this
    // CPU at run time, where Eigen's are fixed at build time to Debian's baseline (SSE2),
    // which made the product 2/3 of an actor's step.
    block.colwise() = layer.bias;
    const float* input = l == 0 ? x : in->data();
    const int ld_in = l == 0 ? ld_x : static_cast<int>(in->rows());
    cblas_sgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, rows, columns, cols, 1.0f,
                layer.weight.data(), rows, input, ld_in, 1.0f, out->data(),
                static_cast<int>(out->rows()));
    const Activation act = l + 1 == layers.size() ? output_ : hidden_;
    if (act == Activation::kRelu) {
      block = block.cwiseMax(0.0f);
    } else if (act == Activation::kTanh) {
      block = block.array().tanh().matrix();
    }
    std::swap(in, out);
  }
  using Strided = Eigen::OuterStride<>;
  Eigen::Map<Eigen::MatrixXf, 0, Strided> result(y, action_dim_, columns, Strided(ld_y));
  result = in->topLeftCorner(action_dim_, columns);
}

}  // namespace flotilla::policy
