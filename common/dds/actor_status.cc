#include "common/dds/actor_status.h"

namespace flotilla::dds {

Result<std::unique_ptr<ActorStatusWriter>> ActorStatusWriter::Create(const Domain& domain,
                                                                     const std::string& run) {
  std::unique_ptr<ActorStatusWriter> p(new ActorStatusWriter());
  auto w = OpenWriter(domain, run, &flotilla_msg_ActorStatus_desc, kActorStatusTopic, StatusQos());
  if (!w.ok()) return w.status();
  p->writer_ = std::move(w).value();
  return p;
}

Status ActorStatusWriter::Publish(const flotilla_msg_ActorStatus& status) {
  return WriteNow(writer_, &status, "dds_write(ActorStatus)");
}

Result<std::unique_ptr<ActorStatusReader>> ActorStatusReader::Open(const Domain& domain,
                                                                   const std::string& run) {
  std::unique_ptr<ActorStatusReader> r(new ActorStatusReader());
  auto reader =
      OpenReader(domain, run, &flotilla_msg_ActorStatus_desc, kActorStatusTopic, StatusQos());
  if (!reader.ok()) return reader.status();
  r->reader_ = std::move(reader).value();
  return r;
}

int ActorStatusReader::TakeAll(const std::function<void(const flotilla_msg_ActorStatus&)>& fn) {
  return TakeEach<flotilla_msg_ActorStatus>(reader_, fn);
}

}  // namespace flotilla::dds
