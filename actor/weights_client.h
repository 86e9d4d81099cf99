#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

#include "actor/policy_runtime.h"
#include "common/dds_topics.h"
#include "common/policy_codec.h"

namespace flotilla::actor {

// Receives PolicyWeights in the background and turns each valid one into a ready
// PolicyRuntime; the env loop picks the newest up between steps without waiting. Data path:
// DDS reader (TRANSIENT_LOCAL, KEEP_LAST 1) -> waitset thread -> ValidatePolicy -> build
// runtime -> pending slot -> TakeNewer() on the env thread. A bad message (wrong shapes,
// non-finite, bad checksum) is logged once per version and counted; the actor keeps what it had.
class WeightsClient {
 public:
  static Result<std::unique_ptr<WeightsClient>> Start(const dds::Domain& domain,
                                                      const std::string& run,
                                                      const PolicyShape& shape, int max_envs);
  ~WeightsClient();
  WeightsClient(const WeightsClient&) = delete;
  WeightsClient& operator=(const WeightsClient&) = delete;

  // The newest valid runtime if one arrived since the last call, else nullptr.
  std::shared_ptr<PolicyRuntime> TakeNewer();
  // Waits up to `timeout` for a valid version to be pending.
  bool WaitForPending(std::chrono::milliseconds timeout);
  uint64_t rejected() const { return rejected_.load(); }

 private:
  WeightsClient(std::string run, PolicyShape shape, int max_envs);
  void Loop();
  void TakeAll();

  const std::string run_;
  const PolicyShape shape_;
  const int max_envs_;
  dds::Endpoint reader_;
  dds::Entity waitset_, stop_guard_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<uint64_t> rejected_{0};
  std::mutex mu_;
  std::condition_variable pending_cv_;
  std::shared_ptr<PolicyRuntime> pending_;  // guarded by mu_
  uint64_t newest_version_ = 0;             // guarded by mu_
};

}  // namespace flotilla::actor
