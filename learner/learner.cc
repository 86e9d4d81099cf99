#include "learner/learner.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "common/log.h"
#include "learner/compute_threads.h"
#include "learner/on_policy_loop.h"
#include "learner/reinforce_trainer.h"
#include "learner/shared_maddpg_trainer.h"
#include "policy/policy_file.h"
#include "sim/env_spec.h"

namespace flotilla::learner {

using Clock = std::chrono::steady_clock;

Learner::Learner(const sim::ScenarioConfig& scenario, const ExperimentConfig& experiment,
                 const LearnerOptions& options, ProgressLogger* progress)
    : scenario_(scenario), experiment_(experiment), options_(options), progress_(progress) {}

Learner::~Learner() {
  // Members go in reverse order; a batch still arriving must find them all.
  ingest_.reset();
}

Result<std::unique_ptr<Learner>> Learner::Create(const dds::Domain& domain,
                                                 const sim::ScenarioConfig& scenario,
                                                 const ExperimentConfig& experiment,
                                                 const LearnerOptions& options,
                                                 ProgressLogger* progress,
                                                 const sim::ScenarioConfig* validation) {
  std::unique_ptr<Learner> l(new Learner(scenario, experiment, options, progress));
  const LearnerSettings& s = experiment.learner;
  const bool on_policy = s.trainer.algorithm == TrainerSettings::Algorithm::kReinforce;
  if (!on_policy) {  // REINFORCE has no rate limiter
    if (Status v = RateLimiter::Validate(s.limiter, s.trainer.batch_size); !v.ok()) {
      return v.Prefixed("learner.");
    }
  }
  if (options.resume && !options.init_from.empty()) {
    return Status::BadInput(
        "--resume and --init-from exclude each other: a resumed run keeps its own networks");
  }
  ConfigureComputeThreads(1);  // per op; learner.threads workers split each batch
  if (mkdir(options.run_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    return Status::Io(options.run_dir + ": cannot create run directory: " + std::strerror(errno));
  }
  const EnvSpec spec = sim::MakeEnvSpec(scenario);
  if ((spec.num_agents != scenario.num_usvs || !scenario.mix.empty()) && !s.trainer.shared) {
    return Status::BadInput("scenario '" + scenario.name +
                            "' pads or mixes fleets (agent_slots, mix_scenario_files): only a "
                            "shared actor acts for any K; set policy { shared: true }");
  }
  const EntityLayout entities = sim::MakeEntityLayout(scenario);
  if (s.trainer.attention > 0 && entities.empty()) {
    return Status::BadInput("policy.attention needs a SLOTS observation; scenario '" +
                            scenario.name + "' has " + sim::ObservationName(scenario.observation));
  }
  ReplayTrainer* maddpg = nullptr;
  ReinforceTrainer* reinforce = nullptr;
  if (on_policy) {
    l->episodes_ = std::make_unique<EpisodeAssembler>(spec, s.trainer.gamma);
    auto t = std::make_unique<ReinforceTrainer>(s.trainer, spec);
    reinforce = t.get();
    l->trainer_ = std::move(t);
  } else {
    l->replay_ = std::make_unique<ReplayTable>(spec, s.replay_capacity, s.seed);
    l->limiter_ = std::make_unique<RateLimiter>(s.limiter, s.trainer.batch_size);
    std::unique_ptr<ReplayTrainer> t;
    if (s.trainer.shared) {
      t = std::make_unique<SharedMaddpgTrainer>(s.trainer, spec, entities);
    } else {
      t = std::make_unique<MaddpgTrainer>(s.trainer, spec);
    }
    maddpg = t.get();
    l->trainer_ = std::move(t);
  }
  l->checkpoints_ =
      std::make_unique<Checkpointer>(options.run_dir + "/checkpoint", experiment, scenario);
  if (Status st = l->StartFrom(); !st.ok()) return st;
  dds::SequenceTracker ledger(l->ingest_state_.ledger);
  if (l->journaling()) {
    const std::string dir = options.run_dir + "/checkpoint";
    if (mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
      return Status::Io(dir + ": cannot create checkpoint folder: " + std::strerror(errno));
    }
    if (options.resume) {
      if (Status st = l->ReplayJournal(&ledger); !st.ok()) return st;
    } else {
      // Until the first checkpoint (at the start of Run) names a journal of its own.
      l->ingest_state_.journal = "journal-start.bin";
      std::remove((dir + "/" + l->ingest_state_.journal).c_str());
    }
    auto journal = IngestJournal::Open(dir + "/" + l->ingest_state_.journal, spec);
    if (!journal.ok()) return journal.status();
    l->journal_ = std::move(journal).value();
  }

  auto weights = dds::WeightsPublisher::Create(domain, options.run, options.incarnation);
  if (!weights.ok()) return weights.status();
  l->weights_ = std::move(weights).value();
  dds::WeightsPublisher* publisher = l->weights_.get();
  PublishPolicy publish = [publisher](const PolicyParams& p, uint64_t version) {
    return publisher->Publish(p, version);
  };
  if (on_policy) {
    l->loop_ =
        std::make_unique<OnPolicyLoop>(l->episodes_.get(), reinforce, publish,
                                       s.trainer.episodes_per_update, l->before_.policy_version);
  } else {
    l->loop_ = std::make_unique<TrainingLoop>(
        TrainingLoop::Parts{l->replay_.get(), l->limiter_.get(), maddpg, publish}, s.publish_every,
        l->before_.policy_version);
  }
  l->evaluator_ = std::make_unique<Evaluator>(validation != nullptr ? *validation : scenario,
                                              s.eval_episodes, s.eval_seed);
  auto best = BestPolicy::Open(options.run_dir + "/best_policy.pb", options.resume);
  if (!best.ok()) return best.status();
  l->best_ = std::move(best).value();
  auto metrics = CsvLogger::Open(options.run_dir + "/metrics.csv", options.resume);
  if (!metrics.ok()) return metrics.status();
  l->metrics_ = std::move(metrics).value();
  auto status = dds::LearnerStatusWriter::Create(domain, options.run);
  if (!status.ok()) return status.status();
  l->status_writer_ = std::move(status).value();
  auto actor_status = dds::ActorStatusReader::Open(domain, options.run);
  if (!actor_status.ok()) return actor_status.status();
  l->actor_status_ = std::move(actor_status).value();
  EpisodeAssembler* episodes = l->episodes_.get();
  Learner* self = l.get();
  auto ingest = dds::TransitionIngest::Start(
      domain, options.run, spec,
      [self, episodes](const flotilla_msg_TransitionBatch& b) {
        if (episodes != nullptr) {
          episodes->Insert({b.obs._buffer, b.actions._buffer, b.rewards._buffer, b.terminal._buffer,
                            b.truncated._buffer, static_cast<int>(b.count), b.policy_version,
                            b.actor_id, b.sequence_number, b.num_envs, b.first_env});
          return;
        }
        // Journaled before the ledger entry: an acknowledged batch is always in the journal.
        // The checkpoint swaps journal_ only while the ingest is paused.
        if (self->journal_ && !self->journal_failed_) {
          if (Status s = self->journal_->Append(b); !s.ok()) {
            self->journal_failed_ = true;
            log::Error("{}; acknowledgements stop, the actors keep their batches", s.message());
          }
        }
        self->InsertIntoReplay(b);
      },
      std::move(ledger));
  if (!ingest.ok()) return ingest.status();
  l->ingest_ = std::move(ingest).value();
  return l;
}

// A fresh run, a warm start (--init-from) or a resumed one (--resume).
Status Learner::StartFrom() {
  if (!options_.init_from.empty()) {
    Result<std::string> file = Checkpointer::TrainerFile(options_.init_from + "/checkpoint");
    if (!file.ok()) return file.status();
    if (Status s = trainer_->Load(file.value(), /*weights_only=*/true); !s.ok()) return s;
    log::Info("starting from the networks in {}", file.value());
  }
  if (!options_.resume) {
    if (checkpoints_->Exists()) {
      return Status::BadInput(options_.run_dir + " already holds a checkpoint (" +
                              checkpoints_->manifest_path() +
                              "): pass --resume to continue that run, or choose another --run-dir");
    }
    return Status::Ok();
  }
  Result<bool> restored = checkpoints_->Restore(
      {trainer_.get(), replay_.get(), limiter_.get(), &before_, &ingest_state_});
  if (!restored.ok()) return restored.status();
  if (trainer_->updates() != before_.updates) {
    return Status::BadInput(checkpoints_->manifest_path() + ": the trainer file holds " +
                            std::to_string(trainer_->updates()) + " updates, the manifest says " +
                            std::to_string(before_.updates));
  }
  return Status::Ok();
}

void Learner::InsertIntoReplay(const flotilla_msg_TransitionBatch& b) {
  replay_->Insert({b.obs._buffer, b.actions._buffer, b.rewards._buffer,
                   dds::NextObservations(b, &next_obs_scratch_), b.terminal._buffer,
                   static_cast<int>(b.count), b.policy_version, b.actor_id});
  limiter_->Inserted(b.count);
}

Status Learner::ReplayJournal(dds::SequenceTracker* ledger) {
  // A checkpoint of a build before journals names none: journal from here on, under a name
  // that a resume from the same checkpoint reads again.
  if (ingest_state_.journal.empty()) ingest_state_.journal = "journal-resumed.bin";
  const std::string& name = ingest_state_.journal;
  if (name.find('/') != std::string::npos) {
    return Status::BadInput(checkpoints_->manifest_path() + ": journal '" + name +
                            "' is not a file name in the checkpoint folder (corrupt manifest?)");
  }
  const auto now = Clock::now();
  Result<JournalReplay> r = IngestJournal::Replay(
      options_.run_dir + "/checkpoint/" + name, options_.run, sim::MakeEnvSpec(scenario_),
      [&](const flotilla_msg_TransitionBatch& b) {
        if (!ledger->Wanted(b.actor_id, b.actor_incarnation, b.sequence_number)) return;
        InsertIntoReplay(b);
        ledger->Observe(b.actor_id, b.actor_incarnation, b.sequence_number, b.unacked_from, b.count,
                        b.policy_version, now);
        before_.transitions_received += b.count;
      });
  if (!r.ok()) return r.status();
  log::Info("journal {}: {} batches ({} transitions) since the checkpoint replayed{}", name,
            r.value().batches, r.value().transitions,
            r.value().torn_bytes > 0
                ? " (a torn tail of " + std::to_string(r.value().torn_bytes) + " bytes cut off)"
                : std::string());
  return Status::Ok();
}

uint64_t Learner::TransitionsReceived() const {
  return before_.transitions_received + ingest_->counters().transitions;
}

policy::PolicyMeta Learner::Meta() const {
  policy::PolicyMeta meta;
  meta.version = loop_->version();
  meta.scenario_name = scenario_.name;
  meta.num_usvs = static_cast<uint32_t>(scenario_.num_usvs);
  meta.observation = sim::ObservationName(scenario_.observation);
  return meta;
}

Status Learner::ExportPolicy(const PolicyParams& params) {
  if (Status s = policy::SavePolicy(options_.run_dir + "/policy.pb", params, Meta()); !s.ok()) {
    return s;
  }
  const PolicyParams target = trainer_->TargetPolicy();
  if (target.agents.empty()) return Status::Ok();
  return policy::SavePolicy(options_.run_dir + "/target_policy.pb", target, Meta());
}

Status Learner::TakeEval(EvalResult e) {
  Result<bool> kept = best_->Offer(e, Meta());
  if (!kept.ok()) return kept.status();
  e.params = {};  // the records need the score only
  last_eval_ = std::move(e);
  return Status::Ok();
}

Status Learner::Checkpoint(double wall_s) {
  if (!journaling()) return WriteCheckpoint(wall_s);
  // The ledger, the replay table and the journal switch must describe the same batches.
  return ingest_->WhilePaused([&] { return WriteCheckpoint(wall_s); });
}

Status Learner::WriteCheckpoint(double wall_s) {
  const auto start = Clock::now();
  std::unique_ptr<IngestJournal> next;
  IngestState state;
  if (journaling()) {
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                        std::chrono::system_clock::now().time_since_epoch())
                        .count();
    state.journal =
        "journal-" + std::to_string(trainer_->updates()) + "-" + std::to_string(ms) + ".bin";
    state.ledger = ingest_->ledger();
    auto j = IngestJournal::Open(options_.run_dir + "/checkpoint/" + state.journal,
                                 sim::MakeEnvSpec(scenario_));
    if (!j.ok()) return j.status();
    next = std::move(j).value();
  }
  RunCounters now;
  now.updates = trainer_->updates();
  now.policy_version = loop_->version();
  now.transitions_received = TransitionsReceived();
  now.training_s = before_.training_s + wall_s;
  const bool with_replay = experiment_.learner.checkpoint_replay;
  const CheckpointParts parts{trainer_.get(), with_replay ? replay_.get() : nullptr, limiter_.get(),
                              &now, next ? &state : nullptr};
  if (Status s = checkpoints_->Write(parts); !s.ok()) {
    if (next) std::remove(next->path().c_str());  // the old journal goes on
    return s;
  }
  if (next) {
    journal_ = std::move(next);
    ingest_state_ = std::move(state);
    journal_failed_ = false;  // the new checkpoint holds everything the failed journal missed
  }
  last_checkpoint_updates_ = now.updates;
  if (Status s = ExportPolicy(trainer_->Policy()); !s.ok()) return s;
  ProgressRecord r = Record("checkpoint", wall_s);
  r.checkpoint_seconds = std::chrono::duration<double>(Clock::now() - start).count();
  r.checkpoint_manifest = checkpoints_->manifest_path();
  r.checkpoint_replay = with_replay;
  progress_->Write(r);
  return Status::Ok();
}

void Learner::ReadActorStatus() {
  actor_status_->TakeAll([this](const flotilla_msg_ActorStatus& st) {
    actor_figures_[st.actor_id] = {st.mean_return, st.success_rate, st.collision_rate, st.episodes,
                                   st.critical_area_episodes};
  });
}

void Learner::ReportActorPresence(const std::vector<ProgressRecord::ActorIngest>& actors) {
  for (const ProgressRecord::ActorIngest& a : actors) {
    auto [it, first] = actor_alive_.emplace(a.actor_id, a.alive);
    if (first) {
      log::Info("actor {}: data arriving", a.actor_id);
    } else if (it->second != a.alive) {
      if (a.alive) {
        log::Info("actor {}: back, data arriving again", a.actor_id);
      } else {
        log::Info("actor {}: gone (DDS liveliness lost); training on with the others", a.actor_id);
      }
    }
    it->second = a.alive;
  }
}

ProgressRecord Learner::Record(const std::string& event, double wall_s) const {
  const dds::IngestCounters c = ingest_->counters();
  const UpdateStats& s = loop_->last_stats();
  ProgressRecord r;
  r.event = event;
  r.incarnation = options_.incarnation;
  r.wall_s = before_.training_s + wall_s;
  r.updates = trainer_->updates();
  r.policy_version = loop_->version();
  r.transitions = TransitionsReceived();
  r.transitions_per_s = transitions_per_s_;
  r.updates_per_s = updates_per_s_;
  r.replay_size = replay_ ? replay_->size() : 0;
  r.actors_alive = c.actors_alive;
  r.actors_gone = c.actors_gone;
  r.ingest_latency = c.latency;
  for (const dds::ActorRecord& a : ingest_->actors()) {
    r.actors.push_back({a.actor_id, a.transitions, a.batches, a.next_sequence, a.gaps, a.alive});
  }
  r.slow_down = limiter_ && limiter_->InsertsAhead();
  if (episodes_) {
    const AssemblerCounts a = episodes_->counts();
    r.discarded = a.stale + a.partial;
  }
  r.gaps = c.gaps;
  r.rejected = c.total_rejected();
  r.duplicates = c.duplicates;
  r.lag_mean = s.lag_mean;
  r.lag_max = s.lag_max;
  r.critic_loss = s.critic_loss;
  r.actor_loss = s.actor_loss;
  if (!actor_figures_.empty()) {
    double ret = 0, success = 0, collision = 0;
    for (const auto& [id, f] : actor_figures_) {
      ret += f.mean_return;
      success += f.success_rate;
      collision += f.collision_rate;
      r.actor_episodes += f.episodes;
      r.actor_critical_area_episodes += f.critical_area_episodes;
    }
    const double n = static_cast<double>(actor_figures_.size());
    r.actor_mean_return = ret / n;
    r.actor_success_rate = success / n;
    r.actor_collision_rate = collision / n;
  }
  if (last_eval_) {
    r.eval_success_rate = last_eval_->summary.success_rate;
    r.eval_usv_collision_rate = last_eval_->summary.usv_collision_rate;
    r.eval_obstacle_collision_rate = last_eval_->summary.obstacle_collision_rate;
    r.eval_critical_area_rate = last_eval_->summary.obstacle_critical_rate;
    r.eval_mean_return = last_eval_->summary.mean_return;
  }
  return r;
}

void Learner::PublishStatus() {
  const dds::IngestCounters c = ingest_->counters();
  flotilla_msg_LearnerStatus st;
  std::memset(&st, 0, sizeof(st));
  st.run = const_cast<char*>(options_.run.c_str());
  st.incarnation = options_.incarnation;
  st.host = const_cast<char*>(options_.host.c_str());
  st.pid = static_cast<int32_t>(getpid());
  st.updates = static_cast<uint64_t>(trainer_->updates());
  st.policy_version = loop_->version();
  st.transitions_received = TransitionsReceived();
  st.transitions_per_s = transitions_per_s_;
  st.updates_per_s = updates_per_s_;
  st.replay_size = replay_ ? static_cast<uint64_t>(replay_->size()) : 0;
  st.rejected = c.total_rejected();
  st.gaps = c.gaps;
  st.slow_down = limiter_ && limiter_->InsertsAhead();
  slow_down_sent_ = st.slow_down;
  if (limiter_ && limiter_->inserted() > 0) {
    st.samples_per_insert =
        static_cast<double>(limiter_->sampled()) / static_cast<double>(limiter_->inserted());
  }
  st.actors_alive = static_cast<uint32_t>(c.actors_alive);
  st.actors_gone = static_cast<uint32_t>(c.actors_gone);
  st.eval_success_rate = last_eval_ ? last_eval_->summary.success_rate : -1;
  st.last_checkpoint_updates = static_cast<uint64_t>(last_checkpoint_updates_);
  // What the learner holds of each actor life: journaled (or, without a journal, received).
  std::vector<flotilla_msg_IngestAck> acks;
  if (!journal_failed_) {
    for (const dds::ActorRecord& a : ingest_->actors()) {
      if (a.alive) acks.push_back({a.actor_id, a.incarnation, a.contiguous()});
    }
  }
  st.acks._buffer = acks.data();
  st.acks._length = st.acks._maximum = static_cast<uint32_t>(acks.size());
  // Best effort: a lost status sample is harmless, the next one follows in a second.
  status_writer_->Publish(st);
}

Status Learner::Run(const std::atomic<bool>& stop) {
  const LearnerSettings& s = experiment_.learner;
  if (Status p = loop_->PublishNow(); !p.ok()) return p;  // at start: actors never wait long
  const auto start = Clock::now();
  auto since_start = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  progress_->Write(Record(options_.resume ? "resumed" : "start", 0));
  int64_t checkpointed_at = options_.resume ? trainer_->updates() : -1;
  if (journaling() && !options_.resume) {
    // From the first acknowledgement on, the run must be resumable: a checkpoint at once.
    if (Status c = Checkpoint(0); !c.ok()) return c;
    checkpointed_at = trainer_->updates();
  }
  auto last_status = start, last_metrics = start, last_flip = start;
  int64_t updates_at_status = trainer_->updates();
  uint64_t transitions_at_status = 0;
  while (!stop) {
    const double wall = since_start();
    if (options_.max_updates > 0 && trainer_->updates() >= options_.max_updates) break;
    if (options_.max_minutes > 0 && wall >= options_.max_minutes * 60) break;
    Result<bool> stepped = loop_->Step(std::chrono::milliseconds(100));
    if (!stepped.ok()) return stepped.status();
    if (stepped.value()) {
      const int64_t u = trainer_->updates();
      if (u % s.eval_every == 0) {
        PolicyParams policy = trainer_->Policy();
        if (Status e = ExportPolicy(policy); !e.ok()) return e;
        evaluator_->Request(std::move(policy), loop_->version());
      }
      if (s.checkpoint_every > 0 && u % s.checkpoint_every == 0) {
        // A full or read-only disk costs this checkpoint, not the run: the previous one
        // stays complete (Checkpointer::Write replaces it only once the new one is).
        if (Status c = Checkpoint(wall); c.ok()) {
          checkpointed_at = u;
        } else {
          ProgressRecord r = Record("checkpoint_failed", wall);
          r.checkpoint_error = c.message();
          r.checkpoint_kept_updates = last_checkpoint_updates_;
          progress_->Write(r);
          log::Error("checkpoint failed, training goes on: {}", c.message());
        }
      }
    }
    if (std::optional<EvalResult> e = evaluator_->TakeResult()) {
      if (Status t = TakeEval(std::move(*e)); !t.ok()) return t;
      progress_->Write(Record("eval", since_start()));
    }
    const auto now = Clock::now();
    // A change of slow_down goes out at once (at most every 50 ms), or actors would pause or
    // run on for up to a second too long.
    if (limiter_ && limiter_->InsertsAhead() != slow_down_sent_ &&
        now - last_flip >= std::chrono::milliseconds(50)) {
      PublishStatus();
      last_flip = now;
    }
    const bool status_due = now - last_status >= std::chrono::seconds(1);
    const bool metrics_due =
        now - last_metrics >= std::chrono::duration<double>(s.metrics_period_s);
    if (status_due || metrics_due) ReadActorStatus();
    if (status_due) {
      const double dt = std::chrono::duration<double>(now - last_status).count();
      const uint64_t transitions = ingest_->counters().transitions;
      updates_per_s_ = (trainer_->updates() - updates_at_status) / dt;
      transitions_per_s_ = (transitions - transitions_at_status) / dt;
      updates_at_status = trainer_->updates();
      transitions_at_status = transitions;
      last_status = now;
      PublishStatus();
      const ProgressRecord r = Record("status", since_start());
      progress_->Write(r);
      ReportActorPresence(r.actors);
    }
    if (metrics_due) {
      last_metrics = now;
      metrics_->Write(Record("metrics", since_start()));
    }
  }
  if (Status p = loop_->PublishNow(); !p.ok()) return p;
  // The final evaluation judges the final policy; an older one still running is dropped.
  if (Status t = TakeEval(evaluator_->EvaluateNow(trainer_->Policy(), loop_->version())); !t.ok()) {
    return t;
  }
  log::Info("best evaluated policy: version {} (success {:.3f}, USV collisions {:.3f}) in {}",
            best_->version(), best_->success_rate(), best_->usv_collision_rate(), best_->path());
  const double wall = since_start();
  if (checkpointed_at != trainer_->updates()) {
    if (Status c = Checkpoint(wall); !c.ok()) return c;
  }
  ReadActorStatus();
  metrics_->Write(Record("final", wall));
  progress_->Write(Record("final", wall));
  return Status::Ok();
}

}  // namespace flotilla::learner
