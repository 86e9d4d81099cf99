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
  void* buf[1] = {nullptr};
  dds_sample_info_t info;
  while (dds_take(reader_.endpoint.get(), buf, &info, 1, 1) > 0) {
    if (info.valid_data) {
      slow_down_ = static_cast<const flotilla_msg_LearnerStatus*>(buf[0])->slow_down;
      heard_at_ = now;
    }
    dds_return_loan(reader_.endpoint.get(), buf, 1);
    buf[0] = nullptr;
  }
  return slow_down_ && now - heard_at_ < stale_after_;
}

}  // namespace flotilla::actor
