#include "tools/cli/fleet_view.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>

namespace flotilla::tools {
namespace {

double Seconds(FleetView::Clock::duration d) { return std::chrono::duration<double>(d).count(); }

// Updates the actor's policy is behind the learner's newest. The learner's status can be up
// to a second older than the actor's, so an actor may look ahead: that counts as 0.
uint64_t Lag(uint64_t learner_version, uint64_t actor_version) {
  return learner_version > actor_version ? learner_version - actor_version : 0;
}

std::string Gone(FleetView::Clock::duration d) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "gone %.0fs", Seconds(d));
  return buf;
}

std::string Str(const char* s) { return s == nullptr ? "" : s; }

// 1234567 -> "1.23M": columns stay narrow.
std::string Short(double v) {
  char buf[32];
  if (v >= 1e9) {
    std::snprintf(buf, sizeof(buf), "%.2fG", v / 1e9);
  } else if (v >= 1e6) {
    std::snprintf(buf, sizeof(buf), "%.2fM", v / 1e6);
  } else if (v >= 1e4) {
    std::snprintf(buf, sizeof(buf), "%.1fk", v / 1e3);
  } else {
    std::snprintf(buf, sizeof(buf), "%.0f", v);
  }
  return buf;
}

}  // namespace

void FleetView::Observe(const flotilla_msg_ActorStatus& s, Clock::time_point now) {
  Actor& a = actors_[{Str(s.run), s.actor_id}];
  a.run = Str(s.run);
  a.host = Str(s.host);
  a.pid = s.pid;
  a.actor_id = s.actor_id;
  a.s = s;
  a.s.run = nullptr;
  a.s.host = nullptr;
  a.seen = now;
}

void FleetView::Observe(const flotilla_msg_LearnerStatus& s, Clock::time_point now) {
  Learner& l = learners_[{Str(s.run), Str(s.host), s.pid}];
  l.run = Str(s.run);
  l.host = Str(s.host);
  l.pid = s.pid;
  l.s = s;
  l.s.run = nullptr;
  l.s.host = nullptr;
  l.seen = now;
}

uint64_t FleetView::LearnerVersion(const std::string& run, Clock::time_point now) const {
  uint64_t v = 0;
  for (const auto& [key, l] : learners_) {
    if (l.run == run && Alive(l.seen, now)) v = std::max(v, l.s.policy_version);
  }
  return v;
}

int FleetView::actors_alive(Clock::time_point now) const {
  int n = 0;
  for (const auto& [key, a] : actors_) n += ActorAlive(a, now) ? 1 : 0;
  return n;
}

std::string FleetView::Table(Clock::time_point now) const {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof(line), "%-8s %-40s %-12s %7s %-9s %9s %9s %7s %9s %9s %7s %-s\n",
                "ROLE", "RUN", "HOST", "PID", "STATE", "RATE/s", "SENT|IN", "QUEUED", "DROPPED",
                "VERSION", "LAG", "NOTES");
  out += line;
  for (const auto& [key, l] : learners_) {
    const bool alive = Alive(l.seen, now);
    char notes[352];
    char rank[48] = "";
    if (l.s.world_size > 1) {
      std::snprintf(rank, sizeof(rank), "rank %u of %u, ", l.s.rank, l.s.world_size);
    }
    const std::string pace = l.s.actor_pace > 0
                                 ? ", paces actors to " + Short(l.s.actor_pace) + "/s each"
                                 : std::string();
    std::snprintf(notes, sizeof(notes),
                  "%s%s upd/s (%s since the start), %s transitions/s since the start, replay "
                  "%s, %.2f samples/insert, rejected %llu, gaps %llu, eval %s, ckpt %llu%s%s",
                  rank, Short(l.s.updates_per_s).c_str(), Short(l.s.updates_per_s_avg).c_str(),
                  Short(l.s.transitions_per_s_avg).c_str(), Short(double(l.s.replay_size)).c_str(),
                  l.s.samples_per_insert, static_cast<unsigned long long>(l.s.rejected),
                  static_cast<unsigned long long>(l.s.gaps),
                  l.s.eval_success_rate < 0
                      ? "-"
                      : (std::to_string(l.s.eval_success_rate).substr(0, 4)).c_str(),
                  static_cast<unsigned long long>(l.s.last_checkpoint_updates), pace.c_str(),
                  l.s.slow_down ? ", asks actors to slow down" : "");
    const std::string state = alive ? "alive" : Gone(now - l.seen);
    std::snprintf(
        line, sizeof(line), "%-8s %-40.40s %-12.12s %7d %-9s %9s %9s %7s %9s %9llu %7s %s\n",
        "learner", l.run.c_str(), l.host.c_str(), l.pid, state.c_str(),
        Short(l.s.transitions_per_s).c_str(), Short(double(l.s.transitions_received)).c_str(), "-",
        "-", static_cast<unsigned long long>(l.s.policy_version), "-", notes);
    out += line;
  }
  double rate = 0, sent = 0, queued = 0, dropped = 0;
  for (const auto& [key, a] : actors_) {
    const bool alive = ActorAlive(a, now);
    const uint64_t lv = LearnerVersion(a.run, now);
    const std::string lag =
        lv == 0 || a.s.policy_version == 0 ? "-" : std::to_string(Lag(lv, a.s.policy_version));
    const std::string pace =
        a.s.learner_pace > 0 ? ", paced to " + Short(a.s.learner_pace) + "/s" : std::string();
    char notes[256];
    std::snprintf(
        notes, sizeof(notes),
        "actor %u, %s steps/s since the start, throttled %.0f%% (%.0f%% since the start)%s, "
        "timeouts %llu, weights rejected %llu%s%s%s",
        a.actor_id, Short(a.s.env_steps_per_s_avg).c_str(), 100 * a.s.throttled_share,
        100 * a.s.throttled_share_avg, pace.c_str(),
        static_cast<unsigned long long>(a.s.write_timeouts),
        static_cast<unsigned long long>(a.s.weights_rejected), a.s.throttled ? ", throttled" : "",
        a.s.waiting_for_weights ? ", waiting for weights" : "", a.s.stopping ? ", stopped" : "");
    const std::string state = alive ? "alive" : a.s.stopping ? "stopped" : Gone(now - a.seen);
    std::snprintf(
        line, sizeof(line), "%-8s %-40.40s %-12.12s %7d %-9s %9s %9s %7s %9s %9llu %7s %s\n",
        "actor", a.run.c_str(), a.host.c_str(), a.pid, state.c_str(),
        Short(alive ? a.s.env_steps_per_s : 0).c_str(), Short(double(a.s.transitions_sent)).c_str(),
        Short(double(a.s.transitions_queued)).c_str(),
        Short(double(a.s.transitions_dropped)).c_str(),
        static_cast<unsigned long long>(a.s.policy_version), lag.c_str(), notes);
    out += line;
    if (alive) rate += a.s.env_steps_per_s;
    sent += double(a.s.transitions_sent);
    queued += double(a.s.transitions_queued);
    dropped += double(a.s.transitions_dropped);
  }
  std::snprintf(line, sizeof(line),
                "totals: %zu learner(s), %d of %zu actor(s) alive, %s env steps/s, sent %s, "
                "queued %s, dropped %s\n",
                learners_.size(), actors_alive(now), actors_.size(), Short(rate).c_str(),
                Short(sent).c_str(), Short(queued).c_str(), Short(dropped).c_str());
  out += line;
  return out;
}

