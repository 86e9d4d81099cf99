#include "actor/learner_status_reader.h"

#include "idl/messages.h"

namespace flotilla::actor {

Result<std::unique_ptr<LearnerStatusReader>> LearnerStatusReader::Open(
    const dds::Domain& domain, const std::string& run, Clock::duration stale_after) {
  std::unique_ptr<LearnerStatusReader> r(new LearnerStatusReader());
  auto reader = dds::OpenReader(domain, run, &flotilla_msg_LearnerStatus_desc,
                                dds::kLearnerStatusTopic, dds::StatusQos());
  if (!reader.ok()) return reader.status();
  r->reader_ = std::move(reader).value();
  r->stale_after_ = stale_after;
  return r;
}

bool LearnerStatusReader::SlowDown(Clock::time_point now) {
  dds::TakeEach<flotilla_msg_LearnerStatus>(reader_, [&](const flotilla_msg_LearnerStatus& st) {
    slow_down_ = st.slow_down;
    heard_at_ = now;
  });
  return slow_down_ && now - heard_at_ < stale_after_;
}

}  // namespace flotilla::actor
