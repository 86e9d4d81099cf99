#include "learner/maddpg_trainer.h"

#include <torch/torch.h>

#include <algorithm>
#include <atomic>
#include <sstream>

#include "common/parallel_for.h"
#include "common/policy_file.h"
#include "learner/networks.h"

namespace flotilla::learner {

struct MaddpgTrainer::Impl {
  Impl(const TrainerConfig& c, const ReplayShape& s, uint64_t seed) : config(c), shape(s) {
    torch::manual_seed(seed);
    const int64_t k = s.num_agents;
    const int64_t joint = k * (s.obs_dim + s.action_dim);
    const int64_t own = s.obs_dim + s.action_dim;
    for (int64_t i = 0; i < k; ++i) {
      const MlpOptions actor_opts{s.obs_dim, s.action_dim, c.actor_hidden, true};
      const MlpOptions critic_opts{c.centralised ? joint : own, 1, c.critic_hidden, false};
      actors.emplace_back(actor_opts);
      target_actors.emplace_back(actor_opts);
      critics.emplace_back(critic_opts);
      target_critics.emplace_back(critic_opts);
      HardUpdate(*target_actors.back(), *actors.back());
      HardUpdate(*target_critics.back(), *critics.back());
      actor_opt.push_back(std::make_unique<torch::optim::Adam>(
          actors.back()->parameters(), torch::optim::AdamOptions(c.actor_lr)));
      critic_opt.push_back(std::make_unique<torch::optim::Adam>(
          critics.back()->parameters(), torch::optim::AdamOptions(c.critic_lr)));
    }
    const int64_t b = c.batch_size;
    obs = torch::empty({b, k, s.obs_dim});
    actions = torch::empty({b, k, s.action_dim});
    rewards = torch::empty({b, k});
    next_obs = torch::empty({b, k, s.obs_dim});
    terminal = torch::empty({b, k});
    versions.resize(static_cast<size_t>(b));
    pool =
        std::make_unique<ParallelFor>(std::max(1, std::min<int>(c.threads, static_cast<int>(k))));
  }

  // The critic input of agent i: everything (MADDPG) or its own observation and action.
  torch::Tensor CriticInput(const torch::Tensor& o, const torch::Tensor& a, int64_t i) const {
    if (config.centralised) return torch::cat({o.flatten(1), a.flatten(1)}, 1);
    return torch::cat({o.select(1, i), a.select(1, i)}, 1);
  }

