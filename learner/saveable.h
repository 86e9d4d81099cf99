#pragma once

#include <string>

#include "common/atomic_file.h"
#include "common/status.h"
#include "idl/checkpoint.pb.h"

namespace flotilla::learner {

// A part of the learner's state that saves itself to a file of its own and restores itself
// from one (trainer, replay table); the Checkpointer only gathers the parts, checks the
// files against its manifest and names them.
class Saveable {
 public:
  virtual ~Saveable() = default;
  // Writes the state to `path` atomically; `digest` receives the file's size and checksum.
  virtual Status Save(const std::string& path, FileDigest* digest) const = 0;
  // Replaces the state with the file's, or leaves it as it was and says why not.
  virtual Status Restore(const std::string& path) = 0;
};

// A part whose state is a few numbers, kept in the checkpoint manifest itself (the rate
// limiter's counts, the run's counters), in the manner of Reverb's rate limiter restoring
// itself from its own checkpoint message.
class ManifestPart {
 public:
  virtual ~ManifestPart() = default;
  virtual void SaveTo(proto::CheckpointManifest* manifest) const = 0;
  virtual void RestoreFrom(const proto::CheckpointManifest& manifest) = 0;
};

}  // namespace flotilla::learner
