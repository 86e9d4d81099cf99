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
class VoteCarrier : public ForwardingReducer {
 public:
  using Votes = std::array<float, 2>;

  // `group` must outlive the carrier.
  explicit VoteCarrier(GradientReducer* group) : ForwardingReducer(group) {}

  // Until Disarm(), every AllReduceSum appends vote()'s values, taken at the call.
  void Arm(std::function<Votes()> vote);
  void Disarm() { vote_ = nullptr; }
  // Every rank's votes summed by the last call since Arm(); none if no call carried them.
  const std::optional<Votes>& carried() const { return carried_; }

  Status AllReduceSum(float* data, size_t n) override;

 private:
  std::function<Votes()> vote_;
  std::optional<Votes> carried_;
  std::vector<float> buffer_;  // data and votes in one array, kept from call to call
};

}  // namespace flotilla::learner
