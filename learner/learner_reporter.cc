#include "learner/learner_reporter.h"

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <utility>

#include "common/log.h"

namespace flotilla::learner {

LearnerReporter::LearnerReporter(Sources sources, LearnerIdentity identity, StatusSink publish,
                                 ActorStatusSource take_actor_status)
    : s_(sources),
      id_(std::move(identity)),
      publish_(std::move(publish)),
      take_actor_status_(std::move(take_actor_status)),
      updates_rate_(WindowedRate::Clock::now(), static_cast<double>(sources.trainer->updates())),
      transitions_rate_(WindowedRate::Clock::now(),
                        static_cast<double>(sources.batches->counters().transitions)),
      sampled_rate_(WindowedRate::Clock::now(),
                    sources.limiter ? static_cast<double>(sources.limiter->sampled()) : 0.0) {}

uint64_t LearnerReporter::TransitionsReceived() const {
  return s_.before->transitions_received + s_.batches->counters().transitions;
}

void LearnerReporter::EndPeriod(WindowedRate::Clock::time_point now) {
  updates_rate_.Add(now, static_cast<double>(s_.trainer->updates()));
  transitions_rate_.Add(now, static_cast<double>(s_.batches->counters().transitions));
  if (s_.limiter) sampled_rate_.Add(now, static_cast<double>(s_.limiter->sampled()));
}

double LearnerReporter::ActorPace(int actors_alive) const {
  if (!s_.limiter) return 0;
  return s_.limiter->PaceInsertsPerS(sampled_rate_.PerSecond()) / std::max(actors_alive, 1);
}

bool LearnerReporter::SlowDownChanged() const {
  return s_.limiter != nullptr && s_.limiter->InsertsAhead() != slow_down_sent_;
}

void LearnerReporter::ReadActorStatus() {
  take_actor_status_([this](const flotilla_msg_ActorStatus& st) {
    actor_figures_[st.actor_id] = {st.mean_return,
                                   st.success_rate,
                                   st.collision_rate,
                                   st.episodes,
                                   st.critical_area_episodes,
                                   st.env_steps_per_s,
                                   st.env_steps_per_s_avg,
                                   st.throttled_share};
  });
}

void LearnerReporter::ReportActorPresence(const std::vector<ProgressRecord::ActorIngest>& actors) {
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

ProgressRecord LearnerReporter::Record(const std::string& event, double wall_s) const {
  const dds::IngestCounters c = s_.batches->counters();
  const UpdateStats& u = s_.loop->last_stats();
  ProgressRecord r;
  r.event = event;
  r.incarnation = id_.incarnation;
  r.rank = id_.rank;
  r.world_size = id_.world_size;
  r.wall_s = s_.before->training_s + wall_s;
  r.updates = s_.trainer->updates();
  r.policy_version = s_.loop->version();
  r.transitions = TransitionsReceived();
  r.transitions_per_s = transitions_rate_.PerSecond();
  r.updates_per_s = updates_rate_.PerSecond();
  r.transitions_per_s_avg = transitions_rate_.Average();
  r.updates_per_s_avg = updates_rate_.Average();
  r.replay_size = s_.replay ? s_.replay->size() : 0;
  r.actors_alive = c.actors_alive;
  r.actors_gone = c.actors_gone;
  r.ingest_latency = c.latency;
  for (const dds::ActorRecord& a : s_.batches->actors()) {
    r.actors.push_back({a.actor_id, a.transitions, a.batches, a.next_sequence, a.gaps, a.alive});
  }
  r.slow_down = s_.limiter && s_.limiter->InsertsAhead();
  r.actor_pace = ActorPace(c.actors_alive);
  if (s_.episodes) {
    const AssemblerCounts a = s_.episodes->counts();
    r.discarded = a.stale + a.partial;
  }
  r.gaps = c.gaps;
  r.rejected = c.total_rejected();
  r.duplicates = c.duplicates;
  r.lag_mean = u.lag_mean;
  r.lag_max = u.lag_max;
  r.critic_loss = u.critic_loss;
  r.actor_loss = u.actor_loss;
  if (!actor_figures_.empty()) {
    double ret = 0, success = 0, collision = 0, throttled = 0;
    for (const auto& [id, f] : actor_figures_) {
      ret += f.mean_return;
      success += f.success_rate;
      collision += f.collision_rate;
      throttled += f.throttled_share;
      r.env_steps_per_s += f.env_steps_per_s;
      r.env_steps_per_s_avg += f.env_steps_per_s_avg;
      r.actor_episodes += f.episodes;
      r.actor_critical_area_episodes += f.critical_area_episodes;
    }
    const double n = static_cast<double>(actor_figures_.size());
    r.actor_mean_return = ret / n;
    r.actor_success_rate = success / n;
    r.actor_collision_rate = collision / n;
    r.actor_throttled_share = throttled / n;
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

void LearnerReporter::PublishStatus() {
  const dds::IngestCounters c = s_.batches->counters();
  flotilla_msg_LearnerStatus st;
  std::memset(&st, 0, sizeof(st));
  st.run = const_cast<char*>(id_.run.c_str());
  st.incarnation = id_.incarnation;
  st.host = const_cast<char*>(id_.host.c_str());
  st.pid = static_cast<int32_t>(getpid());
  st.rank = static_cast<uint32_t>(id_.rank);
  st.world_size = static_cast<uint32_t>(id_.world_size);
  st.updates = static_cast<uint64_t>(s_.trainer->updates());
  st.policy_version = s_.loop->version();
  st.transitions_received = TransitionsReceived();
  st.transitions_per_s = transitions_rate_.PerSecond();
  st.updates_per_s = updates_rate_.PerSecond();
  st.transitions_per_s_avg = transitions_rate_.Average();
  st.updates_per_s_avg = updates_rate_.Average();
  st.replay_size = s_.replay ? static_cast<uint64_t>(s_.replay->size()) : 0;
  st.rejected = c.total_rejected();
  st.gaps = c.gaps;
  st.slow_down = s_.limiter && s_.limiter->InsertsAhead();
  slow_down_sent_ = st.slow_down;
  st.actor_pace = ActorPace(c.actors_alive);
  if (s_.limiter && s_.limiter->inserted() > 0) {
    st.samples_per_insert =
        static_cast<double>(s_.limiter->sampled()) / static_cast<double>(s_.limiter->inserted());
  }
  st.actors_alive = static_cast<uint32_t>(c.actors_alive);
  st.actors_gone = static_cast<uint32_t>(c.actors_gone);
  st.eval_success_rate = last_eval_ ? last_eval_->summary.success_rate : -1;
  st.last_checkpoint_updates = static_cast<uint64_t>(last_checkpoint_updates_);
  // What the learner holds of each actor life: journaled (or, without a journal, received).
  std::vector<flotilla_msg_IngestAck> acks;
  if (s_.durable->durable()) {
    for (const dds::ActorRecord& a : s_.batches->actors()) {
      if (a.alive) acks.push_back({a.actor_id, a.incarnation, a.contiguous()});
    }
  }
  st.acks._buffer = acks.data();
  st.acks._length = st.acks._maximum = static_cast<uint32_t>(acks.size());
  // Best effort: a lost status sample is harmless, the next one follows in a second.
  publish_(st);
}

}  // namespace flotilla::learner
