// Learner::Create: the parts of a learner process made from its experiment and handed to the
// Learner, with the transport over DDS.
#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <memory>
#include <string>
#include <utility>

#include "common/dds/actor_status.h"
#include "common/dds/learner_status.h"
#include "common/dds/topics.h"
#include "common/dds/transition_ingest.h"
#include "common/dds/weights_publisher.h"
#include "common/log.h"
#include "learner/compute_threads.h"
#include "learner/learner.h"
#include "learner/maddpg_trainer.h"
#include "learner/on_policy_loop.h"
#include "learner/reinforce_trainer.h"
#include "learner/shared_maddpg_trainer.h"
#include "learner/training_loop.h"
#include "sim/env_spec.h"

namespace flotilla::learner {
namespace {

// The ingest over DDS as the learner reads it.
class DdsBatchSource : public BatchSource {
 public:
  explicit DdsBatchSource(std::unique_ptr<dds::TransitionIngest> ingest)
      : ingest_(std::move(ingest)) {}
  dds::IngestCounters counters() const override { return ingest_->counters(); }
  std::vector<dds::ActorRecord> actors() const override { return ingest_->actors(); }
  std::vector<dds::ActorRecord> ledger() const override { return ingest_->ledger(); }
  Status WhilePaused(const std::function<Status()>& fn) override {
    return ingest_->WhilePaused(fn);
  }

