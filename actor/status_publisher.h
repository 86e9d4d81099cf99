#pragma once

#include <memory>
#include <string>

#include "common/dds_topics.h"
#include "idl/messages.h"

namespace flotilla::actor {

// Writes ActorStatus samples (best-effort, keep-last) for `flotilla top` and the learner.
class StatusPublisher {
 public:
  static Result<std::unique_ptr<StatusPublisher>> Create(const dds::Domain& domain,
                                                         const std::string& run);
  Status Publish(const flotilla_msg_ActorStatus& status);

 private:
  StatusPublisher() = default;
  dds::Endpoint writer_;
};

}  // namespace flotilla::actor
