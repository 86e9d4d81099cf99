#include "learner/training_loop.h"

namespace flotilla::learner {

TrainingLoop::TrainingLoop(Parts parts, int publish_every, uint64_t version)
    : parts_(std::move(parts)), publish_every_(publish_every), version_(version) {}

Result<bool> TrainingLoop::Step(std::chrono::milliseconds timeout) {
  if (!parts_.limiter->AwaitSample(timeout)) return false;
  stats_ = parts_.trainer->Update(*parts_.replay, version_);
  parts_.limiter->Sampled();
  if (updates() % publish_every_ == 0) {
    if (Status s = PublishNow(); !s.ok()) return s;
  }
  return true;
}

Status TrainingLoop::PublishNow() {
  version_ = static_cast<uint64_t>(updates());
  return parts_.publish(parts_.trainer->Policy(), version_);
}

}  // namespace flotilla::learner
