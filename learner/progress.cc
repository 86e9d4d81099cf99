#include "learner/progress.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <functional>
#include <utility>

namespace flotilla::learner {
namespace {

using nlohmann::json;

void PutOptional(nlohmann::ordered_json& j, const char* key, const std::optional<double>& v) {
  if (v) j[key] = *v;
}

template <typename T>
void Get(const json& j, const char* key, T* out) {
  auto it = j.find(key);
  if (it != j.end() && !it->is_null()) *out = it->get<T>();
}

void GetOptional(const json& j, const char* key, std::optional<double>* out) {
  auto it = j.find(key);
  if (it != j.end() && it->is_number()) *out = it->get<double>();
}

// The metrics.csv columns: name and how a record's value is printed.
struct Column {
  const char* name;
  std::function<std::string(const ProgressRecord&)> value;
};

std::string Num(double v, const char* fmt) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), fmt, v);
  return buf;
}
std::string Opt(const std::optional<double>& v) { return v ? Num(*v, "%.6g") : ""; }

const std::vector<Column>& Columns() {
  static const std::vector<Column> columns = {
      {"wall_s", [](const ProgressRecord& r) { return Num(r.wall_s, "%.1f"); }},
      {"env_transitions", [](const ProgressRecord& r) { return std::to_string(r.transitions); }},
      {"updates", [](const ProgressRecord& r) { return std::to_string(r.updates); }},
      {"transitions_per_s",
       [](const ProgressRecord& r) { return Num(r.transitions_per_s, "%.0f"); }},
      {"updates_per_s", [](const ProgressRecord& r) { return Num(r.updates_per_s, "%.2f"); }},
      {"replay_size", [](const ProgressRecord& r) { return std::to_string(r.replay_size); }},
      {"lag_mean", [](const ProgressRecord& r) { return Num(r.lag_mean, "%.2f"); }},
      {"lag_max", [](const ProgressRecord& r) { return std::to_string(r.lag_max); }},
      {"critic_loss", [](const ProgressRecord& r) { return Num(r.critic_loss, "%.5g"); }},
      {"actor_loss", [](const ProgressRecord& r) { return Num(r.actor_loss, "%.5g"); }},
      {"actor_mean_return", [](const ProgressRecord& r) { return Opt(r.actor_mean_return); }},
      {"actor_success_rate", [](const ProgressRecord& r) { return Opt(r.actor_success_rate); }},
      {"actor_collision_rate", [](const ProgressRecord& r) { return Opt(r.actor_collision_rate); }},
      {"eval_success_rate", [](const ProgressRecord& r) { return Opt(r.eval_success_rate); }},
      {"eval_usv_collision_rate",
       [](const ProgressRecord& r) { return Opt(r.eval_usv_collision_rate); }},
      {"eval_mean_return", [](const ProgressRecord& r) { return Opt(r.eval_mean_return); }},
      // Added last, so the columns before it keep their positions.
      {"actor_episodes", [](const ProgressRecord& r) { return std::to_string(r.actor_episodes); }},
      {"discarded", [](const ProgressRecord& r) { return std::to_string(r.discarded); }},
      {"eval_obstacle_collision_rate",
       [](const ProgressRecord& r) { return Opt(r.eval_obstacle_collision_rate); }},
      {"eval_critical_area_rate",
       [](const ProgressRecord& r) { return Opt(r.eval_critical_area_rate); }},
      // Over every training episode so far: the paper's Figure 5 indicator.
      {"critical_area_rate_total",
       [](const ProgressRecord& r) {
         return r.actor_episodes == 0 ? std::string()
                                      : Num(static_cast<double>(r.actor_critical_area_episodes) /
                                                static_cast<double>(r.actor_episodes),
                                            "%.6g");
       }},
      // This learner life's ingest (a resumed learner counts afresh; `incarnation` tells).
      {"incarnation", [](const ProgressRecord& r) { return std::to_string(r.incarnation); }},
      {"rejected", [](const ProgressRecord& r) { return std::to_string(r.rejected); }},
      {"duplicates", [](const ProgressRecord& r) { return std::to_string(r.duplicates); }},
      {"gaps", [](const ProgressRecord& r) { return std::to_string(r.gaps); }},
      // transitions_per_s and updates_per_s are over the last 10 s; these since the start.
      {"transitions_per_s_avg",
       [](const ProgressRecord& r) { return Num(r.transitions_per_s_avg, "%.0f"); }},
      {"updates_per_s_avg",
       [](const ProgressRecord& r) { return Num(r.updates_per_s_avg, "%.2f"); }},
      {"env_steps_per_s", [](const ProgressRecord& r) { return Num(r.env_steps_per_s, "%.0f"); }},
      {"env_steps_per_s_avg",
       [](const ProgressRecord& r) { return Num(r.env_steps_per_s_avg, "%.0f"); }},
      {"actor_throttled_share",
       [](const ProgressRecord& r) { return Opt(r.actor_throttled_share); }},
      {"actor_pace", [](const ProgressRecord& r) { return Num(r.actor_pace, "%.0f"); }},
  };
  return columns;
}

}  // namespace

