#include "tools/cli/promotion_watch.h"

#include <gtest/gtest.h>

namespace flotilla::tools {
namespace {

learner::ProgressRecord Eval(double success) {
  learner::ProgressRecord r;
  r.event = "eval";
  r.eval_success_rate = success;
  return r;
}

TEST(PromotionWatchTest, PromotesAfterEnoughEvaluationsInARowReachTheRate) {
  CurriculumStage rule;
  rule.promote_success = 0.9f;
  rule.promote_evals = 2;
  PromotionWatch w(rule);
  EXPECT_FALSE(w.Met(Eval(0.95)));
  EXPECT_FALSE(w.Met(Eval(0.5)));  // the run of good evaluations starts again
  EXPECT_FALSE(w.Met(Eval(0.9)));
  learner::ProgressRecord status = Eval(1.0);
  status.event = "status";  // repeats the last evaluation: not a new one
  EXPECT_FALSE(w.Met(status));
  EXPECT_TRUE(w.Met(Eval(0.92)));
}

TEST(PromotionWatchTest, AStageWithoutARateIsNeverPromotedByEvaluation) {
  CurriculumStage rule;
  rule.max_updates = 100;
  PromotionWatch w(rule);
  EXPECT_FALSE(w.Met(Eval(1.0)));
  EXPECT_FALSE(w.Met(Eval(1.0)));
}

}  // namespace
}  // namespace flotilla::tools
