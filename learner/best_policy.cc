#include "learner/best_policy.h"

#include <sys/stat.h>

namespace flotilla::learner {

Result<BestPolicy> BestPolicy::Open(std::string path, bool resume) {
  BestPolicy best(std::move(path));
  struct stat st;
  if (!resume || stat(best.path_.c_str(), &st) != 0) return best;
  policy::PolicyMeta meta;
  Result<PolicyParams> old = policy::LoadPolicy(best.path_, &meta);
  if (!old.ok()) {
    return Status::BadInput(old.status().message() +
                            " (the best policy of the run being resumed; move it away to "
                            "start keeping the best afresh)");
  }
  best.success_ = meta.eval_success_rate;
  best.collisions_ = meta.eval_usv_collision_rate;
  best.version_ = meta.version;
  return best;
}

Result<bool> BestPolicy::Offer(const EvalResult& r, policy::PolicyMeta meta) {
  const double success = r.summary.success_rate, collisions = r.summary.usv_collision_rate;
  const bool better = success > success_ || (success == success_ && collisions <= collisions_);
  if (!better) return false;
  meta.version = r.version;
  meta.eval_success_rate = success;
  meta.eval_usv_collision_rate = collisions;
  if (Status s = policy::SavePolicy(path_, r.params, meta); !s.ok()) return s;
  success_ = success;
  collisions_ = collisions;
  version_ = r.version;
  return true;
}

}  // namespace flotilla::learner
