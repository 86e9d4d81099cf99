#include "learner/on_policy_loop.h"

#include <optional>
#include <utility>

namespace flotilla::learner {

OnPolicyLoop::OnPolicyLoop(EpisodeAssembler* episodes, ReinforceTrainer* trainer,
                           PublishPolicy publish, int episodes_per_update, uint64_t version)
    : episodes_(episodes),
      trainer_(trainer),
      publish_(std::move(publish)),
      episodes_per_update_(episodes_per_update),
      version_(version) {
  episodes_->SetVersion(version_);
}

Result<bool> OnPolicyLoop::Step(std::chrono::milliseconds timeout) {
  std::optional<EpisodeBatch> batch = episodes_->Take(episodes_per_update_, timeout);
  if (!batch) return false;
  stats_ = trainer_->Update(*batch);
  if (Status s = PublishNow(); !s.ok()) return s;
  return true;
}

Status OnPolicyLoop::PublishNow() {
  version_ = static_cast<uint64_t>(trainer_->updates());
  episodes_->SetVersion(version_);
  return publish_(trainer_->Policy(), version_);
}

}  // namespace flotilla::learner
