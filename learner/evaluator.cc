#include "learner/evaluator.h"

#include "policy/policy_controller.h"

namespace flotilla::learner {

Evaluator::Evaluator(const sim::ScenarioConfig& scenario, int episodes, uint64_t seed)
    : scenario_(scenario), episodes_(episodes), seed_(seed), worker_([this] { Loop(); }) {}

Evaluator::~Evaluator() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stop_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void Evaluator::Request(PolicyParams params, uint64_t version) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    pending_ = Job{std::move(params), version};
  }
  cv_.notify_all();
}

std::optional<EvalResult> Evaluator::TakeResult() {
  std::lock_guard<std::mutex> lock(mu_);
  std::optional<EvalResult> r = std::move(done_);
  done_.reset();
  return r;
}

EvalResult Evaluator::EvaluateNow(const PolicyParams& params, uint64_t version) const {
  policy::PolicyController controller(
      std::make_unique<policy::PolicyRuntime>(params, version, /*max_envs=*/1,
                                              /*rows=*/scenario_.agent_rows()));
  return {version, sim::Evaluate(scenario_, controller, episodes_, seed_), params};
}

void Evaluator::WaitIdle() {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [this] { return stop_ || (!pending_ && !busy_); });
}

void Evaluator::Loop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return stop_ || pending_.has_value(); });
    if (stop_) return;
    Job job = std::move(*pending_);
    pending_.reset();
    busy_ = true;
    lock.unlock();
    EvalResult r = EvaluateNow(job.params, job.version);
    lock.lock();
    busy_ = false;
    done_ = std::move(r);
    cv_.notify_all();
  }
}

}  // namespace flotilla::learner
