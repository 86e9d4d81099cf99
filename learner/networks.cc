#include "learner/networks.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "common/rng.h"
#include "common/rng_streams.h"

namespace flotilla::learner {

namespace {

std::vector<int64_t> Widths(const MlpOptions& o) {
  std::vector<int64_t> widths = {o.in};
  widths.insert(widths.end(), o.hidden.begin(), o.hidden.end());
  widths.push_back(o.out);
  return widths;
}

}  // namespace

StackedMlpImpl::StackedMlpImpl(const MlpOptions& o, uint64_t seed)
    : options(o), layout(Widths(o)), flat(torch::empty({o.agents, layout.per_agent})) {
  std::vector<torch::Tensor> w, b;
  for (int64_t l = 0; l < layout.layers(); ++l) {
    const size_t li = static_cast<size_t>(l);
    const int64_t in = layout.in(l), out = layout.out(l);
    w.push_back(flat.narrow(1, layout.weight_offset[li], in * out).view({o.agents, in, out}));
    b.push_back(flat.narrow(1, layout.bias_offset[li], out).view({o.agents, 1, out}));
  }
  // Linear's default: weights and biases uniform in +-1/sqrt(fan_in), agent by agent.
  for (int64_t k = 0; k < o.agents; ++k) {
    Rng rng(seed, rng_stream::NetworkInit(o.init_stream + static_cast<uint64_t>(k)));
    for (size_t l = 0; l < w.size(); ++l) {
      const float bound = 1.0f / std::sqrt(static_cast<float>(w[l].size(1)));
      const torch::Tensor wt = w[l][k], bt = b[l][k];
      auto wk = wt.accessor<float, 2>();
      for (int64_t i = 0; i < wk.size(0); ++i) {
        for (int64_t j = 0; j < wk.size(1); ++j) wk[i][j] = rng.Uniform(-bound, bound);
      }
      auto bk = bt.accessor<float, 2>();
      for (int64_t j = 0; j < bk.size(1); ++j) bk[0][j] = rng.Uniform(-bound, bound);
    }
  }
  for (size_t l = 0; l < w.size(); ++l) {
    weights.push_back(register_parameter("weight" + std::to_string(l), w[l]));
    biases.push_back(register_parameter("bias" + std::to_string(l), b[l]));
  }
}

torch::Tensor StackedMlpImpl::forward(torch::Tensor x) {
  if (x.dim() == 2) x = x.unsqueeze(0).expand({options.agents, x.size(0), x.size(1)});
  for (size_t l = 0; l < weights.size(); ++l) {
    x = torch::baddbmm(biases[l], x, weights[l]);
    if (l + 1 < weights.size()) {
      x = torch::relu(x);
    } else if (options.tanh_output) {
      x = torch::tanh(x);
    }
  }
  return x;
}

torch::Tensor StackedMlpImpl::Shared(const torch::Tensor& x) {
  if (options.agents != 1)
    throw std::logic_error("StackedMlp::Shared: a stack of one network only");
  std::vector<int64_t> shape = x.sizes().vec();
  shape.back() = options.out;
  return forward(x.reshape({1, -1, options.in})).view(shape);
}

std::vector<DenseLayer> ToDense(const StackedMlp& mlp, int64_t agent) {
  torch::NoGradGuard no_grad;
  std::vector<DenseLayer> out;
  for (size_t l = 0; l < mlp->weights.size(); ++l) {
    const torch::Tensor w = mlp->weights[l][agent].t().contiguous();  // [out, in]
    const torch::Tensor b = mlp->biases[l][agent][0].contiguous();
    DenseLayer d;
    d.rows = static_cast<uint32_t>(w.size(0));
    d.cols = static_cast<uint32_t>(w.size(1));
    d.weight.assign(w.data_ptr<float>(), w.data_ptr<float>() + w.numel());
    d.bias.assign(b.data_ptr<float>(), b.data_ptr<float>() + b.numel());
    out.push_back(std::move(d));
  }
  return out;
}

void ClipGradNormPerAgent(std::vector<torch::Tensor>& grads, double max_norm) {
  torch::NoGradGuard no_grad;
  torch::Tensor sq;
  for (const torch::Tensor& g : grads) {
    const torch::Tensor s = g.pow(2).flatten(1).sum(1);  // [K]
    sq = sq.defined() ? sq + s : s;
  }
  const torch::Tensor coef = (max_norm / (sq.sqrt() + 1e-6)).clamp_max(1.0);
  for (torch::Tensor& g : grads) {
    std::vector<int64_t> shape(static_cast<size_t>(g.dim()), 1);
    shape[0] = g.size(0);
    g.mul_(coef.view(shape));
  }
}

void ClippedAdamStep(torch::optim::Adam& opt, const torch::Tensor& params,
                     const std::vector<const float*>& grads, double max_norm) {
  torch::NoGradGuard no_grad;
  auto& group = opt.param_groups().at(0);
  if (opt.param_groups().size() != 1 || group.params().size() != 1 ||
      !group.params()[0].is_same(params) || params.dim() != 2 || !params.is_contiguous() ||
      params.scalar_type() != torch::kFloat) {
    throw std::logic_error("ClippedAdamStep: the optimiser must hold just this [K, P] tensor");
  }
  const auto& options = static_cast<const torch::optim::AdamOptions&>(group.options());
  if (options.weight_decay() != 0 || options.amsgrad()) {
    throw std::logic_error("ClippedAdamStep: weight decay and amsgrad are not written out");
  }
  // The key and the lazily made state are those of torch's own step.
  const std::string key = c10::guts::to_string(params.unsafeGetTensorImpl());
  auto found = opt.state().find(key);
  if (found == opt.state().end()) {
    auto fresh = std::make_unique<torch::optim::AdamParamState>();
    fresh->step(0);
    fresh->exp_avg(torch::zeros_like(params, torch::MemoryFormat::Preserve));
    fresh->exp_avg_sq(torch::zeros_like(params, torch::MemoryFormat::Preserve));
    found = opt.state().emplace(key, std::move(fresh)).first;
  }
  auto& state = static_cast<torch::optim::AdamParamState&>(*found->second);
  state.step(state.step() + 1);
  const double beta1 = std::get<0>(options.betas()), beta2 = std::get<1>(options.betas());
  const double correction1 = 1.0 - std::pow(beta1, static_cast<double>(state.step()));
  const double correction2 = 1.0 - std::pow(beta2, static_cast<double>(state.step()));
  const float b1 = static_cast<float>(beta1), b2 = static_cast<float>(beta2);
  const float keep1 = static_cast<float>(1.0 - beta1), keep2 = static_cast<float>(1.0 - beta2);
  const float root2 = static_cast<float>(std::sqrt(correction2));
  const float eps = static_cast<float>(options.eps());
  const float step_size = static_cast<float>(options.lr() / correction1);
  const int64_t agents = params.size(0), per_agent = params.size(1);
  float* p = params.data_ptr<float>();
  float* m = state.exp_avg().data_ptr<float>();
  float* v = state.exp_avg_sq().data_ptr<float>();
  std::vector<float> sum(static_cast<size_t>(per_agent));
  for (int64_t k = 0; k < agents; ++k) {
    const int64_t row = k * per_agent;
    float* __restrict g = sum.data();
    std::copy_n(grads.at(0) + row, per_agent, g);
    for (size_t w = 1; w < grads.size(); ++w) {
      const float* __restrict add = grads[w] + row;
      for (int64_t j = 0; j < per_agent; ++j) g[j] += add[j];
    }
    // Eight partial sums, so that the loop vectorises (one chain would wait on every add).
    double part[8] = {};
    int64_t j = 0;
    for (; j + 8 <= per_agent; j += 8) {
      for (int l = 0; l < 8; ++l) part[l] += static_cast<double>(g[j + l]) * g[j + l];
    }
    for (; j < per_agent; ++j) part[0] += static_cast<double>(g[j]) * g[j];
    double sq = 0;
    for (double x : part) sq += x;
    const float scale = static_cast<float>(std::min(1.0, max_norm / (std::sqrt(sq) + 1e-6)));
    float* __restrict pk = p + row;
    float* __restrict mk = m + row;
    float* __restrict vk = v + row;
    for (j = 0; j < per_agent; ++j) {
      const float grad = g[j] * scale;
      mk[j] = mk[j] * b1 + keep1 * grad;
      vk[j] = vk[j] * b2 + keep2 * grad * grad;
      pk[j] -= step_size * mk[j] / (std::sqrt(vk[j]) / root2 + eps);
    }
  }
}

namespace {

// source's parameters into target's: y <- blend(y, x), one op for a stack's one tensor.
template <class Blend>
void Blend2(torch::nn::Module& target, const torch::nn::Module& source, Blend blend) {
  torch::NoGradGuard no_grad;
  auto* t = dynamic_cast<StackedMlpImpl*>(&target);
  const auto* s = dynamic_cast<const StackedMlpImpl*>(&source);
  if (t != nullptr && s != nullptr) {
    blend(t->flat, s->flat);
    return;
  }
  std::vector<torch::Tensor> tp = target.parameters();
  const std::vector<torch::Tensor> sp = source.parameters();
  if (tp.size() != sp.size()) throw std::logic_error("target update: modules of other shapes");
  for (size_t i = 0; i < tp.size(); ++i) blend(tp[i], sp[i]);
}

}  // namespace

void SoftUpdate(torch::nn::Module& target, const torch::nn::Module& source, double tau) {
  Blend2(target, source,
         [tau](torch::Tensor& y, const torch::Tensor& x) { y.mul_(1.0 - tau).add_(x, tau); });
}

void HardUpdate(torch::nn::Module& target, const torch::nn::Module& source) {
  Blend2(target, source, [](torch::Tensor& y, const torch::Tensor& x) { y.copy_(x); });
}

torch::Tensor TdTarget(const torch::Tensor& reward, const torch::Tensor& terminal,
                       const torch::Tensor& next_q, double gamma) {
  return reward + gamma * (1.0 - terminal) * next_q;
}

PolicyParams ActorsAsPolicy(const StackedMlp& actors, const EnvSpec& spec) {
  PolicyParams p;
  p.obs_dim = static_cast<uint32_t>(spec.obs_dim);
  p.action_dim = static_cast<uint32_t>(spec.action_dim);
  p.hidden_activation = "relu";
  p.output_activation = "tanh";
  for (int64_t i = 0; i < spec.num_agents; ++i) p.agents.push_back(ToDense(actors, i));
  return p;
}

Status SaveArchive(torch::serialize::OutputArchive& archive, const std::string& path,
                   FileDigest* digest) {
  try {
    std::ostringstream bytes;
    archive.save_to(bytes);
    AtomicFile file(path);
    const std::string data = bytes.str();
    file.Write(data.data(), data.size());
    if (Status s = file.Commit(); !s.ok()) return s;
    if (digest != nullptr) *digest = file.digest();
    return Status::Ok();
  } catch (const c10::Error& e) {
    return Status::Io(path + ": cannot write the trainer state: " + e.what_without_backtrace());
  }
}

namespace {

// Pairs every parameter of m with its value in archive a (Module::save's layout); false at the
// first one of another shape.
bool ReadParameters(torch::serialize::InputArchive& a, torch::nn::Module& m,
                    std::vector<std::pair<torch::Tensor, torch::Tensor>>& out) {
  for (const auto& p : m.named_parameters(/*recurse=*/false)) {
    torch::Tensor value;
    a.read(p.key(), value);
    if (value.sizes() != p.value().sizes()) return false;
    out.emplace_back(p.value(), value);
  }
  for (const auto& child : m.named_children()) {
    torch::serialize::InputArchive sub;
    a.read(child.key(), sub);
    if (!ReadParameters(sub, *child.value(), out)) return false;
  }
  return true;
}

}  // namespace

Status LoadShapeChecked(torch::serialize::InputArchive& archive, const std::string& name,
                        torch::nn::Module& net, const std::string& path,
                        const std::string& missing) {
  torch::serialize::InputArchive a;
  if (!archive.try_read(name, a)) {
    return Status::BadInput(path + ": no network '" + name + "': " + missing);
  }
  std::vector<std::pair<torch::Tensor, torch::Tensor>> loaded;  // (parameter, its value)
  if (!ReadParameters(a, net, loaded)) {
    return Status::BadInput(path + ": " + name +
                            " has other layer sizes or agent count than this run's "
                            "configuration");
  }
  torch::NoGradGuard no_grad;
  for (auto& [param, value] : loaded) param.copy_(value);
  return Status::Ok();
}

}  // namespace flotilla::learner
