#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <functional>
#include <vector>

#include "common/policy_params.h"
#include "common/status.h"

namespace flotilla::learner {

// Sends a policy version to the actors (the learner passes its DDS WeightsPublisher; a test
// passes a function that records what it got).
using PublishPolicy = std::function<Status(const PolicyParams& params, uint64_t version)>;

struct UpdateStats {
  double critic_loss = 0;  // mean over agents (REINFORCE: the value baseline's)
  double actor_loss = 0;   // mean over agents
  double lag_mean = 0;     // of (current version - version that produced the sample)
  uint64_t lag_max = 0;
};

// An update's stats before its losses: the lag of each sampled row behind `current`, the
// version being trained (rows from a newer version, after a resume, count as 0).
inline UpdateStats LagStats(const std::vector<uint64_t>& versions, uint64_t current) {
  UpdateStats stats;
  for (uint64_t v : versions) {
    const uint64_t lag = current >= v ? current - v : 0;
    stats.lag_mean += static_cast<double>(lag);
    stats.lag_max = std::max(stats.lag_max, lag);
  }
  if (!versions.empty()) stats.lag_mean /= static_cast<double>(versions.size());
  return stats;
}

// The learner's core loop of one algorithm, apart from transport, logging, evaluation and
// checkpoints: wait for data, update, publish. Runs on the training thread.
class UpdateLoop {
 public:
  virtual ~UpdateLoop() = default;
  // Waits up to `timeout` for data; true if an update ran. A failed publish is the error;
  // the update it followed stands.
  virtual Result<bool> Step(std::chrono::milliseconds timeout) = 0;
  // Publishes the current actors as the current version (at start and at the end).
  virtual Status PublishNow() = 0;
  virtual int64_t updates() const = 0;
  virtual uint64_t version() const = 0;
  virtual const UpdateStats& last_stats() const = 0;
  // Asks the loop to stop. A lone learner's stops at once; in a data-parallel group the ask
  // travels with the next Step, after which every rank's loop has stopped at one update.
  virtual void RequestStop() { stop_requested_ = true; }
  virtual bool stopped() const { return stop_requested_; }

 protected:
  bool stop_requested_ = false;
};

}  // namespace flotilla::learner
