#include "learner/shared_maddpg_trainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "common/parallel_for.h"
#include "common/rng.h"
#include "common/rng_streams.h"
#include "learner/networks.h"

namespace flotilla::learner {
namespace {

// One network (a stack of K = 1, networks.h) of `widths` with ReLU between layers (an
// actor applies its tanh itself); its weights drawn from Rng(seed, NetworkInit(stream)).
StackedMlp Net(const std::vector<int64_t>& widths, uint64_t seed, uint64_t stream) {
  MlpOptions o;
  o.in = widths.front();
  o.out = widths.back();
  o.hidden.assign(widths.begin() + 1, widths.end() - 1);
  o.init_stream = stream;
  return StackedMlp(o, seed);
}

// The single layer of `net` as the Eigen runtime runs it: a set-based actor's layer kinds.
DenseLayer Layer(const StackedMlp& net, uint32_t kind, uint32_t offset = 0, uint32_t count = 0) {
  DenseLayer d = ToDense(net, 0).at(0);
  d.kind = kind;
  d.offset = offset;
  d.count = count;
  return d;
}

// What the trainer needs of an actor network: its forward pass on [.., obs_dim] rows and its
// layers as the Eigen runtime runs them.
struct ActorNet : torch::nn::Module {
  // The action before its tanh (what preactivation_l2 penalises).
  virtual torch::Tensor Preactivation(torch::Tensor x) = 0;
  virtual std::vector<DenseLayer> Export() const = 0;
  torch::Tensor forward(torch::Tensor x) { return torch::tanh(Preactivation(x)); }
};

// The shared MLP actor: obs -> hidden... -> action, tanh at the end.
struct MlpActorImpl : ActorNet {
  MlpActorImpl(const std::vector<int64_t>& widths, uint64_t seed)
      : net(register_module("mlp", Net(widths, seed, 0))) {}
  torch::Tensor Preactivation(torch::Tensor x) override { return net->Shared(x); }
  std::vector<DenseLayer> Export() const override { return ToDense(net, 0); }
  StackedMlp net;
};

// The set-based actor (policy.attention; the program it exports is in common/policy_params.h):
// s = relu(own(x_self)); per entity kind g, e_j = relu(embed_g(x_j)), q = query_g(s), pool_g =
// sum over present j of softmax_j(q . e_j / sqrt(h)) e_j; action = head([s, pool_1, ...]).
struct SetActorImpl : ActorNet {
  SetActorImpl(const EntityLayout& l, int64_t h, const std::vector<int64_t>& hidden,
               int64_t actions, uint64_t seed)
      : layout(l), width(h) {
    own = register_module("own", Net({layout.self_dim, h}, seed, 100));
    for (size_t g = 0; g < layout.groups.size(); ++g) {
      const uint64_t stream = 102 + 2 * g;
      embed.push_back(register_module("embed" + std::to_string(g),
                                      Net({layout.groups[g].width, h}, seed, stream)));
      query.push_back(register_module("query" + std::to_string(g), Net({h, h}, seed, stream + 1)));
    }
    std::vector<int64_t> widths = {h * static_cast<int64_t>(1 + layout.groups.size())};
    widths.insert(widths.end(), hidden.begin(), hidden.end());
    widths.push_back(actions);
    head = register_module("head", Net(widths, seed, 101));
  }
  torch::Tensor Preactivation(torch::Tensor x) override {
    std::vector<int64_t> lead = x.sizes().vec();
    lead.pop_back();
    const torch::Tensor s = torch::relu(own->Shared(x.narrow(-1, 0, layout.self_dim)));
    std::vector<torch::Tensor> parts = {s};
    const double scale = 1.0 / std::sqrt(static_cast<double>(width));
    for (size_t g = 0; g < layout.groups.size(); ++g) {
      const EntityLayout::Group& gr = layout.groups[g];
      std::vector<int64_t> shape = lead;
      shape.push_back(gr.count);
      shape.push_back(gr.width);
      const torch::Tensor ents =
          x.narrow(-1, gr.offset, int64_t{gr.count} * gr.width).reshape(shape);
      const torch::Tensor present = ents.select(-1, gr.width - 1) > 0.5f;
      const torch::Tensor e = torch::relu(embed[g]->Shared(ents));
      const torch::Tensor q = query[g]->Shared(s).unsqueeze(-2);
      // Absent slots get no weight; with none present the pool is 0 (the runtime's rule).
      const torch::Tensor score = ((e * q).sum(-1) * scale).masked_fill(~present, -1e9);
      const torch::Tensor a = torch::softmax(score, -1) * present.to(torch::kFloat);
      parts.push_back((a.unsqueeze(-1) * e).sum(-2));
    }
    return head->Shared(torch::cat(parts, -1));
  }
  std::vector<DenseLayer> Export() const override {
    std::vector<DenseLayer> out = {Layer(own, DenseLayer::kSelf)};
    for (size_t g = 0; g < layout.groups.size(); ++g) {
      out.push_back(
          Layer(embed[g], DenseLayer::kEntities, layout.groups[g].offset, layout.groups[g].count));
      out.push_back(Layer(query[g], DenseLayer::kQuery));
    }
    for (DenseLayer& d : ToDense(head, 0)) out.push_back(std::move(d));
    return out;
  }
  EntityLayout layout;
  int64_t width;
  StackedMlp own{nullptr};
  std::vector<StackedMlp> embed, query;
  StackedMlp head{nullptr};
};

// The actor of settings: set-based when policy.attention is set, else an MLP.
std::shared_ptr<ActorNet> MakeActor(const TrainerSettings& c, const EnvSpec& s,
                                    const EntityLayout& layout) {
  if (c.attention > 0) {
    if (layout.empty() || layout.self_dim == 0) {
      throw std::invalid_argument("policy.attention needs an observation with entity groups");
    }
    return std::make_shared<SetActorImpl>(layout, c.attention, c.actor_hidden, s.action_dim,
                                          c.seed);
  }
  std::vector<int64_t> w = {s.obs_dim};
  w.insert(w.end(), c.actor_hidden.begin(), c.actor_hidden.end());
  w.push_back(s.action_dim);
  return std::make_shared<MlpActorImpl>(w, c.seed);
}

// The USV rows of a [n][K][...] batch share, packed: a mix pads every transition to the
// largest K, so the networks run on the present rows only (a mix of K = 2..8 padded to 8
// leaves 3 rows in 8 empty) and padded rows cost nothing.
struct Rows {
  explicit Rows(const torch::Tensor& mask)  // [n][K], 1 = a USV
      : n(mask.size(0)), k(mask.size(1)), index(mask.reshape({-1}).nonzero().squeeze(1)) {}
  // [n][K][F] -> [N][F]
  torch::Tensor Pack(const torch::Tensor& t) const {
    return t.reshape({n * k, -1}).index_select(0, index);
  }
  // [N][F] -> [n][K][F], padded rows 0
  torch::Tensor Unpack(const torch::Tensor& t) const {
    return torch::zeros({n * k, t.size(1)}).index_copy(0, index, t).view({n, k, t.size(1)});
  }
  int64_t n, k;
  torch::Tensor index;
};

// Q_i = head(relu(e_s(x_i)), mean over present j != i of relu(e_o(x_j))), x = (o, a); every
// input and output is packed (Rows).
struct CriticImpl : torch::nn::Module {
  // pooled false: independent DDPG, the other agents' pool is 0 (the critic sees its own
  // observation and action only).
  CriticImpl(int64_t in, const std::vector<int64_t>& hidden, uint64_t seed, bool pooled = true)
      : pooled(pooled) {
    const int64_t h = hidden.empty() ? 64 : hidden[0];
    std::vector<int64_t> head_widths = {2 * h};
    head_widths.insert(head_widths.end(), hidden.begin() + (hidden.empty() ? 0 : 1), hidden.end());
    head_widths.push_back(1);
    self_encoder = register_module("self_encoder", Net({in, h}, seed, 0));
    other_encoder = register_module("other_encoder", Net({in, h}, seed, 1));
    head = register_module("head", Net(head_widths, seed, 2));
  }
  torch::Tensor Self(const torch::Tensor& x) { return torch::relu(self_encoder->Shared(x)); }
  // For each present agent, the mean of the other present agents' encodings: [N][h].
  torch::Tensor Pool(const torch::Tensor& x, const Rows& rows) {
    if (!pooled) return torch::zeros({x.size(0), self_encoder->options.out});
    const torch::Tensor e = rows.Unpack(torch::relu(other_encoder->Shared(x)));  // 0 if padded
    const torch::Tensor m = rows.Unpack(torch::ones({x.size(0), 1}));
    const torch::Tensor others = m.sum(1, /*keepdim=*/true) - m;
    return rows.Pack((e.sum(1, /*keepdim=*/true) - e) / others.clamp_min(1.0));
  }
  torch::Tensor Head(const torch::Tensor& self, const torch::Tensor& pool) {
    return head->Shared(torch::cat({self, pool}, -1)).squeeze(-1);
  }
  torch::Tensor forward(const torch::Tensor& x, const Rows& rows) {
    return Head(Self(x), Pool(x, rows));
  }
  bool pooled;
  StackedMlp self_encoder{nullptr}, other_encoder{nullptr}, head{nullptr};
};
TORCH_MODULE(Critic);

// The rows of a [.., K, ..] batch that hold a USV: with `flagged` (SLOTS) observation feature
// 0 is 1 there and 0 in padded rows; otherwise every row.
torch::Tensor Present(const torch::Tensor& obs, bool flagged) {
  if (!flagged) return torch::ones({obs.size(0), obs.size(1)});
  return (obs.select(2, 0) > 0.5f).to(torch::kFloat);
}

}  // namespace

struct SharedMaddpgTrainer::Impl {
  Impl(const TrainerSettings& c, const EnvSpec& s, const EntityLayout& l, GradientReducer* g)
      : config(c),
        shape(s),
        layout(l),
        actor(MakeActor(c, s, l)),
        target_actor(MakeActor(c, s, l)),
        average_actor(c.average_tau > 0 ? MakeActor(c, s, l) : nullptr),
        critic(s.obs_dim + s.action_dim, c.critic_hidden, ~c.seed, c.centralised),
        target_critic(s.obs_dim + s.action_dim, c.critic_hidden, ~c.seed, c.centralised),
        critic2(c.twin_critics ? Critic(s.obs_dim + s.action_dim, c.critic_hidden, ~c.seed ^ 0x9e37,
                                        c.centralised)
                               : Critic(nullptr)),
        target_critic2(c.twin_critics ? Critic(s.obs_dim + s.action_dim, c.critic_hidden,
                                               ~c.seed ^ 0x9e37, c.centralised)
                                      : Critic(nullptr)),
        actor_opt(actor->parameters(), torch::optim::AdamOptions(c.actor_lr)),
        critic_opt(CriticParameters(), torch::optim::AdamOptions(c.critic_lr)),
        workers(std::max(1, std::min(c.threads, c.batch_size))),
        pool(workers),
        group(g),
        flagged_rows(!l.empty()) {
    const size_t b = static_cast<size_t>(c.batch_size), k = static_cast<size_t>(s.num_agents);
    obs.resize(b * k * s.obs_dim);
    next_obs.resize(obs.size());
    actions.resize(b * k * s.action_dim);
    rewards.resize(b * k);
    terminal.resize(b * k);
    if (c.target_noise > 0) noise.resize(actions.size());
    versions.resize(b);
  }
  std::vector<torch::Tensor> CriticParameters() const {
    std::vector<torch::Tensor> p = critic->parameters();
    if (critic2) {
      for (const torch::Tensor& t : critic2->parameters()) p.push_back(t);
    }
    return p;
  }
  // Checkpoint names; a set-based actor's differ, so neither kind loads into the other.
  const char* ActorName(bool target) const {
    if (config.attention > 0) return target ? "target_set_actor" : "set_actor";
    return target ? "target_shared_actor" : "shared_actor";
  }
  const char* AverageName() const {
    return config.attention > 0 ? "average_set_actor" : "average_shared_actor";
  }
  torch::Tensor Batch(std::vector<float>& v, int64_t last) const {
    return torch::from_blob(v.data(), {config.batch_size, shape.num_agents, last});
  }

