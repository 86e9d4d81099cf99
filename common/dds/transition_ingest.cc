#include "common/dds/transition_ingest.h"

#include <cstring>

namespace flotilla::dds {
namespace {

IngestCounters WithSequences(IngestCounters c, const SequenceCounts& s) {
  static_cast<SequenceCounts&>(c) = s;
  return c;
}

}  // namespace

TransitionIngest::TransitionIngest(std::string run, EnvSpec spec, Sink sink, SequenceTracker ledger)
    : run_(std::move(run)), spec_(spec), sink_(std::move(sink)), sequences_(std::move(ledger)) {}

Result<std::unique_ptr<TransitionIngest>> TransitionIngest::Start(const Domain& domain,
                                                                  const std::string& run,
                                                                  const EnvSpec& spec, Sink sink,
                                                                  SequenceTracker ledger) {
  std::unique_ptr<TransitionIngest> in(
      new TransitionIngest(run, spec, std::move(sink), std::move(ledger)));
  dds_listener_t* listener = dds_create_listener(in.get());
  dds_lset_data_available(listener, &TransitionIngest::OnDataAvailable);
  auto reader = OpenReader(domain, run, &flotilla_msg_TransitionBatch_desc, kTransitionsTopic,
                           TransitionQos(100), listener);
  dds_delete_listener(listener);
  if (!reader.ok()) return reader.status();
  in->reader_ = std::move(reader).value();
  in->thread_ = std::thread([p = in.get()] { p->Loop(); });
  return in;
}

TransitionIngest::~TransitionIngest() {
  stop_ = true;
  // No listener call may run while the ring goes away: detach it first.
  dds_set_listener(reader_.endpoint.get(), nullptr);
  ring_cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  for (flotilla_msg_TransitionBatch& s : ring_) {
    flotilla_msg_TransitionBatch_free(&s, DDS_FREE_CONTENTS);
  }
}

void TransitionIngest::OnDataAvailable(dds_entity_t reader, void* arg) {
  // The listener can fire while Start is still moving the reader into reader_: take through
  // the handle it is given.
  static_cast<TransitionIngest*>(arg)->Fill(reader);
}

void TransitionIngest::Fill(dds_entity_t reader) {
  std::lock_guard<std::mutex> take_lock(take_mu_);
  for (;;) {
    size_t slot;
    {
      std::lock_guard<std::mutex> lock(ring_mu_);
      if (ring_count_ == kRing) {
        left_behind_ = true;  // the ingest thread takes the rest when it catches up
        return;
      }
      slot = (ring_head_ + ring_count_) % kRing;
    }
    void* ptr = &ring_[slot];
    if (dds_take(reader, &ptr, &ring_info_[slot], 1, 1) <= 0) return;
    std::lock_guard<std::mutex> lock(ring_mu_);
    ++ring_count_;
    if (wake_at_ != 0 && ring_count_ >= wake_at_) ring_cv_.notify_one();
  }
}

void TransitionIngest::Loop() {
  bool streaming = false;  // the last wait ended with data in the ring
  while (!stop_) {
    size_t slot;
    {
      std::unique_lock<std::mutex> lock(ring_mu_);
      if (ring_count_ == 0) {
        // While data streams in, one wake-up per few batches: a wake-up per batch cost the
        // receive thread a futex call and this thread a sleep for every 48 KB (README,
        // "Measured"). When idle, the first batch wakes it.
        wake_at_ = streaming ? kWakeBatches : 1;
        ring_cv_.wait_for(lock, streaming ? kStreamingWait : kIdleWait,
                          [this] { return ring_count_ >= wake_at_ || stop_; });
        wake_at_ = 0;
      }
      if (stop_) break;
      streaming = ring_count_ > 0;
      if (ring_count_ == 0) {
        lock.unlock();
        CheckLiveliness();
        Fill(reader_.endpoint.get());  // data the listener left behind while the ring was full
        continue;
      }
      slot = ring_head_;
    }
    Handle(ring_[slot], ring_info_[slot]);
    changed_.notify_all();
    bool drained;
    {
      std::lock_guard<std::mutex> lock(ring_mu_);
      ring_head_ = (ring_head_ + 1) % kRing;
      --ring_count_;
      drained = ring_count_ == 0;
    }
    if (drained) AfterDrain();
  }
}

void TransitionIngest::AfterDrain() {
  // Both take locks the listener needs too: the liveliness query at most every
  // kLivelinessEvery, the take only when the listener left data in the reader.
  const auto now = std::chrono::steady_clock::now();
  if (now >= liveliness_checked_at_ + kLivelinessEvery) {
    liveliness_checked_at_ = now;
    CheckLiveliness();
  }
  bool left;
  {
    std::lock_guard<std::mutex> lock(ring_mu_);
    left = left_behind_;
    left_behind_ = false;
  }
  if (left) Fill(reader_.endpoint.get());
}

void TransitionIngest::Handle(const flotilla_msg_TransitionBatch& b,
                              const dds_sample_info_t& info) {
  if (info.valid_data) {
    Accept(b, info.publication_handle,
           static_cast<double>(dds_time() - info.source_timestamp) / DDS_NSECS_IN_SEC);
  } else if (info.instance_state != DDS_IST_ALIVE) {
    // The actor's writer is gone (no writers left) or it disposed its instance.
    flotilla_msg_TransitionBatch key;
    std::memset(&key, 0, sizeof(key));
    if (dds_instance_get_key(reader_.endpoint.get(), info.instance_handle, &key) >= 0) {
      std::lock_guard<std::mutex> lock(mu_);
      sequences_.MarkGone(key.actor_id);
    }
    flotilla_msg_TransitionBatch_free(&key, DDS_FREE_CONTENTS);
    changed_.notify_all();
  }
}

void TransitionIngest::CheckLiveliness() {
  dds_liveliness_changed_status_t st;
  if (dds_get_liveliness_changed_status(reader_.endpoint.get(), &st) < 0) return;
  if (st.not_alive_count_change <= 0 && st.alive_count_change >= 0) return;
  std::lock_guard<std::mutex> lock(mu_);
  auto it = publication_actor_.find(st.last_publication_handle);
  if (it == publication_actor_.end()) return;
  sequences_.MarkGone(it->second);
  changed_.notify_all();
}

void TransitionIngest::Accept(const flotilla_msg_TransitionBatch& b,
                              dds_instance_handle_t publication, double latency_s) {
  const std::optional<RejectReason> reject = ValidateBatch(b, run_, spec_);
  if (reject) {
    std::lock_guard<std::mutex> lock(mu_);
    ++counters_.rejected[static_cast<int>(*reject)];
    return;
  }
  std::lock_guard<std::mutex> accept(accept_mu_);
  bool wanted;
  {
    std::lock_guard<std::mutex> lock(mu_);
    publication_actor_[publication] = b.actor_id;
    wanted = sequences_.Wanted(b.actor_id, b.actor_incarnation, b.sequence_number);
    if (!wanted) ++counters_.duplicates;
  }
  if (!wanted) return;  // written again after a restart, and held already
  sink_(b);
  std::lock_guard<std::mutex> lock(mu_);
  sequences_.Observe(b.actor_id, b.actor_incarnation, b.sequence_number, b.unacked_from, b.count,
                     b.policy_version, std::chrono::steady_clock::now());
  ++counters_.batches;
  counters_.transitions += b.count;
  counters_.bytes += PayloadBytes(b);
  counters_.latency.Observe(latency_s);
}

IngestCounters TransitionIngest::counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  return WithSequences(counters_, sequences_.counts());
}

std::vector<ActorRecord> TransitionIngest::actors() const {
  std::lock_guard<std::mutex> lock(mu_);
  return sequences_.actors();
}

std::vector<ActorRecord> TransitionIngest::ledger() const {
  std::lock_guard<std::mutex> lock(mu_);
  return sequences_.ledger();
}

bool TransitionIngest::WaitUntil(const std::function<bool(const IngestCounters&)>& pred,
                                 std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mu_);
  return changed_.wait_for(lock, timeout,
                           [&] { return pred(WithSequences(counters_, sequences_.counts())); });
}

}  // namespace flotilla::dds
