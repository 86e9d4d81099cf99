#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <vector>

#include "actor/exploration.h"
#include "actor/transition_batcher.h"
#include "common/dds/transition_codec.h"
#include "common/env_spec.h"
#include "common/experiment.h"
#include "policy/policy_runtime.h"
#include "sim/vec_env.h"

namespace flotilla::actor {

// Episode figures over the most recent episodes an actor finished.
struct RecentEpisodes {
  double mean_return = 0;  // per USV
  double success_rate = 0;
  double collision_rate = 0;  // any USV-USV or USV-obstacle collision
  int count = 0;
};

// The actor's environment loop without the network: VecEnv of E envs, the current policy
// (or warm-up), exploration noise, and batching. Data path per Step():
// obs -> policy (Eigen, all envs at once) -> exploration -> VecEnv.Step -> (obs, action,
// reward, next obs, flags) per env -> TransitionBatcher -> completed batches to `emit`.
class Rollout {
 public:
  using Emit = std::function<void(dds::OwnedBatch)>;

  // cfg must outlive the Rollout; settings gives envs, seed, exploration and batch size.
  // actor_id offsets the env seeds so actors differ.
  Rollout(const sim::ScenarioConfig& cfg, const ActorSettings& settings, uint32_t actor_id,
          Emit emit);

  // Installs a newer policy (called between steps).
  void SetPolicy(std::shared_ptr<policy::PolicyRuntime> policy) { policy_ = std::move(policy); }
  uint64_t policy_version() const { return policy_ ? policy_->version() : 0; }
  // True when warm-up is over and no policy has arrived: Step() would have nothing to act on.
  bool needs_policy() const;
  // One step of all envs. Requires !needs_policy().
  void Step();
  // Emits the open, partial batch (at shutdown).
  void Flush();

  int64_t env_steps() const { return env_steps_; }
  int64_t episodes() const { return episodes_; }
  // Episodes so far in which a USV entered an obstacle's critical area (contact included).
  int64_t critical_area_episodes() const { return critical_area_episodes_; }
  RecentEpisodes recent() const;
  const EnvSpec& spec() const { return spec_; }
  uint32_t per_batch() const { return batcher_.per_batch(); }

 private:
  sim::VecEnv env_;
  Exploration exploration_;
  EnvSpec spec_;
  TransitionBatcher batcher_;
  Emit emit_;
  std::shared_ptr<policy::PolicyRuntime> policy_;
  std::vector<float> prev_obs_, actions_;
  int64_t env_steps_ = 0;
  int64_t episodes_ = 0;
  int64_t critical_area_episodes_ = 0;
  struct Episode {
    float ret;
    bool success, collided;
  };
  std::deque<Episode> recent_;
};

}  // namespace flotilla::actor
