#include "common/dds/transition_sender.h"

#include <algorithm>
#include <cstring>
#include <thread>

namespace flotilla::dds {
namespace {

constexpr std::chrono::milliseconds kFirstBackoff{10};
constexpr std::chrono::milliseconds kMaxBackoff{1000};
constexpr std::chrono::milliseconds kMatchRecheck{20};

}  // namespace

TransitionSender::TransitionSender(std::string run, uint32_t actor_id, uint64_t incarnation,
                                   EnvSpec spec, size_t cap, bool retain)
    : run_(std::move(run)),
      actor_id_(actor_id),
      incarnation_(incarnation),
      spec_(spec),
      queue_(cap, retain) {}

Result<std::unique_ptr<TransitionSender>> TransitionSender::Create(
    const Domain& domain, const std::string& run, uint32_t actor_id, const EnvSpec& spec,
    int write_timeout_ms, size_t memory_cap_bytes, uint64_t incarnation, bool retain) {
  std::unique_ptr<TransitionSender> s(
      new TransitionSender(run, actor_id, incarnation, spec, memory_cap_bytes, retain));
  auto writer = OpenWriter(domain, run, &flotilla_msg_TransitionBatch_desc, kTransitionsTopic,
                           TransitionQos(write_timeout_ms));
  if (!writer.ok()) return writer.status();
  s->writer_ = std::move(writer).value();
  return s;
}

void TransitionSender::Enqueue(OwnedBatch batch) {
  Enqueue(std::make_shared<const OwnedBatch>(std::move(batch)));
}

void TransitionSender::Enqueue(std::shared_ptr<const OwnedBatch> batch) {
  std::lock_guard<std::mutex> lock(mu_);
  queue_.Push(std::move(batch));
}

void TransitionSender::Acknowledge(uint64_t next_sequence) {
  std::lock_guard<std::mutex> lock(mu_);
  queue_.Acknowledge(next_sequence);
}

void TransitionSender::Rewind(uint64_t from) {
  std::lock_guard<std::mutex> lock(mu_);
  queue_.Rewind(from);
}

SenderCounters TransitionSender::counters() const {
  std::lock_guard<std::mutex> lock(mu_);
  return queue_.counters();
}

bool TransitionSender::Idle() const {
  std::lock_guard<std::mutex> lock(mu_);
  return queue_.empty() || held_;
}

bool TransitionSender::learner_matched() const {
  dds_publication_matched_status_t st;
  if (dds_get_publication_matched_status(writer_.endpoint.get(), &st) < 0) return false;
  return st.current_count > 0;
}

dds_return_t TransitionSender::Write(const SendQueue::Item& q, uint64_t unacked_from) {
  flotilla_msg_TransitionBatch m;
  std::memset(&m, 0, sizeof(m));
  m.run = const_cast<char*>(run_.c_str());
  m.actor_id = actor_id_;
  m.actor_incarnation = incarnation_;
  m.sequence_number = q.sequence;
  m.unacked_from = unacked_from;
  m.num_agents = static_cast<uint32_t>(spec_.num_agents);
  m.obs_dim = static_cast<uint32_t>(spec_.obs_dim);
  m.action_dim = static_cast<uint32_t>(spec_.action_dim);
  ViewAsSample(*q.batch, &m);
  return dds_write(writer_.endpoint.get(), &m);
}

void TransitionSender::Pump() {
  if (Idle()) return;
  const auto now = std::chrono::steady_clock::now();
  if (now < retry_at_) return;
  // Without a matched learner a write would go nowhere: keep the data instead. The match
  // is re-read every kMatchRecheck (the query takes locks; a learner appearing or going
  // is noticed that much later, a lease takes far longer anyway).
  if (now >= match_checked_at_ + kMatchRecheck || !matched_) {
    matched_ = learner_matched();
    match_checked_at_ = now;
  }
  if (!matched_) return;
  bool wrote = false;
  for (;;) {
    // A copy: producers may push (and drop unnumbered batches) while this one is written;
    // the front, numbered, stays the front, as only this thread pops or rewinds.
    SendQueue::Item item;
    uint64_t unacked_from = 0;
    {
      std::lock_guard<std::mutex> lock(mu_);
      if (queue_.empty() || held_) break;
      item = queue_.Front();
      unacked_from = queue_.unacked_from();
    }
    const dds_return_t rc = Write(item, unacked_from);
    std::lock_guard<std::mutex> lock(mu_);
    if (rc == DDS_RETCODE_OK) {
      queue_.PopSent();
      backoff_ = std::chrono::milliseconds(0);
      wrote = true;
      continue;
    }
    // Back-pressure (TIMEOUT) or a transient error: keep the batch, retry later.
    queue_.CountTimeout();
    backoff_ = std::min(kMaxBackoff, backoff_.count() == 0 ? kFirstBackoff : 2 * backoff_);
    retry_at_ = std::chrono::steady_clock::now() + backoff_;
    break;
  }
  if (wrote) dds_write_flush(writer_.endpoint.get());
}

bool TransitionSender::Drain(std::chrono::steady_clock::time_point deadline) {
  // The last chance to deliver: try even a learner that went silent.
  held_ = false;
  while (!Idle() && std::chrono::steady_clock::now() < deadline) {
    Pump();
    if (!Idle()) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (!Idle()) return false;
  // Written is not delivered: wait until the learner acknowledged everything.
  const auto left = std::chrono::duration_cast<std::chrono::nanoseconds>(
      deadline - std::chrono::steady_clock::now());
  return dds_wait_for_acks(writer_.endpoint.get(), std::max<int64_t>(0, left.count())) ==
         DDS_RETCODE_OK;
}

}  // namespace flotilla::dds
