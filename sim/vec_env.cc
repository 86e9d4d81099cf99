#include "sim/vec_env.h"

#include <algorithm>
#include <stdexcept>

namespace flotilla::sim {

VecEnv::VecEnv(const ScenarioConfig& cfg, int num_envs, uint64_t seed, int threads)
    : cfg_(cfg), agents_(cfg.agent_rows()), obs_dim_(ObservationWriter::Dim(cfg)), pool_(threads) {
  if (num_envs < 1) throw std::invalid_argument("VecEnv: num_envs must be >= 1");
  envs_.reserve(num_envs);
  for (int e = 0; e < num_envs; ++e) {
    envs_.push_back(std::make_unique<Env>(cfg.Member(static_cast<uint64_t>(e)), seed, e));
  }
  const size_t obs_size = static_cast<size_t>(num_envs) * agents_ * obs_dim_;
  obs_.resize(obs_size);
  final_obs_.resize(obs_size);
  rewards_.resize(static_cast<size_t>(num_envs) * agents_);
  terminal_.resize(num_envs);
  truncated_.resize(num_envs);
  finished_.resize(num_envs);
  final_info_.resize(num_envs);
}

void VecEnv::Reset() {
  for (int e = 0; e < num_envs(); ++e) {
    envs_[e]->Reset(obs_.data() + Offset(e));
    terminal_[e] = truncated_[e] = 0;
  }
}

void VecEnv::StepRange(size_t begin, size_t end, const float* actions) {
  const size_t k = agents_;
  const size_t per_env_obs = k * obs_dim_;
  for (size_t e = begin; e < end; ++e) {
    float* obs = obs_.data() + e * per_env_obs;
    // Env e writes its own K rows; the rest of its agents_ rows stay zero.
    const StepResult r =
        envs_[e]->Step(actions + e * k * Env::kActionDim, obs, rewards_.data() + e * k);
    terminal_[e] = r.terminal;
    truncated_[e] = r.truncated;
    if (r.done()) {
      std::copy_n(obs, per_env_obs, final_obs_.data() + e * per_env_obs);
      finished_[e] = envs_[e]->metrics();
      final_info_[e] = envs_[e]->last_info();
      envs_[e]->Reset(obs);
    }
  }
}

void VecEnv::Step(const float* actions) {
  auto fn = [this, actions](size_t b, size_t e) { StepRange(b, e, actions); };
  pool_.Run(envs_.size(), fn);
}

}  // namespace flotilla::sim