  TrainerSettings config;
  EnvSpec shape;
  EntityLayout layout;
  std::shared_ptr<ActorNet> actor, target_actor;
  std::shared_ptr<ActorNet> average_actor;  // average_tau > 0 only
  Critic critic, target_critic;
  Critic critic2, target_critic2;            // twin_critics only
  torch::optim::Adam actor_opt, critic_opt;  // critic_opt: both critics
  std::vector<float> obs, next_obs, actions, rewards, terminal;
  std::vector<uint64_t> versions;
  std::vector<float> noise;  // target_noise: [B][K][action_dim] standard normal draws
  int64_t updates = 0;
  double last_actor_loss = 0;  // reported on the updates that policy_delay skips
  int workers;
  ParallelFor pool;
  GradientReducer* group;  // the data-parallel group, or none
  // SLOTS rows (a layout given) say in feature 0 whether they hold a USV, and a padded row
  // does not; other observations are never padded, and their feature 0 is a position.
  bool flagged_rows;
  std::vector<float> reduced;  // Step's: the gradients of every parameter, one flat buffer

  // Each worker takes rows [B w / W, B (w + 1) / W) of the batch; loss(w, begin, n) is its
  // share of a loss already divided by the whole batch's count. Their gradients of `params`
  // are summed in worker order (so the result does not depend on timing), clipped and
  // stepped. In a group the ranks' sums are summed too, as one buffer per network group;
  // on a failure nothing steps. Returns the summed loss.
  template <class Loss>
  double Step(const std::vector<torch::Tensor>& params, torch::optim::Adam& opt, Loss loss) {
    std::vector<std::vector<torch::Tensor>> grads(static_cast<size_t>(workers));
    std::vector<double> losses(static_cast<size_t>(workers));
    const int64_t b = config.batch_size;
    auto run = [&](size_t first, size_t last) {
      for (size_t w = first; w < last; ++w) {
        const int64_t begin = b * static_cast<int64_t>(w) / workers;
        const int64_t end = b * static_cast<int64_t>(w + 1) / workers;
        const torch::Tensor l = loss(begin, end - begin);
        // allow_unused: independent DDPG's critic never uses its other-agent encoder, whose
        // gradient is then 0.
        grads[w] = torch::autograd::grad({l}, params, {}, c10::nullopt, false,
                                         /*allow_unused=*/true);
        for (size_t i = 0; i < params.size(); ++i) {
          if (!grads[w][i].defined()) grads[w][i] = torch::zeros_like(params[i]);
        }
        losses[w] = l.item<double>();
      }
    };
    pool.Run(static_cast<size_t>(workers), run);
    double total = 0;
    for (size_t w = 0; w < grads.size(); ++w) {
      total += losses[w];
      if (w == 0) continue;
      for (size_t i = 0; i < params.size(); ++i) grads[0][i].add_(grads[w][i]);
    }
    if (group != nullptr && !SumOverRanks(grads[0])) return total;
    for (size_t i = 0; i < params.size(); ++i) params[i].mutable_grad() = grads[0][i];
    torch::nn::utils::clip_grad_norm_(params, config.grad_clip);
    opt.step();
    return total;
  }