std::string ProgressRecord::ToJson() const {
  nlohmann::ordered_json j;  // in this order on the line: the event first
  j["event"] = event;
  j["incarnation"] = incarnation;
  if (world_size > 1 || event == "group") {
    j["rank"] = rank;
    j["world_size"] = world_size;
  }
  if (event == "group") j["store_port"] = group_store_port;
  j["wall_s"] = wall_s;
  j["updates"] = updates;
  j["policy_version"] = policy_version;
  j["transitions"] = transitions;
  j["transitions_per_s"] = transitions_per_s;
  j["updates_per_s"] = updates_per_s;
  j["transitions_per_s_avg"] = transitions_per_s_avg;
  j["updates_per_s_avg"] = updates_per_s_avg;
  j["env_steps_per_s"] = env_steps_per_s;
  j["env_steps_per_s_avg"] = env_steps_per_s_avg;
  PutOptional(j, "actor_throttled_share", actor_throttled_share);
  j["actor_pace"] = actor_pace;
  j["replay_size"] = replay_size;
  j["actors_alive"] = actors_alive;
  j["actors_gone"] = actors_gone;
  j["ingest_latency"] = {{"le_s", dds::LatencyHistogram::kBounds},
                         {"counts", ingest_latency.counts},
                         {"sum_s", ingest_latency.sum_s}};
  j["actors"] = nlohmann::ordered_json::array();
  for (const ActorIngest& a : actors) {
    j["actors"].push_back({{"actor_id", a.actor_id},
                           {"transitions", a.transitions},
                           {"batches", a.batches},
                           {"next_sequence", a.next_sequence},
                           {"gaps", a.gaps},
                           {"alive", a.alive}});
  }
  j["slow_down"] = slow_down;
  j["gaps"] = gaps;
  j["rejected"] = rejected;
  j["duplicates"] = duplicates;
  j["discarded"] = discarded;
  j["lag_mean"] = lag_mean;
  j["lag_max"] = lag_max;
  j["critic_loss"] = critic_loss;
  j["actor_loss"] = actor_loss;
  PutOptional(j, "actor_mean_return", actor_mean_return);
  PutOptional(j, "actor_success_rate", actor_success_rate);
  PutOptional(j, "actor_collision_rate", actor_collision_rate);
  j["actor_episodes"] = actor_episodes;
  j["actor_critical_area_episodes"] = actor_critical_area_episodes;
  PutOptional(j, "eval_success_rate", eval_success_rate);
  PutOptional(j, "eval_usv_collision_rate", eval_usv_collision_rate);
  PutOptional(j, "eval_mean_return", eval_mean_return);
  PutOptional(j, "eval_obstacle_collision_rate", eval_obstacle_collision_rate);
  PutOptional(j, "eval_critical_area_rate", eval_critical_area_rate);
  if (event == "checkpoint") {
    j["seconds"] = checkpoint_seconds;
    j["manifest"] = checkpoint_manifest;
    j["replay_saved"] = checkpoint_replay;
  }
  if (event == "checkpoint_failed") {
    j["error"] = checkpoint_error;
    j["kept_updates"] = checkpoint_kept_updates;
  }
  // Non-finite losses become null (JSON has no NaN) rather than an exception.
  return j.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace);
}

