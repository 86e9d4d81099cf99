#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "common/parallel_for.h"
#include "sim/env.h"

namespace flotilla::sim {

// E environments stepped together. Data path:
// actions [E][K][2] -> per-env Step (chunks of envs on `threads` threads) -> obs [E][K][D],
// rewards [E][K], terminal/truncated [E]; a finished env's last observation and episode
// metrics are kept in final_obs / finished, then it resets in place (auto-reset).
// Env e is seeded (seed, e), so env e's results do not depend on E or on the thread count.
// With cfg.agent_slots beyond K, every env has P = agent_slots agent rows: rows K..P-1 of
// obs and rewards stay zero and their actions are ignored. For a mix, env e runs member
// e mod n (cfg.Member(e)) for good, each padded to the same P rows.
class VecEnv {
 public:
  VecEnv(const ScenarioConfig& cfg, int num_envs, uint64_t seed, int threads = 1);

  int num_envs() const { return static_cast<int>(envs_.size()); }
  // Agent rows per env in obs(), rewards() and the actions Step() takes (>= each env's K).
  int num_agents() const { return agents_; }
  int obs_dim() const { return obs_dim_; }
  int action_dim() const { return Env::kActionDim; }

  // Resets every env; obs() then holds the first observations.
  void Reset();
  // actions: E * num_agents() * 2 floats. Never allocates.
  void Step(const float* actions);

  const float* obs() const { return obs_.data(); }
  const float* rewards() const { return rewards_.data(); }
  const uint8_t* terminal() const { return terminal_.data(); }
  const uint8_t* truncated() const { return truncated_.data(); }
  bool done(int e) const { return terminal_[e] || truncated_[e]; }
  // Valid for env e after a Step() in which done(e): the observation before the reset.
  const float* final_obs(int e) const { return final_obs_.data() + Offset(e); }
  // Valid for env e after a Step() in which done(e): the finished episode's metrics.
  const EpisodeMetrics& finished(int e) const { return finished_[e]; }
  // What happened in env e's last Step(), kept across the auto-reset of a finished env.
  const StepInfo& step_info(int e) const {
    return done(e) ? final_info_[e] : envs_[e]->last_info();
  }
  const Env& env(int e) const { return *envs_[e]; }

 private:
  size_t Offset(int e) const { return static_cast<size_t>(e) * agents_ * obs_dim_; }
  void StepRange(size_t begin, size_t end, const float* actions);

  const ScenarioConfig& cfg_;
  std::vector<std::unique_ptr<Env>> envs_;
  const int agents_;
  const int obs_dim_;
  std::vector<float> obs_, final_obs_, rewards_;
  std::vector<uint8_t> terminal_, truncated_;
  std::vector<EpisodeMetrics> finished_;
  std::vector<StepInfo> final_info_;  // a finished env's last step, from before its reset
  ParallelFor pool_;
};

}  // namespace flotilla::sim
