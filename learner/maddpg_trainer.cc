#include "learner/maddpg_trainer.h"

#include <torch/torch.h>

#include <algorithm>

#include "common/parallel_for.h"
#include "learner/networks.h"

namespace flotilla::learner {

namespace {

// One worker's share of the batch, rows [begin, begin + n), and everything its passes keep.
struct WorkerState {
  WorkerState(const StackedMlpImpl& actor, const StackedMlpImpl& critic, int64_t begin_row,
              int64_t rows, int64_t critic_in_rows)
      : begin(begin_row),
        n(rows),
        actor_pass(actor.layout, actor.options.agents, rows, true),
        target_actor_pass(actor.layout, actor.options.agents, rows, true),
        critic_pass(critic.layout, critic.options.agents, rows, false),
        target_critic_pass(critic.layout, critic.options.agents, rows, false),
        critic_in(static_cast<size_t>(critic_in_rows * critic.options.in)),
        next_critic_in(critic_in.size()),
        q_grad(static_cast<size_t>(critic.options.agents * rows)),
        delta(static_cast<size_t>(actor.options.agents * rows * actor.options.out)),
        mu_grad(delta.size()),
        critic_grad(torch::zeros_like(critic.flat)),
        actor_grad(torch::zeros_like(actor.flat)) {}

  int64_t begin, n;
  MlpPass actor_pass, target_actor_pass, critic_pass, target_critic_pass;
  std::vector<float> critic_in, next_critic_in;  // the critics' inputs for (o, a), (o', a')
  AgentRows critic_rows;                         // where each critic's rows of critic_in are
  std::vector<float> q_grad;                     // [K][n]
  std::vector<float> delta, mu_grad;             // [K][n][act]: mu - a, dL/dmu
  torch::Tensor critic_grad, actor_grad;         // [K][per_agent]
  double loss = 0;
};

}  // namespace

struct MaddpgTrainer::Impl {
  Impl(const TrainerSettings& c, const EnvSpec& s, GradientReducer* g)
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
        actor_opt({actors->flat}, torch::optim::AdamOptions(c.actor_lr)),
        critic_opt({critics->flat}, torch::optim::AdamOptions(c.critic_lr)),
        workers(std::max(1, std::min(c.threads, c.batch_size))),
        pool(workers),
        group(g),
        global_batch(static_cast<double>(c.batch_size) * (g != nullptr ? g->world_size() : 1)) {
    HardUpdate(*target_actors, *actors);
    HardUpdate(*target_critics, *critics);
    const int64_t b = c.batch_size;
    obs.resize(static_cast<size_t>(b * k * s.obs_dim));
    actions.resize(static_cast<size_t>(b * k * s.action_dim));
    rewards.resize(static_cast<size_t>(b * k));
    next_obs.resize(obs.size());
    terminal.resize(rewards.size());
    versions.resize(static_cast<size_t>(b));
    for (int w = 0; w < workers; ++w) {
      const int64_t begin = b * w / workers, end = b * (w + 1) / workers;
      const int64_t in_rows = c.centralised ? end - begin : k * (end - begin);
      state.emplace_back(
          std::make_unique<WorkerState>(*actors, *critics, begin, end - begin, in_rows));
    }
    for (int64_t i = 0; i < k; ++i) {
      own_action_offset.push_back(c.centralised ? k * s.obs_dim + i * s.action_dim : s.obs_dim);
    }
  }

  int64_t ObsRow() const { return k * shape.obs_dim; }
  int64_t ActRow() const { return k * shape.action_dim; }

  // Agent k's observations of rows from `begin` of a batch [B][K][obs].
  AgentRows Observations(const std::vector<float>& o, int64_t begin) const {
    return {o.data() + begin * ObsRow(), shape.obs_dim, ObsRow()};
  }

