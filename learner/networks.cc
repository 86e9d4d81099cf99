#include "learner/networks.h"

namespace flotilla::learner {

MlpImpl::MlpImpl(const MlpOptions& o) : options(o) {
  int64_t in = o.in;
  std::vector<int64_t> widths = o.hidden;
  widths.push_back(o.out);
  for (size_t l = 0; l < widths.size(); ++l) {
    layers.push_back(
        register_module("layer" + std::to_string(l), torch::nn::Linear(in, widths[l])));
    in = widths[l];
  }
}

torch::Tensor MlpImpl::forward(torch::Tensor x) {
  for (size_t l = 0; l < layers.size(); ++l) {
    x = layers[l]->forward(x);
    if (l + 1 < layers.size()) {
      x = torch::relu(x);
    } else if (options.tanh_output) {
      x = torch::tanh(x);
    }
  }
  return x;
}

std::vector<DenseLayer> ToDense(Mlp& mlp) {
  torch::NoGradGuard no_grad;
  std::vector<DenseLayer> out;
  for (torch::nn::Linear& l : mlp->layers) {
    const torch::Tensor w = l->weight.contiguous();
    const torch::Tensor b = l->bias.contiguous();
    DenseLayer d;
    d.rows = static_cast<uint32_t>(w.size(0));
    d.cols = static_cast<uint32_t>(w.size(1));
    d.weight.assign(w.data_ptr<float>(), w.data_ptr<float>() + w.numel());
    d.bias.assign(b.data_ptr<float>(), b.data_ptr<float>() + b.numel());
    out.push_back(std::move(d));
  }
  return out;
}

void SoftUpdate(torch::nn::Module& target, const torch::nn::Module& source, double tau) {
  torch::NoGradGuard no_grad;
  const std::vector<torch::Tensor> src = source.parameters();
  std::vector<torch::Tensor> dst = target.parameters();
  for (size_t i = 0; i < dst.size(); ++i) dst[i].mul_(1.0 - tau).add_(src[i], tau);
}

void HardUpdate(torch::nn::Module& target, const torch::nn::Module& source) {
  torch::NoGradGuard no_grad;
  const std::vector<torch::Tensor> src = source.parameters();
  std::vector<torch::Tensor> dst = target.parameters();
  for (size_t i = 0; i < dst.size(); ++i) dst[i].copy_(src[i]);
}

torch::Tensor TdTarget(const torch::Tensor& reward, const torch::Tensor& terminal,
                       const torch::Tensor& next_q, double gamma) {
  return reward + gamma * (1.0 - terminal) * next_q;
}

}  // namespace flotilla::learner