  // grads (contiguous, as autograd returns them) summed over the ranks in place, through
  // one buffer; false if the group failed.
  bool SumOverRanks(std::vector<torch::Tensor>& grads) {
    size_t n = 0;
    for (const torch::Tensor& g : grads) n += static_cast<size_t>(g.numel());
    reduced.resize(n);
    size_t at = 0;
    for (torch::Tensor& g : grads) {
      g = g.contiguous();
      std::copy_n(g.data_ptr<float>(), g.numel(), reduced.data() + at);
      at += static_cast<size_t>(g.numel());
    }
    if (!group->AllReduceSum(reduced.data(), n).ok()) return false;
    at = 0;
    for (torch::Tensor& g : grads) {  // back into the same tensors: no new ones per update
      std::copy_n(reduced.data() + at, g.numel(), g.data_ptr<float>());
      at += static_cast<size_t>(g.numel());
    }
    return true;
  }
};

SharedMaddpgTrainer::SharedMaddpgTrainer(const TrainerSettings& settings, const EnvSpec& spec,
                                         const EntityLayout& entities, GradientReducer* group)
    : impl_(std::make_unique<Impl>(settings, spec, entities, group)) {
  HardUpdate(*impl_->target_actor, *impl_->actor);
  if (impl_->average_actor) HardUpdate(*impl_->average_actor, *impl_->actor);
  HardUpdate(*impl_->target_critic, *impl_->critic);
  if (impl_->critic2) HardUpdate(*impl_->target_critic2, *impl_->critic2);
}

SharedMaddpgTrainer::~SharedMaddpgTrainer() = default;

int64_t SharedMaddpgTrainer::updates() const { return impl_->updates; }

UpdateStats SharedMaddpgTrainer::Update(ReplayTable& table, uint64_t version) {
  Impl& m = *impl_;
  table.Sample(m.config.batch_size,
               {m.obs.data(), m.actions.data(), m.rewards.data(), m.next_obs.data(),
                m.terminal.data(), m.versions.data(), nullptr},
               &m.pool);
  UpdateStats stats = LagStats(m.versions, version);

  const torch::Tensor o = m.Batch(m.obs, m.shape.obs_dim);
  const torch::Tensor o2 = m.Batch(m.next_obs, m.shape.obs_dim);
  const torch::Tensor a = m.Batch(m.actions, m.shape.action_dim);
  const torch::Tensor r = m.Batch(m.rewards, 1).squeeze(-1);
  const torch::Tensor done = m.Batch(m.terminal, 1).squeeze(-1);
  const torch::Tensor mask = Present(o, m.flagged_rows);
  // Losses are means over the whole batch's USV rows (every rank's, in a group), whichever
  // worker computes a share.
  float rows_present = mask.sum().item<float>();
  if (m.group != nullptr && !m.group->AllReduceSum(&rows_present, 1).ok()) return stats;
  const double present = std::max(1.0, static_cast<double>(rows_present));
  auto rows = [](const torch::Tensor& t, int64_t begin, int64_t n) {
    return t.narrow(0, begin, n);
  };

  // TD3's smoothing noise, drawn for the whole batch before the workers split it, from a
  // stream of this update's own.
  torch::Tensor smoothing;
  if (!m.noise.empty()) {
    Rng rng(m.config.seed, rng_stream::TargetNoise(static_cast<uint64_t>(m.updates)));
    const float c = m.config.target_noise_clip;
    for (float& x : m.noise) x = std::clamp(m.config.target_noise * rng.Normal(), -c, c);
    smoothing = m.Batch(m.noise, m.shape.action_dim);
  }
  stats.critic_loss = m.Step(m.CriticParameters(), m.critic_opt, [&](int64_t b, int64_t n) {
    const Rows usv(rows(mask, b, n));  // the same rows in the next observation
    torch::Tensor y;
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor next = usv.Pack(rows(o2, b, n));
      torch::Tensor a2 = m.target_actor->forward(next);
      if (smoothing.defined()) a2 = (a2 + usv.Pack(rows(smoothing, b, n))).clamp(-1.0, 1.0);
      const torch::Tensor x2 = torch::cat({next, a2}, -1);
      torch::Tensor q2 = m.target_critic->forward(x2, usv);
      if (m.critic2) q2 = torch::min(q2, m.target_critic2->forward(x2, usv));
      y = TdTarget(usv.Pack(rows(r, b, n).unsqueeze(-1)).squeeze(-1),
                   usv.Pack(rows(done, b, n).unsqueeze(-1)).squeeze(-1), q2, m.config.gamma);
    }
    const torch::Tensor x = torch::cat({usv.Pack(rows(o, b, n)), usv.Pack(rows(a, b, n))}, -1);
    torch::Tensor loss = (m.critic->forward(x, usv) - y).pow(2).sum();
    if (m.critic2) loss = loss + (m.critic2->forward(x, usv) - y).pow(2).sum();
    return loss / present;
  });

