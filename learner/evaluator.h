#pragma once

#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>

#include "common/policy_params.h"
#include "sim/evaluate.h"
#include "sim/scenario.h"

namespace flotilla::learner {

// The result of evaluating one policy version.
struct EvalResult {
  uint64_t version = 0;
  sim::EvalSummary summary;
  PolicyParams params;  // what was evaluated, so the best version can be kept
};

// Evaluates policy versions on held-out seeds on a thread of its own, so training never
// waits for an evaluation. Data path: Request(params, version) -> one pending slot (a newer
// request replaces one not yet started) -> worker: PolicyController + sim::Evaluate on
// `episodes` episodes from `seed` -> TakeResult() on the training thread. Every version is
// judged on the same episodes, as `flotilla eval --seed` would judge it.
class Evaluator {
 public:
  // scenario must outlive the Evaluator.
  Evaluator(const sim::ScenarioConfig& scenario, int episodes, uint64_t seed);
  ~Evaluator();
  Evaluator(const Evaluator&) = delete;
  Evaluator& operator=(const Evaluator&) = delete;

  // Queues `params` for evaluation and returns at once.
  void Request(PolicyParams params, uint64_t version);
  // The newest finished evaluation since the last call, if any.
  std::optional<EvalResult> TakeResult();
  // Evaluates on the calling thread (the final evaluation, when nothing else runs).
  EvalResult EvaluateNow(const PolicyParams& params, uint64_t version) const;
  // Waits until no evaluation is pending or running (tests, shutdown).
  void WaitIdle();

 private:
  void Loop();

  const sim::ScenarioConfig& scenario_;
  const int episodes_;
  const uint64_t seed_;
  std::mutex mu_;
  std::condition_variable cv_;
  struct Job {
    PolicyParams params;
    uint64_t version;
  };
  std::optional<Job> pending_;      // guarded by mu_
  std::optional<EvalResult> done_;  // guarded by mu_
  bool busy_ = false;               // guarded by mu_
  bool stop_ = false;               // guarded by mu_
  std::thread worker_;
};

}  // namespace flotilla::learner
