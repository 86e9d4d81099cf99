#include "tools/cli/train_supervisor.h"

#include <signal.h>

#include <chrono>

#include "common/log.h"

namespace flotilla::tools {
namespace {

std::string ActorLog(int id) { return "actor-" + std::to_string(id) + ".log"; }
std::string RankLog(int rank) { return "learner-rank-" + std::to_string(rank) + ".log"; }

}  // namespace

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

void TrainSupervisor::LogLine(const std::string& file, const std::string& line) {
  if (run_.log_dir.empty()) return;
  auto it = logs_.find(file);
  if (it == logs_.end()) {
    const std::string path = run_.log_dir + "/" + file;
    std::FILE* f = std::fopen(path.c_str(), "a");
    if (f == nullptr) {
      log::Warn("{}: cannot append the process's output; it is dropped", path);
    }
    it =
        logs_.emplace(file, std::unique_ptr<std::FILE, int (*)(std::FILE*)>(f, &std::fclose)).first;
  }
  if (it->second == nullptr) return;
  std::fputs(line.c_str(), it->second.get());
  std::fputc('\n', it->second.get());
  std::fflush(it->second.get());  // a reader (the soak) sees every line at once
}

void TrainSupervisor::LogOutput(const std::string& file, Subprocess* p,
                                std::chrono::milliseconds wait) {
  while (std::optional<std::string> line = p->ReadLine(wait)) LogLine(file, *line);
}

Result<std::unique_ptr<Subprocess>> TrainSupervisor::StartLearner(std::vector<std::string> args) {
  life_ = {};
  life_.args = std::move(args);
  std::vector<std::string> rank0 = life_.args;
  if (run_.learners > 1) rank0.insert(rank0.end(), {"--rank", "0", "--group-store", "127.0.0.1:0"});
  if (run_.learner_metrics_port > 0) {
    rank0.insert(rank0.end(), {"--metrics-port", std::to_string(run_.learner_metrics_port)});
  }
  auto p = Subprocess::Spawn(rank0, /*capture_stdout=*/true);
  if (!p.ok()) return p.status();
  return std::make_unique<Subprocess>(std::move(p).value());
}

Status TrainSupervisor::StartFollowers(int store_port) {
  life_.store_port = store_port;
  for (int r = 1; r < run_.learners; ++r) {
    std::vector<std::string> args = life_.args;
    args.insert(args.end(), {"--rank", std::to_string(r), "--group-store",
                             "127.0.0.1:" + std::to_string(store_port)});
    if (run_.learner_metrics_port > 0) {
      args.insert(args.end(),
                  {"--metrics-port", std::to_string(run_.learner_metrics_port + run_.actors + r)});
    }
    auto p = Subprocess::Spawn(args, /*capture_stdout=*/true);
    if (!p.ok()) return p.status();
    life_.followers.push_back(std::make_unique<Subprocess>(std::move(p).value()));
  }
  return Status::Ok();
}

void TrainSupervisor::TendFollowers(std::chrono::milliseconds wait) {
  for (size_t i = 0; i < life_.followers.size(); ++i) {
    Subprocess* f = life_.followers[i].get();
    const int rank = static_cast<int>(i) + 1;
    LogOutput(RankLog(rank), f, wait);
    if (f->Exited() && f->term_signal() != 0 && life_.follower_signal == 0) {
      life_.follower_signal = f->term_signal();
      log::Warn("learner rank {} died by {}; the group stops", rank, SignalName(f->term_signal()));
    }
  }
}

void TrainSupervisor::EndFollowers(std::chrono::milliseconds grace) {
  const auto deadline = std::chrono::steady_clock::now() + grace;
  for (size_t i = 0; i < life_.followers.size(); ++i) {
    Subprocess* f = life_.followers[i].get();
    while (!f->Exited() && std::chrono::steady_clock::now() < deadline) {
      LogOutput(RankLog(static_cast<int>(i) + 1), f, std::chrono::milliseconds(100));
    }
    if (!f->Exited()) f->Signal(SIGKILL);
    LogOutput(RankLog(static_cast<int>(i) + 1), f, std::chrono::milliseconds(0));
    f->Wait();
  }
  TendFollowers(std::chrono::milliseconds(0));
}

void TrainSupervisor::Handle(const std::string& line, SupervisorResult* result) {
  result->last_learner_line = line;
  ++life_.lines;
  Result<learner::ProgressRecord> r = learner::ProgressRecord::FromJson(line);
  if (!r.ok()) return;
  if (r.value().event == "group") {
    // Rank 0's store is up: the other ranks can join it now.
    result->group_store_port = r.value().group_store_port;
    if (life_.followers.empty()) {
      if (Status s = StartFollowers(r.value().group_store_port); !s.ok()) {
        log::Error("cannot start the other learner ranks: {}", s.message());
      }
    }
    return;
  }
  // The learner writes "final" after its final checkpoint and policy.pb.
  if (r.value().event == "final") life_.final_written = true;
  if (on_record_(r.value())) finish_ = true;
}

bool TrainSupervisor::AfterLearnerExit(const Subprocess& learner, const StopSignal& stop,
                                       SupervisorResult* result) {
  result->learner_exit = learner.exit_code();
  result->learner_signal = learner.term_signal();
  // In a group, a rank killed by a signal makes rank 0 fail on its next all-reduce: the
  // group died by that signal.
  const int sig = result->learner_signal != 0 ? result->learner_signal : life_.follower_signal;
  if (sig == 0) {
    result->learner_done = result->learner_exit == 0;
    return false;
  }
  const std::string died = result->learner_signal != 0
                               ? "the learner died by " + SignalName(sig)
                               : "a learner rank died by " + SignalName(sig);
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
  log::Warn("{} before its final checkpoint; resuming {} ({} of {})", died,
            run_.learners > 1 ? "every rank from its checkpoint" : "it from its checkpoint",
            result->learner_restarts + 1, run_.max_learner_restarts);
  return true;
}

Result<SupervisorResult> TrainSupervisor::Run(const StopSignal& stop) {
  auto first = StartLearner(run_.learner_args);
  if (!first.ok()) return first.status();
  std::unique_ptr<Subprocess> learner = std::move(first).value();
  std::vector<std::unique_ptr<Subprocess>> actors;
  for (int a = 0; a < run_.actors; ++a) {
    auto p = StartActor(a + 1);
    if (!p.ok()) return p.status();
    actors.push_back(std::move(p).value());
  }
  SupervisorResult result;
  for (;;) {
    const bool stopping = stop.stopped() || finish_;
    // SIGTERM makes the learner evaluate, checkpoint and end (in a group, rank 0's stop
    // stops every rank at the same update). A user's stop goes out at once; a promotion
    // waits for the learner's first line (its stop handler is up by then), so a learner
    // resumed after a crash is asked again once it runs.
    if (stopping && !life_.asked_to_stop && (life_.lines > 0 || stop.stopped())) {
      result.finished_on_request = finish_ && !stop.stopped();
      learner->Signal(SIGTERM);
      life_.asked_to_stop = true;
    }
    for (size_t a = 0; a < actors.size(); ++a) {
      const int id = static_cast<int>(a) + 1;
      LogOutput(ActorLog(id), actors[a].get(), std::chrono::milliseconds(0));
      if (!stopping && actors[a]->Exited()) {
        LogOutput(ActorLog(id), actors[a].get(), std::chrono::seconds(1));
        log::Warn("actor {} died (exit {}); restarting it", id, actors[a]->Wait());
        auto p = StartActor(id);
        if (p.ok()) actors[a] = std::move(p).value();
        ++result.actor_restarts;
      }
    }
    TendFollowers(std::chrono::milliseconds(0));
    if (std::optional<std::string> line = learner->ReadLine(std::chrono::milliseconds(200))) {
      Handle(*line, &result);
      continue;
    }
    if (!learner->at_eof()) continue;
    // The learner closes its stdout when it exits.
    learner->Wait();
    EndFollowers(std::chrono::seconds(30));
    if (!AfterLearnerExit(*learner, stop, &result)) break;
    auto again = StartLearner(run_.learner_restart_args());
    if (!again.ok()) return again.status();
    learner = std::move(again).value();
    ++result.learner_restarts;
  }
  for (auto& a : actors) a->Signal(SIGTERM);
  for (size_t a = 0; a < actors.size(); ++a) {
    // Their final status lines, then the exit.
    LogOutput(ActorLog(static_cast<int>(a) + 1), actors[a].get(), std::chrono::seconds(10));
    actors[a]->Wait();
  }
  return result;
}

}  // namespace flotilla::tools
