#include "actor/actor.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <optional>
#include <thread>

#include "common/dds/topics.h"
#include "common/log.h"
#include "common/windowed_rate.h"
#include "sim/env_spec.h"

namespace flotilla::actor {

Result<std::unique_ptr<Actor>> Actor::Create(const dds::Domain& domain,
                                             const sim::ScenarioConfig& scenario,
                                             const ActorSettings& settings,
                                             const ActorOptions& options, OnStatus on_status) {
  std::unique_ptr<Actor> a(new Actor());
  a->options_ = options;
  a->settings_ = settings;
  a->on_status_ = std::move(on_status);
  Actor* self = a.get();
  a->rollout_ =
      std::make_unique<Rollout>(scenario, settings, options.actor_id, [self](dds::OwnedBatch b) {
        self->sender_->Enqueue(std::move(b));
        self->Wake();
      });
  const EnvSpec& spec = a->rollout_->spec();
  const int shards = std::max(options.learner_replicas, 1);
  const std::string shard = dds::ShardPartition(
      options.run, static_cast<int>(options.actor_id % static_cast<uint32_t>(shards)), shards);
  auto sender = dds::TransitionSender::Create(
      domain, shard, options.actor_id, spec, static_cast<int>(settings.write_timeout_ms),
      static_cast<size_t>(settings.memory_cap_mb) << 20, options.incarnation, /*retain=*/true);
  if (!sender.ok()) return sender.status();
  a->sender_ = std::move(sender).value();
  const PolicyShape shape{spec, settings.policy_hidden, settings.policy_shared,
                          settings.policy_attention, sim::MakeEntityLayout(scenario)};
  if (shape.attention > 0 && shape.entities.empty()) {
    return Status::BadInput("policy.attention needs a SLOTS observation; scenario '" +
                            scenario.name + "' has " + sim::ObservationName(scenario.observation));
  }
  auto weights = dds::WeightsClient::Start(domain, options.run, shape);
  if (!weights.ok()) return weights.status();
  a->weights_ = std::move(weights).value();
  auto status = dds::ActorStatusWriter::Create(domain, options.run);
  if (!status.ok()) return status.status();
  a->status_ = std::move(status).value();
  // The learner publishes its status every second: three missed ones mean it is gone.
  auto learner = dds::LearnerStatusReader::Open(domain, shard, std::chrono::seconds(3),
                                                options.actor_id, options.incarnation);
  if (!learner.ok()) return learner.status();
  a->learner_status_ = std::move(learner).value();
  return a;
}

void Actor::PublishStatus(bool stopping, const Rates& rates) {
  flotilla_msg_ActorStatus st;
  std::memset(&st, 0, sizeof(st));
  st.run = const_cast<char*>(options_.run.c_str());
  st.actor_id = options_.actor_id;
  st.host = const_cast<char*>(options_.host.c_str());
  st.pid = static_cast<int32_t>(getpid());
  st.env_steps = static_cast<uint64_t>(rollout_->env_steps());
  st.env_steps_per_s = rates.steps_per_s;
  st.env_steps_per_s_avg = rates.steps_per_s_avg;
  st.throttled_share = rates.throttled;
  st.throttled_share_avg = rates.throttled_avg;
  st.episodes = static_cast<uint64_t>(rollout_->episodes());
  st.critical_area_episodes = static_cast<uint64_t>(rollout_->critical_area_episodes());
  const RecentEpisodes r = rollout_->recent();
  st.mean_return = r.mean_return;
  st.success_rate = r.success_rate;
  st.collision_rate = r.collision_rate;
  st.policy_version = rollout_->policy_version();
  st.learner_incarnation = learner_incarnation_;
  st.weights_rejected = weights_->rejected();
  const dds::SenderCounters c = sender_->counters();
  st.write_timeouts = c.write_timeouts;
  st.transitions_sent = c.transitions_sent;
  st.transitions_acked = c.transitions_acked;
  st.transitions_resent = c.transitions_resent;
  st.transitions_released = c.transitions_released;
  st.actor_incarnation = options_.incarnation;
  st.transitions_queued = c.transitions_queued;
  st.transitions_dropped = c.transitions_dropped;
  st.waiting_for_weights = rollout_->needs_policy();
  st.stopping = stopping;
  st.throttled = throttled_;
  st.learner_pace = learner_pace_;
  if (on_status_) on_status_(st);
  if (stopping) {
    if (!learner_silent_) status_->Publish(st);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(network_mu_);
    pending_status_ = st;
    network_work_ = true;
  }
  network_cv_.notify_one();
}

void Actor::Wake() {
  {
    std::lock_guard<std::mutex> lock(network_mu_);
    network_work_ = true;
  }
  network_cv_.notify_one();
}

void Actor::NetworkLoop() {
  // Acknowledgements and the learner's silence are followed at least this often.
  constexpr auto kPoll = std::chrono::milliseconds(20);
  for (;;) {
    std::optional<flotilla_msg_ActorStatus> status;
    {
      std::unique_lock<std::mutex> lock(network_mu_);
      network_cv_.wait_for(lock, kPoll, [this] { return network_work_ || network_done_; });
      if (network_done_) return;
      network_work_ = false;
      status.swap(pending_status_);
    }
    const bool silent = learner_status_->WentSilent(std::chrono::steady_clock::now());
    if (learner_silent_ && !silent) rewind_pending_ = true;
    learner_silent_ = silent;
    sender_->Hold(learner_silent_);
    FollowAcks();
    sender_->Pump();
    // Toward a learner that went silent (its host cut off) a write can block in sendmsg for
    // seconds: the status then goes to stdout and the metrics only.
    if (status && !learner_silent_) status_->Publish(*status);
  }
}

void Actor::FollowAcks() {
  const dds::LearnerAck ack = learner_status_->ack();
  if (ack.learner_incarnation == 0) return;  // no learner heard yet
  if (ack.learner_incarnation != acked_by_ || rewind_pending_) {
    if (acked_by_ != 0) {
      log::Info("actor {}: {} holds batches below {}; writing the rest again", options_.actor_id,
                ack.learner_incarnation != acked_by_ ? "a new learner incarnation"
                                                     : "the learner, heard again,",
                ack.next_sequence);
    }
    sender_->Rewind(ack.next_sequence);
    acked_by_ = ack.learner_incarnation;
    rewind_pending_ = false;
  } else {
    sender_->Acknowledge(ack.next_sequence);
  }
}

void Actor::Run(const std::atomic<bool>& stop) {
  using Clock = std::chrono::steady_clock;
  auto Seconds = [](Clock::duration d) { return std::chrono::duration<double>(d).count(); };
  const auto period = std::chrono::duration<double>(settings_.status_period_s);
  const auto run_start = Clock::now();
  auto last_status = run_start, last_poll = run_start;
  WindowedRate steps_rate(run_start), throttled_rate(run_start);
  double throttled_s = 0;  // paused at the learner's request, before the current pause
  auto throttled_since = run_start;
  // The rates up to `now`, for a status.
  auto rates = [&](Clock::time_point now) {
    steps_rate.Add(now, static_cast<double>(rollout_->env_steps()));
    const double paused = throttled_s + (throttled_ ? Seconds(now - throttled_since) : 0.0);
    throttled_rate.Add(now, paused);
    return Rates{steps_rate.PerSecond(), steps_rate.Average(), throttled_rate.PerSecond(),
                 throttled_rate.Average()};
  };
  // The rate held (env steps/s; 0: at will) is the smaller of the configured cap and the
  // learner's pace. It counts from pace_start; it restarts when the rate changes and after a
  // pause, so no burst makes up for a slower past.
  double pace = settings_.max_env_steps_per_s;
  auto pace_start = run_start;
  int64_t pace_steps = 0;
  auto next_step_due = [&] {
    return pace_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                            static_cast<double>(rollout_->env_steps() - pace_steps) / pace));
  };
  auto restart_pace = [&](Clock::time_point from) {
    pace_start = from;
    pace_steps = rollout_->env_steps();
  };
  // Joined before the final flush, and on every way out of this scope, an exception included.
  struct NetworkThread {
    explicit NetworkThread(Actor* a) : actor(a), thread([a] { a->NetworkLoop(); }) {}
    NetworkThread(const NetworkThread&) = delete;
    NetworkThread& operator=(const NetworkThread&) = delete;
    ~NetworkThread() {
      {
        std::lock_guard<std::mutex> lock(actor->network_mu_);
        actor->network_done_ = true;
      }
      actor->network_cv_.notify_one();
      thread.join();
    }
    Actor* actor;
    std::thread thread;
  };
  std::optional<NetworkThread> network;
  network.emplace(this);
  while (!stop) {
    if (const auto now = Clock::now(); now - last_poll >= std::chrono::milliseconds(20)) {
      const bool was_throttled = throttled_;
      throttled_ = learner_status_->SlowDown(now);
      if (throttled_ && !was_throttled) throttled_since = now;
      if (!throttled_ && was_throttled) throttled_s += Seconds(now - throttled_since);
      learner_pace_ = learner_status_->Pace(now);
      const double cap = settings_.max_env_steps_per_s;
      const double held = cap > 0 && learner_pace_ > 0 ? std::min<double>(cap, learner_pace_)
                                                       : std::max<double>(cap, learner_pace_);
      if (held != pace) {
        pace = held;
        restart_pace(now);
      }
      last_poll = now;
    }
    if (options_.max_steps > 0 && rollout_->env_steps() >= options_.max_steps) break;
    if (auto newer = weights_->TakeNewer()) {
      rollout_->SetPolicy(std::make_shared<policy::PolicyRuntime>(
          newer->params, newer->version, settings_.envs, rollout_->spec().num_agents));
      learner_incarnation_ = newer->incarnation;
    }
    if (rollout_->needs_policy()) {
      if (!waiting_said_) {
        log::Info(
            "actor {}: warm-up done ({} env steps); waiting for the first policy weights "
            "from a learner on run '{}'",
            options_.actor_id, rollout_->env_steps(), options_.run);
        waiting_said_ = true;
      }
      weights_->WaitForPending(std::chrono::milliseconds(50));
    } else if (throttled_) {
      // Paused until the learner catches up; its status arrives at least once a second.
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      restart_pace(Clock::now());
    } else if (const auto now = Clock::now(), due = pace > 0 ? next_step_due() : now; now < due) {
      // Ahead of the rate held: wait for the next step's time, in slices short enough that the
      // learner's status and the acknowledgements are still followed.
      std::this_thread::sleep_until(std::min(due, now + std::chrono::milliseconds(20)));
      // Time spent to the learner's pace, not to the configured cap, is time held back by it.
      if (learner_pace_ > 0 && pace == learner_pace_) throttled_s += Seconds(Clock::now() - now);
    } else {
      rollout_->Step();
    }
    const auto now = Clock::now();
    if (now - last_status >= period) {
      PublishStatus(false, rates(now));
      last_status = now;
    }
  }
  network.reset();
  rollout_->Flush();
  sender_->Drain(Clock::now() + std::chrono::seconds(2));
  PublishStatus(true, rates(Clock::now()));
}

}  // namespace flotilla::actor
