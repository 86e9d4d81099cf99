#include "common/experiment.h"

#include <cmath>

#include "common/textproto.h"
#include "idl/experiment.pb.h"

namespace flotilla {

Result<ExperimentConfig> LoadExperiment(const std::string& path) {
  proto::Experiment p;
  TextProtoFile file;
  if (Status s = file.ParseFile(path, &p); !s.ok()) return s;
  ExperimentConfig c;
  c.name = p.name();
  if (p.scenario_file().empty()) {
    return Status::Error(
        file.Error("scenario_file", "required: the scenario .textproto to train on"));
  }
  const size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  c.scenario_path = p.scenario_file()[0] == '/' ? p.scenario_file() : dir + p.scenario_file();

  const proto::ActorConfig& a = p.actor();
  auto fail = [&](const std::string& field, const std::string& what) {
    return Status::Error(file.Error(field, what));
  };
  if (a.envs() < 1 || a.envs() > 65536) return fail("actor.envs", "must be in 1..65536");
  const proto::ExplorationConfig& x = a.exploration();
  if (x.warmup_steps() < 0) return fail("actor.exploration.warmup_steps", "must be >= 0");
  if (!(x.sigma_start() >= 0) || !std::isfinite(x.sigma_start())) {
    return fail("actor.exploration.sigma_start", "must be a finite number >= 0");
  }
  if (!(x.sigma_end() >= 0) || !std::isfinite(x.sigma_end())) {
    return fail("actor.exploration.sigma_end", "must be a finite number >= 0");
  }
  if (x.sigma_decay_steps() < 0) return fail("actor.exploration.sigma_decay_steps", "must be >= 0");
  if (a.batch_bytes() < 1024 || a.batch_bytes() > (16u << 20)) {
    return fail("actor.batch_bytes", "must be between 1024 and 16 MiB");
  }
  if (a.memory_cap_mb() < 1) return fail("actor.memory_cap_mb", "must be >= 1");
  if (!(a.status_period_s() > 0) || !std::isfinite(a.status_period_s())) {
    return fail("actor.status_period_s", "must be a finite number > 0");
  }
  if (a.write_timeout_ms() < 1) return fail("actor.write_timeout_ms", "must be >= 1");
  c.actor = {static_cast<int>(a.envs()),
             a.seed(),
             x.warmup_steps(),
             x.sigma_start(),
             x.sigma_end(),
             x.sigma_decay_steps(),
             a.batch_bytes(),
             a.memory_cap_mb(),
             a.status_period_s(),
             a.write_timeout_ms(),
             a.max_env_steps_per_s()};
  if (!(c.actor.max_env_steps_per_s >= 0) || !std::isfinite(c.actor.max_env_steps_per_s)) {
    return fail("actor.max_env_steps_per_s", "must be a finite number >= 0");
  }
  if (p.policy().hidden_size() > 0) {
    c.hidden.assign(p.policy().hidden().begin(), p.policy().hidden().end());
    for (int i = 0; i < p.policy().hidden_size(); ++i) {
      if (c.hidden[i] < 1 || c.hidden[i] > 4096) {
        return fail("policy.hidden[" + std::to_string(i) + "]", "must be in 1..4096");
      }
    }
  }
  if (p.dds().domain() > 200) return fail("dds.domain", "must be in 0..200");
  c.domain = p.dds().domain();

  const proto::LearnerConfig& l = p.learner();
  const proto::TrainerProto& t = l.trainer();
  LearnerSettings& s = c.learner;
  if (l.replay_capacity() < 1 || l.replay_capacity() > (1ull << 31)) {
    return fail("learner.replay_capacity", "must be in 1..2^31");
  }
  if (t.batch_size() < 1 || t.batch_size() > (1u << 20)) {
    return fail("learner.trainer.batch_size", "must be in 1..2^20");
  }
  if (!(t.gamma() >= 0 && t.gamma() <= 1))
    return fail("learner.trainer.gamma", "must be in [0, 1]");
  if (!(t.tau() > 0 && t.tau() <= 1)) return fail("learner.trainer.tau", "must be in (0, 1]");
  if (!(t.actor_lr() > 0) || !(t.critic_lr() > 0)) {
    return fail(t.actor_lr() > 0 ? "learner.trainer.critic_lr" : "learner.trainer.actor_lr",
                "must be > 0");
  }
  if (!(t.grad_clip() > 0)) return fail("learner.trainer.grad_clip", "must be > 0");
  if (l.publish_every() < 1) return fail("learner.publish_every", "must be >= 1");
  if (l.eval_every() < 1) return fail("learner.eval_every", "must be >= 1");
  if (l.eval_episodes() < 1) return fail("learner.eval_episodes", "must be >= 1");
  if (!(l.metrics_period_s() > 0)) return fail("learner.metrics_period_s", "must be > 0");
  if (l.threads() < 1 || l.threads() > 64) return fail("learner.threads", "must be in 1..64");
  s.replay_capacity = static_cast<int64_t>(l.replay_capacity());
  s.samples_per_insert = l.samples_per_insert();
  s.min_size_to_sample = static_cast<int64_t>(l.min_size_to_sample());
  s.error_buffer = l.error_buffer();
  s.centralised = t.centralised();
  s.gamma = t.gamma();
  s.tau = t.tau();
  s.actor_lr = t.actor_lr();
  s.critic_lr = t.critic_lr();
  s.grad_clip = t.grad_clip();
  s.batch_size = static_cast<int>(t.batch_size());
  if (t.critic_hidden_size() > 0)
    s.critic_hidden.assign(t.critic_hidden().begin(), t.critic_hidden().end());
  s.publish_every = static_cast<int>(l.publish_every());
  s.eval_every = static_cast<int>(l.eval_every());
  s.eval_episodes = static_cast<int>(l.eval_episodes());
  s.eval_seed = l.eval_seed();
  s.metrics_period_s = l.metrics_period_s();
  s.threads = static_cast<int>(l.threads());
  s.seed = l.seed();
  return c;
}

}  // namespace flotilla