Result<ProgressRecord> ProgressRecord::FromJson(const std::string& line) {
  const json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("event")) {
    return Status::BadInput("not a learner progress record: " + line.substr(0, 120));
  }
  ProgressRecord r;
  try {
    Get(j, "event", &r.event);
    Get(j, "incarnation", &r.incarnation);
    Get(j, "rank", &r.rank);
    Get(j, "world_size", &r.world_size);
    Get(j, "store_port", &r.group_store_port);
    Get(j, "wall_s", &r.wall_s);
    Get(j, "updates", &r.updates);
    Get(j, "policy_version", &r.policy_version);
    Get(j, "transitions", &r.transitions);
    Get(j, "transitions_per_s", &r.transitions_per_s);
    Get(j, "updates_per_s", &r.updates_per_s);
    Get(j, "transitions_per_s_avg", &r.transitions_per_s_avg);
    Get(j, "updates_per_s_avg", &r.updates_per_s_avg);
    Get(j, "env_steps_per_s", &r.env_steps_per_s);
    Get(j, "env_steps_per_s_avg", &r.env_steps_per_s_avg);
    GetOptional(j, "actor_throttled_share", &r.actor_throttled_share);
    Get(j, "actor_pace", &r.actor_pace);
    Get(j, "replay_size", &r.replay_size);
    Get(j, "actors_alive", &r.actors_alive);
    Get(j, "actors_gone", &r.actors_gone);
    if (j.contains("ingest_latency") && j["ingest_latency"].is_object()) {
      const json& h = j["ingest_latency"];
      const json counts = h.value("counts", json::array());
      for (size_t i = 0; i < counts.size() && i < r.ingest_latency.counts.size(); ++i) {
        r.ingest_latency.counts[i] = counts[i].get<uint64_t>();
        r.ingest_latency.total += r.ingest_latency.counts[i];
      }
      Get(h, "sum_s", &r.ingest_latency.sum_s);
    }
    if (j.contains("actors") && j["actors"].is_array()) {
      for (const json& a : j["actors"]) {
        ProgressRecord::ActorIngest ai;
        Get(a, "actor_id", &ai.actor_id);
        Get(a, "transitions", &ai.transitions);
        Get(a, "batches", &ai.batches);
        Get(a, "next_sequence", &ai.next_sequence);
        Get(a, "gaps", &ai.gaps);
        Get(a, "alive", &ai.alive);
        r.actors.push_back(ai);
      }
    }
    Get(j, "slow_down", &r.slow_down);
    Get(j, "gaps", &r.gaps);
    Get(j, "rejected", &r.rejected);
    Get(j, "duplicates", &r.duplicates);
    Get(j, "discarded", &r.discarded);
    Get(j, "lag_mean", &r.lag_mean);
    Get(j, "lag_max", &r.lag_max);
    Get(j, "critic_loss", &r.critic_loss);
    Get(j, "actor_loss", &r.actor_loss);
    GetOptional(j, "actor_mean_return", &r.actor_mean_return);
    GetOptional(j, "actor_success_rate", &r.actor_success_rate);
    GetOptional(j, "actor_collision_rate", &r.actor_collision_rate);
    Get(j, "actor_episodes", &r.actor_episodes);
    Get(j, "actor_critical_area_episodes", &r.actor_critical_area_episodes);
    GetOptional(j, "eval_success_rate", &r.eval_success_rate);
    GetOptional(j, "eval_usv_collision_rate", &r.eval_usv_collision_rate);
    GetOptional(j, "eval_mean_return", &r.eval_mean_return);
    GetOptional(j, "eval_obstacle_collision_rate", &r.eval_obstacle_collision_rate);
    GetOptional(j, "eval_critical_area_rate", &r.eval_critical_area_rate);
    Get(j, "seconds", &r.checkpoint_seconds);
    Get(j, "manifest", &r.checkpoint_manifest);
    Get(j, "replay_saved", &r.checkpoint_replay);
    Get(j, "error", &r.checkpoint_error);
    Get(j, "kept_updates", &r.checkpoint_kept_updates);
  } catch (const json::exception& e) {
    return Status::BadInput(std::string("learner progress record: ") + e.what());
  }
  return r;
}

