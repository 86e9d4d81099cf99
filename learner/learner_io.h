#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "common/dds/sequence_tracker.h"
#include "common/dds/transition_ingest.h"
#include "common/status.h"
#include "idl/messages.h"
#include "learner/update_loop.h"

namespace flotilla::learner {

// What the learner reads of the ingest that feeds it (dds::TransitionIngest in a process;
// a test may feed batches itself).
class BatchSource {
 public:
  virtual ~BatchSource() = default;
  virtual dds::IngestCounters counters() const = 0;
  virtual std::vector<dds::ActorRecord> actors() const = 0;
  // Every actor life's record, for the checkpoint.
  virtual std::vector<dds::ActorRecord> ledger() const = 0;
  // Runs fn while no batch is between its duplicate check and its ledger entry, so fn sees
  // the sink's state and the ledger agree (a checkpoint).
  virtual Status WhilePaused(const std::function<Status()>& fn) = 0;
};

using StatusSink = std::function<void(const flotilla_msg_LearnerStatus&)>;
// Hands every actor status sample that arrived since the last call to the visitor.
using ActorStatusSource =
    std::function<void(const std::function<void(const flotilla_msg_ActorStatus&)>&)>;

// The learner's ends of the transport: over DDS (BuildLearner) or in one process (tests).
struct LearnerIo {
  std::unique_ptr<BatchSource> batches;  // its thread writes into the learner's parts
  PublishPolicy publish_policy;
  StatusSink publish_status;
  ActorStatusSource take_actor_status;
};

}  // namespace flotilla::learner