  // TD3 updates the actor and the targets on every policy_delay-th critic update only.
  if (m.updates % std::max(1, m.config.policy_delay) == 0) {
    // Each agent's own action comes from the actor; the others' stay as sampled (MADDPG), so
    // their pooled encoding is a constant of the actor step.
    m.last_actor_loss = m.Step(m.actor->parameters(), m.actor_opt, [&](int64_t b, int64_t n) {
      const Rows usv(rows(mask, b, n));
      const torch::Tensor ob = usv.Pack(rows(o, b, n));
      torch::Tensor pool;
      {
        torch::NoGradGuard no_grad;
        pool = m.critic->Pool(torch::cat({ob, usv.Pack(rows(a, b, n))}, -1), usv);
      }
      const torch::Tensor pre = m.actor->Preactivation(ob);
      const torch::Tensor mu = torch::tanh(pre);
      const torch::Tensor q_mu = m.critic->Head(m.critic->Self(torch::cat({ob, mu}, -1)), pool);
      torch::Tensor loss = -q_mu.sum() + m.config.action_l2 * mu.pow(2).mean(-1).sum();
      if (m.config.preactivation_l2 > 0) {
        loss = loss + m.config.preactivation_l2 * pre.pow(2).mean(-1).sum();
      }
      return loss / present;
    });
    if (m.group != nullptr && !m.group->status().ok()) return stats;
    SoftUpdate(*m.target_actor, *m.actor, m.config.tau);
    if (m.average_actor) SoftUpdate(*m.average_actor, *m.actor, m.config.average_tau);
    SoftUpdate(*m.target_critic, *m.critic, m.config.tau);
    if (m.critic2) SoftUpdate(*m.target_critic2, *m.critic2, m.config.tau);
  }
  stats.actor_loss = m.last_actor_loss;
  if (m.group != nullptr && !m.group->status().ok()) return stats;  // nothing stepped after it
  ++m.updates;
  return stats;
}

