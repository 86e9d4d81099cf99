#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace flotilla {

// Actor settings of an experiment (idl/experiment.proto documents units and defaults).
struct ActorSettings {
  int envs = 16;
  uint64_t seed = 1;
  int64_t warmup_steps = 3000;
  float sigma_start = 0.3f;
  float sigma_end = 0.05f;
  int64_t sigma_decay_steps = 200000;
  uint32_t batch_bytes = 49152;
  uint32_t memory_cap_mb = 256;
  float status_period_s = 1.0f;
  uint32_t write_timeout_ms = 100;
  float max_env_steps_per_s = 0;  // 0 = unlimited
};

// Learner settings (idl/experiment.proto documents sources and defaults).
struct LearnerSettings {
  int64_t replay_capacity = 1000000;
  double samples_per_insert = 32;
  int64_t min_size_to_sample = 3000;
  double error_buffer = 1000000;
  bool centralised = true;
  double gamma = 0.95, tau = 0.01, actor_lr = 1e-3, critic_lr = 1e-3, grad_clip = 0.5;
  double action_l2 = 1e-3;
  int batch_size = 1024;
  std::vector<int64_t> critic_hidden = {64, 52, 30};
  int publish_every = 10;
  int eval_every = 2000;
  int eval_episodes = 100;
  uint64_t eval_seed = 1000003;
  float metrics_period_s = 5;
  int threads = 1;
  uint64_t seed = 1;
  int64_t checkpoint_every = 10000;  // updates; 0 = only on SIGTERM and at the end
  bool checkpoint_replay = true;
};

// A validated experiment: the scenario it trains on and how actors run.
struct ExperimentConfig {
  std::string name;
  std::string scenario_path;  // resolved against the experiment file's folder
  ActorSettings actor;
  std::vector<uint32_t> hidden = {64, 64};
  uint32_t domain = 0;
  LearnerSettings learner;
  std::string text;  // the parsed file in canonical text format (checkpoints compare it)
};

// Reads an experiment `.textproto`; errors are `file:line: field: what is wrong`.
Result<ExperimentConfig> LoadExperiment(const std::string& path);

}  // namespace flotilla
