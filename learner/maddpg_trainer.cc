#include "learner/maddpg_trainer.h"

#include <torch/torch.h>

#include <algorithm>

#include "common/parallel_for.h"
#include "learner/networks.h"

namespace flotilla::learner {

struct MaddpgTrainer::Impl {
  Impl(const TrainerSettings& c, const EnvSpec& s)
      : config(c),
        shape(s),
        k(s.num_agents),
        actor_opts{k, s.obs_dim, s.action_dim, c.actor_hidden, true},
        critic_opts{k, c.centralised ? k * (s.obs_dim + s.action_dim) : s.obs_dim + s.action_dim, 1,
                    c.critic_hidden, false},
        actors(actor_opts, c.seed),
        target_actors(actor_opts, c.seed),
        critics(critic_opts, ~c.seed),
        target_critics(critic_opts, ~c.seed),
        actor_opt(actors->parameters(), torch::optim::AdamOptions(c.actor_lr)),
        critic_opt(critics->parameters(), torch::optim::AdamOptions(c.critic_lr)),
        workers(std::max(1, std::min(c.threads, c.batch_size))),
        pool(workers) {
    HardUpdate(*target_actors, *actors);
    HardUpdate(*target_critics, *critics);
    const int64_t b = c.batch_size;
    obs = torch::empty({b, k, s.obs_dim});
    actions = torch::empty({b, k, s.action_dim});
    rewards = torch::empty({b, k});
    next_obs = torch::empty({b, k, s.obs_dim});
    terminal = torch::empty({b, k});
    versions.resize(static_cast<size_t>(b));
  }

  // The critics' input for observations o [b, K, obs] and actions a [K, b, act]: all of
  // them (MADDPG; [b, D], shared by the K critics) or each agent's own ([K, b, obs+act]).
  torch::Tensor CriticInput(const torch::Tensor& o, const torch::Tensor& a) const {
    if (config.centralised) return torch::cat({o.flatten(1), a.transpose(0, 1).flatten(1)}, 1);
    return torch::cat({o.transpose(0, 1), a}, 2);
  }

  // Critic i's input for its actor's step: the sampled joint action with agent i's entry
  // replaced by mu_i(o_i), for every i at once ([K, b, D]); or, for DDPG, its own.
  torch::Tensor ActorStepInput(const torch::Tensor& o, const torch::Tensor& a,
                               const torch::Tensor& mu) const {
    if (!config.centralised) return torch::cat({o.transpose(0, 1), mu}, 2);
    const torch::Tensor joint = OwnActionReplaced(a, mu);
    const int64_t b = o.size(0);
    return torch::cat(
        {o.flatten(1).unsqueeze(0).expand({k, b, o.size(1) * o.size(2)}), joint.flatten(2)}, 2);
  }

  // Rows [begin, end) of the batch (one worker's share).
  struct Rows {
    torch::Tensor o, a, r, term, next;
  };
  Rows Slice(int w) const {
    const int64_t b = config.batch_size;
    const int64_t begin = b * w / workers, end = b * (w + 1) / workers;
    return {obs.slice(0, begin, end), actions.slice(0, begin, end),
            rewards.slice(0, begin, end).t(), terminal.slice(0, begin, end).t(),
            next_obs.slice(0, begin, end)};
  }

  // Each worker's loss is its rows' share of the batch mean, so the gradients sum to the
  // whole batch's.
  std::vector<torch::Tensor> CriticGrads(int w, double* loss_out) {
    const Rows r = Slice(w);
    torch::Tensor y;
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor next_a = target_actors->forward(r.next.transpose(0, 1));
      const torch::Tensor next_q =
          target_critics->forward(CriticInput(r.next, next_a)).squeeze(2);  // [K, b]
      y = TdTarget(r.r, r.term, next_q, config.gamma);
    }
    const torch::Tensor q = critics->forward(CriticInput(r.o, r.a.transpose(0, 1))).squeeze(2);
    const torch::Tensor loss = (q - y).pow(2).sum() / static_cast<double>(config.batch_size);
    *loss_out = loss.item<double>();
    return torch::autograd::grad({loss}, critics->parameters());
  }

  std::vector<torch::Tensor> ActorGrads(int w, double* loss_out) {
    const Rows r = Slice(w);
    const torch::Tensor mu = actors->forward(r.o.transpose(0, 1));  // [K, b, act]
    const torch::Tensor q = critics->forward(ActorStepInput(r.o, r.a, mu)).squeeze(2);
    const double n = static_cast<double>(config.batch_size);
    const torch::Tensor loss =
        -q.sum() / n + config.action_l2 * mu.pow(2).sum() / (n * shape.action_dim);
    *loss_out = loss.item<double>();
    return torch::autograd::grad({loss}, actors->parameters());
  }

