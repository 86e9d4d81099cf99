#include "learner/replay_table.h"

#include <algorithm>
#include <fstream>
#include <stdexcept>

#include "common/parallel_for.h"
#include "common/rng_streams.h"

namespace flotilla::learner {

ReplayTable::ReplayTable(const EnvSpec& shape, int64_t capacity, uint64_t seed)
    : shape_(shape),
      capacity_(capacity),
      obs_row_(static_cast<size_t>(shape.num_agents) * shape.obs_dim),
      act_row_(static_cast<size_t>(shape.num_agents) * shape.action_dim),
      agent_row_(static_cast<size_t>(shape.num_agents)),
      rng_(seed, rng_stream::kReplaySampling) {
  if (capacity < 1) throw std::invalid_argument("ReplayTable: capacity must be >= 1");
  const size_t cap = static_cast<size_t>(capacity);
  obs_.resize(cap * obs_row_);
  next_obs_.resize(cap * obs_row_);
  actions_.resize(cap * act_row_);
  rewards_.resize(cap * agent_row_);
  terminal_.resize(cap * agent_row_);
  version_.resize(cap);
  actor_.resize(cap);
}

void ReplayTable::Insert(const TransitionRows& rows) {
  std::lock_guard<std::mutex> lock(mu_);
  for (int t = 0; t < rows.count; ++t) {
    const size_t slot = static_cast<size_t>(next_);
    std::copy_n(rows.obs + t * obs_row_, obs_row_, obs_.begin() + slot * obs_row_);
    std::copy_n(rows.next_obs + t * obs_row_, obs_row_, next_obs_.begin() + slot * obs_row_);
    std::copy_n(rows.actions + t * act_row_, act_row_, actions_.begin() + slot * act_row_);
    std::copy_n(rows.rewards + t * agent_row_, agent_row_, rewards_.begin() + slot * agent_row_);
    for (size_t k = 0; k < agent_row_; ++k) {
      terminal_[slot * agent_row_ + k] = rows.terminal[t * agent_row_ + k] != 0 ? 1.0f : 0.0f;
    }
    version_[slot] = rows.policy_version;
    actor_[slot] = rows.actor_id;
    next_ = (next_ + 1) % capacity_;
    size_ = std::min(size_ + 1, capacity_);
    ++inserted_;
  }
}

void ReplayTable::Sample(int batch, const SampleBuffers& out, ParallelFor* pool) {
  std::lock_guard<std::mutex> lock(mu_);
  if (size_ == 0) throw std::logic_error("ReplayTable: Sample() on an empty table");
  drawn_.resize(static_cast<size_t>(batch));
  for (size_t& slot : drawn_) slot = rng_.Below(static_cast<uint32_t>(size_));
  auto copy = [&](size_t begin, size_t end) {
    // Rows this far ahead are fetched while the current one is copied: a row's fields are
    // seven cache misses in a table larger than the cache.
    constexpr size_t kAhead = 8;
    for (size_t b = begin; b < end; ++b) {
      if (b + kAhead < end) {
        const size_t ahead = drawn_[b + kAhead];
        for (size_t i = 0; i < obs_row_; i += 16) {
          __builtin_prefetch(obs_.data() + ahead * obs_row_ + i);
          __builtin_prefetch(next_obs_.data() + ahead * obs_row_ + i);
        }
        __builtin_prefetch(actions_.data() + ahead * act_row_);
        __builtin_prefetch(rewards_.data() + ahead * agent_row_);
        __builtin_prefetch(terminal_.data() + ahead * agent_row_);
      }
      const size_t slot = drawn_[b];
      std::copy_n(obs_.begin() + slot * obs_row_, obs_row_, out.obs + b * obs_row_);
      std::copy_n(next_obs_.begin() + slot * obs_row_, obs_row_, out.next_obs + b * obs_row_);
      std::copy_n(actions_.begin() + slot * act_row_, act_row_, out.actions + b * act_row_);
      std::copy_n(rewards_.begin() + slot * agent_row_, agent_row_, out.rewards + b * agent_row_);
      std::copy_n(terminal_.begin() + slot * agent_row_, agent_row_, out.terminal + b * agent_row_);
      if (out.policy_version != nullptr) out.policy_version[b] = version_[slot];
      if (out.actor_id != nullptr) out.actor_id[b] = actor_[slot];
    }
  };
  if (pool != nullptr) {
    pool->Run(drawn_.size(), copy);
  } else {
    copy(0, drawn_.size());
  }
}

namespace {

constexpr uint32_t kMagic = 0x50524C46;  // "FLRP"
constexpr uint32_t kFormat = 1;

// The fixed-size head of a replay file; the arrays follow, `size` rows each.
struct FileHead {
  uint32_t magic = kMagic, format = kFormat;
  int32_t num_agents = 0, obs_dim = 0, action_dim = 0, pad = 0;
  int64_t capacity = 0, next = 0, size = 0, inserted = 0;
  Rng::State rng{};
};

template <typename T>
void WriteRows(AtomicFile& out, const std::vector<T>& v, size_t row, int64_t rows) {
  out.Write(v.data(), row * static_cast<size_t>(rows) * sizeof(T));
}

template <typename T>
bool ReadRows(std::ifstream& in, std::vector<T>& v, size_t row, int64_t rows) {
  const size_t n = row * static_cast<size_t>(rows);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  return static_cast<size_t>(in.gcount()) == n * sizeof(T);
}

}  // namespace

void ReplayTable::Save(AtomicFile& out) const {
  std::lock_guard<std::mutex> lock(mu_);
  FileHead head;
  head.num_agents = shape_.num_agents;
  head.obs_dim = shape_.obs_dim;
  head.action_dim = shape_.action_dim;
  head.capacity = capacity_;
  head.next = next_;
  head.size = size_;
  head.inserted = inserted_;
  head.rng = rng_.state();
  out.WriteValue(head);
  // Slots [0, size) are the filled ones: the ring fills from 0 and wraps only when full.
  WriteRows(out, obs_, obs_row_, size_);
  WriteRows(out, next_obs_, obs_row_, size_);
  WriteRows(out, actions_, act_row_, size_);
  WriteRows(out, rewards_, agent_row_, size_);
  WriteRows(out, terminal_, agent_row_, size_);
  WriteRows(out, version_, 1, size_);
  WriteRows(out, actor_, 1, size_);
}

Result<std::unique_ptr<ReplayTable>> ReplayTable::Load(const std::string& path,
                                                       const EnvSpec& shape, int64_t capacity) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::BadInput(path + ": cannot open the replay checkpoint");
  FileHead head;
  in.read(reinterpret_cast<char*>(&head), sizeof(head));
  if (in.gcount() != sizeof(head) || head.magic != kMagic) {
    return Status::BadInput(path + ": not a replay checkpoint (bad header)");
  }
  if (head.format != kFormat) {
    return Status::BadInput(path + ": replay checkpoint format " + std::to_string(head.format) +
                            ", this build reads " + std::to_string(kFormat));
  }
  if (head.num_agents != shape.num_agents || head.obs_dim != shape.obs_dim ||
      head.action_dim != shape.action_dim || head.capacity != capacity) {
    return Status::BadInput(
        path + ": replay of " + std::to_string(head.num_agents) + " agents, obs " +
        std::to_string(head.obs_dim) + ", capacity " + std::to_string(head.capacity) +
        "; this run has " + std::to_string(shape.num_agents) + " agents, obs " +
        std::to_string(shape.obs_dim) + ", capacity " + std::to_string(capacity));
  }
  if (head.size < 0 || head.size > capacity || head.next < 0 || head.next >= capacity ||
      head.inserted < head.size || (head.size < capacity && head.next != head.size)) {
    return Status::BadInput(path + ": inconsistent replay counters (corrupt file?)");
  }
  auto t = std::make_unique<ReplayTable>(shape, capacity, 0);
  const bool complete = ReadRows(in, t->obs_, t->obs_row_, head.size) &&
                        ReadRows(in, t->next_obs_, t->obs_row_, head.size) &&
                        ReadRows(in, t->actions_, t->act_row_, head.size) &&
                        ReadRows(in, t->rewards_, t->agent_row_, head.size) &&
                        ReadRows(in, t->terminal_, t->agent_row_, head.size) &&
                        ReadRows(in, t->version_, 1, head.size) &&
                        ReadRows(in, t->actor_, 1, head.size);
  if (!complete) return Status::BadInput(path + ": replay checkpoint is truncated");
  if (in.peek() != std::ifstream::traits_type::eof()) {
    return Status::BadInput(path + ": replay checkpoint has trailing bytes (corrupt file?)");
  }
  t->next_ = head.next;
  t->size_ = head.size;
  t->inserted_ = head.inserted;
  t->rng_.SetState(head.rng);
  return t;
}

