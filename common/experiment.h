#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace flotilla {

// The validated settings of an experiment, one struct per component, nested like
// idl/experiment.proto (which documents every field's unit, source and default). Every
// default lives in the .proto: DefaultExperiment() is what an empty file means, and the
// members below start zeroed, not with numbers of their own. LoadExperiment() fills them
// in one place (common/experiment.cc).

// actor.exploration
struct ExplorationSettings {
  int64_t warmup_steps = 0;       // env steps (per actor) of uniform random actions
  float sigma_start = 0;          // Gaussian noise std after warm-up, in action units
  float sigma_end = 0;            // floor
  int64_t sigma_decay_steps = 0;  // env steps of linear decay
};

// actor
struct ActorSettings {
  int envs = 0;
  uint64_t seed = 0;
  ExplorationSettings exploration;
  uint32_t batch_bytes = 0;
  uint32_t memory_cap_mb = 0;
  float status_period_s = 0;
  uint32_t write_timeout_ms = 0;
  float max_env_steps_per_s = 0;        // 0 = unlimited
  std::vector<uint32_t> policy_hidden;  // policy.hidden: the networks the actor runs
  bool policy_shared = false;           // policy.shared
  uint32_t policy_attention = 0;        // policy.attention: set-based actor's width, 0 = MLP
};

// learner.{samples_per_insert, min_size_to_sample, error_buffer}
struct RateLimiterSettings {
  double samples_per_insert = 0;
  int64_t min_size_to_sample = 0;
  double error_buffer = 0;
  bool pace = false;  // learner.pace_actors
};

// learner.trainer, with the learner fields the trainer needs (policy.hidden,
// learner.threads, learner.seed).
struct TrainerSettings {
  enum class Algorithm { kMaddpg, kReinforce };
  Algorithm algorithm = Algorithm::kMaddpg;
  int episodes_per_update = 0;  // REINFORCE
  float policy_sigma = 0;       // REINFORCE: actor.exploration.sigma_end, the actors' noise
  bool centralised = false;
  double gamma = 0, tau = 0, actor_lr = 0, critic_lr = 0, grad_clip = 0, action_l2 = 0;
  int batch_size = 0;
  std::vector<int64_t> critic_hidden;
  std::vector<int64_t> actor_hidden;  // policy.hidden
  bool shared = false;                // policy.shared: one actor, one pooled critic
  int attention = 0;                  // policy.attention: set-based actor's width, 0 = MLP
  bool twin_critics = false;          // TD3 options (shared actor only)
  float target_noise = 0, target_noise_clip = 0;
  int policy_delay = 0;
  double preactivation_l2 = 0;  // shared actor only
  double average_tau = 0;       // shared actor only: average_policy.pb, 0 = none
  int threads = 0;              // learner.threads
  uint64_t seed = 0;            // learner.seed
};

// learner
struct LearnerSettings {
  int64_t replay_capacity = 0;
  RateLimiterSettings limiter;
  TrainerSettings trainer;
  int publish_every = 0;
  int eval_every = 0;
  int eval_episodes = 0;
  uint64_t eval_seed = 0;
  float metrics_period_s = 0;
  uint64_t seed = 0;             // replay sampling and network initialisation
  int64_t checkpoint_every = 0;  // updates; 0 = only on SIGTERM and at the end
  bool checkpoint_replay = false;
  // learner.validation_scenario_file, resolved against the experiment file's folder; "" = none
  std::string validation_path;
  int replicas = 1;  // learner processes in the data-parallel group
};

// One entry of curriculum.
struct CurriculumStage {
  std::string scenario_path;  // resolved against the experiment file's folder
  float promote_success = 0;  // 0 = not by evaluation
  int promote_evals = 0;
  int64_t max_updates = 0;  // 0 = no cap
};

// A validated experiment: the scenario it trains on and the settings of each process.
struct ExperimentConfig {
  std::string name;
  std::string scenario_path;  // resolved against the experiment file's folder
  uint32_t domain = 0;        // dds.domain
  std::string security_dir;   // dds.security_dir, resolved like scenario_path; "" = plain
  ActorSettings actor;
  LearnerSettings learner;
  std::vector<CurriculumStage> curriculum;  // trained before scenario_path, in order
  std::string text;  // the parsed file in canonical text format (checkpoints compare it)
};

// Reads an experiment `.textproto`; errors are `file:line: field: what is wrong`.
Result<ExperimentConfig> LoadExperiment(const std::string& path);
// What is wrong with `replicas` learners for a trainer of `batch_size` rows ("" if nothing):
// the rule learner.replicas, --learner-replicas and flotilla train --learners share.
std::string ReplicasProblem(int replicas, int64_t batch_size, bool reinforce);
// Where rank `rank` of a data-parallel group keeps its checkpoint, journal and files: the
// run's own folder for rank 0, RUN_DIR/rank-N for the others.
std::string RankRunDir(const std::string& run_dir, int rank);
// What an experiment file without any setting means: the schema's defaults.
ExperimentConfig DefaultExperiment();

}  // namespace flotilla
