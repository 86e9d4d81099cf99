#include "actor/rollout.h"

#include <algorithm>

#include "sim/env_spec.h"

namespace flotilla::actor {
namespace {

constexpr size_t kRecentEpisodes = 100;

}  // namespace

Rollout::Rollout(const sim::ScenarioConfig& cfg, const ActorSettings& settings, uint32_t actor_id,
                 Emit emit)
    :  // Actor a's env e is seeded (seed ^ a << 40, e): actors never share a stream.
      env_(cfg, settings.envs, settings.seed ^ (static_cast<uint64_t>(actor_id) << 40), 1),
      exploration_(settings.exploration, settings.seed * 1000003u + actor_id),
      spec_(sim::MakeEnvSpec(cfg)),
      batcher_(spec_,
               dds::TransitionsPerBatch(spec_, settings.batch_bytes,
                                        static_cast<uint32_t>(settings.envs)),
               static_cast<uint32_t>(settings.envs)),
      emit_(std::move(emit)) {
  env_.Reset();
  prev_obs_.resize(static_cast<size_t>(settings.envs) * env_.num_agents() * env_.obs_dim());
  actions_.resize(static_cast<size_t>(settings.envs) * env_.num_agents() * env_.action_dim());
}

bool Rollout::needs_policy() const {
  return !exploration_.warming_up(env_steps_) && policy_ == nullptr;
}

void Rollout::Step() {
  const int envs = env_.num_envs();
  const bool acting = !exploration_.warming_up(env_steps_) && policy_ != nullptr;
  // Warm-up transitions are stamped version 0, as is the learner's initial policy.
  const uint64_t version = acting ? policy_->version() : 0;
  if (acting) policy_->Act(env_.obs(), envs, actions_.data());
  exploration_.Apply(env_steps_, actions_.data(), static_cast<int>(actions_.size()));
  std::copy(env_.obs(), env_.obs() + prev_obs_.size(), prev_obs_.begin());
  env_.Step(actions_.data());

  const size_t rows = env_.num_agents();  // agent rows, padded beyond the K USVs
  const size_t obs_row = rows * env_.obs_dim();
  const size_t act_row = rows * env_.action_dim();
  if (batcher_.must_close(version)) emit_(batcher_.Take());
  for (int e = 0; e < envs; ++e) {
    const bool done = env_.done(e);
    const float* next = done ? env_.final_obs(e) : env_.obs() + e * obs_row;
    if (batcher_.Add(prev_obs_.data() + e * obs_row, actions_.data() + e * act_row,
                     env_.rewards() + e * rows, next, env_.terminal()[e] != 0,
                     env_.truncated()[e] != 0, version)) {
      emit_(batcher_.Take());
    }
    if (done) {
      const sim::EpisodeMetrics& m = env_.finished(e);
      const size_t k = env_.env(e).num_usvs();  // a mix's envs differ in K
      float ret = 0;
      for (size_t i = 0; i < k; ++i) ret += m.usv_return[i];
      recent_.push_back(
          {ret / static_cast<float>(k), m.success, m.usv_collisions + m.obstacle_collisions > 0});
      if (recent_.size() > kRecentEpisodes) recent_.pop_front();
      ++episodes_;
      critical_area_episodes_ += m.obstacle_threat_intrusions + m.obstacle_collisions > 0 ? 1 : 0;
    }
  }
  env_steps_ += envs;
}

void Rollout::Flush() {
  if (!batcher_.empty()) emit_(batcher_.Take());
}

RecentEpisodes Rollout::recent() const {
  RecentEpisodes r;
  r.count = static_cast<int>(recent_.size());
  if (r.count == 0) return r;
  for (const Episode& e : recent_) {
    r.mean_return += e.ret;
    r.success_rate += e.success ? 1 : 0;
    r.collision_rate += e.collided ? 1 : 0;
  }
  r.mean_return /= r.count;
  r.success_rate /= r.count;
  r.collision_rate /= r.count;
  return r;
}

}  // namespace flotilla::actor
