#include "tools/cli/train_supervisor.h"

#include <signal.h>

#include <chrono>

#include "common/log.h"

namespace flotilla::tools {

Result<std::unique_ptr<Subprocess>> TrainSupervisor::StartActor(int id) const {
  std::vector<std::string> args;
  if (auto wrap = run_.actor_wrap.find(id); wrap != run_.actor_wrap.end()) args = wrap->second;
  args.insert(args.end(), run_.actor_args.begin(), run_.actor_args.end());
  args.insert(args.end(), {"--actor-id", std::to_string(id)});
  if (run_.actor_metrics_base > 0) {
    args.insert(args.end(), {"--metrics-port", std::to_string(run_.actor_metrics_base + id)});
  }
  auto p = Subprocess::Spawn(args, /*capture_stdout=*/true);
  if (!p.ok()) return p.status();
  return std::make_unique<Subprocess>(std::move(p).value());
}

void TrainSupervisor::LogActorLine(int id, const std::string& line) {
  if (run_.log_dir.empty()) return;
  auto it = actor_logs_.find(id);
  if (it == actor_logs_.end()) {
    const std::string path = run_.log_dir + "/actor-" + std::to_string(id) + ".log";
    std::FILE* f = std::fopen(path.c_str(), "a");
    if (f == nullptr) {
      log::Warn("{}: cannot append the actor's output; it is dropped", path);
    }
    it = actor_logs_.emplace(id, std::unique_ptr<std::FILE, int (*)(std::FILE*)>(f, &std::fclose))
             .first;
  }
  if (it->second == nullptr) return;
  std::fputs(line.c_str(), it->second.get());
  std::fputc('\n', it->second.get());
  std::fflush(it->second.get());  // a reader (the soak) sees every line at once
}

void TrainSupervisor::LogActorOutput(int id, Subprocess* actor, std::chrono::milliseconds wait) {
  while (std::optional<std::string> line = actor->ReadLine(wait)) LogActorLine(id, *line);
}

void TrainSupervisor::Handle(const std::string& line, SupervisorResult* result) {
  result->last_learner_line = line;
  ++life_.lines;
  Result<learner::ProgressRecord> r = learner::ProgressRecord::FromJson(line);
  if (!r.ok()) return;
  // The learner writes "final" after its final checkpoint and policy.pb.
  if (r.value().event == "final") life_.final_written = true;
  if (on_record_(r.value())) finish_ = true;
}

bool TrainSupervisor::AfterLearnerExit(const Subprocess& learner, const StopSignal& stop,
                                       SupervisorResult* result) {
  result->learner_exit = learner.exit_code();
  result->learner_signal = learner.term_signal();
  const int sig = result->learner_signal;
  if (sig == 0) {
    result->learner_done = result->learner_exit == 0;
    return false;
  }
  const std::string died = "the learner died by " + SignalName(sig);
  if (life_.final_written) {
    // Its checkpoint and policy were complete before it died: its work is done.
    log::Warn("{} after writing its final checkpoint and policy; its run is complete", died);
    result->learner_done = true;
    return false;
  }
  if (stop.stopped()) {
    log::Error("{} before its final checkpoint, while stopping; resume with --resume", died);
    return false;
  }
  if (!run_.learner_restart_args || result->learner_restarts >= run_.max_learner_restarts) {
    log::Error("{} before its final checkpoint, after {} restart(s) of at most {}", died,
               result->learner_restarts, run_.max_learner_restarts);
    return false;
  }
  log::Warn("{} before its final checkpoint; resuming it from its checkpoint ({} of {})", died,
            result->learner_restarts + 1, run_.max_learner_restarts);
  return true;
}

Result<SupervisorResult> TrainSupervisor::Run(const StopSignal& stop) {
  auto first = Subprocess::Spawn(run_.learner_args, /*capture_stdout=*/true);
  if (!first.ok()) return first.status();
  auto learner = std::make_unique<Subprocess>(std::move(first).value());
  life_ = {};
  std::vector<std::unique_ptr<Subprocess>> actors;
  for (int a = 0; a < run_.actors; ++a) {
    auto p = StartActor(a + 1);
    if (!p.ok()) return p.status();
    actors.push_back(std::move(p).value());
  }
  SupervisorResult result;
  for (;;) {
    const bool stopping = stop.stopped() || finish_;
    // SIGTERM makes the learner evaluate, checkpoint and end. A user's stop goes out at once;
    // a promotion waits for the learner's first line (its stop handler is up by then), so a
    // learner resumed after a crash is asked again once it runs.
    if (stopping && !life_.asked_to_stop && (life_.lines > 0 || stop.stopped())) {
      result.finished_on_request = finish_ && !stop.stopped();
      learner->Signal(SIGTERM);
      life_.asked_to_stop = true;
    }
    for (size_t a = 0; a < actors.size(); ++a) {
      const int id = static_cast<int>(a) + 1;
      LogActorOutput(id, actors[a].get(), std::chrono::milliseconds(0));
      if (!stopping && actors[a]->Exited()) {
        LogActorOutput(id, actors[a].get(), std::chrono::seconds(1));
        log::Warn("actor {} died (exit {}); restarting it", id, actors[a]->Wait());
        auto p = StartActor(id);
        if (p.ok()) actors[a] = std::move(p).value();
        ++result.actor_restarts;
      }
    }
    if (std::optional<std::string> line = learner->ReadLine(std::chrono::milliseconds(200))) {
      Handle(*line, &result);
      continue;
    }
    if (!learner->at_eof()) continue;
    // The learner closes its stdout when it exits.
    learner->Wait();
    if (!AfterLearnerExit(*learner, stop, &result)) break;
    auto again = Subprocess::Spawn(run_.learner_restart_args(), /*capture_stdout=*/true);
    if (!again.ok()) return again.status();
    learner = std::make_unique<Subprocess>(std::move(again).value());
    life_ = {};
    ++result.learner_restarts;
  }
  for (auto& a : actors) a->Signal(SIGTERM);
  for (size_t a = 0; a < actors.size(); ++a) {
    // Their final status lines, then the exit.
    LogActorOutput(static_cast<int>(a) + 1, actors[a].get(), std::chrono::seconds(10));
    actors[a]->Wait();
  }
  return result;
}

}  // namespace flotilla::tools