  // Writes the critics' input for observations rows [n][K][obs] and the agents' actions:
  // every observation and action ([n][D], shared by the K critics, MADDPG) or each agent's
  // own ([K][n][obs + act], DDPG). Returns where agent k's rows are.
  AgentRows CriticInput(const float* o, const AgentRows& a, int64_t n, float* out) const {
    const int64_t obs = shape.obs_dim, act = shape.action_dim;
    if (config.centralised) {
      const int64_t d = ObsRow() + ActRow();
      for (int64_t i = 0; i < n; ++i) {
        float* row = out + i * d;
        std::copy(o + i * ObsRow(), o + (i + 1) * ObsRow(), row);
        for (int64_t j = 0; j < k; ++j) std::copy_n(a.Row(j, i), act, row + ObsRow() + j * act);
      }
      return {out, 0, d};
    }
    const int64_t d = obs + act;
    for (int64_t j = 0; j < k; ++j) {
      for (int64_t i = 0; i < n; ++i) {
        float* row = out + (j * n + i) * d;
        std::copy_n(o + i * ObsRow() + j * obs, obs, row);
        std::copy_n(a.Row(j, i), act, row + obs);
      }
    }
    return {out, n * d, d};
  }

  // Critic step on one worker's rows: regress Q_i(s, a) on r_i + gamma (1 - terminal_i)
  // Q'_i(s', mu'(s')); each worker's loss is its rows' share of the batch mean, so the
  // gradients sum to the whole batch's.
  void CriticGrads(WorkerState& w) {
    const int64_t n = w.n, act = shape.action_dim;
    const float* next_a = w.target_actor_pass.Forward(target_actors->flat.data_ptr<float>(),
                                                      Observations(next_obs, w.begin));
    const AgentRows next_in = CriticInput(next_obs.data() + w.begin * ObsRow(),
                                          {next_a, n * act, act}, n, w.next_critic_in.data());
    const float* next_q =
        w.target_critic_pass.Forward(target_critics->flat.data_ptr<float>(), next_in);
    // The sampled (o, a) input, kept for the actor step: the same rows, the updated critics.
    w.critic_rows =
        CriticInput(obs.data() + w.begin * ObsRow(),
                    {actions.data() + w.begin * ActRow(), act, ActRow()}, n, w.critic_in.data());
    const AgentRows& in = w.critic_rows;
    const float* q = w.critic_pass.Forward(critics->flat.data_ptr<float>(), in);
    const double b = global_batch;
    w.loss = 0;
    for (int64_t j = 0; j < k; ++j) {
      for (int64_t i = 0; i < n; ++i) {
        const size_t row = static_cast<size_t>((w.begin + i) * k + j),
                     at = static_cast<size_t>(j * n + i);
        const float e = q[at] - TdTarget(rewards[row], terminal[row], next_q[at],
                                         static_cast<float>(config.gamma));
        w.loss += static_cast<double>(e) * e / b;
        w.q_grad[at] = static_cast<float>(2.0 * e / b);
      }
    }
    w.critic_grad.zero_();
    w.critic_pass.Backward(critics->flat.data_ptr<float>(), in, w.q_grad.data(),
                           w.critic_grad.data_ptr<float>());
  }

  // Actor step on one worker's rows, through the updated critics: ascend Q_i with agent i's
  // action from mu_i(o_i) and the others' as sampled, with a small penalty on |mu|^2.
  void ActorGrads(WorkerState& w) {
    const int64_t n = w.n, act = shape.action_dim;
    const AgentRows o = Observations(obs, w.begin);
    const float* mu = w.actor_pass.Forward(actors->flat.data_ptr<float>(), o);
    for (int64_t j = 0; j < k; ++j) {
      for (int64_t i = 0; i < n; ++i) {
        const float* sampled = actions.data() + (w.begin + i) * ActRow() + j * act;
        for (int64_t c = 0; c < act; ++c) {
          const size_t at = static_cast<size_t>((j * n + i) * act + c);
          w.delta[at] = mu[at] - sampled[c];
        }
      }
    }
    const MlpPass::FirstLayerExtra own{{w.delta.data(), n * act, act}, act, own_action_offset};
    const AgentRows& in = w.critic_rows;
    const float* q = w.critic_pass.Forward(critics->flat.data_ptr<float>(), in, &own);
    const double b = global_batch;
    const double l2 = config.action_l2 / (b * static_cast<double>(act));
    w.loss = 0;
    for (int64_t at = 0; at < k * n; ++at) {
      w.loss -= q[at] / b;
      w.q_grad[static_cast<size_t>(at)] = static_cast<float>(-1.0 / b);
    }
    w.critic_pass.Backward(critics->flat.data_ptr<float>(), in, w.q_grad.data(), nullptr, &own,
                           w.mu_grad.data());
    for (size_t at = 0; at < w.mu_grad.size(); ++at) {
      w.loss += l2 * mu[at] * mu[at];
      w.mu_grad[at] += static_cast<float>(2.0 * l2 * mu[at]);
    }
    w.actor_grad.zero_();
    w.actor_pass.Backward(actors->flat.data_ptr<float>(), o, w.mu_grad.data(),
                          w.actor_grad.data_ptr<float>());
  }