Status ReplayTable::Save(const std::string& path, FileDigest* digest) const {
  AtomicFile f(path);
  Save(f);
  if (Status s = f.Commit(); !s.ok()) return s;
  if (digest != nullptr) *digest = f.digest();
  return Status::Ok();
}

Status ReplayTable::Restore(const std::string& path) {
  Result<std::unique_ptr<ReplayTable>> loaded = Load(path, shape_, capacity_);
  if (!loaded.ok()) return loaded.status();
  ReplayTable& t = *loaded.value();
  std::lock_guard<std::mutex> lock(mu_);
  obs_.swap(t.obs_);
  next_obs_.swap(t.next_obs_);
  actions_.swap(t.actions_);
  rewards_.swap(t.rewards_);
  terminal_.swap(t.terminal_);
  version_.swap(t.version_);
  actor_.swap(t.actor_);
  next_ = t.next_;
  size_ = t.size_;
  inserted_ = t.inserted_;
  rng_ = t.rng_;
  return Status::Ok();
}

int64_t ReplayTable::size() const {
  std::lock_guard<std::mutex> lock(mu_);
  return size_;
}

int64_t ReplayTable::inserted() const {
  std::lock_guard<std::mutex> lock(mu_);
  return inserted_;
}

}  // namespace flotilla::learner