namespace {

PolicyParams Exported(const ActorNet& actor, const EnvSpec& shape) {
  torch::NoGradGuard no_grad;
  PolicyParams p;
  p.obs_dim = static_cast<uint32_t>(shape.obs_dim);
  p.action_dim = static_cast<uint32_t>(shape.action_dim);
  p.hidden_activation = "relu";
  p.output_activation = "tanh";
  p.agents.push_back(actor.Export());
  return p;
}

}  // namespace

PolicyParams SharedMaddpgTrainer::Policy() const { return Exported(*impl_->actor, impl_->shape); }

PolicyParams SharedMaddpgTrainer::TargetPolicy() const {
  return Exported(*impl_->target_actor, impl_->shape);
}

PolicyParams SharedMaddpgTrainer::AveragePolicy() const {
  if (!impl_->average_actor) return {};
  return Exported(*impl_->average_actor, impl_->shape);
}

std::vector<float> SharedMaddpgTrainer::Act(const std::vector<float>& obs, int n, int rows) const {
  torch::NoGradGuard no_grad;
  const torch::Tensor o =
      torch::from_blob(const_cast<float*>(obs.data()), {n, rows, impl_->shape.obs_dim});
  const torch::Tensor a = impl_->actor->forward(o).contiguous();
  return std::vector<float>(a.data_ptr<float>(), a.data_ptr<float>() + a.numel());
}