 private:
  std::unique_ptr<dds::TransitionIngest> ingest_;
};

Status MakeDirectory(const std::string& dir, const std::string& what) {
  if (mkdir(dir.c_str(), 0755) != 0 && errno != EEXIST) {
    return Status::Io(dir + ": cannot create " + what + ": " + std::strerror(errno));
  }
  return Status::Ok();
}

// A fresh run, a warm start (--init-from) or a resumed one (--resume): the checkpoint's state
// into the parts, its ingest state into `restored`.
Status StartFrom(const LearnerOptions& options, LearnerParts* p, IngestState* restored) {
  if (!options.init_from.empty()) {
    Result<std::string> file = Checkpointer::TrainerFile(options.init_from + "/checkpoint");
    if (!file.ok()) return file.status();
    if (Status s = p->trainer->Load(file.value(), /*weights_only=*/true); !s.ok()) return s;
    log::Info("starting from the networks in {}", file.value());
  }
  if (!options.resume) {
    if (p->checkpoints->Exists()) {
      return Status::BadInput(options.run_dir + " already holds a checkpoint (" +
                              p->checkpoints->manifest_path() +
                              "): pass --resume to continue that run, or choose another --run-dir");
    }
    return Status::Ok();
  }
  Result<bool> r = p->checkpoints->Restore(
      {p->trainer.get(), p->replay.get(), p->limiter.get(), &p->before, restored});
  if (!r.ok()) return r.status();
  if (p->trainer->updates() != p->before.updates) {
    return Status::BadInput(p->checkpoints->manifest_path() + ": the trainer file holds " +
                            std::to_string(p->trainer->updates()) + " updates, the manifest says " +
                            std::to_string(p->before.updates));
  }
  return Status::Ok();
}

}  // namespace

Result<std::unique_ptr<Learner>> Learner::Create(
    const dds::Domain& domain, const sim::ScenarioConfig& scenario,
    const ExperimentConfig& experiment, const LearnerOptions& given, ProgressLogger* progress,
    const sim::ScenarioConfig* validation, GradientReducer* group) {
  const LearnerSettings& s = experiment.learner;
  const int world = group != nullptr ? group->world_size() : 1;
  if (world != s.replicas) {
    return Status::BadInput("learner.replicas is " + std::to_string(s.replicas) +
                            " but this learner's group has " + std::to_string(world) +
                            " rank(s): start learner.replicas ranks with the same experiment");
  }
  LearnerOptions options = given;
  options.rank = group != nullptr ? group->rank() : 0;
  options.world_size = world;
  // Each rank samples its share of the global batch from its own shard.
  TrainerSettings trainer_settings = s.trainer;
  trainer_settings.batch_size = s.trainer.batch_size / world;
  const bool on_policy = s.trainer.algorithm == TrainerSettings::Algorithm::kReinforce;
  if (!on_policy) {  // REINFORCE has no rate limiter
    if (Status v = RateLimiter::Validate(s.limiter, trainer_settings.batch_size); !v.ok()) {
      return v.Prefixed("learner.");
    }
  }
  if (options.resume && !options.init_from.empty()) {
    return Status::BadInput(
        "--resume and --init-from exclude each other: a resumed run keeps its own networks");
  }
  ConfigureComputeThreads(1);  // per op; learner.threads workers split each batch
  if (Status d = MakeDirectory(options.run_dir, "run directory"); !d.ok()) return d;
  if (options.rank > 0) {
    // The same networks as rank 0's, with this rank's shard: its own checkpoint and journal.
    options.run_dir = RankRunDir(options.run_dir, options.rank);
    if (Status d = MakeDirectory(options.run_dir, "rank directory"); !d.ok()) return d;
  }
  // This rank's actors and its acknowledgements to them travel in its shard's partition.
  const std::string shard = dds::ShardPartition(options.run, options.rank, world);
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

  LearnerParts p;
  ReplayTrainer* replay_trainer = nullptr;
  ReinforceTrainer* reinforce = nullptr;
  if (on_policy) {
    p.episodes = std::make_unique<EpisodeAssembler>(spec, s.trainer.gamma);
    auto t = std::make_unique<ReinforceTrainer>(trainer_settings, spec);
    reinforce = t.get();
    p.trainer = std::move(t);
  } else {
    p.replay = std::make_unique<ReplayTable>(spec, s.replay_capacity, s.seed);
    // Per shard: with batch_size / R samples per update, each rank's ratio of samples to
    // its inserts is the run's, and the lockstep updates let the slowest shard pace them all.
    p.limiter = std::make_unique<RateLimiter>(s.limiter, trainer_settings.batch_size);
    // The per-agent trainer's all-reduces carry the training loop's votes on the next
    // update. The shared trainer keeps a vote call of its own: carried, its group ran slower
    // (docs/performance.md, "The vote in the update's calls").
    if (group != nullptr && !s.trainer.shared) p.votes = std::make_unique<VoteCarrier>(group);
    GradientReducer* reducer = p.votes ? p.votes.get() : group;
    std::unique_ptr<ReplayTrainer> t;
    if (s.trainer.shared) {
      t = std::make_unique<SharedMaddpgTrainer>(trainer_settings, spec, entities, reducer);
    } else {
      t = std::make_unique<MaddpgTrainer>(trainer_settings, spec, reducer);
    }
    replay_trainer = t.get();
    p.trainer = std::move(t);
  }
  const std::string checkpoint_dir = options.run_dir + "/checkpoint";
  p.checkpoints = std::make_unique<Checkpointer>(checkpoint_dir, experiment, scenario);
  IngestState restored;
  if (Status st = StartFrom(options, &p, &restored); !st.ok()) return st;

  // Batches are journaled with the replay table they go into (learner.checkpoint_replay).
  const bool journaling = !on_policy && s.checkpoint_replay;
  p.durable = std::make_unique<DurableIngest>(p.replay.get(), p.limiter.get(), p.episodes.get(),
                                              spec, journaling ? checkpoint_dir : "");
  dds::SequenceTracker ledger(restored.ledger);
  if (journaling) {
    if (Status d = MakeDirectory(checkpoint_dir, "checkpoint folder"); !d.ok()) return d;
  }
  if (options.resume) {
    if (Status st = p.durable->Resume(std::move(restored), shard, p.checkpoints->manifest_path(),
                                      &ledger, &p.before.transitions_received);
        !st.ok()) {
      return st;
    }
  } else if (Status st = p.durable->StartFresh(); !st.ok()) {
    return st;
  }

  if (options.rank == 0) {
    auto weights = dds::WeightsPublisher::Create(domain, options.run, options.incarnation);
    if (!weights.ok()) return weights.status();
    std::shared_ptr<dds::WeightsPublisher> publisher = std::move(weights).value();
    p.io.publish_policy = [publisher](const PolicyParams& params, uint64_t version) {
      return publisher->Publish(params, version);
    };
  } else {
    // Rank 0 publishes the group's weights (every rank holds the same).
    p.io.publish_policy = [](const PolicyParams&, uint64_t) { return Status::Ok(); };
  }
  auto status = dds::LearnerStatusWriter::Create(domain, shard);
  if (!status.ok()) return status.status();
  std::shared_ptr<dds::LearnerStatusWriter> status_writer = std::move(status).value();
  p.io.publish_status = [status_writer](const flotilla_msg_LearnerStatus& st) {
    (void)status_writer->Publish(st);
  };
  auto actor_status = dds::ActorStatusReader::Open(domain, options.run);
  if (!actor_status.ok()) return actor_status.status();
  std::shared_ptr<dds::ActorStatusReader> reader = std::move(actor_status).value();
  p.io.take_actor_status =
      [reader](const std::function<void(const flotilla_msg_ActorStatus&)>& visit) {
        reader->TakeAll(visit);
      };

  if (on_policy) {
    p.loop = std::make_unique<OnPolicyLoop>(p.episodes.get(), reinforce, p.io.publish_policy,
                                            s.trainer.episodes_per_update, p.before.policy_version);
  } else {
    TrainingLoop::Parts loop{p.replay.get(), p.limiter.get(), replay_trainer, p.io.publish_policy,
                             group};
    loop.votes = p.votes.get();
    loop.stop_at = options.max_updates;
    loop.align_file = options.run_dir + "/group-align.trainer";
    p.loop =
        std::make_unique<TrainingLoop>(std::move(loop), s.publish_every, p.before.policy_version);
  }
  if (options.rank == 0) {
    p.evaluator = std::make_unique<Evaluator>(validation != nullptr ? *validation : scenario,
                                              s.eval_episodes, s.eval_seed);
    auto best = BestPolicy::Open(options.run_dir + "/best_policy.pb", options.resume);
    if (!best.ok()) return best.status();
    p.best = std::move(best).value();
  }
  auto metrics = CsvLogger::Open(options.run_dir + "/metrics.csv", options.resume);
  if (!metrics.ok()) return metrics.status();
  p.metrics = std::move(metrics).value();

  // Last: from here on batches arrive, into parts that all exist.
  DurableIngest* durable = p.durable.get();
  auto ingest = dds::TransitionIngest::Start(
      domain, shard, spec, [durable](const flotilla_msg_TransitionBatch& b) { durable->Accept(b); },
      std::move(ledger));
  if (!ingest.ok()) return ingest.status();
  p.io.batches = std::make_unique<DdsBatchSource>(std::move(ingest).value());
  return std::make_unique<Learner>(scenario, experiment, options, progress, std::move(p));
}

}  // namespace flotilla::learner
