#include "actor/status_publisher.h"

#include "common/dds_topics.h"

namespace flotilla::actor {

Result<std::unique_ptr<StatusPublisher>> StatusPublisher::Create(const dds::Domain& domain,
                                                                 const std::string& run) {
  std::unique_ptr<StatusPublisher> p(new StatusPublisher());
  auto pub = dds::RunPublisher(domain, run);
  if (!pub.ok()) return pub.status();
  p->publisher_ = std::move(pub).value();
  auto topic = dds::MakeTopic(domain, &flotilla_msg_ActorStatus_desc, dds::kActorStatusTopic);
  if (!topic.ok()) return topic.status();
  p->topic_ = std::move(topic).value();
  auto writer = dds::MakeWriter(p->publisher_, p->topic_, dds::StatusQos());
  if (!writer.ok()) return writer.status();
  p->writer_ = std::move(writer).value();
  return p;
}

Status StatusPublisher::Publish(const flotilla_msg_ActorStatus& status) {
  if (Status s = dds::Check(dds_write(writer_.get(), &status), "dds_write(ActorStatus)"); !s.ok()) {
    return s;
  }
  // The loopback configuration batches writes (WriteBatch): send this one now.
  dds_write_flush(writer_.get());
  return Status::Ok();
}

}  // namespace flotilla::actor