std::vector<float> SharedMaddpgTrainer::Q(const std::vector<float>& obs,
                                          const std::vector<float>& actions, int n,
                                          int rows) const {
  torch::NoGradGuard no_grad;
  const torch::Tensor o =
      torch::from_blob(const_cast<float*>(obs.data()), {n, rows, impl_->shape.obs_dim});
  const torch::Tensor a =
      torch::from_blob(const_cast<float*>(actions.data()), {n, rows, impl_->shape.action_dim});
  const Rows usv(Present(o, impl_->flagged_rows));
  const torch::Tensor q_packed =
      impl_->critic->forward(torch::cat({usv.Pack(o), usv.Pack(a)}, -1), usv);
  const torch::Tensor q = usv.Unpack(q_packed.unsqueeze(-1)).squeeze(-1).contiguous();
  return std::vector<float>(q.data_ptr<float>(), q.data_ptr<float>() + q.numel());
}

Status SharedMaddpgTrainer::Save(const std::string& path, FileDigest* digest) const {
  torch::serialize::OutputArchive ar;
  try {
    const Impl& m = *impl_;
    const std::pair<const char*, const torch::nn::Module*> nets[] = {
        {m.ActorName(false), m.actor.get()},
        {m.ActorName(true), m.target_actor.get()},
        {"pooled_critic", m.critic.get()},
        {"target_pooled_critic", m.target_critic.get()},
        {"pooled_critic2", m.critic2 ? m.critic2.get() : nullptr},
        {"target_pooled_critic2", m.critic2 ? m.target_critic2.get() : nullptr},
        {m.AverageName(), m.average_actor.get()}};
    for (const auto& [name, net] : nets) {
      if (net == nullptr) continue;
      torch::serialize::OutputArchive a;
      net->save(a);
      ar.write(name, a);
    }
    torch::serialize::OutputArchive ao, co;
    m.actor_opt.save(ao);
    m.critic_opt.save(co);
    ar.write("actor_adam", ao);
    ar.write("critic_adam", co);
    ar.write("updates", torch::tensor(m.updates, torch::kInt64));
  } catch (const c10::Error& e) {
    return Status::Io(path + ": cannot write the trainer state: " + e.what_without_backtrace());
  }
  return SaveArchive(ar, path, digest);
}

