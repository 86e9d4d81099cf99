#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace flotilla::learner {

// Where K stacked MLPs keep their parameters: one row of `per_agent` floats per agent, and
// in it, layer by layer, the weight [in][out] (row-major) followed by the bias [out].
// widths = {in, hidden..., out}.
struct MlpLayout {
  explicit MlpLayout(std::vector<int64_t> widths);
  int64_t layers() const { return static_cast<int64_t>(widths.size()) - 1; }
  int64_t in(int64_t l) const { return widths[static_cast<size_t>(l)]; }
  int64_t out(int64_t l) const { return widths[static_cast<size_t>(l) + 1]; }

  std::vector<int64_t> widths;
  std::vector<int64_t> weight_offset, bias_offset;  // per layer, within an agent's row
  int64_t per_agent = 0;
};

// Rows of a row-major matrix per agent: agent k's row i is at data + k * agent_stride +
// i * ld. agent_stride 0 shares one input among all agents (a centralised critic's).
struct AgentRows {
  const float* data = nullptr;
  int64_t agent_stride = 0;
  int64_t ld = 0;
  const float* Row(int64_t k, int64_t i) const { return data + k * agent_stride + i * ld; }
};

// A forward and backward pass of K stacked MLPs (ReLU between layers, optional tanh at the
// end) over n rows, written out by hand: one GEMM per layer and agent (SmallGemm) into
// buffers kept from pass to pass, the bias and activation (backwards: the ReLU's gradient
// and the bias gradient) on each block of rows as soon as the product has written it, and no
// autograd graph. It
// replaces torch's autograd in the MADDPG update, where per-op overhead, allocations and
// copies took about as long as the matrix products. Data path: Forward(params, x) keeps
// every layer's activations [K][n][width]; Backward(params, x, dL/dout) walks them back,
// adding dL/dparams into a [K][per_agent] array and, on request, dL/d(one slice of the
// first layer's input). Not thread-safe; one per worker.
class MlpPass {
 public:
  MlpPass(const MlpLayout& layout, int64_t agents, int64_t rows, bool tanh_output);

  // Agent k's first layer also adds extra(k, i) . W0_k[rows offset[k] .. offset[k] + cols]:
  // the input x with `cols` of its columns replaced by x_cols + extra, without building
  // that input (the actor step: a critic's input with its own agent's action from mu).
  struct FirstLayerExtra {
    AgentRows rows;
    int64_t cols = 0;
    std::vector<int64_t> offset;  // per agent
  };

  // params [K][per_agent]; returns the output [K][n][out].
  const float* Forward(const float* params, const AgentRows& x,
                       const FirstLayerExtra* extra = nullptr);
  // grad_out [K][n][out] is dL/d(output) of the last Forward and is overwritten. Adds
  // dL/dparams to param_grads (nullptr: not wanted). extra_grad [K][n][extra cols]
  // receives dL/d(extra) (nullptr: not wanted).
  void Backward(const float* params, const AgentRows& x, float* grad_out, float* param_grads,
                const FirstLayerExtra* extra = nullptr, float* extra_grad = nullptr);

  const float* output() const { return act_.back().data(); }
  int64_t rows() const { return n_; }

 private:
  float* Act(size_t l, int64_t k) { return act_[l].data() + k * n_ * layout_.out(l); }
  float* Grad(size_t l, int64_t k) { return grad_[l].data() + k * n_ * layout_.out(l); }
  // w [rows][cols] (row-major, packed) transposed into wt_: the products with W^T then take
  // the kernels, which have no transposed-weights form.
  const float* Transposed(const float* w, int64_t rows, int64_t cols);

  MlpLayout layout_;
  int64_t k_, n_;
  bool tanh_output_;
  std::vector<std::vector<float>> act_;   // per layer: [K][n][out(l)], after activation
  std::vector<std::vector<float>> grad_;  // per layer but the last: dL/d(pre-activation)
  std::vector<float> wt_;
};

}  // namespace flotilla::learner
