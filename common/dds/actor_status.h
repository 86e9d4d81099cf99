#pragma once

#include <functional>
#include <memory>
#include <string>

#include "common/dds/topics.h"
#include "idl/messages.h"

namespace flotilla::dds {

// Both ends of the ActorStatus topic (best-effort, keep-last 1 per actor): each actor
// writes one sample per status period; the learner and `flotilla top` read them.
class ActorStatusWriter {
 public:
  static Result<std::unique_ptr<ActorStatusWriter>> Create(const Domain& domain,
                                                           const std::string& run);
  Status Publish(const flotilla_msg_ActorStatus& status);

 private:
  ActorStatusWriter() = default;
  Endpoint writer_;
};

class ActorStatusReader {
 public:
  static Result<std::unique_ptr<ActorStatusReader>> Open(const Domain& domain,
                                                         const std::string& run);
  // Calls fn for every status sample that arrived since the last call; returns how many.
  int TakeAll(const std::function<void(const flotilla_msg_ActorStatus&)>& fn);

 private:
  ActorStatusReader() = default;
  Endpoint reader_;
};

}  // namespace flotilla::dds
