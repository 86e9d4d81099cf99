#include "learner/replay_table.h"

#include <algorithm>
#include <stdexcept>

namespace flotilla::learner {

ReplayTable::ReplayTable(const ReplayShape& shape, int64_t capacity, uint64_t seed)
    : shape_(shape),
      capacity_(capacity),
      obs_row_(static_cast<size_t>(shape.num_agents) * shape.obs_dim),
      act_row_(static_cast<size_t>(shape.num_agents) * shape.action_dim),
      agent_row_(static_cast<size_t>(shape.num_agents)),
      rng_(seed, /*stream=*/0x4E9) {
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

void ReplayTable::Sample(int batch, const SampleBuffers& out) {
  std::lock_guard<std::mutex> lock(mu_);
  if (size_ == 0) throw std::logic_error("ReplayTable: Sample() on an empty table");
  for (int b = 0; b < batch; ++b) {
    const size_t slot = rng_.Below(static_cast<uint32_t>(size_));
    std::copy_n(obs_.begin() + slot * obs_row_, obs_row_, out.obs + b * obs_row_);
    std::copy_n(next_obs_.begin() + slot * obs_row_, obs_row_, out.next_obs + b * obs_row_);
    std::copy_n(actions_.begin() + slot * act_row_, act_row_, out.actions + b * act_row_);
    std::copy_n(rewards_.begin() + slot * agent_row_, agent_row_, out.rewards + b * agent_row_);
    std::copy_n(terminal_.begin() + slot * agent_row_, agent_row_, out.terminal + b * agent_row_);
    if (out.policy_version != nullptr) out.policy_version[b] = version_[slot];
    if (out.actor_id != nullptr) out.actor_id[b] = actor_[slot];
  }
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
