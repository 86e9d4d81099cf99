#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "common/status.h"
#include "learner/gradient_reducer.h"

namespace flotilla::learner {

// Carries a data-parallel group's vote on its next update inside the gradient all-reduces
// of the current one, so the vote needs no call of its own: a call is a round trip through
// every rank (about 1 ms on a busy 2-core box, a quarter of an update at batch 1024). Data
// path: Arm(vote) -> each AllReduceSum(data, n) of the update sums [data, vote()] in one
// call of the group's -> carried() holds the last call's sums. Every other call goes
// straight to the group. The trainer reduces through it; the training loop arms it.
class VoteCarrier : public GradientReducer {
 public:
  using Votes = std::array<float, 2>;

  // `group` must outlive the carrier.
  explicit VoteCarrier(GradientReducer* group) : group_(group) {}

  // Until Disarm(), every AllReduceSum appends vote()'s values, taken at the call.
  void Arm(std::function<Votes()> vote);
  void Disarm() { vote_ = nullptr; }
  // Every rank's votes summed by the last call since Arm(); none if no call carried them.
  const std::optional<Votes>& carried() const { return carried_; }

  int rank() const override { return group_->rank(); }
  int world_size() const override { return group_->world_size(); }
  Status AllReduceSum(float* data, size_t n) override;
  Status CheckAgreement(uint64_t digest, int64_t updates) override {
    return group_->CheckAgreement(digest, updates);
  }
  Result<std::vector<int64_t>> AllGather(int64_t value) override {
    return group_->AllGather(value);
  }
  Status Broadcast(std::string* bytes) override { return group_->Broadcast(bytes); }
  Status status() const override { return group_->status(); }

 private:
  GradientReducer* group_;
  std::function<Votes()> vote_;
  std::optional<Votes> carried_;
  std::vector<float> buffer_;  // data and votes in one array, kept from call to call
};

}  // namespace flotilla::learner
