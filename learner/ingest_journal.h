#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "common/env_spec.h"
#include "common/status.h"
#include "idl/messages.h"

namespace flotilla::learner {

// What reading a journal found.
struct JournalReplay {
  uint64_t batches = 0;
  uint64_t transitions = 0;
  uint64_t torn_bytes = 0;  // an incomplete or damaged tail, cut off (a kill mid-write)
};

// The batches the learner accepted since its newest checkpoint, appended to one file as they
// arrive, so a learner killed between checkpoints loses none it acknowledged: a resumed one
// reads the checkpoint, then the journal the checkpoint names. Each record is a header
// (magic, length, checksum of the body) and the batch's header fields and arrays; a write is
// one write(2), in the kernel's page cache once it returns, so it survives the process. Data
// path: ingest thread -> Append -> file; at a resume Replay -> ValidateBatch -> the sink.
class IngestJournal {
 public:
  // Opens `path` for appending (created if missing) for batches of `spec`.
  static Result<std::unique_ptr<IngestJournal>> Open(const std::string& path, const EnvSpec& spec);
  ~IngestJournal();
  IngestJournal(const IngestJournal&) = delete;
  IngestJournal& operator=(const IngestJournal&) = delete;

  // Appends one accepted batch (of this journal's spec). Errors name the file.
  Status Append(const flotilla_msg_TransitionBatch& b);
  const std::string& path() const { return path_; }

  // Hands every intact record of `path` to fn, in order, as a batch of run `run` that passed
  // ValidateBatch; stops at the first record that is torn or fails a check and truncates
  // the file there, so appends continue after the last good record. A missing file is
  // empty. Errors: a file that cannot be read or cut.
  static Result<JournalReplay> Replay(
      const std::string& path, const std::string& run, const EnvSpec& spec,
      const std::function<void(const flotilla_msg_TransitionBatch&)>& fn);

 private:
  IngestJournal(std::string path, EnvSpec spec, int fd)
      : path_(std::move(path)), spec_(spec), fd_(fd) {}

  std::string path_;
  EnvSpec spec_;
  int fd_ = -1;
  std::string buffer_;  // one record, reused
};

}  // namespace flotilla::learner
