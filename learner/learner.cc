#include "learner/learner.h"

#include <sys/stat.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>

#include "actor/policy_controller.h"
#include "common/json_line.h"
#include "common/policy_file.h"
#include "learner/compute_threads.h"
#include "sim/evaluate.h"
#include "sim/observation.h"

namespace flotilla::learner {

using Clock = std::chrono::steady_clock;

Learner::Learner(const sim::ScenarioConfig& scenario, const ExperimentConfig& experiment,
                 const LearnerOptions& options)
    : scenario_(scenario), experiment_(experiment), options_(options) {}

Result<std::unique_ptr<Learner>> Learner::Create(const dds::Domain& domain,
                                                 const sim::ScenarioConfig& scenario,
                                                 const ExperimentConfig& experiment,
                                                 const LearnerOptions& options) {
  std::unique_ptr<Learner> l(new Learner(scenario, experiment, options));
  const LearnerSettings& s = experiment.learner;
  const RateLimiter::Options limits{s.samples_per_insert, s.min_size_to_sample, s.error_buffer};
  if (Status v = RateLimiter::Validate(limits, s.batch_size); !v.ok()) {
    return Status::Error("learner." + v.message());
  }
  ConfigureComputeThreads(1);  // per op; learner.threads workers update agents in parallel
  if (mkdir(options.run_dir.c_str(), 0755) != 0 && errno != EEXIST) {
    return Status::Error(options.run_dir +
                         ": cannot create run directory: " + std::strerror(errno));
  }
  l->shape_ = {scenario.num_usvs, sim::ObservationWriter::Dim(scenario), sim::Env::kActionDim};
  l->replay_ = std::make_unique<ReplayTable>(l->shape_, s.replay_capacity, s.seed);
  l->limiter_ = std::make_unique<RateLimiter>(limits, s.batch_size);
  TrainerConfig t;
  t.centralised = s.centralised;
  t.gamma = s.gamma;
  t.tau = s.tau;
  t.actor_lr = s.actor_lr;
  t.critic_lr = s.critic_lr;
  t.grad_clip = s.grad_clip;
  t.action_l2 = s.action_l2;
  t.batch_size = s.batch_size;
  t.threads = s.threads;
  t.actor_hidden.assign(experiment.hidden.begin(), experiment.hidden.end());
  t.critic_hidden = s.critic_hidden;
  l->trainer_ = std::make_unique<MaddpgTrainer>(t, l->shape_, s.seed);
  l->checkpoints_ =
      std::make_unique<Checkpointer>(options.run_dir + "/checkpoint", experiment, scenario);
  if (options.resume && !options.init_from.empty()) {
    return Status::Error(
        "--resume and --init-from exclude each other: a resumed run keeps its "
        "own networks");
  }
  if (!options.init_from.empty()) {
    Result<std::string> file = Checkpointer::TrainerFile(options.init_from + "/checkpoint");
    if (!file.ok()) return file.status();
    if (Status s = l->trainer_->Load(file.value(), /*weights_only=*/true); !s.ok()) return s;
    std::cerr << "flotilla-learner: starting from the networks in " << file.value() << "\n";
  }
  if (options.resume) {
    if (Status r = l->Resume(t); !r.ok()) return r;
  } else if (l->checkpoints_->Exists()) {
    return Status::Error(options.run_dir + " already holds a checkpoint (" +
                         l->checkpoints_->manifest_path() +
                         "): pass --resume to continue that run, or choose another --run-dir");
  }
  auto weights = WeightsPublisher::Create(domain, options.run);
  if (!weights.ok()) return weights.status();
  l->weights_ = std::move(weights).value();
  auto status = dds::OpenWriter(domain, options.run, &flotilla_msg_LearnerStatus_desc,
                                dds::kLearnerStatusTopic, dds::StatusQos());
  if (!status.ok()) return status.status();
  l->status_writer_ = std::move(status).value();
  auto actor_status = dds::OpenReader(domain, options.run, &flotilla_msg_ActorStatus_desc,
                                      dds::kActorStatusTopic, dds::StatusQos());
  if (!actor_status.ok()) return actor_status.status();
  l->actor_status_reader_ = std::move(actor_status).value();
  // A resumed run goes on appending to its metrics file.
  l->metrics_.open(options.run_dir + "/metrics.csv",
                   options.resume ? std::ios::app : std::ios::out);
  if (!l->metrics_) return Status::Error(options.run_dir + "/metrics.csv: cannot create");
  if (!options.resume)
    l->metrics_ << "wall_s,env_transitions,updates,transitions_per_s,updates_per_s,replay_size,"
                   "lag_mean,lag_max,critic_loss,actor_loss,actor_mean_return,"
                   "actor_success_rate,actor_collision_rate,eval_success_rate,"
                   "eval_usv_collision_rate,eval_mean_return\n";
  Learner* self = l.get();
  const TransitionShape tshape{static_cast<uint32_t>(l->shape_.num_agents),
                               static_cast<uint32_t>(l->shape_.obs_dim),
                               static_cast<uint32_t>(l->shape_.action_dim)};
  auto ingest = TransitionIngest::Start(
      domain, options.run, tshape, [self](const flotilla_msg_TransitionBatch& b) {
        self->replay_->Insert({b.obs._buffer, b.actions._buffer, b.rewards._buffer,
                               b.next_obs._buffer, b.terminal._buffer, static_cast<int>(b.count),
                               b.policy_version, b.actor_id});
        self->limiter_->Inserted(b.count);
      });
  if (!ingest.ok()) return ingest.status();
  l->ingest_ = std::move(ingest).value();
  return l;
}

Status Learner::Resume(const TrainerConfig& t) {
  auto restored = checkpoints_->Restore(t, shape_);
  if (!restored.ok()) return restored.status();
  RestoredState& r = restored.value();
  trainer_ = std::move(r.trainer);
  // Without a saved table the limiter starts over: the table must refill before training.
  if (r.replay != nullptr) {
    replay_ = std::move(r.replay);
    limiter_->Restore(r.counters.limiter_inserted, r.counters.limiter_sampled);
  }
  version_ = r.counters.policy_version;
  transitions_before_ = r.counters.transitions_received;
  training_s_before_ = r.counters.training_s;
  return Status::Ok();
}

uint64_t Learner::TransitionsReceived() const {
  return transitions_before_ + ingest_->counters().transitions;
}

Status Learner::Checkpoint(double wall_s) {
  const auto start = Clock::now();
  const CheckpointCounters c{trainer_->updates(),   version_,
                             limiter_->inserted(),  limiter_->sampled(),
                             TransitionsReceived(), training_s_before_ + wall_s};
  if (Status s = checkpoints_->Write(
          *trainer_, experiment_.learner.checkpoint_replay ? replay_.get() : nullptr, c);
      !s.ok()) {
    return s;
  }
  if (Status s = ExportPolicy(); !s.ok()) return s;
  const double took = std::chrono::duration<double>(Clock::now() - start).count();
  if (options_.json) {
    JsonLine j;
    j.Add("event", "checkpoint")
        .Add("updates", static_cast<int64_t>(c.updates))
        .Add("policy_version", static_cast<int64_t>(c.policy_version))
        .Add("seconds", took)
        .Add("manifest", checkpoints_->manifest_path());
    std::cout << j.str() << std::endl;
  } else {
    std::printf("[checkpoint] %lld updates, replay %s, in %.2fs: %s\n",
                static_cast<long long>(c.updates),
                experiment_.learner.checkpoint_replay ? std::to_string(replay_->size()).c_str()
                                                      : "not saved",
                took, checkpoints_->manifest_path().c_str());
    std::fflush(stdout);
  }
  return Status::Ok();
}

Status Learner::Publish() { return weights_->Publish(trainer_->Policy(), version_); }

Status Learner::ExportPolicy() {
  PolicyMeta meta;
  meta.version = version_;
  meta.scenario_name = scenario_.name;
  meta.num_usvs = static_cast<uint32_t>(scenario_.num_usvs);
  meta.observation = scenario_.observation == sim::ScenarioConfig::Observation::kLocal   ? "LOCAL"
                     : scenario_.observation == sim::ScenarioConfig::Observation::kPaper ? "PAPER"
                                                                                         : "MPE";
  return SavePolicy(options_.run_dir + "/policy.pb", trainer_->Policy(), meta);
}

Learner::Eval Learner::Evaluate() {
  actor::PolicyController controller(
      std::make_unique<actor::PolicyRuntime>(trainer_->Policy(), version_, 1));
  const sim::EvalSummary s = sim::Evaluate(scenario_, controller, experiment_.learner.eval_episodes,
                                           experiment_.learner.eval_seed);
  return {s.success_rate, s.usv_collision_rate, s.mean_return};
}

Learner::ActorFigures Learner::ReadActorStatus() {
  dds::TakeEach<flotilla_msg_ActorStatus>(
      actor_status_reader_, [this](const flotilla_msg_ActorStatus& st) {
        actor_figures_[st.actor_id] = {st.mean_return, st.success_rate, st.collision_rate, 1};
      });
  ActorFigures avg;
  for (const auto& [id, f] : actor_figures_) {
    avg.mean_return += f.mean_return;
    avg.success_rate += f.success_rate;
    avg.collision_rate += f.collision_rate;
    ++avg.actors;
  }
  if (avg.actors > 0) {
    avg.mean_return /= avg.actors;
    avg.success_rate /= avg.actors;
    avg.collision_rate /= avg.actors;
  }
  return avg;
}

void Learner::WriteMetrics(double wall_s, double updates_per_s, double transitions_per_s,
                           const UpdateStats& s, const Eval& e) {
  const ActorFigures a = ReadActorStatus();
  char actors[128] = ",,";
  if (a.actors > 0) {
    std::snprintf(actors, sizeof(actors), "%.4g,%.4g,%.4g", a.mean_return, a.success_rate,
                  a.collision_rate);
  }
  char row[640];
  std::snprintf(row, sizeof(row), "%.1f,%llu,%lld,%.0f,%.2f,%lld,%.2f,%llu,%.5g,%.5g,%s,%s,%s,%s\n",
                training_s_before_ + wall_s, static_cast<unsigned long long>(TransitionsReceived()),
                static_cast<long long>(trainer_->updates()), transitions_per_s, updates_per_s,
                static_cast<long long>(replay_->size()), s.lag_mean,
                static_cast<unsigned long long>(s.lag_max), s.critic_loss, s.actor_loss, actors,
                e.success_rate < 0 ? "" : std::to_string(e.success_rate).c_str(),
                e.usv_collision_rate < 0 ? "" : std::to_string(e.usv_collision_rate).c_str(),
                e.success_rate < 0 ? "" : std::to_string(e.mean_return).c_str());
  metrics_ << row;
  metrics_.flush();
}

void Learner::PublishStatus(double updates_per_s, double transitions_per_s) {
  const IngestCounters c = ingest_->counters();
  flotilla_msg_LearnerStatus st;
  std::memset(&st, 0, sizeof(st));
  st.run = const_cast<char*>(options_.run.c_str());
  st.updates = static_cast<uint64_t>(trainer_->updates());
  st.policy_version = version_;
  st.transitions_received = TransitionsReceived();
  st.transitions_per_s = transitions_per_s;
  st.updates_per_s = updates_per_s;
  st.replay_size = static_cast<uint64_t>(replay_->size());
  st.rejected = c.total_rejected();
  st.gaps = c.gaps;
  st.slow_down = limiter_->InsertsAhead();
  slow_down_sent_ = st.slow_down;
  // Best effort: a lost status sample is harmless, the next one follows in a second.
  dds::WriteNow(status_writer_, &st, "dds_write(LearnerStatus)");
}

void Learner::Report(const std::string& event, double wall_s, double updates_per_s,
                     double transitions_per_s, const UpdateStats& s, const Eval& e) {
  const IngestCounters c = ingest_->counters();
  if (options_.json) {
    JsonLine j;
    j.Add("event", event)
        .Add("wall_s", training_s_before_ + wall_s)
        .Add("updates", static_cast<int64_t>(trainer_->updates()))
        .Add("policy_version", static_cast<int64_t>(version_))
        .Add("transitions", static_cast<int64_t>(TransitionsReceived()))
        .Add("transitions_per_s", transitions_per_s)
        .Add("updates_per_s", updates_per_s)
        .Add("replay_size", static_cast<int64_t>(replay_->size()))
        .Add("actors_alive", c.actors_alive)
        .Add("slow_down", limiter_->InsertsAhead())
        .Add("gaps", static_cast<int64_t>(c.gaps))
        .Add("rejected", static_cast<int64_t>(c.total_rejected()))
        .Add("lag_mean", s.lag_mean)
        .Add("critic_loss", s.critic_loss)
        .Add("actor_loss", s.actor_loss)
        .Add("eval_success_rate", e.success_rate)
        .Add("eval_usv_collision_rate", e.usv_collision_rate)
        .Add("eval_mean_return", e.mean_return);
    std::cout << j.str() << std::endl;
  } else {
    char eval[64] = "no evaluation yet";
    if (e.success_rate >= 0) {
      std::snprintf(eval, sizeof(eval), "eval success %.2f collisions %.2f", e.success_rate,
                    e.usv_collision_rate);
    }
    std::printf(
        "[%s] %.0fs updates %lld (%.1f/s), transitions %llu (%.0f/s), replay %lld, "
        "actors %d%s, lag %.1f, %s\n",
        event.c_str(), training_s_before_ + wall_s, static_cast<long long>(trainer_->updates()),
        updates_per_s, static_cast<unsigned long long>(TransitionsReceived()), transitions_per_s,
        static_cast<long long>(replay_->size()), c.actors_alive,
        limiter_->InsertsAhead() ? " (asked to slow down)" : "", s.lag_mean, eval);
    std::fflush(stdout);
  }
}

Status Learner::Run(const std::atomic<bool>& stop) {
  const LearnerSettings& s = experiment_.learner;
  if (Status p = Publish(); !p.ok()) return p;  // at start: actors never wait long
  const auto start = Clock::now();
  Report(options_.resume ? "resumed" : "start", 0, 0, 0, UpdateStats{}, Eval{});
  int64_t checkpointed_at = options_.resume ? trainer_->updates() : -1;
  auto last_status = start, last_metrics = start, last_flip = start;
  int64_t updates_at_status = trainer_->updates();
  uint64_t transitions_at_status = 0;
  double updates_per_s = 0, transitions_per_s = 0;
  UpdateStats stats;
  Eval eval;
  while (!stop) {
    const double wall = std::chrono::duration<double>(Clock::now() - start).count();
    if (options_.max_updates > 0 && trainer_->updates() >= options_.max_updates) break;
    if (options_.max_minutes > 0 && wall >= options_.max_minutes * 60) break;
    if (limiter_->AwaitSample(std::chrono::milliseconds(100))) {
      stats = trainer_->Update(*replay_, version_);
      limiter_->Sampled();
      const int64_t u = trainer_->updates();
      if (u % s.publish_every == 0) {
        version_ = static_cast<uint64_t>(u);
        if (Status p = Publish(); !p.ok()) return p;
      }
      if (u % s.eval_every == 0) {
        eval = Evaluate();
        if (Status e = ExportPolicy(); !e.ok()) return e;
        Report("eval", wall, updates_per_s, transitions_per_s, stats, eval);
      }
      if (s.checkpoint_every > 0 && u % s.checkpoint_every == 0) {
        if (Status c = Checkpoint(wall); !c.ok()) return c;
        checkpointed_at = u;
      }
    }
    const auto now = Clock::now();
    // A change of slow_down goes out at once (at most every 50 ms), or actors would pause or
    // run on for up to a second too long.
    if (limiter_->InsertsAhead() != slow_down_sent_ &&
        now - last_flip >= std::chrono::milliseconds(50)) {
      PublishStatus(updates_per_s, transitions_per_s);
      last_flip = now;
    }
    if (now - last_status >= std::chrono::seconds(1)) {
      const double dt = std::chrono::duration<double>(now - last_status).count();
      const uint64_t transitions = ingest_->counters().transitions;
      updates_per_s = (trainer_->updates() - updates_at_status) / dt;
      transitions_per_s = (transitions - transitions_at_status) / dt;
      updates_at_status = trainer_->updates();
      transitions_at_status = transitions;
      last_status = now;
      PublishStatus(updates_per_s, transitions_per_s);
      Report("status", std::chrono::duration<double>(now - start).count(), updates_per_s,
             transitions_per_s, stats, eval);
    }
    if (now - last_metrics >= std::chrono::duration<double>(s.metrics_period_s)) {
      last_metrics = now;
      WriteMetrics(std::chrono::duration<double>(now - start).count(), updates_per_s,
                   transitions_per_s, stats, eval);
    }
  }
  version_ = static_cast<uint64_t>(trainer_->updates());
  if (Status p = Publish(); !p.ok()) return p;
  eval = Evaluate();
  const double wall = std::chrono::duration<double>(Clock::now() - start).count();
  if (checkpointed_at != trainer_->updates()) {
    if (Status c = Checkpoint(wall); !c.ok()) return c;
  }
  WriteMetrics(wall, updates_per_s, transitions_per_s, stats, eval);
  Report("final", wall, updates_per_s, transitions_per_s, stats, eval);
  return Status::Ok();
}

}  // namespace flotilla::learner
