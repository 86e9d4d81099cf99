#include "actor/status_publisher.h"

#include "common/dds_topics.h"

namespace flotilla::actor {

Result<std::unique_ptr<StatusPublisher>> StatusPublisher::Create(const dds::Domain& domain,
                                                                 const std::string& run) {
  std::unique_ptr<StatusPublisher> p(new StatusPublisher());
  auto w = dds::OpenWriter(domain, run, &flotilla_msg_ActorStatus_desc, dds::kActorStatusTopic,
                           dds::StatusQos());
  if (!w.ok()) return w.status();
  p->writer_ = std::move(w).value();
  return p;
}

Status StatusPublisher::Publish(const flotilla_msg_ActorStatus& status) {
  return dds::WriteNow(writer_, &status, "dds_write(ActorStatus)");
}

}  // namespace flotilla::actor
