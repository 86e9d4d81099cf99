#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "common/dds/topics.h"
#include "idl/messages.h"

namespace flotilla::dds {

// Both ends of the LearnerStatus topic (best-effort, keep-last 1): the learner writes one
// sample a second, and at once when its slow_down request changes; actors follow it.
class LearnerStatusWriter {
 public:
  static Result<std::unique_ptr<LearnerStatusWriter>> Create(const Domain& domain,
                                                             const std::string& run);
  Status Publish(const flotilla_msg_LearnerStatus& status);

 private:
  LearnerStatusWriter() = default;
  Endpoint writer_;
};

// What the newest LearnerStatus acknowledges of one actor life.
struct LearnerAck {
  uint64_t learner_incarnation = 0;  // 0: no status heard yet
  uint64_t next_sequence = 0;        // it holds every batch numbered below (0: none of them)
};

// Follows the run's LearnerStatus for its slow_down request, its pace and its acknowledgement
// of this actor life's batches, the learner's side of the rate limiter: actors hold the pace
// and pause while the trainer is far behind them. Polled from the env loop
// without blocking. A learner not heard from for `stale_after` does not count as asking,
// so an actor never stalls on a learner that went away (it keeps its data and its pace).
// Samples are taken by a listener on Cyclone's receive thread, so "heard" is when a sample
// arrived, however long the env loop was held up.
class LearnerStatusReader {
 public:
  using Clock = std::chrono::steady_clock;

  static Result<std::unique_ptr<LearnerStatusReader>> Open(const Domain& domain,
                                                           const std::string& run,
                                                           Clock::duration stale_after,
                                                           uint32_t actor_id = 0,
                                                           uint64_t actor_incarnation = 0);
  ~LearnerStatusReader();
  LearnerStatusReader(const LearnerStatusReader&) = delete;
  LearnerStatusReader& operator=(const LearnerStatusReader&) = delete;

  // True while the newest status asks to slow down and is fresh at `now`.
  bool SlowDown(Clock::time_point now) const;
  // The env steps per second the newest fresh status asks each actor to hold; 0: at will.
  double Pace(Clock::time_point now) const;
  // True once a learner was heard and then not for `stale_after`: its host is cut off or it
  // died. False before any learner was heard.
  bool WentSilent(Clock::time_point now) const;
  // When the newest sample arrived (the clock's epoch: none yet).
  Clock::time_point heard_at() const;
  // The newest sample's acknowledgement of this actor life.
  LearnerAck ack() const;

 private:
  LearnerStatusReader() = default;
  static void OnDataAvailable(dds_entity_t reader, void* self);

  Clock::duration stale_after_{};
  uint32_t actor_id_ = 0;
  uint64_t actor_incarnation_ = 0;
  mutable std::mutex ack_mu_;
  LearnerAck ack_;  // guarded by ack_mu_
  std::atomic<bool> slow_down_{false};
  std::atomic<double> pace_{0};
  std::atomic<int64_t> heard_ns_{0};  // heard_at() since the epoch; 0: none
  Endpoint reader_;                   // last member: the listener goes first
};

// Every LearnerStatus sample as it comes, for watchers (`flotilla top`), from every rank of
// the run's learner group. `run` may be a partition pattern: "*" follows every run on the
// domain.
class LearnerStatusFeed {
 public:
  static Result<std::unique_ptr<LearnerStatusFeed>> Open(const Domain& domain,
                                                         const std::string& run);
  // Calls fn for every sample that arrived since the last call; returns how many.
  int TakeAll(const std::function<void(const flotilla_msg_LearnerStatus&)>& fn);

 private:
  LearnerStatusFeed() = default;
  Endpoint reader_;
};

}  // namespace flotilla::dds
