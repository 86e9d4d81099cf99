#include "learner/training_loop.h"

#include "common/checksum.h"

namespace flotilla::learner {
namespace {

// A digest of the update count and every actor weight, bit for bit.
uint64_t ActorDigest(const PolicyParams& p, int64_t updates) {
  Checksum c;
  c.Add(&updates, sizeof(updates));
  for (const auto& agent : p.agents) {
    for (const DenseLayer& l : agent) {
      c.Add(l.weight.data(), l.weight.size() * sizeof(float));
      c.Add(l.bias.data(), l.bias.size() * sizeof(float));
    }
  }
  return c.value();
}

}  // namespace

TrainingLoop::TrainingLoop(Parts parts, int publish_every, uint64_t version)
    : parts_(std::move(parts)), publish_every_(publish_every), version_(version) {}

Result<bool> TrainingLoop::Step(std::chrono::milliseconds timeout) {
  if (stopped()) return false;
  bool ready = parts_.limiter->AwaitSample(timeout);
  GradientReducer* group = parts_.group;
  if (group != nullptr) {
    // The update's all-reduces need every rank, so all update or none.
    float votes[2] = {ready ? 0.0f : 1.0f, stop_requested_ ? 1.0f : 0.0f};
    if (Status s = group->AllReduceSum(votes, 2); !s.ok()) return s;
    if (votes[1] > 0) {
      group_stopped_ = true;
      return false;
    }
    ready = votes[0] == 0;
  }
  if (!ready) return false;
  if (group != nullptr && !checked_start_) {
    // Ranks resumed from checkpoints of different updates, or started from different
    // networks, stop before the first update.
    if (Status s =
            group->CheckAgreement(ActorDigest(parts_.trainer->Policy(), updates()), updates());
        !s.ok()) {
      return s;
    }
    checked_start_ = true;
  }
  stats_ = parts_.trainer->Update(*parts_.replay, version_);
  if (group != nullptr) {
    if (!group->status().ok()) return group->status();
    if (updates() % parts_.check_every == 0) {
      if (Status s =
              group->CheckAgreement(ActorDigest(parts_.trainer->Policy(), updates()), updates());
          !s.ok()) {
        return s;
      }
    }
  }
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
