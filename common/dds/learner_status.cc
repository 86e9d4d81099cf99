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
  r->stale_after_ = stale_after;
  dds_listener_t* listener = dds_create_listener(r.get());
  dds_lset_data_available(listener, &LearnerStatusReader::OnDataAvailable);
  auto reader = OpenReader(domain, run, &flotilla_msg_LearnerStatus_desc, kLearnerStatusTopic,
                           StatusQos(), listener);
  dds_delete_listener(listener);
  if (!reader.ok()) return reader.status();
  r->reader_ = std::move(reader).value();
  return r;
}

LearnerStatusReader::~LearnerStatusReader() {
  // No listener call may run while the object goes away: detach it first.
  if (reader_.endpoint.get() > 0) dds_set_listener(reader_.endpoint.get(), nullptr);
}

void LearnerStatusReader::OnDataAvailable(dds_entity_t reader, void* self) {
  auto* r = static_cast<LearnerStatusReader*>(self);
  // The listener can fire while Open is still moving the reader into place: take through
  // the handle it is given.
  TakeEach<flotilla_msg_LearnerStatus>(reader, [r](const flotilla_msg_LearnerStatus& st) {
    r->slow_down_ = st.slow_down;
    r->heard_ns_ =
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
            .count();
  });
}

LearnerStatusReader::Clock::time_point LearnerStatusReader::heard_at() const {
  return Clock::time_point(
      std::chrono::duration_cast<Clock::duration>(std::chrono::nanoseconds(heard_ns_.load())));
}

bool LearnerStatusReader::SlowDown(Clock::time_point now) const {
  return slow_down_ && heard_ns_ != 0 && now - heard_at() < stale_after_;
}

bool LearnerStatusReader::WentSilent(Clock::time_point now) const {
  return heard_ns_ != 0 && now - heard_at() >= stale_after_;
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
