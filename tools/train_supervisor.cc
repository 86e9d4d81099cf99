#include "tools/train_supervisor.h"

#include <signal.h>

#include <chrono>

#include "common/log.h"

namespace flotilla::tools {

Result<std::unique_ptr<Subprocess>> TrainSupervisor::StartActor(int id) const {
  std::vector<std::string> args = run_.actor_args;
  args.insert(args.end(), {"--actor-id", std::to_string(id)});
  if (run_.actor_metrics_base > 0) {
    args.insert(args.end(), {"--metrics-port", std::to_string(run_.actor_metrics_base + id)});
  }
  auto p = Subprocess::Spawn(args, /*capture_stdout=*/true);
  if (!p.ok()) return p.status();
  return std::make_unique<Subprocess>(std::move(p).value());
}

void TrainSupervisor::Handle(const std::string& line, SupervisorResult* result) {
  result->last_learner_line = line;
  Result<learner::ProgressRecord> r = learner::ProgressRecord::FromJson(line);
  if (r.ok() && on_record_(r.value())) finish_ = true;
}

Result<SupervisorResult> TrainSupervisor::Run(const StopSignal& stop) {
  auto learner = Subprocess::Spawn(run_.learner_args, /*capture_stdout=*/true);
  if (!learner.ok()) return learner.status();
  std::vector<std::unique_ptr<Subprocess>> actors;
  for (int a = 0; a < run_.actors; ++a) {
    auto p = StartActor(a + 1);
    if (!p.ok()) return p.status();
    actors.push_back(std::move(p).value());
  }
  SupervisorResult result;
  for (;;) {
    if (stop.stopped() || finish_) {
      result.finished_on_request = finish_ && !stop.stopped();
      learner.value().Signal(SIGTERM);
      break;
    }
    for (size_t a = 0; a < actors.size(); ++a) {
      while (actors[a]->ReadLine(std::chrono::milliseconds(0))) {
      }
      if (actors[a]->Exited()) {
        log::Warn("actor {} died (exit {}); restarting it", a + 1, actors[a]->Wait());
        auto p = StartActor(static_cast<int>(a) + 1);
        if (p.ok()) actors[a] = std::move(p).value();
        ++result.actor_restarts;
      }
    }
    std::optional<std::string> line = learner.value().ReadLine(std::chrono::milliseconds(200));
    if (line) {
      Handle(*line, &result);
    } else if (learner.value().at_eof()) {
      break;  // the learner closes its stdout when it exits
    }
  }
  // After a stop the learner still evaluates and checkpoints: read what it says about it.
  while (std::optional<std::string> line = learner.value().ReadLine(std::chrono::seconds(600))) {
    Handle(*line, &result);
  }
  result.learner_exit = learner.value().Wait();
  for (auto& a : actors) a->Signal(SIGTERM);
  for (auto& a : actors) a->Wait();
  return result;
}

}  // namespace flotilla::tools