void JsonLinesLogger::Write(const ProgressRecord& r) { out_ << r.ToJson() << std::endl; }

void ConsoleLogger::Write(const ProgressRecord& r) {
  char line[512];
  if (r.event == "group") {
    std::snprintf(line, sizeof(line),
                  "[group] rank %d of %d: the group's store listens on port %d; the other ranks "
                  "join it with --group-store HOST:%d",
                  r.rank, r.world_size, r.group_store_port, r.group_store_port);
  } else if (r.event == "checkpoint_failed") {
    std::snprintf(line, sizeof(line),
                  "[checkpoint FAILED] at %lld updates: %s; training goes on, the checkpoint of "
                  "update %lld stays the one to resume from",
                  static_cast<long long>(r.updates), r.checkpoint_error.c_str(),
                  static_cast<long long>(r.checkpoint_kept_updates));
  } else if (r.event == "checkpoint") {
    std::snprintf(line, sizeof(line), "[checkpoint] %lld updates, replay %s, in %.2fs: %s",
                  static_cast<long long>(r.updates),
                  r.checkpoint_replay ? std::to_string(r.replay_size).c_str() : "not saved",
                  r.checkpoint_seconds, r.checkpoint_manifest.c_str());
  } else {
    char eval[64] = "no evaluation yet";
    if (r.eval_success_rate) {
      std::snprintf(eval, sizeof(eval), "eval success %.2f collisions %.2f", *r.eval_success_rate,
                    r.eval_usv_collision_rate.value_or(0));
    }
    char pace[48] = "";
    if (r.actor_pace > 0) {
      std::snprintf(pace, sizeof(pace), " paced to %.0f env steps/s each", r.actor_pace);
    }
    std::snprintf(line, sizeof(line),
                  "[%s] %.0fs updates %lld (%.1f/s, %.1f/s since the start), transitions %llu "
                  "(%.0f/s, %.0f/s), replay %lld, actors %d%s%s, lag %.1f, %s",
                  r.event.c_str(), r.wall_s, static_cast<long long>(r.updates), r.updates_per_s,
                  r.updates_per_s_avg, static_cast<unsigned long long>(r.transitions),
                  r.transitions_per_s, r.transitions_per_s_avg,
                  static_cast<long long>(r.replay_size), r.actors_alive, pace,
                  r.slow_down ? " (asked to slow down)" : "", r.lag_mean, eval);
  }
  out_ << line << std::endl;
}

Result<std::unique_ptr<CsvLogger>> CsvLogger::Open(const std::string& path, bool append) {
  std::unique_ptr<CsvLogger> l(new CsvLogger());
  l->out_.open(path, append ? std::ios::app : std::ios::out);
  if (!l->out_) return Status::Io(path + ": cannot create");
  if (!append) l->out_ << Header() << "\n" << std::flush;
  return l;
}

std::string CsvLogger::Header() {
  std::string h;
  for (const Column& c : Columns()) h += (h.empty() ? "" : ",") + std::string(c.name);
  return h;
}

void CsvLogger::Write(const ProgressRecord& r) {
  std::string row;
  bool first = true;
  for (const Column& c : Columns()) {
    if (!first) row += ",";
    row += c.value(r);
    first = false;
  }
  out_ << row << "\n" << std::flush;
}

}  // namespace flotilla::learner
