#include "learner/durable_ingest.h"

#include <chrono>
#include <cstdio>
#include <utility>

#include "common/dds/transition_codec.h"
#include "common/log.h"

namespace flotilla::learner {

DurableIngest::DurableIngest(ReplayTable* replay, RateLimiter* limiter, EpisodeAssembler* episodes,
                             const EnvSpec& spec, std::string journal_dir)
    : replay_(replay),
      limiter_(limiter),
      episodes_(episodes),
      spec_(spec),
      journal_dir_(std::move(journal_dir)) {}

Status DurableIngest::StartFresh() {
  if (!journaling()) return Status::Ok();
  state_.journal = "journal-start.bin";
  std::remove((journal_dir_ + "/" + state_.journal).c_str());
  return OpenJournal();
}

Status DurableIngest::OpenJournal() {
  auto journal = IngestJournal::Open(journal_dir_ + "/" + state_.journal, spec_);
  if (!journal.ok()) return journal.status();
  journal_ = std::move(journal).value();
  return Status::Ok();
}

Status DurableIngest::Resume(IngestState restored, const std::string& run,
                             const std::string& manifest, dds::SequenceTracker* ledger,
                             uint64_t* transitions) {
  state_ = std::move(restored);
  if (!journaling()) return Status::Ok();
  // A checkpoint of a build before journals names none: journal from here on, under a name
  // that a resume from the same checkpoint reads again.
  if (state_.journal.empty()) state_.journal = "journal-resumed.bin";
  const std::string& name = state_.journal;
  if (name.find('/') != std::string::npos) {
    return Status::BadInput(manifest + ": journal '" + name +
                            "' is not a file name in the checkpoint folder (corrupt manifest?)");
  }
  const std::string path = journal_dir_ + "/" + name;
  const auto now = std::chrono::steady_clock::now();
  Result<JournalReplay> r =
      IngestJournal::Replay(path, run, spec_, [&](const flotilla_msg_TransitionBatch& b) {
        if (!ledger->Wanted(b.actor_id, b.actor_incarnation, b.sequence_number)) return;
        Insert(b);
        ledger->Observe(b.actor_id, b.actor_incarnation, b.sequence_number, b.unacked_from, b.count,
                        b.policy_version, now);
        *transitions += b.count;
      });
  if (!r.ok()) return r.status();
  log::Info("journal {}: {} batches ({} transitions) since the checkpoint replayed{}", name,
            r.value().batches, r.value().transitions,
            r.value().torn_bytes > 0
                ? " (a torn tail of " + std::to_string(r.value().torn_bytes) + " bytes cut off)"
                : std::string());
  return OpenJournal();  // appends continue after the last good record
}

void DurableIngest::Accept(const flotilla_msg_TransitionBatch& b) {
  // Journaled before the ledger entry: an acknowledged batch is always in the journal.
  // Checkpoint swaps journal_ only while the ingest is paused.
  if (journal_ && !failed_) {
    if (Status s = journal_->Append(b); !s.ok()) {
      failed_ = true;
      log::Error("{}; acknowledgements stop, the actors keep their batches", s.message());
    }
  }
  Insert(b);
}

void DurableIngest::Insert(const flotilla_msg_TransitionBatch& b) {
  if (episodes_ != nullptr) {
    episodes_->Insert({b.obs._buffer, b.actions._buffer, b.rewards._buffer, b.terminal._buffer,
                       b.truncated._buffer, static_cast<int>(b.count), b.policy_version, b.actor_id,
                       b.sequence_number, b.num_envs, b.first_env});
    return;
  }
  replay_->Insert({b.obs._buffer, b.actions._buffer, b.rewards._buffer,
                   dds::NextObservations(b, &next_obs_scratch_), b.terminal._buffer,
                   static_cast<int>(b.count), b.policy_version, b.actor_id});
  limiter_->Inserted(b.count);
}

Status DurableIngest::Checkpoint(int64_t updates, std::vector<dds::ActorRecord> ledger,
                                 const std::function<Status(IngestState*)>& write) {
  if (!journaling()) return write(nullptr);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                      std::chrono::system_clock::now().time_since_epoch())
                      .count();
  IngestState next;
  next.journal = "journal-" + std::to_string(updates) + "-" + std::to_string(ms) + ".bin";
  next.ledger = std::move(ledger);
  auto journal = IngestJournal::Open(journal_dir_ + "/" + next.journal, spec_);
  if (!journal.ok()) return journal.status();
  if (Status s = write(&next); !s.ok()) {
    std::remove(journal.value()->path().c_str());  // the old journal goes on
    return s;
  }
  journal_ = std::move(journal).value();
  state_ = std::move(next);
  failed_ = false;  // the new checkpoint holds everything the failed journal missed
  return Status::Ok();
}

}  // namespace flotilla::learner
