#include "learner/learner.h"

#include <chrono>
#include <optional>
#include <utility>

#include "common/log.h"
#include "policy/policy_file.h"

namespace flotilla::learner {

using Clock = std::chrono::steady_clock;

Learner::Learner(const sim::ScenarioConfig& scenario, const ExperimentConfig& experiment,
                 const LearnerOptions& options, ProgressLogger* progress, LearnerParts parts)
    : scenario_(scenario),
      experiment_(experiment),
      options_(options),
      progress_(progress),
      parts_(std::move(parts)),
      reporter_(
          {parts_.trainer.get(), parts_.loop.get(), parts_.replay.get(), parts_.limiter.get(),
           parts_.episodes.get(), parts_.io.batches.get(), parts_.durable.get(), &parts_.before},
          {options.run, options.incarnation, options.host, options.rank, options.world_size},
          parts_.io.publish_status, parts_.io.take_actor_status) {}

Learner::~Learner() {
  // A batch still arriving must find every part it is written into.
  parts_.io.batches.reset();
}

policy::PolicyMeta Learner::Meta() const {
  policy::PolicyMeta meta;
  meta.version = parts_.loop->version();
  meta.scenario_name = scenario_.name;
  meta.num_usvs = static_cast<uint32_t>(scenario_.num_usvs);
  meta.observation = sim::ObservationName(scenario_.observation);
  return meta;
}

Status Learner::ExportPolicy(const PolicyParams& params) {
  if (Status s = policy::SavePolicy(options_.run_dir + "/policy.pb", params, Meta()); !s.ok()) {
    return s;
  }
  const std::pair<const char*, PolicyParams> others[] = {
      {"/target_policy.pb", parts_.trainer->TargetPolicy()},
      {"/average_policy.pb", parts_.trainer->AveragePolicy()}};
  for (const auto& [file, other] : others) {
    if (other.agents.empty()) continue;
    if (Status s = policy::SavePolicy(options_.run_dir + file, other, Meta()); !s.ok()) return s;
  }
  return Status::Ok();
}

Status Learner::TakeEval(EvalResult e) {
  if (!parts_.best) return Status::Ok();
  Result<bool> kept = parts_.best->Offer(e, Meta());
  if (!kept.ok()) return kept.status();
  e.params = {};  // the records need the score only
  reporter_.SetEval(std::move(e));
  return Status::Ok();
}

Status Learner::Checkpoint(double wall_s) {
  const auto start = Clock::now();
  const bool with_replay = experiment_.learner.checkpoint_replay;
  RunCounters now;
  // Inside the pause (with a journal): the counters, the ledger, the replay table and the
  // journal switch describe the same batches.
  auto write = [&](IngestState* state) {
    now.updates = parts_.trainer->updates();
    now.policy_version = parts_.loop->version();
    now.transitions_received = reporter_.TransitionsReceived();
    now.training_s = parts_.before.training_s + wall_s;
    return parts_.checkpoints->Write({parts_.trainer.get(),
                                      with_replay ? parts_.replay.get() : nullptr,
                                      parts_.limiter.get(), &now, state});
  };
  DurableIngest& durable = *parts_.durable;
  const Status written = durable.journaling() ? parts_.io.batches->WhilePaused([&] {
    return durable.Checkpoint(parts_.trainer->updates(), parts_.io.batches->ledger(), write);
  })
                                              : write(nullptr);
  if (!written.ok()) return written;
  reporter_.SetCheckpointed(now.updates);
  if (Status s = ExportPolicy(parts_.trainer->Policy()); !s.ok()) return s;
  ProgressRecord r = reporter_.Record("checkpoint", wall_s);
  r.checkpoint_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  r.checkpoint_manifest = parts_.checkpoints->manifest_path();
  r.checkpoint_replay = with_replay;
  progress_->Write(r);
  return Status::Ok();
}

void Learner::PeriodicCheckpoint(double wall_s, int64_t* checkpointed_at) {
  // A full or read-only disk costs this checkpoint, not the run: the previous one stays
  // complete (Checkpointer::Write replaces it only once the new one is).
  const Status c = Checkpoint(wall_s);
  if (c.ok()) {
    *checkpointed_at = parts_.trainer->updates();
    return;
  }
  ProgressRecord r = reporter_.Record("checkpoint_failed", wall_s);
  r.checkpoint_error = c.message();
  r.checkpoint_kept_updates = reporter_.last_checkpoint_updates();
  progress_->Write(r);
  log::Error("checkpoint failed, training goes on: {}", c.message());
}

Status Learner::Run(const std::atomic<bool>& stop) {
  const LearnerSettings& s = experiment_.learner;
  Trainer& trainer = *parts_.trainer;
  UpdateLoop& loop = *parts_.loop;
  if (Status p = loop.PublishNow(); !p.ok()) return p;  // at start: actors never wait long
  const auto start = Clock::now();
  auto since_start = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  progress_->Write(reporter_.Record(options_.resume ? "resumed" : "start", 0));
  int64_t checkpointed_at = options_.resume ? trainer.updates() : -1;
  if (parts_.durable->journaling() && !options_.resume) {
    // From the first acknowledgement on, the run must be resumable: a checkpoint at once.
    if (Status c = Checkpoint(0); !c.ok()) return c;
    checkpointed_at = trainer.updates();
  }
  auto last_status = start, last_metrics = start, last_flip = start;
  while (true) {
    const double wall = since_start();
    // In a data-parallel group the loop stops every rank at the same update.
    if (stop || (options_.max_updates > 0 && trainer.updates() >= options_.max_updates) ||
        (options_.max_minutes > 0 && wall >= options_.max_minutes * 60)) {
      loop.RequestStop();
    }
    if (loop.stopped()) break;
    Result<bool> stepped = loop.Step(std::chrono::milliseconds(100));
    if (!stepped.ok()) return stepped.status();
    if (stepped.value()) {
      const int64_t u = trainer.updates();
      if (u % s.eval_every == 0 && parts_.evaluator) {
        PolicyParams policy = trainer.Policy();
        if (Status e = ExportPolicy(policy); !e.ok()) return e;
        parts_.evaluator->Request(std::move(policy), loop.version());
      }
      if (s.checkpoint_every > 0 && u % s.checkpoint_every == 0) {
        PeriodicCheckpoint(wall, &checkpointed_at);
      }
    }
    if (std::optional<EvalResult> e =
            parts_.evaluator ? parts_.evaluator->TakeResult() : std::nullopt) {
      if (Status t = TakeEval(std::move(*e)); !t.ok()) return t;
      progress_->Write(reporter_.Record("eval", since_start()));
    }
    const auto now = Clock::now();
    // A change of slow_down goes out at once (at most every 50 ms), or actors would pause or
    // run on for up to a second too long.
    if (reporter_.SlowDownChanged() && now - last_flip >= std::chrono::milliseconds(50)) {
      reporter_.PublishStatus();
      last_flip = now;
    }
    const bool status_due = now - last_status >= std::chrono::seconds(1);
    const bool metrics_due =
        now - last_metrics >= std::chrono::duration<double>(s.metrics_period_s);
    if (status_due || metrics_due) reporter_.ReadActorStatus();
    if (status_due) {
      reporter_.EndPeriod(now);
      last_status = now;
      reporter_.PublishStatus();
      const ProgressRecord r = reporter_.Record("status", since_start());
      progress_->Write(r);
      reporter_.ReportActorPresence(r.actors);
    }
    if (metrics_due) {
      last_metrics = now;
      parts_.metrics->Write(reporter_.Record("metrics", since_start()));
    }
  }
  if (Status p = loop.PublishNow(); !p.ok()) return p;
  if (parts_.evaluator) {
    // The final evaluation judges the final policy; an older one still running is dropped.
    if (Status t = TakeEval(parts_.evaluator->EvaluateNow(trainer.Policy(), loop.version()));
        !t.ok()) {
      return t;
    }
    const BestPolicy& best = *parts_.best;
    log::Info("best evaluated policy: version {} (success {:.3f}, USV collisions {:.3f}) in {}",
              best.version(), best.success_rate(), best.usv_collision_rate(), best.path());
  }
  const double wall = since_start();
  if (checkpointed_at != trainer.updates()) {
    if (Status c = Checkpoint(wall); !c.ok()) return c;
  }
  reporter_.ReadActorStatus();
  parts_.metrics->Write(reporter_.Record("final", wall));
  progress_->Write(reporter_.Record("final", wall));
  return Status::Ok();
}

}  // namespace flotilla::learner
