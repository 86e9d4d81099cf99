#include "common/experiment.h"

#include <cmath>

#include "common/textproto.h"
#include "idl/experiment.pb.h"

namespace flotilla {
namespace {

// The one place where proto fields become settings; no range checks here (Validate).
ExperimentConfig FromProto(const proto::Experiment& p, const std::string& source) {
  ExperimentConfig c;
  c.name = p.name();
  const size_t slash = source.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : source.substr(0, slash + 1);
  auto resolve = [&dir](const std::string& file) {
    return file.empty() || file[0] == '/' ? file : dir + file;
  };
  c.scenario_path = resolve(p.scenario_file());
  for (const proto::CurriculumStage& st : p.curriculum()) {
    c.curriculum.push_back({resolve(st.scenario_file()), st.promote_success(),
                            static_cast<int>(st.promote_evals()),
                            static_cast<int64_t>(st.max_updates())});
  }
  c.domain = p.dds().domain();
  if (p.dds().has_security_dir()) c.security_dir = resolve(p.dds().security_dir());

  const proto::ActorConfig& a = p.actor();
  const proto::ExplorationConfig& x = a.exploration();
  c.actor.envs = static_cast<int>(a.envs());
  c.actor.seed = a.seed();
  c.actor.exploration.warmup_steps = x.warmup_steps();
  c.actor.exploration.sigma_start = x.sigma_start();
  c.actor.exploration.sigma_end = x.sigma_end();
  c.actor.exploration.sigma_decay_steps = x.sigma_decay_steps();
  c.actor.batch_bytes = a.batch_bytes();
  c.actor.memory_cap_mb = a.memory_cap_mb();
  c.actor.status_period_s = a.status_period_s();
  c.actor.write_timeout_ms = a.write_timeout_ms();
  c.actor.max_env_steps_per_s = a.max_env_steps_per_s();
  c.actor.policy_shared = p.policy().shared();
  c.actor.policy_attention = p.policy().attention();
  // A repeated field has no default in proto2: the schema comment names it (64, 64).
  c.actor.policy_hidden = {64, 64};
  if (p.policy().hidden_size() > 0) {
    c.actor.policy_hidden.assign(p.policy().hidden().begin(), p.policy().hidden().end());
  }

  const proto::LearnerConfig& l = p.learner();
  const proto::TrainerProto& t = l.trainer();
  LearnerSettings& s = c.learner;
  s.replay_capacity = static_cast<int64_t>(l.replay_capacity());
  s.limiter.samples_per_insert = l.samples_per_insert();
  s.limiter.min_size_to_sample = static_cast<int64_t>(l.min_size_to_sample());
  s.limiter.error_buffer = l.error_buffer();
  s.limiter.pace = l.pace_actors();
  s.trainer.algorithm = t.algorithm() == proto::TrainerProto::REINFORCE
                            ? TrainerSettings::Algorithm::kReinforce
                            : TrainerSettings::Algorithm::kMaddpg;
  s.trainer.episodes_per_update = static_cast<int>(t.episodes_per_update());
  s.trainer.policy_sigma = x.sigma_end();
  s.trainer.centralised = t.centralised();
  s.trainer.gamma = t.gamma();
  s.trainer.tau = t.tau();
  s.trainer.actor_lr = t.actor_lr();
  s.trainer.critic_lr = t.critic_lr();
  s.trainer.grad_clip = t.grad_clip();
  s.trainer.action_l2 = t.action_l2();
  s.trainer.batch_size = static_cast<int>(t.batch_size());
  s.trainer.critic_hidden = {64, 52, 30};  // the schema comment's default (the paper)
  if (t.critic_hidden_size() > 0) {
    s.trainer.critic_hidden.assign(t.critic_hidden().begin(), t.critic_hidden().end());
  }
  s.trainer.actor_hidden.assign(c.actor.policy_hidden.begin(), c.actor.policy_hidden.end());
  s.trainer.shared = p.policy().shared();
  s.trainer.attention = static_cast<int>(p.policy().attention());
  s.trainer.twin_critics = t.twin_critics();
  s.trainer.target_noise = t.target_noise();
  s.trainer.target_noise_clip = t.target_noise_clip();
  s.trainer.policy_delay = static_cast<int>(t.policy_delay());
  s.trainer.preactivation_l2 = t.preactivation_l2();
  s.trainer.average_tau = t.average_tau();
  s.trainer.threads = static_cast<int>(l.threads());
  s.trainer.seed = l.seed();
  s.publish_every = static_cast<int>(l.publish_every());
  s.eval_every = static_cast<int>(l.eval_every());
  s.eval_episodes = static_cast<int>(l.eval_episodes());
  s.eval_seed = l.eval_seed();
  s.metrics_period_s = l.metrics_period_s();
  s.seed = l.seed();
  s.checkpoint_every = l.checkpoint_every();
  s.checkpoint_replay = l.checkpoint_replay();
  s.validation_path = resolve(l.validation_scenario_file());
  s.replicas = static_cast<int>(l.replicas());
  google::protobuf::TextFormat::PrintToString(p, &c.text);
  return c;
}

// The first rule the parsed file breaks, as `file:line: field: what`.
void Validate(const proto::Experiment& p, FieldChecker& check) {
  check.Require(!p.scenario_file().empty(), "scenario_file",
                "required: the scenario .textproto to train on");
  const proto::ActorConfig& a = p.actor();
  check.Require(!(a.envs() < 1 || a.envs() > 65536), "actor.envs", "must be in 1..65536");
  const proto::ExplorationConfig& x = a.exploration();
  check.Require(!(x.warmup_steps() < 0), "actor.exploration.warmup_steps", "must be >= 0");
  check.Require(x.sigma_start() >= 0 && std::isfinite(x.sigma_start()),
                "actor.exploration.sigma_start", "must be a finite number >= 0");
  check.Require(x.sigma_end() >= 0 && std::isfinite(x.sigma_end()), "actor.exploration.sigma_end",
                "must be a finite number >= 0");
  check.Require(!(x.sigma_decay_steps() < 0), "actor.exploration.sigma_decay_steps",
                "must be >= 0");
  check.Require(!(a.batch_bytes() < 1024 || a.batch_bytes() > (16u << 20)), "actor.batch_bytes",
                "must be between 1024 and 16 MiB");
  check.Require(!(a.memory_cap_mb() < 1), "actor.memory_cap_mb", "must be >= 1");
  check.Require(a.status_period_s() > 0 && std::isfinite(a.status_period_s()),
                "actor.status_period_s", "must be a finite number > 0");
  check.Require(!(a.write_timeout_ms() < 1), "actor.write_timeout_ms", "must be >= 1");
  check.Require(a.max_env_steps_per_s() >= 0 && std::isfinite(a.max_env_steps_per_s()),
                "actor.max_env_steps_per_s", "must be a finite number >= 0");
  for (int i = 0; i < p.policy().hidden_size(); ++i) {
    check.Require(!(p.policy().hidden(i) < 1 || p.policy().hidden(i) > 4096),
                  "policy.hidden[" + std::to_string(i) + "]", "must be in 1..4096");
  }
  check.Require(p.policy().attention() <= 1024, "policy.attention", "must be in 0..1024");
  check.Require(p.policy().attention() == 0 || p.policy().shared(), "policy.attention",
                "needs policy.shared: true (the set-based actor acts for every USV)");
  check.Require(p.policy().attention() == 0 ||
                    p.learner().trainer().algorithm() == proto::TrainerProto::MADDPG,
                "policy.attention", "needs learner.trainer.algorithm: MADDPG");
  check.Require(!(p.dds().domain() > 200), "dds.domain", "must be in 0..200");

  const proto::LearnerConfig& l = p.learner();
  const proto::TrainerProto& t = l.trainer();
  check.Require(!(l.replay_capacity() < 1 || l.replay_capacity() > (1ull << 31)),
                "learner.replay_capacity", "must be in 1..2^31");
  check.Require(!(t.batch_size() < 1 || t.batch_size() > (1u << 20)), "learner.trainer.batch_size",
                "must be in 1..2^20");
  check.Require(t.gamma() >= 0 && t.gamma() <= 1, "learner.trainer.gamma", "must be in [0, 1]");
  check.Require(t.tau() > 0 && t.tau() <= 1, "learner.trainer.tau", "must be in (0, 1]");
  check.Require(t.actor_lr() > 0, "learner.trainer.actor_lr", "must be > 0");
  check.Require(t.critic_lr() > 0, "learner.trainer.critic_lr", "must be > 0");
  check.Require(t.grad_clip() > 0, "learner.trainer.grad_clip", "must be > 0");
  check.Require(t.action_l2() >= 0 && std::isfinite(t.action_l2()), "learner.trainer.action_l2",
                "must be a finite number >= 0");
  for (int i = 0; i < t.critic_hidden_size(); ++i) {
    check.Require(!(t.critic_hidden(i) < 1 || t.critic_hidden(i) > 4096),
                  "learner.trainer.critic_hidden[" + std::to_string(i) + "]", "must be in 1..4096");
  }
  const bool td3 = t.twin_critics() || t.target_noise() != 0 || t.policy_delay() != 1;
  check.Require(!td3 || p.policy().shared(),
                t.twin_critics()        ? "learner.trainer.twin_critics"
                : t.target_noise() != 0 ? "learner.trainer.target_noise"
                                        : "learner.trainer.policy_delay",
                "TD3 options need policy.shared: true (the shared-actor trainer has them)");
  check.Require(t.target_noise() >= 0 && std::isfinite(t.target_noise()),
                "learner.trainer.target_noise", "must be a finite number >= 0");
  check.Require(t.target_noise_clip() > 0 && std::isfinite(t.target_noise_clip()),
                "learner.trainer.target_noise_clip", "must be a finite number > 0");
  check.Require(t.preactivation_l2() >= 0 && std::isfinite(t.preactivation_l2()),
                "learner.trainer.preactivation_l2", "must be a finite number >= 0");
  check.Require(t.preactivation_l2() == 0 || p.policy().shared(),
                "learner.trainer.preactivation_l2",
                "needs policy.shared: true (the shared-actor trainer has it)");
  check.Require(t.policy_delay() >= 1 && t.policy_delay() <= 1000, "learner.trainer.policy_delay",
                "must be in 1..1000");
  check.Require(t.average_tau() >= 0 && t.average_tau() <= 1, "learner.trainer.average_tau",
                "must be in [0, 1] (0 = no average_policy.pb)");
  check.Require(t.average_tau() == 0 || p.policy().shared(), "learner.trainer.average_tau",
                "needs policy.shared: true (the shared-actor trainer has it)");
  check.Require(!(l.publish_every() < 1), "learner.publish_every", "must be >= 1");
  check.Require(!(l.eval_every() < 1), "learner.eval_every", "must be >= 1");
  check.Require(!(l.eval_episodes() < 1), "learner.eval_episodes", "must be >= 1");
  check.Require(l.metrics_period_s() > 0, "learner.metrics_period_s", "must be > 0");
  check.Require(!(l.threads() < 1 || l.threads() > 64), "learner.threads", "must be in 1..64");
  check.Require(!(l.replicas() < 1 || l.replicas() > 64), "learner.replicas", "must be in 1..64");
  if (l.replicas() >= 1) {
    const std::string problem = ReplicasProblem(static_cast<int>(l.replicas()), t.batch_size(),
                                                t.algorithm() == proto::TrainerProto::REINFORCE);
    check.Require(problem.empty(), "learner.replicas", problem);
  }
  if (t.algorithm() == proto::TrainerProto::REINFORCE) {
    check.Require(x.warmup_steps() == 0, "actor.exploration.warmup_steps",
                  "must be 0 for REINFORCE: it learns only from its own policy's actions");
    check.Require(x.sigma_end() > 0 && x.sigma_start() == x.sigma_end(),
                  "actor.exploration.sigma_end",
                  "REINFORCE needs a fixed Gaussian policy: sigma_start = sigma_end > 0");
    check.Require(!(t.episodes_per_update() < 1), "learner.trainer.episodes_per_update",
                  "must be >= 1");
  }
  if (p.policy().shared()) {
    check.Require(t.algorithm() == proto::TrainerProto::MADDPG, "policy.shared",
                  "a shared actor is trained by MADDPG (pooled critic) or DDPG (centralised "
                  "false): set learner.trainer.algorithm MADDPG, or shared false");
  }
  for (int i = 0; i < p.curriculum_size(); ++i) {
    const proto::CurriculumStage& st = p.curriculum(i);
    const std::string field = "curriculum[" + std::to_string(i) + "].";
    check.Require(!st.scenario_file().empty(), field + "scenario_file",
                  "required: the scenario .textproto of this stage");
    check.Require(st.promote_success() >= 0 && st.promote_success() <= 1, field + "promote_success",
                  "must be in [0, 1]");
    check.Require(!(st.promote_evals() < 1), field + "promote_evals", "must be >= 1");
    check.Require(st.promote_success() > 0 || st.max_updates() > 0, field + "max_updates",
                  "a stage needs promote_success > 0 or max_updates > 0, or it never ends");
  }
}

}  // namespace

std::string RankRunDir(const std::string& run_dir, int rank) {
  return rank == 0 ? run_dir : run_dir + "/rank-" + std::to_string(rank);
}

std::string ReplicasProblem(int replicas, int64_t batch_size, bool reinforce) {
  if (batch_size % replicas != 0) {
    return "must divide learner.trainer.batch_size (" + std::to_string(batch_size) +
           "): each rank samples batch_size / replicas rows per update";
  }
  if (replicas > 1 && reinforce) {
    return "must be 1 for REINFORCE (it learns from whole episodes of one learner's actors)";
  }
  return "";
}

Result<ExperimentConfig> LoadExperiment(const std::string& path) {
  proto::Experiment p;
  TextProtoFile file;
  if (Status s = file.ParseFile(path, &p); !s.ok()) return s;
  FieldChecker check(file);
  Validate(p, check);
  if (!check.ok()) return Status::BadInput(check.error());
  return FromProto(p, path);
}

ExperimentConfig DefaultExperiment() { return FromProto(proto::Experiment(), ""); }

}  // namespace flotilla
