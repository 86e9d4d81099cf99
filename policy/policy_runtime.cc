#include "policy/policy_runtime.h"

#include <cblas.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/policy_structure.h"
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
  int pooled = 0;  // rows of z_: own features plus every pool, summed over the networks
  for (const auto& layers : params.agents) {
    const std::string problem = LayerProblem(layers, params.obs_dim, params.action_dim);
    if (!problem.empty()) throw std::invalid_argument("PolicyRuntime: " + problem);
    std::vector<Layer> out;
    for (const DenseLayer& d : layers) {
      Layer l;
      l.weight = Eigen::Map<const RowMajor>(d.weight.data(), d.rows, d.cols);
      l.bias = Eigen::Map<const Eigen::VectorXf>(d.bias.data(), d.rows);
      l.kind = d.kind;
      l.offset = static_cast<int>(d.offset);
      l.count = static_cast<int>(d.count);
      widest = std::max(widest, static_cast<int>(d.rows));
      if (d.kind == DenseLayer::kSelf || d.kind == DenseLayer::kQuery) pooled += d.rows;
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
  if (pooled > 0) {
    z_.resize(pooled, columns);
    q_.resize(widest, columns);
    e_.resize(widest, columns);
    pool_.resize(widest, columns);
    max_.resize(columns);
    sum_.resize(columns);
    score_.resize(columns);
  }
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

void PolicyRuntime::Affine(const Layer& layer, const float* in, int ld_in, int columns, float* out,
                           int ld_out) {
  const int rows = static_cast<int>(layer.weight.rows());
  const int cols = static_cast<int>(layer.weight.cols());
  Eigen::Map<Eigen::MatrixXf, 0, Eigen::OuterStride<>> block(out, rows, columns,
                                                             Eigen::OuterStride<>(ld_out));
  // The bias first, then W x added onto it by OpenBLAS: its kernels are chosen for this
  // CPU at run time, where Eigen's are fixed at build time to Debian's baseline (SSE2),
  // which made the product 2/3 of an actor's step.
  block.colwise() = layer.bias;
  cblas_sgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, rows, columns, cols, 1.0f,
              layer.weight.data(), rows, in, ld_in, 1.0f, out, ld_out);
}

size_t PolicyRuntime::Encode(const std::vector<Layer>& layers, const float* x, int ld_x,
                             int columns) {
  const int ld_z = static_cast<int>(z_.rows());
  const Layer& self = layers[0];
  const int h_self = static_cast<int>(self.weight.rows());
  Affine(self, x + self.offset, ld_x, columns, z_.data(), ld_z);
  z_.topRows(h_self).leftCols(columns) = z_.topRows(h_self).leftCols(columns).cwiseMax(0.0f);
  int at = h_self;  // the next pool's first row in z_
  size_t l = 1;
  for (; l + 1 < layers.size() && layers[l].kind == DenseLayer::kEntities; l += 2) {
    const Layer& ent = layers[l];
    const Layer& query = layers[l + 1];
    const int h = static_cast<int>(ent.weight.rows());
    const int width = static_cast<int>(ent.weight.cols());
    const float scale = 1.0f / std::sqrt(static_cast<float>(h));
    Affine(query, z_.data(), ld_z, columns, q_.data(), static_cast<int>(q_.rows()));
    auto q = q_.topLeftCorner(h, columns);
    auto e = e_.topLeftCorner(h, columns);
    auto pool = pool_.topLeftCorner(h, columns);
    pool.setZero();
    max_.head(columns).setConstant(-INFINITY);
    sum_.head(columns).setZero();
    // Online softmax over the slots (one pass, no score buffer per slot): when a higher score
    // arrives, the pool and the sum so far are scaled down to the new maximum.
    for (int j = 0; j < ent.count; ++j) {
      const int first = ent.offset + j * width;
      Affine(ent, x + first, ld_x, columns, e_.data(), static_cast<int>(e_.rows()));
      e = e.cwiseMax(0.0f);
      score_.head(columns) = (q.cwiseProduct(e)).colwise().sum().transpose() * scale;
      for (int c = 0; c < columns; ++c) {
        if (!(x[static_cast<size_t>(c) * ld_x + first + width - 1] > 0.5f)) continue;
        const float sc = score_[c];
        if (sc > max_[c]) {
          const float shrink = std::exp(max_[c] - sc);  // 0 for the first present slot
          pool.col(c) *= shrink;
          sum_[c] *= shrink;
          max_[c] = sc;
        }
        const float w = std::exp(sc - max_[c]);
        sum_[c] += w;
        pool.col(c) += w * e.col(c);
      }
    }
    for (int c = 0; c < columns; ++c) {
      if (sum_[c] > 0.0f) pool.col(c) /= sum_[c];
    }
    z_.block(at, 0, h, columns) = pool;
    at += h;
  }
  return l;
}

void PolicyRuntime::Forward(const std::vector<Layer>& layers, const float* x, int ld_x, int columns,
                            float* y, int ld_y) {
  size_t first = 0;
  if (layers[0].kind == DenseLayer::kSelf) {
    first = Encode(layers, x, ld_x, columns);
    x = z_.data();
    ld_x = static_cast<int>(z_.rows());
  }
  Eigen::MatrixXf* in = &a_;
  Eigen::MatrixXf* out = &b_;
  for (size_t l = first; l < layers.size(); ++l) {
    const Layer& layer = layers[l];
    const int rows = static_cast<int>(layer.weight.rows());
    const float* input = l == first ? x : in->data();
    const int ld_in = l == first ? ld_x : static_cast<int>(in->rows());
    Affine(layer, input, ld_in, columns, out->data(), static_cast<int>(out->rows()));
    auto block = out->topLeftCorner(rows, columns);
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
