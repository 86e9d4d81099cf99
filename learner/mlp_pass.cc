#include "learner/mlp_pass.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "learner/small_gemm.h"

namespace flotilla::learner {
namespace {

// The element-wise loops, compiled for the widest vector unit the machine has (they are a
// tenth of an update; the default build targets SSE2 only). Not under the sanitizers: the
// clones' resolver runs while the program is relocated, before their runtime is up.
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
#define FLOTILLA_VECTOR_CLONES
#else
#define FLOTILLA_VECTOR_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#endif

// y[i][j] <- max(y[i][j] + b[j], 0) for rows x cols: the bias and the activation in one pass
// over a GEMM's output (a bias copied in first cost a memmove call per row).
FLOTILLA_VECTOR_CLONES void AddBiasRelu(float* y, const float* b, int64_t rows, int64_t cols) {
  for (int64_t i = 0; i < rows; ++i) {
    float* row = y + i * cols;
    for (int64_t j = 0; j < cols; ++j) row[j] = std::max(row[j] + b[j], 0.0f);
  }
}

FLOTILLA_VECTOR_CLONES void AddBias(float* y, const float* b, int64_t rows, int64_t cols) {
  for (int64_t i = 0; i < rows; ++i) {
    float* row = y + i * cols;
    for (int64_t j = 0; j < cols; ++j) row[j] += b[j];
  }
}

// g <- g where the ReLU's output a was positive, else 0.
FLOTILLA_VECTOR_CLONES void ReluBackward(const float* a, float* g, int64_t n) {
  for (int64_t i = 0; i < n; ++i) g[i] = a[i] > 0.0f ? g[i] : 0.0f;
}

// sums[j] += sum over rows of g [rows][cols].
FLOTILLA_VECTOR_CLONES void ColumnSums(const float* g, int64_t rows, int64_t cols, float* sums) {
  for (int64_t i = 0; i < rows; ++i) {
    for (int64_t j = 0; j < cols; ++j) sums[j] += g[i * cols + j];
  }
}

}  // namespace

MlpLayout::MlpLayout(std::vector<int64_t> w) : widths(std::move(w)) {
  for (int64_t l = 0; l < layers(); ++l) {
    weight_offset.push_back(per_agent);
    per_agent += in(l)*out(l);
    bias_offset.push_back(per_agent);
    per_agent += out(l);
  }
}

MlpPass::MlpPass(const MlpLayout& layout, int64_t agents, int64_t rows, bool tanh_output)
    : layout_(layout), k_(agents), n_(rows), tanh_output_(tanh_output) {
  for (int64_t l = 0; l < layout_.layers(); ++l) {
    act_.emplace_back(static_cast<size_t>(k_ * n_ * layout_.out(l)));
    // The last layer's gradient is the caller's grad_out.
    if (l + 1 < layout_.layers()) grad_.emplace_back(static_cast<size_t>(k_ * n_ * layout_.out(l)));
  }
}

const float* MlpPass::Forward(const float* params, const AgentRows& x,
                              const FirstLayerExtra* extra) {
  const int64_t layers = layout_.layers();
  // Agent by agent, so one agent's activations stay in cache from layer to layer.
  for (int64_t k = 0; k < k_; ++k) {
    const float* p = params + k * layout_.per_agent;
    for (int64_t l = 0; l < layers; ++l) {
      const size_t li = static_cast<size_t>(l);
      const int64_t in = layout_.in(l), out = layout_.out(l);
      const float* w = p + layout_.weight_offset[li];
      const float* bias = p + layout_.bias_offset[li];
      float* y = Act(li, k);
      const float* input = l == 0 ? x.Row(k, 0) : Act(li - 1, k);
      // The bias and activation on each block of rows the product has just written.
      auto activate = [&](int64_t r0, int64_t rows) {
        float* t = y + r0 * out;
        if (l + 1 < layers) {
          AddBiasRelu(t, bias, rows, out);
        } else {
          AddBias(t, bias, rows, out);
          if (tanh_output_) {
            for (int64_t i = 0; i < rows * out; ++i) t[i] = std::tanh(t[i]);
          }
        }
      };
      const RowsDone done(activate);
      const bool add_extra = l == 0 && extra != nullptr;
      SmallGemm(false, false, n_, out, in, input, l == 0 ? x.ld : in, w, out, 0.0f, y, out,
                add_extra ? nullptr : &done);
      if (add_extra) {
        const int64_t off = extra->offset[static_cast<size_t>(k)];
        SmallGemm(false, false, n_, out, extra->cols, extra->rows.Row(k, 0), extra->rows.ld,
                  w + off * out, out, 1.0f, y, out, &done);
      }
    }
  }
  return output();
}

const float* MlpPass::Transposed(const float* w, int64_t rows, int64_t cols) {
  wt_.resize(static_cast<size_t>(rows * cols));
  for (int64_t i = 0; i < rows; ++i) {
    for (int64_t j = 0; j < cols; ++j) wt_[static_cast<size_t>(j * rows + i)] = w[i * cols + j];
  }
  return wt_.data();
}

void MlpPass::Backward(const float* params, const AgentRows& x, float* grad_out, float* param_grads,
                       const FirstLayerExtra* extra, float* extra_grad) {
  const int64_t layers = layout_.layers();
  const int64_t last_out = layout_.out(layers - 1);
  for (int64_t k = 0; k < k_; ++k) {
    const float* p = params + k * layout_.per_agent;
    float* gp = param_grads != nullptr ? param_grads + k * layout_.per_agent : nullptr;
    float* g = grad_out + k * n_ * last_out;  // dL/d(pre-activation) of layer l
    if (tanh_output_) {
      const float* y = Act(static_cast<size_t>(layers - 1), k);
      for (int64_t i = 0; i < n_ * last_out; ++i) g[i] *= 1.0f - y[i] * y[i];
    }
    // The bias gradient of the layer below is summed as its g is written (the last layer's
    // g is the caller's).
    bool bias_summed = false;
    for (int64_t l = layers - 1; l >= 0; --l) {
      const size_t li = static_cast<size_t>(l);
      const int64_t in = layout_.in(l), out = layout_.out(l);
      const float* w = p + layout_.weight_offset[li];
      if (gp != nullptr) {
        const float* input = l == 0 ? x.Row(k, 0) : Act(li - 1, k);
        const int64_t ld = l == 0 ? x.ld : in;
        SmallGemm(true, false, in, out, n_, input, ld, g, out, 1.0f, gp + layout_.weight_offset[li],
                  out);
        if (!bias_summed) ColumnSums(g, n_, out, gp + layout_.bias_offset[li]);
        if (extra != nullptr && l == 0) {
          const int64_t off = extra->offset[static_cast<size_t>(k)];
          SmallGemm(true, false, extra->cols, out, n_, extra->rows.Row(k, 0), extra->rows.ld, g,
                    out, 1.0f, gp + layout_.weight_offset[li] + off * out, out);
        }
      }
      if (l == 0) {
        if (extra != nullptr && extra_grad != nullptr) {
          const int64_t off = extra->offset[static_cast<size_t>(k)];
          SmallGemm(false, false, n_, extra->cols, out, g, out,
                    Transposed(w + off * out, extra->cols, out), extra->cols, 0.0f,
                    extra_grad + k * n_ * extra->cols, extra->cols);
        }
        break;
      }
      // dL/d(input) = g . W^T, through the ReLU of the layer below, block by block as the
      // product writes it, with the layer below's bias gradient.
      float* below = Grad(li - 1, k);
      const float* below_act = Act(li - 1, k);
      float* below_bias_grad = gp != nullptr ? gp + layout_.bias_offset[li - 1] : nullptr;
      auto through_relu = [&](int64_t r0, int64_t rows) {
        ReluBackward(below_act + r0 * in, below + r0 * in, rows * in);
        if (below_bias_grad != nullptr) ColumnSums(below + r0 * in, rows, in, below_bias_grad);
      };
      const RowsDone done(through_relu);
      SmallGemm(false, false, n_, in, out, g, out, Transposed(w, in, out), in, 0.0f, below, in,
                &done);
      bias_summed = true;
      g = below;
    }
  }
}

}  // namespace flotilla::learner
