#pragma once

#include <string>

#include "common/status.h"
#include "learner/evaluator.h"
#include "policy/policy_file.h"

namespace flotilla::learner {

// Keeps RUN_DIR/best_policy.pb the best evaluated version of a run, since an actor-critic
// policy's success can swing from one evaluation to the next while policy.pb follows the
// newest weights. Data path: each EvalResult -> Offer -> the file is rewritten (atomically,
// the score in its meta) when the result beats the best so far. Better means a higher
// success rate, then fewer USV collisions; a tie goes to the newer version.
class BestPolicy {
 public:
  // `resume`: the file already there is this run's earlier best and the score to beat
  // (read from its meta); otherwise the first evaluation replaces whatever is there.
  static Result<BestPolicy> Open(std::string path, bool resume);

  // Writes r.params under `meta` (with r's score) if r beats the best so far; returns
  // whether it did.
  Result<bool> Offer(const EvalResult& r, policy::PolicyMeta meta);

  const std::string& path() const { return path_; }
  // The best so far: success -1 before any.
  double success_rate() const { return success_; }
  double usv_collision_rate() const { return collisions_; }
  uint64_t version() const { return version_; }

 private:
  explicit BestPolicy(std::string path) : path_(std::move(path)) {}

  std::string path_;
  double success_ = -1, collisions_ = 0;
  uint64_t version_ = 0;
};

}  // namespace flotilla::learner