  TrainerConfig config;
  ReplayShape shape;
  std::vector<Mlp> actors, target_actors, critics, target_critics;
  std::vector<std::unique_ptr<torch::optim::Adam>> actor_opt, critic_opt;
  torch::Tensor obs, actions, rewards, next_obs, terminal;  // preallocated batch
  std::vector<uint64_t> versions;
  int64_t updates = 0;
  std::unique_ptr<ParallelFor> pool;
};

MaddpgTrainer::MaddpgTrainer(const TrainerConfig& config, const ReplayShape& shape, uint64_t seed)
    : impl_(std::make_unique<Impl>(config, shape, seed)), seed_(seed) {}

namespace {

// The archive keys of one trainer's parts, agent by agent.
std::string Key(const char* part, size_t agent) {
  return std::string(part) + std::to_string(agent);
}

}  // namespace

Status MaddpgTrainer::Save(const std::string& path) const {
  try {
    torch::serialize::OutputArchive ar;
    const Impl& m = *impl_;
    for (size_t i = 0; i < m.actors.size(); ++i) {
      const std::pair<const char*, const Mlp*> nets[] = {{"actor", &m.actors[i]},
                                                         {"target_actor", &m.target_actors[i]},
                                                         {"critic", &m.critics[i]},
                                                         {"target_critic", &m.target_critics[i]}};
      for (const auto& [name, net] : nets) {
        torch::serialize::OutputArchive a;
        (*net)->save(a);
        ar.write(Key(name, i), a);
      }
      torch::serialize::OutputArchive ao, co;
      m.actor_opt[i]->save(ao);
      m.critic_opt[i]->save(co);
      ar.write(Key("actor_adam", i), ao);
      ar.write(Key("critic_adam", i), co);
    }
    ar.write("updates", torch::tensor(m.updates, torch::kInt64));
    std::ostringstream bytes;
    ar.save_to(bytes);
    return WriteFileAtomically(path, bytes.str());
  } catch (const c10::Error& e) {
    return Status::Error(path + ": cannot write the trainer state: " + e.what_without_backtrace());
  }
}

Status MaddpgTrainer::Load(const std::string& path) {
  // Load into a fresh trainer state and swap it in only when everything fitted.
  auto fresh = std::make_unique<Impl>(impl_->config, impl_->shape, seed_);
  try {
    torch::serialize::InputArchive ar;
    ar.load_from(path);
    for (size_t i = 0; i < fresh->actors.size(); ++i) {
      const std::pair<const char*, Mlp*> nets[] = {{"actor", &fresh->actors[i]},
                                                   {"target_actor", &fresh->target_actors[i]},
                                                   {"critic", &fresh->critics[i]},
                                                   {"target_critic", &fresh->target_critics[i]}};
      for (const auto& [name, net] : nets) {
        // Module::load adopts whatever shapes the file has: check them against ours.
        std::vector<std::vector<int64_t>> want;
        for (const torch::Tensor& p : (*net)->parameters()) want.push_back(p.sizes().vec());
        torch::serialize::InputArchive a;
        ar.read(Key(name, i), a);
        (*net)->load(a);
        const std::vector<torch::Tensor> got = (*net)->parameters();
        for (size_t p = 0; p < got.size(); ++p) {
          if (p >= want.size() || got[p].sizes().vec() != want[p]) {
            return Status::Error(path + ": " + Key(name, i) +
                                 " has other layer sizes than this run's configuration");
          }
        }
      }
      torch::serialize::InputArchive ao, co;
      ar.read(Key("actor_adam", i), ao);
      ar.read(Key("critic_adam", i), co);
      fresh->actor_opt[i]->load(ao);
      fresh->critic_opt[i]->load(co);
    }
    torch::Tensor updates;
    ar.read("updates", updates);
    fresh->updates = updates.item<int64_t>();
  } catch (const c10::Error& e) {
    return Status::Error(path + ": not a usable trainer checkpoint for this run (" +
                         std::string(e.what_without_backtrace()).substr(0, 200) + ")");
  }
  impl_ = std::move(fresh);
  return Status::Ok();
}

MaddpgTrainer::~MaddpgTrainer() = default;

int64_t MaddpgTrainer::updates() const { return impl_->updates; }

UpdateStats MaddpgTrainer::Update(ReplayTable& table, uint64_t version) {
  Impl& m = *impl_;
  const int64_t k = m.shape.num_agents;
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

  torch::Tensor next_actions;
  {
    torch::NoGradGuard no_grad;
    std::vector<torch::Tensor> per_agent;
    for (int64_t j = 0; j < k; ++j) {
      per_agent.push_back(m.target_actors[j]->forward(m.next_obs.select(1, j)));
    }
    next_actions = torch::stack(per_agent, 1);
  }
  std::vector<double> critic_losses(k), actor_losses(k);
  auto update_agent = [&](int64_t i) {
    // Critic: regress Q_i(s, a) on r_i + gamma (1 - terminal_i) Q'_i(s', mu'(s')).
    torch::Tensor y;
    {
      torch::NoGradGuard no_grad;
      const torch::Tensor next_q =
          m.target_critics[i]->forward(m.CriticInput(m.next_obs, next_actions, i)).squeeze(1);
      y = TdTarget(m.rewards.select(1, i), m.terminal.select(1, i), next_q, m.config.gamma);
    }
    const torch::Tensor q = m.critics[i]->forward(m.CriticInput(m.obs, m.actions, i)).squeeze(1);
    const torch::Tensor critic_loss = torch::mse_loss(q, y);
    m.critic_opt[i]->zero_grad();
    critic_loss.backward();
    torch::nn::utils::clip_grad_norm_(m.critics[i]->parameters(), m.config.grad_clip);
    m.critic_opt[i]->step();

    // Actor: ascend Q_i with agent i's action replaced by mu_i(o_i).
    const torch::Tensor mine = m.actors[i]->forward(m.obs.select(1, i));
    torch::Tensor joint = m.actions.clone();
    joint.select(1, i).copy_(mine);  // keeps the graph through `mine`
    const torch::Tensor actor_loss = -m.critics[i]->forward(m.CriticInput(m.obs, joint, i)).mean() +
                                     m.config.action_l2 * mine.pow(2).mean();
    m.actor_opt[i]->zero_grad();
    actor_loss.backward();
    torch::nn::utils::clip_grad_norm_(m.actors[i]->parameters(), m.config.grad_clip);
    m.actor_opt[i]->step();

    critic_losses[i] = critic_loss.item<double>();
    actor_losses[i] = actor_loss.item<double>();
  };
  // Workers take agents one at a time (K need not divide evenly among them).
  std::atomic<int64_t> next_agent{0};
  auto worker = [&](size_t, size_t) {
    torch::set_num_threads(1);
    for (int64_t i = next_agent++; i < k; i = next_agent++) update_agent(i);
  };
  m.pool->Run(static_cast<size_t>(m.pool->threads()), worker);
  for (int64_t i = 0; i < k; ++i) {
    stats.critic_loss += critic_losses[i] / static_cast<double>(k);
    stats.actor_loss += actor_losses[i] / static_cast<double>(k);
  }
  for (int64_t i = 0; i < k; ++i) {
    SoftUpdate(*m.target_actors[i], *m.actors[i], m.config.tau);
    SoftUpdate(*m.target_critics[i], *m.critics[i], m.config.tau);
  }
  ++m.updates;
  return stats;
}

PolicyParams MaddpgTrainer::Policy() const {
  PolicyParams p;
  p.obs_dim = static_cast<uint32_t>(impl_->shape.obs_dim);
  p.action_dim = static_cast<uint32_t>(impl_->shape.action_dim);
  p.hidden_activation = "relu";
  p.output_activation = "tanh";
  for (Mlp& a : impl_->actors) p.agents.push_back(ToDense(a));
  return p;
}

std::vector<float> MaddpgTrainer::Act(const std::vector<float>& obs, int n) const {
  torch::NoGradGuard no_grad;
  const int64_t k = impl_->shape.num_agents;
  const torch::Tensor o =
      torch::from_blob(const_cast<float*>(obs.data()), {n, k, impl_->shape.obs_dim});
  std::vector<torch::Tensor> per_agent;
  for (int64_t i = 0; i < k; ++i) per_agent.push_back(impl_->actors[i]->forward(o.select(1, i)));
  const torch::Tensor a = torch::stack(per_agent, 1).contiguous();
  return std::vector<float>(a.data_ptr<float>(), a.data_ptr<float>() + a.numel());
}

}  // namespace flotilla::learner