Status SharedMaddpgTrainer::Load(const std::string& path, bool weights_only) {
  // Load into a fresh state and swap it in only when every network has this run's shapes
  // (Module::load adopts whatever sizes the file has).
  auto fresh = std::make_unique<Impl>(impl_->config, impl_->shape, impl_->layout, impl_->group);
  try {
    torch::serialize::InputArchive ar;
    ar.load_from(path);
    const std::pair<const char*, torch::nn::Module*> nets[] = {
        {fresh->ActorName(false), fresh->actor.get()},
        {fresh->ActorName(true), fresh->target_actor.get()},
        {"pooled_critic", fresh->critic.get()},
        {"target_pooled_critic", fresh->target_critic.get()},
        {"pooled_critic2", fresh->critic2 ? fresh->critic2.get() : nullptr},
        {"target_pooled_critic2", fresh->critic2 ? fresh->target_critic2.get() : nullptr}};
    for (const auto& [name, net] : nets) {
      if (net == nullptr) continue;
      const Status s = LoadShapeChecked(ar, name, *net, path,
                                        "not a shared-actor trainer checkpoint of this run's kind "
                                        "(policy.shared, policy.attention, twin_critics)");
      if (!s.ok()) return s;
    }
    // A checkpoint written without the average (average_tau 0 then, or an earlier stage)
    // starts it at the loaded actor.
    if (fresh->average_actor) {
      torch::serialize::InputArchive unused;
      if (ar.try_read(fresh->AverageName(), unused)) {
        const Status s = LoadShapeChecked(ar, fresh->AverageName(), *fresh->average_actor, path,
                                          "not a shared-actor trainer checkpoint");
        if (!s.ok()) return s;
      } else {
        HardUpdate(*fresh->average_actor, *fresh->actor);
      }
    }
    if (!weights_only) {
      torch::serialize::InputArchive ao, co;
      ar.read("actor_adam", ao);
      ar.read("critic_adam", co);
      fresh->actor_opt.load(ao);
      fresh->critic_opt.load(co);
      torch::Tensor updates;
      ar.read("updates", updates);
      fresh->updates = updates.item<int64_t>();
    }
  } catch (const c10::Error& e) {
    return Status::BadInput(path + ": not a usable trainer checkpoint for this run (" +
                            std::string(e.what_without_backtrace()).substr(0, 200) + ")");
  }
  impl_ = std::move(fresh);
  return Status::Ok();
}

}  // namespace flotilla::learner
