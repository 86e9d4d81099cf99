#include "common/dds/learner_status.h"

namespace flotilla::dds {

Result<std::unique_ptr<LearnerStatusWriter>> LearnerStatusWriter::Create(const Domain& domain,
                                                                         const std::string& run) {
  std::unique_ptr<LearnerStatusWriter> p(new LearnerStatusWriter());
  auto w =
      OpenWriter(domain, run, &flotilla_msg_LearnerStatus_desc, kLearnerStatusTopic, StatusQos());
  if (!w.ok()) return w.status();
  p->writer_ = std::move(w).value();
  return p;
}

Status LearnerStatusWriter::Publish(const flotilla_msg_LearnerStatus& status) {
  return WriteNow(writer_, &status, "dds_write(LearnerStatus)");
}

Result<std::unique_ptr<LearnerStatusReader>> LearnerStatusReader::Open(
    const Domain& domain, const std::string& run, Clock::duration stale_after) {
  std::unique_ptr<LearnerStatusReader> r(new LearnerStatusReader());
  auto reader =
      OpenReader(domain, run, &flotilla_msg_LearnerStatus_desc, kLearnerStatusTopic, StatusQos());
  if (!reader.ok()) return reader.status();
  r->reader_ = std::move(reader).value();
  r->stale_after_ = stale_after;
  return r;
}

bool LearnerStatusReader::SlowDown(Clock::time_point now) {
  TakeEach<flotilla_msg_LearnerStatus>(reader_, [&](const flotilla_msg_LearnerStatus& st) {
    slow_down_ = st.slow_down;
    heard_ = true;
    heard_at_ = now;
  });
  return slow_down_ && now - heard_at_ < stale_after_;
}

bool LearnerStatusReader::WentSilent(Clock::time_point now) const {
  return heard_ && now - heard_at_ >= stale_after_;
}

Result<std::unique_ptr<LearnerStatusFeed>> LearnerStatusFeed::Open(const Domain& domain,
                                                                   const std::string& run) {
  std::unique_ptr<LearnerStatusFeed> f(new LearnerStatusFeed());
  auto reader =
      OpenReader(domain, run, &flotilla_msg_LearnerStatus_desc, kLearnerStatusTopic, StatusQos());
  if (!reader.ok()) return reader.status();
  f->reader_ = std::move(reader).value();
  return f;
}

int LearnerStatusFeed::TakeAll(const std::function<void(const flotilla_msg_LearnerStatus&)>& fn) {
  return TakeEach<flotilla_msg_LearnerStatus>(reader_, fn);
}

}  // namespace flotilla::dds
