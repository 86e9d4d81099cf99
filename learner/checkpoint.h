#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/experiment.h"
#include "common/status.h"
#include "learner/maddpg_trainer.h"
#include "learner/replay_table.h"
#include "sim/scenario.h"

namespace flotilla::learner {

// The learner's counters a checkpoint keeps beside the trainer and the replay table.
struct CheckpointCounters {
  int64_t updates = 0;
  uint64_t policy_version = 0;
  int64_t limiter_inserted = 0;
  int64_t limiter_sampled = 0;
  uint64_t transitions_received = 0;
  double training_s = 0;
};

// What Restore() rebuilt, ready to be swapped in whole.
struct RestoredState {
  std::unique_ptr<MaddpgTrainer> trainer;
  std::unique_ptr<ReplayTable> replay;  // null when the checkpoint has none
  CheckpointCounters counters;
};

// The learner's checkpoints in one folder (RUN_DIR/checkpoint). Write(): the trainer
// archive and the replay table go to new files, then manifest.textproto (idl/
// checkpoint.proto) is replaced atomically, then the previous checkpoint's files are
// removed; a crash at any point leaves one complete checkpoint. Restore(): manifest ->
// configuration compared with this run's -> every file's size and checksum -> a fresh
// trainer and table loaded; any failure names the file and leaves nothing half-loaded.
class Checkpointer {
 public:
  Checkpointer(std::string dir, const ExperimentConfig& experiment,
               const sim::ScenarioConfig& scenario);

  // Whether the folder holds a manifest (a run that can be resumed).
  bool Exists() const;
  // `replay` may be null (learner.checkpoint_replay off).
  Status Write(const MaddpgTrainer& trainer, const ReplayTable* replay,
               const CheckpointCounters& counters);
  Result<RestoredState> Restore(const TrainerConfig& trainer, const ReplayShape& shape) const;

  // The trainer archive of the checkpoint in `dir`, its size and checksum verified against
  // the manifest; for a warm start, so the configuration is not compared.
  static Result<std::string> TrainerFile(const std::string& dir);

  std::string manifest_path() const { return dir_ + "/manifest.textproto"; }

 private:
  Status CheckConfiguration(const std::string& experiment, const std::string& scenario) const;

  std::string dir_;
  std::string experiment_text_, scenario_text_;
  int64_t replay_capacity_;
  uint64_t seed_;
};

}  // namespace flotilla::learner