  // Runs one gradient phase on all workers, then one Adam step on the sum of their
  // gradients, clipped per agent. Returns the summed loss.
  double Step(void (Impl::*grads)(WorkerState&), torch::Tensor WorkerState::*grad,
              torch::Tensor& params, torch::optim::Adam& opt) {
    auto run = [&](size_t begin, size_t end) {
      for (size_t w = begin; w < end; ++w) (this->*grads)(*state[w]);
    };
    pool.Run(state.size(), run);
    double loss = 0;
    worker_grads.clear();
    for (const auto& w : state) {
      worker_grads.push_back(((*w).*grad).data_ptr<float>());
      loss += w->loss;
    }
    if (group != nullptr) {
      // The ranks' shares summed: every rank then takes the same step. On a failure the
      // networks stay as they are and the loop stops on the group's status.
      const size_t n = static_cast<size_t>(params.numel());
      reduced.assign(n, 0.0f);
      for (const float* g : worker_grads) {
        for (size_t i = 0; i < n; ++i) reduced[i] += g[i];
      }
      if (!group->AllReduceSum(reduced.data(), n).ok()) return loss;
      worker_grads.assign(1, reduced.data());
    }
    ClippedAdamStep(opt, params, worker_grads, config.grad_clip);
    return loss;
  }

  TrainerSettings config;
  EnvSpec shape;
  int64_t k;
  MlpOptions actor_opts, critic_opts;
  StackedMlp actors, target_actors, critics, target_critics;
  torch::optim::Adam actor_opt, critic_opt;
  int workers;
  ParallelFor pool;
  std::vector<std::unique_ptr<WorkerState>> state;
  std::vector<const float*> worker_grads;  // Step's: each worker's gradient, in worker order
  GradientReducer* group;                  // the data-parallel group, or none
  double global_batch;                     // the rows of one update over every rank
  std::vector<float> reduced;              // Step's: the gradient summed over the ranks
  std::vector<int64_t> own_action_offset;  // where agent i's action sits in critic i's input
  std::vector<float> obs, actions, rewards, next_obs, terminal;  // the sampled batch
  std::vector<uint64_t> versions;
  int64_t updates = 0;
};

MaddpgTrainer::MaddpgTrainer(const TrainerSettings& settings, const EnvSpec& spec,
                             GradientReducer* group)
    : impl_(std::make_unique<Impl>(settings, spec, group)) {}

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
  auto fresh = std::make_unique<Impl>(impl_->config, impl_->shape, impl_->group);
  try {
    torch::serialize::InputArchive ar;
    ar.load_from(path);
    const std::pair<const char*, StackedMlp*> nets[] = {{"actor", &fresh->actors},
                                                        {"target_actor", &fresh->target_actors},
                                                        {"critic", &fresh->critics},
                                                        {"target_critic", &fresh->target_critics}};
    for (const auto& [name, net] : nets) {
      if (Status s = LoadShapeChecked(ar, name, **net, path); !s.ok()) return s;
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
  table.Sample(m.config.batch_size,
               {m.obs.data(), m.actions.data(), m.rewards.data(), m.next_obs.data(),
                m.terminal.data(), m.versions.data(), nullptr},
               &m.pool);
  UpdateStats stats = LagStats(m.versions, version);
  // Critics first (regress Q_i(s, a) on r_i + gamma (1 - terminal_i) Q'_i(s', mu'(s'))),
  // then actors through the updated critics (ascend Q_i with a_i = mu_i(o_i)).
  const double k = static_cast<double>(m.k);
  stats.critic_loss =
      m.Step(&Impl::CriticGrads, &WorkerState::critic_grad, m.critics->flat, m.critic_opt) / k;
  stats.actor_loss =
      m.Step(&Impl::ActorGrads, &WorkerState::actor_grad, m.actors->flat, m.actor_opt) / k;
  if (m.group != nullptr && !m.group->status().ok()) return stats;  // the group failed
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