std::vector<std::string> FleetView::JsonLines(Clock::time_point now) const {
  using json = nlohmann::ordered_json;
  std::vector<std::string> lines;
  for (const auto& [key, l] : learners_) {
    const json j = {{"role", "learner"},
                    {"run", l.run},
                    {"host", l.host},
                    {"pid", l.pid},
                    {"rank", l.s.rank},
                    {"world_size", std::max<uint32_t>(l.s.world_size, 1)},
                    {"alive", Alive(l.seen, now)},
                    {"last_seen_s", Seconds(now - l.seen)},
                    {"incarnation", l.s.incarnation},
                    {"updates", l.s.updates},
                    {"policy_version", l.s.policy_version},
                    {"transitions_received", l.s.transitions_received},
                    {"transitions_per_s", l.s.transitions_per_s},
                    {"updates_per_s", l.s.updates_per_s},
                    {"transitions_per_s_avg", l.s.transitions_per_s_avg},
                    {"updates_per_s_avg", l.s.updates_per_s_avg},
                    {"samples_per_insert", l.s.samples_per_insert},
                    {"replay_size", l.s.replay_size},
                    {"rejected", l.s.rejected},
                    {"gaps", l.s.gaps},
                    {"actors_alive", l.s.actors_alive},
                    {"actors_gone", l.s.actors_gone},
                    {"eval_success_rate", l.s.eval_success_rate},
                    {"last_checkpoint_updates", l.s.last_checkpoint_updates},
                    {"slow_down", static_cast<bool>(l.s.slow_down)},
                    {"actor_pace", l.s.actor_pace}};
    lines.push_back(j.dump());
  }
  double rate = 0;
  uint64_t sent = 0, queued = 0, dropped = 0;
  for (const auto& [key, a] : actors_) {
    const bool alive = ActorAlive(a, now);
    const uint64_t lv = LearnerVersion(a.run, now);
    json j = {{"role", "actor"},
              {"run", a.run},
              {"actor_id", a.actor_id},
              {"host", a.host},
              {"pid", a.pid},
              {"alive", alive},
              {"last_seen_s", Seconds(now - a.seen)},
              {"env_steps", a.s.env_steps},
              {"env_steps_per_s", a.s.env_steps_per_s},
              {"env_steps_per_s_avg", a.s.env_steps_per_s_avg},
              {"throttled_share", a.s.throttled_share},
              {"throttled_share_avg", a.s.throttled_share_avg},
              {"transitions_sent", a.s.transitions_sent},
              {"transitions_queued", a.s.transitions_queued},
              {"transitions_dropped", a.s.transitions_dropped},
              {"policy_version", a.s.policy_version},
              {"learner_incarnation", a.s.learner_incarnation},
              {"throttled", static_cast<bool>(a.s.throttled)},
              {"learner_pace", a.s.learner_pace},
              {"write_timeouts", a.s.write_timeouts},
              {"weights_rejected", a.s.weights_rejected}};
    if (lv > 0 && a.s.policy_version > 0) {
      j["policy_lag"] = Lag(lv, a.s.policy_version);
    }
    lines.push_back(j.dump());
    if (alive) rate += a.s.env_steps_per_s;
    sent += a.s.transitions_sent;
    queued += a.s.transitions_queued;
    dropped += a.s.transitions_dropped;
  }
  const json t = {{"role", "totals"},
                  {"learners", learners_.size()},
                  {"actors", actors_.size()},
                  {"actors_alive", actors_alive(now)},
                  {"env_steps_per_s", rate},
                  {"transitions_sent", sent},
                  {"transitions_queued", queued},
                  {"transitions_dropped", dropped}};
  lines.push_back(t.dump());
  return lines;
}

}  // namespace flotilla::tools
