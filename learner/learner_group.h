#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/status.h"
#include "learner/gradient_reducer.h"

namespace flotilla::learner {

// Where a learner process stands in its data-parallel group and how it finds the others.
struct GroupSettings {
  int rank = 0;
  int world_size = 1;
  // The rendezvous: a key-value store that rank 0 hosts and the others connect to.
  std::string store_host = "127.0.0.1";
  uint16_t store_port = 0;  // 0 on rank 0: any free port (see LearnerGroup::Join's callback)
  // The address this rank's collectives bind to (its host's address on the group's network).
  std::string bind_host = "127.0.0.1";
  // How long joining, and then each collective, waits for the slowest rank.
  std::chrono::milliseconds timeout{10000};
};

// A data-parallel group of learner processes: torch.distributed's Gloo process group over a
// TCP store hosted by rank 0. Data path: a trainer's summed gradients (one flat buffer per
// network) -> AllReduceSum (a ring all-reduce over TCP) -> the same Adam step on every rank.
class LearnerGroup : public GradientReducer {
 public:
  // Joins the group: rank 0 starts the store (and calls `listening` with its port once others
  // can connect, e.g. to hand it to them), then every rank waits for all the others, up to
  // settings.timeout. Errors name the rank, the store address and what failed.
  static Result<std::unique_ptr<LearnerGroup>> Join(
      const GroupSettings& settings, const std::function<void(uint16_t)>& listening = nullptr);
  ~LearnerGroup() override;
  LearnerGroup(const LearnerGroup&) = delete;
  LearnerGroup& operator=(const LearnerGroup&) = delete;

  int rank() const override;
  int world_size() const override;
  Status AllReduceSum(float* data, size_t n) override;
  Status CheckAgreement(uint64_t digest, int64_t updates) override;
  Result<std::vector<int64_t>> AllGather(int64_t value) override;
  Status Broadcast(std::string* bytes) override;
  Status status() const override;
  // The store's port (the one chosen when settings.store_port was 0 on rank 0).
  uint16_t store_port() const;

 private:
  struct Impl;
  explicit LearnerGroup(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace flotilla::learner
