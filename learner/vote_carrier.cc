#include "learner/vote_carrier.h"

#include <algorithm>
#include <utility>

namespace flotilla::learner {

void VoteCarrier::Arm(std::function<Votes()> vote) {
  vote_ = std::move(vote);
  carried_.reset();
}

Status VoteCarrier::AllReduceSum(float* data, size_t n) {
  if (!vote_) return inner()->AllReduceSum(data, n);
  // One copy each way (a few hundred kB at most) costs microseconds; the call it saves, a
  // millisecond.
  const Votes votes = vote_();
  buffer_.resize(n + votes.size());
  std::copy(data, data + n, buffer_.begin());
  std::copy(votes.begin(), votes.end(), buffer_.begin() + static_cast<std::ptrdiff_t>(n));
  if (Status s = inner()->AllReduceSum(buffer_.data(), buffer_.size()); !s.ok()) return s;
  std::copy(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(n), data);
  Votes sums;
  std::copy(buffer_.begin() + static_cast<std::ptrdiff_t>(n), buffer_.end(), sums.begin());
  carried_ = sums;
  return Status::Ok();
}

}  // namespace flotilla::learner
