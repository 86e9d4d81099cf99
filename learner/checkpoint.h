#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "common/experiment.h"
#include "common/status.h"
#include "learner/saveable.h"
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

// The parts a checkpoint holds, each saving and restoring its own file.
struct CheckpointParts {
  Saveable* trainer = nullptr;
  Saveable* replay = nullptr;  // null: the table is not saved (learner.checkpoint_replay off)
};

// What Restore() found beside the parts it restored.
struct RestoredCounters {
  CheckpointCounters counters;
  bool replay_restored = false;  // the checkpoint held a table and it was restored
};

// The learner's checkpoints in one folder (RUN_DIR/checkpoint). Write(): each part saves
// itself to a new file, then manifest.textproto (idl/checkpoint.proto: the files' sizes and
// checksums and the counters) is replaced atomically, then the previous checkpoint's files
// are removed; a crash at any point leaves one complete checkpoint. Restore(): manifest ->
// configuration compared with this run's (fields marked resume_may_change in the schema
// may differ) -> every file's size and checksum -> each part restores itself. Any failure
// names the file; every check runs before the first part changes, and each part restores
// all or nothing.
class Checkpointer {
 public:
  Checkpointer(std::string dir, const ExperimentConfig& experiment,
               const sim::ScenarioConfig& scenario);

  // Whether the folder holds a manifest (a run that can be resumed).
  bool Exists() const;
  Status Write(const CheckpointParts& parts, const CheckpointCounters& counters);
  Result<RestoredCounters> Restore(const CheckpointParts& parts) const;

  // The trainer archive of the checkpoint in `dir`, its size and checksum verified against
  // the manifest; for a warm start, so the configuration is not compared.
  static Result<std::string> TrainerFile(const std::string& dir);

  std::string manifest_path() const { return dir_ + "/manifest.textproto"; }

 private:
  Status CheckConfiguration(const std::string& experiment, const std::string& scenario) const;

  std::string dir_;
  std::string experiment_text_, scenario_text_;
};

}  // namespace flotilla::learner
