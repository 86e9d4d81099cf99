#include "learner/mlp_pass.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <vector>

#include "learner/networks.h"

namespace flotilla::learner {
namespace {

void ExpectClose(const float* got, const torch::Tensor& want, const char* what) {
  const torch::Tensor w = want.contiguous();
  const float* p = w.data_ptr<float>();
  for (int64_t i = 0; i < w.numel(); ++i) {
    ASSERT_NEAR(got[i], p[i], 1e-4f * (1.0f + std::abs(p[i]))) << what << " entry " << i;
  }
}

// The hand-written pass against torch autograd through StackedMlp::forward, for the three
// uses in the MADDPG update: per-agent inputs with a tanh output (actors), one input shared
// by all agents (centralised critics), and the first-layer extra (the actor step).
TEST(MlpPassTest, ForwardAndParameterGradientsMatchAutogradForPerAgentInputs) {
  torch::manual_seed(1);
  const int64_t k = 3, n = 7, in = 5, out = 2;
  StackedMlp net(MlpOptions{k, in, out, {8, 6}, true}, 4);
  const torch::Tensor x = torch::randn({n, k, in});  // as a batch [n][K][in]
  const torch::Tensor g = torch::randn({k, n, out});
  const torch::Tensor y = net->forward(x.transpose(0, 1));
  (y * g).sum().backward();

  MlpPass pass(net->layout, k, n, true);
  const AgentRows rows{x.data_ptr<float>(), in, k * in};
  const float* got = pass.Forward(net->flat.data_ptr<float>(), rows);
  ExpectClose(got, y.detach(), "output");
  std::vector<float> grad_out(g.data_ptr<float>(), g.data_ptr<float>() + g.numel());
  torch::Tensor grads = torch::zeros_like(net->flat);
  pass.Backward(net->flat.data_ptr<float>(), rows, grad_out.data(), grads.data_ptr<float>());
  for (size_t l = 0; l < net->weights.size(); ++l) {
    const int64_t w_off = net->layout.weight_offset[l], b_off = net->layout.bias_offset[l];
    const torch::Tensor gw = grads.narrow(1, w_off, net->weights[l][0].numel()).contiguous();
    const torch::Tensor gb = grads.narrow(1, b_off, net->biases[l][0].numel()).contiguous();
    ExpectClose(gw.data_ptr<float>(), net->weights[l].grad().flatten(1), "weight grad");
    ExpectClose(gb.data_ptr<float>(), net->biases[l].grad().flatten(1), "bias grad");
  }
}

TEST(MlpPassTest, ASharedInputAndTheFirstLayerExtraMatchAutogradOnTheReplacedInput) {
  torch::manual_seed(2);
  const int64_t k = 2, n = 6, d = 7, cols = 2;
  StackedMlp net(MlpOptions{k, d, 1, {9}, false}, 5);
  const torch::Tensor x = torch::randn({n, d});  // shared by both agents
  const torch::Tensor extra = torch::randn({k, n, cols}).requires_grad_(true);
  const std::vector<int64_t> offset = {1, 4};
  // Agent j's input: x with columns offset[j].. offset[j] + cols increased by extra[j].
  std::vector<torch::Tensor> inputs;
  for (int64_t j = 0; j < k; ++j) {
    const torch::Tensor pad = torch::constant_pad_nd(
        extra[j], {offset[static_cast<size_t>(j)], d - offset[static_cast<size_t>(j)] - cols});
    inputs.push_back(x + pad);
  }
  const torch::Tensor y = net->forward(torch::stack(inputs));
  const torch::Tensor g = torch::randn({k, n, 1});
  (y * g).sum().backward();

  MlpPass pass(net->layout, k, n, false);
  const AgentRows rows{x.data_ptr<float>(), 0, d};
  const torch::Tensor e = extra.detach().contiguous();
  const MlpPass::FirstLayerExtra own{{e.data_ptr<float>(), n * cols, cols}, cols, offset};
  ExpectClose(pass.Forward(net->flat.data_ptr<float>(), rows, &own), y.detach(), "output");
  std::vector<float> grad_out(g.data_ptr<float>(), g.data_ptr<float>() + g.numel());
  std::vector<float> extra_grad(static_cast<size_t>(k * n * cols));
  torch::Tensor grads = torch::zeros_like(net->flat);
  pass.Backward(net->flat.data_ptr<float>(), rows, grad_out.data(), grads.data_ptr<float>(), &own,
                extra_grad.data());
  ExpectClose(extra_grad.data(), extra.grad(), "extra grad");
  const torch::Tensor gw = grads.narrow(1, 0, d * 9).contiguous();
  ExpectClose(gw.data_ptr<float>(), net->weights[0].grad().flatten(1), "first weight grad");
}

}  // namespace
}  // namespace flotilla::learner
