#pragma once

#include "common/experiment.h"
#include "learner/progress.h"

namespace flotilla::tools {

// Promotion rule of a curriculum stage, fed the learner's records: true once
// promote_evals evaluations in a row reach promote_success.
class PromotionWatch {
 public:
  explicit PromotionWatch(const CurriculumStage& rule) : rule_(rule) {}
  bool Met(const learner::ProgressRecord& r) {
    if (rule_.promote_success <= 0 || r.event != "eval" || !r.eval_success_rate) return false;
    in_a_row_ = *r.eval_success_rate >= rule_.promote_success ? in_a_row_ + 1 : 0;
    return in_a_row_ >= rule_.promote_evals;
  }

 private:
  const CurriculumStage rule_;
  int in_a_row_ = 0;
};

}  // namespace flotilla::tools
