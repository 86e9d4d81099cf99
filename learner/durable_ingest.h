#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/dds/sequence_tracker.h"
#include "common/env_spec.h"
#include "common/status.h"
#include "idl/messages.h"
#include "learner/checkpoint.h"
#include "learner/episode_assembler.h"
#include "learner/ingest_journal.h"
#include "learner/rate_limiter.h"
#include "learner/replay_table.h"

namespace flotilla::learner {

// Where every accepted batch goes, and what makes it durable. Data path (the ingest thread):
// Accept -> the journal of the batches since the newest checkpoint, before the ingest's ledger
// entry, so every batch the learner acknowledges is in a file -> the replay table and the rate
// limiter's count (MADDPG/DDPG), or the episode assembler (REINFORCE). A failed append stops
// the acknowledgements (the actors keep their batches) until a checkpoint holds everything.
// Checkpoint switches to a new journal; the caller runs it while the ingest is paused.
class DurableIngest {
 public:
  // replay and limiter (off-policy) or episodes (on-policy); `journal_dir` empty: no journal
  // (learner.checkpoint_replay off, or REINFORCE).
  DurableIngest(ReplayTable* replay, RateLimiter* limiter, EpisodeAssembler* episodes,
                const EnvSpec& spec, std::string journal_dir);

  // A fresh run's journal, until the first checkpoint names one of its own.
  Status StartFresh();
  // A resumed run: the batches the journal of `restored` holds after its checkpoint go into
  // the replay table and `ledger` (those of actor lives `ledger` wants, of run `run`), and
  // appends continue in that journal. `transitions` counts them; `manifest` names the
  // checkpoint in errors.
  Status Resume(IngestState restored, const std::string& run, const std::string& manifest,
                dds::SequenceTracker* ledger, uint64_t* transitions);

  // The ingest's sink, on its thread.
  void Accept(const flotilla_msg_TransitionBatch& b);

  // A checkpoint at `updates` whose ledger is `ledger`: `write` saves it, given the ingest
  // state to record (null without a journal). Once it has, appends go to the new journal
  // that state names, and acknowledgements resume; if it fails, the old journal goes on.
  Status Checkpoint(int64_t updates, std::vector<dds::ActorRecord> ledger,
                    const std::function<Status(IngestState*)>& write);

  bool journaling() const { return !journal_dir_.empty(); }
  // Whether what was received may be acknowledged: false after an append failed.
  bool durable() const { return !failed_; }
  const IngestState& state() const { return state_; }

 private:
  // Opens state_.journal in the journal folder for appending.
  Status OpenJournal();
  // A validated batch into the replay table and the limiter's count, or the assembler.
  void Insert(const flotilla_msg_TransitionBatch& b);

  ReplayTable* const replay_;
  RateLimiter* const limiter_;
  EpisodeAssembler* const episodes_;
  const EnvSpec spec_;
  const std::string journal_dir_;
  std::unique_ptr<IngestJournal> journal_;
  IngestState state_;  // the journal's name and the ledger the newest checkpoint holds
  std::atomic<bool> failed_{false};
  // Insert's rebuilt next_obs: the journal replay and the ingest never overlap.
  std::vector<float> next_obs_scratch_;
};

}  // namespace flotilla::learner