  // Runs one gradient phase on all workers, sums their gradients, clips them per agent and
  // steps the optimiser. Returns the summed loss.
  template <typename Grads>
  double Step(Grads grads, torch::nn::Module& net, torch::optim::Adam& opt) {
    std::vector<std::vector<torch::Tensor>> g(static_cast<size_t>(workers));
    std::vector<double> loss(static_cast<size_t>(workers));
    auto run = [&](size_t begin, size_t end) {
      torch::set_num_threads(1);
      for (size_t w = begin; w < end; ++w) g[w] = (this->*grads)(static_cast<int>(w), &loss[w]);
    };
    pool.Run(static_cast<size_t>(workers), run);
    for (size_t w = 1; w < g.size(); ++w) {
      for (size_t p = 0; p < g[0].size(); ++p) g[0][p] += g[w][p];
    }
    ClipGradNormPerAgent(g[0], config.grad_clip);
    std::vector<torch::Tensor> params = net.parameters();
    for (size_t p = 0; p < params.size(); ++p) params[p].mutable_grad() = g[0][p];
    opt.step();
    double total = 0;
    for (double l : loss) total += l;
    return total;
  }

  TrainerSettings config;
  EnvSpec shape;
  int64_t k;
  MlpOptions actor_opts, critic_opts;
  StackedMlp actors, target_actors, critics, target_critics;
  torch::optim::Adam actor_opt, critic_opt;
  int workers;
  ParallelFor pool;
  torch::Tensor obs, actions, rewards, next_obs, terminal;  // preallocated batch
  std::vector<uint64_t> versions;
  int64_t updates = 0;
};

MaddpgTrainer::MaddpgTrainer(const TrainerSettings& settings, const EnvSpec& spec)
    : impl_(std::make_unique<Impl>(settings, spec)) {}

Status MaddpgTrainer::Save(const std::string& path, FileDigest* digest) const {
  torch::serialize::OutputArchive ar;
  try {
    const Impl& m = *impl_;
    const std::pair<const char*, const StackedMlp*> nets[] = {{"actor", &m.actors},
                                                              {"target_actor", &m.target_actors},
                                                              {"critic", &m.critics},
                                                              {"target_critic", &m.target_critics}};
    for (const auto& [name, net] : nets) {
      torch::serialize::OutputArchive a;
      (*net)->save(a);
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

Status MaddpgTrainer::Load(const std::string& path, bool weights_only) {
  // Load into a fresh trainer state and swap it in only when everything fitted.
  auto fresh = std::make_unique<Impl>(impl_->config, impl_->shape);
  try {
    torch::serialize::InputArchive ar;
    ar.load_from(path);
    const std::pair<const char*, StackedMlp*> nets[] = {{"actor", &fresh->actors},
                                                        {"target_actor", &fresh->target_actors},
                                                        {"critic", &fresh->critics},
                                                        {"target_critic", &fresh->target_critics}};
    for (const auto& [name, net] : nets) {
      if (Status s = LoadShapeChecked(ar, name, *net, path); !s.ok()) return s;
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

MaddpgTrainer::~MaddpgTrainer() = default;

int64_t MaddpgTrainer::updates() const { return impl_->updates; }

UpdateStats MaddpgTrainer::Update(ReplayTable& table, uint64_t version) {
  Impl& m = *impl_;
  table.Sample(m.config.batch_size, {m.obs.data_ptr<float>(), m.actions.data_ptr<float>(),
                                     m.rewards.data_ptr<float>(), m.next_obs.data_ptr<float>(),
                                     m.terminal.data_ptr<float>(), m.versions.data(), nullptr});
  UpdateStats stats;
  for (uint64_t v : m.versions) {
    const uint64_t lag = version >= v ? version - v : 0;
    stats.lag_mean += static_cast<double>(lag);
    stats.lag_max = std::max(stats.lag_max, lag);
  }
  stats.lag_mean /= static_cast<double>(m.versions.size());
  // Critics first (regress Q_i(s, a) on r_i + gamma (1 - terminal_i) Q'_i(s', mu'(s'))),
  // then actors through the updated critics (ascend Q_i with a_i = mu_i(o_i)).
  const double k = static_cast<double>(m.k);
  stats.critic_loss = m.Step(&Impl::CriticGrads, *m.critics, m.critic_opt) / k;
  stats.actor_loss = m.Step(&Impl::ActorGrads, *m.actors, m.actor_opt) / k;
  SoftUpdate(*m.target_actors, *m.actors, m.config.tau);
  SoftUpdate(*m.target_critics, *m.critics, m.config.tau);
  ++m.updates;
  return stats;
}

PolicyParams MaddpgTrainer::Policy() const { return ActorsAsPolicy(impl_->actors, impl_->shape); }

std::vector<float> MaddpgTrainer::Act(const std::vector<float>& obs, int n) const {
  torch::NoGradGuard no_grad;
  const torch::Tensor o =
      torch::from_blob(const_cast<float*>(obs.data()), {n, impl_->k, impl_->shape.obs_dim});
  const torch::Tensor a = impl_->actors->forward(o.transpose(0, 1)).transpose(0, 1).contiguous();
  return std::vector<float>(a.data_ptr<float>(), a.data_ptr<float>() + a.numel());
}

}  // namespace flotilla::learner
