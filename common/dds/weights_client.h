#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "common/dds/topics.h"
#include "common/dds/weights_codec.h"
#include "common/policy_params.h"

namespace flotilla::dds {

// A validated policy version as it arrived.
struct ReceivedPolicy {
  uint64_t version = 0;
  uint64_t incarnation = 0;  // of the learner that published it
  PolicyParams params;
};

// The checks and the hand-over slot of the weights client, without DDS: a sample that is
// for another run, of other shapes, non-finite or with a bad checksum is counted and
// reported, and the newest valid one waits in one slot until the env loop takes it.
// Thread-safe: Offer() runs on the reader thread, Take() on the env thread.
class WeightsInbox {
 public:
  WeightsInbox(std::string run, PolicyShape shape)
      : run_(std::move(run)), shape_(std::move(shape)) {}

  // Ok when `w` was valid (pending now unless an equal or newer version of the same learner
  // incarnation came before: a new incarnation's versions are taken whatever their number);
  // otherwise why it was rejected.
  Status Offer(const flotilla_msg_PolicyWeights& w);
  // The newest valid version if one arrived since the last call, else nullptr.
  std::shared_ptr<const ReceivedPolicy> Take();
  // Waits up to `timeout` for a valid version to be pending.
  bool WaitForPending(std::chrono::milliseconds timeout);
  uint64_t rejected() const { return rejected_.load(); }

 private:
  const std::string run_;
  const PolicyShape shape_;
  std::atomic<uint64_t> rejected_{0};
  std::mutex mu_;
  std::condition_variable pending_cv_;
  std::shared_ptr<const ReceivedPolicy> pending_;  // guarded by mu_
  uint64_t newest_version_ = 0;                    // guarded by mu_
  uint64_t incarnation_ = 0;                       // guarded by mu_: of newest_version_
  bool any_ = false;                               // guarded by mu_
};

// The actors' side of the PolicyWeights topic: receives versions in the background and
// hands the newest valid one to the env loop, which picks it up between steps without
// waiting. Data path: DDS reader (TRANSIENT_LOCAL, KEEP_LAST 1) -> waitset thread ->
// WeightsInbox (ValidatePolicy, newest-version slot) -> TakeNewer() on the env thread. A bad
// message is logged and counted; the actor keeps what it had.
class WeightsClient {
 public:
  static Result<std::unique_ptr<WeightsClient>> Start(const Domain& domain, const std::string& run,
                                                      const PolicyShape& shape);
  ~WeightsClient();
  WeightsClient(const WeightsClient&) = delete;
  WeightsClient& operator=(const WeightsClient&) = delete;

  std::shared_ptr<const ReceivedPolicy> TakeNewer() { return inbox_.Take(); }
  bool WaitForPending(std::chrono::milliseconds timeout) { return inbox_.WaitForPending(timeout); }
  uint64_t rejected() const { return inbox_.rejected(); }

 private:
  WeightsClient(const std::string& run, const PolicyShape& shape) : inbox_(run, shape) {}
  void Loop();

  WeightsInbox inbox_;
  Endpoint reader_;
  Entity waitset_, stop_guard_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
};

}  // namespace flotilla::dds
