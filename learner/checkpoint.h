#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/sequence_tracker.h"
#include "common/experiment.h"
#include "common/status.h"
#include "learner/saveable.h"
#include "sim/scenario.h"

namespace flotilla::learner {

// The run's own counters, kept in the manifest beside the parts: updates and policy version
// (the trainer's file holds its update count too; Restore() checks they agree), the
// transitions received and the training time over the whole run.
struct RunCounters : ManifestPart {
  int64_t updates = 0;
  uint64_t policy_version = 0;
  uint64_t transitions_received = 0;
  double training_s = 0;

  void SaveTo(proto::CheckpointManifest* manifest) const override;
  void RestoreFrom(const proto::CheckpointManifest& manifest) override;
};

// The ingest's ledger (every actor life's sequence numbers in the replay table) and the
// journal of what arrives after the checkpoint; saved and restored with the replay table.
struct IngestState : ManifestPart {
  std::vector<dds::ActorRecord> ledger;
  std::string journal;  // file name in the checkpoint folder; empty: none

  void SaveTo(proto::CheckpointManifest* manifest) const override;
  void RestoreFrom(const proto::CheckpointManifest& manifest) override;
};

// The parts a checkpoint gathers; each saves and restores its own state.
struct CheckpointParts {
  Saveable* trainer = nullptr;
  Saveable* replay = nullptr;  // null: the table is not saved (learner.checkpoint_replay off)
  // Counts that describe the replay table: saved and restored with it (without a table a
  // resumed run refills min_size_to_sample before training).
  ManifestPart* limiter = nullptr;
  RunCounters* run = nullptr;
  IngestState* ingest = nullptr;  // with the replay table; null: not kept
};

// The learner's checkpoints in one folder (RUN_DIR/checkpoint). Write(): each part saves
// itself to a new file, then manifest.textproto (idl/checkpoint.proto: the files' sizes and
// checksums and the counters) is replaced atomically, then the previous checkpoint's files
// (and journals it does not name) are removed; a crash at any point leaves one complete checkpoint.
// Restore(): manifest -> configuration compared with this run's (fields marked resume_may_change in
// the schema may differ) -> every file's size and checksum -> each part restores itself. Any
// failure names the file; every check runs before the first part changes, and each part restores
// all or nothing.
class Checkpointer {
 public:
  Checkpointer(std::string dir, const ExperimentConfig& experiment,
               const sim::ScenarioConfig& scenario);

  // Whether the folder holds a manifest (a run that can be resumed).
  bool Exists() const;
  Status Write(const CheckpointParts& parts);
  // Restores every part the checkpoint holds into `parts`; true when it held a replay
  // table (and so also the limiter's counts).
  Result<bool> Restore(const CheckpointParts& parts) const;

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
