#include "learner/reinforce_trainer.h"

#include <torch/torch.h>

#include "learner/networks.h"

namespace flotilla::learner {

struct ReinforceTrainer::Impl {
  Impl(const TrainerSettings& c, const EnvSpec& s)
      : config(c),
        shape(s),
        k(s.num_agents),
        actor_opts{k, s.obs_dim, s.action_dim, c.actor_hidden, true},
        value_opts{k, s.obs_dim, 1, c.critic_hidden, false},
        actors(actor_opts, c.seed),
        values(value_opts, ~c.seed),
        actor_opt(actors->parameters(), torch::optim::AdamOptions(c.actor_lr)),
        value_opt(values->parameters(), torch::optim::AdamOptions(c.critic_lr)) {}

  // Clipped per agent, then one Adam step.
  void Step(const torch::Tensor& loss, torch::nn::Module& net, torch::optim::Adam& opt) const {
    std::vector<torch::Tensor> params = net.parameters();
    std::vector<torch::Tensor> g = torch::autograd::grad({loss}, params);
    ClipGradNormPerAgent(g, config.grad_clip);
    for (size_t p = 0; p < params.size(); ++p) params[p].mutable_grad() = g[p];
    opt.step();
  }

  TrainerSettings config;
  EnvSpec shape;
  int64_t k;
  MlpOptions actor_opts, value_opts;
  StackedMlp actors, values;
  torch::optim::Adam actor_opt, value_opt;
  int64_t updates = 0;
};

ReinforceTrainer::ReinforceTrainer(const TrainerSettings& settings, const EnvSpec& spec)
    : impl_(std::make_unique<Impl>(settings, spec)) {}
ReinforceTrainer::~ReinforceTrainer() = default;

int64_t ReinforceTrainer::updates() const { return impl_->updates; }

UpdateStats ReinforceTrainer::Update(const EpisodeBatch& b) {
  Impl& m = *impl_;
  const int64_t n = b.steps;
  auto view = [n, &m](const std::vector<float>& v, int64_t dim) {
    return torch::from_blob(const_cast<float*>(v.data()), {n, m.k, dim}).transpose(0, 1);
  };
  const torch::Tensor obs = view(b.obs, m.shape.obs_dim);             // [K, n, obs]
  const torch::Tensor actions = view(b.actions, m.shape.action_dim);  // [K, n, act]
  const torch::Tensor returns = view(b.returns, 1).squeeze(2);        // [K, n]
  UpdateStats stats;
  // The baseline as it was before this update, so the advantage does not see its own data.
  const torch::Tensor v = m.values->forward(obs).squeeze(2);
  const torch::Tensor value_loss = (v - returns).pow(2).mean(1).sum();
  torch::Tensor advantage = (returns - v.detach());
  advantage = (advantage - advantage.mean(1, true)) / (advantage.std(1, true, true) + 1e-6);
  const torch::Tensor mu = m.actors->forward(obs);
  const double sigma = m.config.policy_sigma;
  // log N(a; mu, sigma) up to a constant; the action is as the env executed it (clipped to
  // [-1, 1]), which biases the gradient slightly near saturation.
  const torch::Tensor log_prob = -0.5 * ((actions - mu) / sigma).pow(2).sum(2);  // [K, n]
  const torch::Tensor policy_loss =
      -(log_prob * advantage).mean(1).sum() + m.config.action_l2 * mu.pow(2).mean(2).mean(1).sum();
  m.Step(policy_loss, *m.actors, m.actor_opt);
  m.Step(value_loss, *m.values, m.value_opt);
  stats.actor_loss = policy_loss.item<double>() / static_cast<double>(m.k);
  stats.critic_loss = value_loss.item<double>() / static_cast<double>(m.k);
  ++m.updates;
  return stats;
}

PolicyParams ReinforceTrainer::Policy() const {
  return ActorsAsPolicy(impl_->actors, impl_->shape);
}

Status ReinforceTrainer::Save(const std::string& path, FileDigest* digest) const {
  torch::serialize::OutputArchive ar;
  try {
    const Impl& m = *impl_;
    torch::serialize::OutputArchive actor, value, ao, vo;
    m.actors->save(actor);
    m.values->save(value);
    m.actor_opt.save(ao);
    m.value_opt.save(vo);
    ar.write("actor", actor);
    ar.write("value", value);
    ar.write("actor_adam", ao);
    ar.write("value_adam", vo);
    ar.write("updates", torch::tensor(m.updates, torch::kInt64));
  } catch (const c10::Error& e) {
    return Status::Io(path + ": cannot write the trainer state: " + e.what_without_backtrace());
  }
  return SaveArchive(ar, path, digest);
}

Status ReinforceTrainer::Load(const std::string& path, bool weights_only) {
  auto fresh = std::make_unique<Impl>(impl_->config, impl_->shape);
  try {
    torch::serialize::InputArchive ar;
    ar.load_from(path);
    if (Status s = LoadShapeChecked(ar, "actor", *fresh->actors, path); !s.ok()) return s;
    // A MADDPG checkpoint has no value network: a warm start from it keeps a fresh one.
    torch::serialize::InputArchive probe;
    if (!weights_only || ar.try_read("value", probe)) {
      if (Status s = LoadShapeChecked(ar, "value", *fresh->values, path); !s.ok()) return s;
    }
    if (!weights_only) {
      torch::serialize::InputArchive ao, vo;
      ar.read("actor_adam", ao);
      ar.read("value_adam", vo);
      fresh->actor_opt.load(ao);
      fresh->value_opt.load(vo);
      torch::Tensor updates;
      ar.read("updates", updates);
      fresh->updates = updates.item<int64_t>();
    }
  } catch (const c10::Error& e) {
    return Status::BadInput(path + ": not a usable REINFORCE checkpoint for this run (" +
                            std::string(e.what_without_backtrace()).substr(0, 200) + ")");
  }
  impl_ = std::move(fresh);
  return Status::Ok();
}

}  // namespace flotilla::learner
