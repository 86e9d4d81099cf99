#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "common/dds/latency_histogram.h"
#include "common/status.h"

namespace flotilla::learner {

// One progress record of the learner: what the console line, the --json event and the
// metrics.csv row are all written from. The --json form is the schema `flotilla train`
// reads back (ToJson/FromJson), so writer and reader share one definition.
struct ProgressRecord {
  // group | start | resumed | status | eval | checkpoint | checkpoint_failed | final
  std::string event;
  // The learner's rank in its data-parallel group of world_size (0 of 1 alone).
  int rank = 0;
  int world_size = 1;
  // "group" events (rank 0, before the others can join): the port its store listens on.
  int group_store_port = 0;
  uint64_t incarnation = 0;  // the learner life's id (PolicyWeights.incarnation)
  double wall_s = 0;         // training seconds over the whole run
  int64_t updates = 0;
  uint64_t policy_version = 0;
  uint64_t transitions = 0;  // received over the whole run
  // Over the last 10 s (common/windowed_rate.h), and since this learner life started.
  double transitions_per_s = 0;
  double updates_per_s = 0;
  double transitions_per_s_avg = 0;
  double updates_per_s_avg = 0;
  int64_t replay_size = 0;
  int actors_alive = 0;
  int actors_gone = 0;  // heard from once, now gone (DDS liveliness lost)
  // What the ingest received from each actor heard from (the --json form only): a cluster
  // test compares these with what each actor says it sent.
  struct ActorIngest {
    uint32_t actor_id = 0;
    uint64_t transitions = 0;
    uint64_t batches = 0;
    uint64_t next_sequence = 0;  // the sequence number expected next
    uint64_t gaps = 0;
    bool alive = false;
  };
  std::vector<ActorIngest> actors;
  // Write-to-accept time of every transition batch accepted so far (the --json form and
  // /metrics; not in metrics.csv).
  dds::LatencyHistogram ingest_latency;
  bool slow_down = false;
  uint64_t gaps = 0;
  uint64_t rejected = 0;
  uint64_t duplicates = 0;  // batches written again after a restart and held already
  // On-policy learners: transitions not used because a newer policy replaced the one that
  // acted, or their episode's start was not received.
  uint64_t discarded = 0;
  double lag_mean = 0;
  uint64_t lag_max = 0;
  double critic_loss = 0;
  double actor_loss = 0;
  // Averages of the actors' ActorStatus figures (recent episodes), when any reported.
  std::optional<double> actor_mean_return, actor_success_rate, actor_collision_rate;
  // The actors' env steps per second (over their last 10 s, and since each started), summed,
  // and their mean share of time paused at the learner's request (last 10 s), when any
  // reported.
  double env_steps_per_s = 0;
  double env_steps_per_s_avg = 0;
  std::optional<double> actor_throttled_share;
  // The env steps per second each actor is asked to hold (LearnerStatus.actor_pace; 0: at
  // will).
  double actor_pace = 0;
  // Episodes the actors finished, summed over the actors heard from (the x axis of a
  // learning curve in episodes).
  uint64_t actor_episodes = 0;
  // Of those, the episodes in which a USV entered an obstacle's critical area.
  uint64_t actor_critical_area_episodes = 0;
  // The latest evaluation (held-out seeds), once one ran.
  std::optional<double> eval_success_rate, eval_usv_collision_rate, eval_mean_return;
  std::optional<double> eval_obstacle_collision_rate, eval_critical_area_rate;
  // checkpoint events only
  double checkpoint_seconds = 0;
  std::string checkpoint_manifest;
  bool checkpoint_replay = false;
  // checkpoint_failed events only: why, and the update count of the checkpoint that stays
  // the one to resume from (0: none yet)
  std::string checkpoint_error;
  int64_t checkpoint_kept_updates = 0;

  // One JSON object on one line.
  std::string ToJson() const;
  // Reads a line ToJson() wrote; fields it lacks keep their defaults.
  static Result<ProgressRecord> FromJson(const std::string& line);
};

// Where progress records go; the learner only calls Write().
class ProgressLogger {
 public:
  virtual ~ProgressLogger() = default;
  virtual void Write(const ProgressRecord& r) = 0;
};

// --json: one object per line on `out`.
class JsonLinesLogger : public ProgressLogger {
 public:
  explicit JsonLinesLogger(std::ostream& out) : out_(out) {}
  void Write(const ProgressRecord& r) override;

 private:
  std::ostream& out_;
};

// The human form: one line per record on `out`.
class ConsoleLogger : public ProgressLogger {
 public:
  explicit ConsoleLogger(std::ostream& out) : out_(out) {}
  void Write(const ProgressRecord& r) override;

 private:
  std::ostream& out_;
};

// RUN_DIR/metrics.csv: the header and every row come from one column list, so they cannot
// drift apart. A resumed run appends to its file.
class CsvLogger : public ProgressLogger {
 public:
  static Result<std::unique_ptr<CsvLogger>> Open(const std::string& path, bool append);
  void Write(const ProgressRecord& r) override;
  // The header line (without newline).
  static std::string Header();

 private:
  std::ofstream out_;
};

}  // namespace flotilla::learner
