#include "common/dds/learner_status.h"

#include <cmath>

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

Result<std::unique_ptr<LearnerStatusReader>> LearnerStatusReader::Open(const Domain& domain,
                                                                       const std::string& run,
                                                                       Clock::duration stale_after,
                                                                       uint32_t actor_id,
                                                                       uint64_t actor_incarnation) {
  std::unique_ptr<LearnerStatusReader> r(new LearnerStatusReader());
  r->stale_after_ = stale_after;
  r->actor_id_ = actor_id;
  r->actor_incarnation_ = actor_incarnation;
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
    r->pace_ = std::isfinite(st.actor_pace) && st.actor_pace > 0 ? st.actor_pace : 0.0;
    LearnerAck ack{st.incarnation, 0};
    for (uint32_t i = 0; i < st.acks._length; ++i) {
      const flotilla_msg_IngestAck& a = st.acks._buffer[i];
      if (a.actor_id == r->actor_id_ && a.actor_incarnation == r->actor_incarnation_) {
        ack.next_sequence = a.next_sequence;
      }
    }
    {
      std::lock_guard<std::mutex> lock(r->ack_mu_);
      r->ack_ = ack;
    }
    r->heard_ns_ =
        std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
            .count();
  });
}

LearnerStatusReader::Clock::time_point LearnerStatusReader::heard_at() const {
  return Clock::time_point(
      std::chrono::duration_cast<Clock::duration>(std::chrono::nanoseconds(heard_ns_.load())));
}

LearnerAck LearnerStatusReader::ack() const {
  std::lock_guard<std::mutex> lock(ack_mu_);
  return ack_;
}

bool LearnerStatusReader::SlowDown(Clock::time_point now) const {
  return slow_down_ && heard_ns_ != 0 && now - heard_at() < stale_after_;
}

double LearnerStatusReader::Pace(Clock::time_point now) const {
  return heard_ns_ != 0 && now - heard_at() < stale_after_ ? pace_.load() : 0.0;
}

bool LearnerStatusReader::WentSilent(Clock::time_point now) const {
  return heard_ns_ != 0 && now - heard_at() >= stale_after_;
}

Result<std::unique_ptr<LearnerStatusFeed>> LearnerStatusFeed::Open(const Domain& domain,
                                                                   const std::string& run) {
  std::unique_ptr<LearnerStatusFeed> f(new LearnerStatusFeed());
  // Every rank of a data-parallel group writes in its shard's partition.
  auto reader = OpenReader(domain, std::vector<std::string>{run, AllShardsPattern(run)},
                           &flotilla_msg_LearnerStatus_desc, kLearnerStatusTopic, StatusQos());
  if (!reader.ok()) return reader.status();
  f->reader_ = std::move(reader).value();
  return f;
}

int LearnerStatusFeed::TakeAll(const std::function<void(const flotilla_msg_LearnerStatus&)>& fn) {
  return TakeEach<flotilla_msg_LearnerStatus>(reader_, fn);
}

}  // namespace flotilla::dds
