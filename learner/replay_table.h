#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/env_spec.h"
#include "common/rng.h"
#include "common/status.h"
#include "learner/saveable.h"

namespace flotilla {
class ParallelFor;
}  // namespace flotilla

namespace flotilla::learner {

// Where Sample() writes a batch of B transitions; row-major [B][K][dim], any of the
// pointers may point into preallocated tensors. `terminal` holds 1.0 for a terminal state.
struct SampleBuffers {
  float* obs = nullptr;                // B * K * obs_dim
  float* actions = nullptr;            // B * K * action_dim
  float* rewards = nullptr;            // B * K
  float* next_obs = nullptr;           // B * K * obs_dim
  float* terminal = nullptr;           // B * K
  uint64_t* policy_version = nullptr;  // B, optional
  uint32_t* actor_id = nullptr;        // B, optional
};

// Transitions in one insertion call, in the TransitionBatch layout ([count][K][dim]).
struct TransitionRows {
  const float* obs;
  const float* actions;
  const float* rewards;
  const float* next_obs;
  const uint8_t* terminal;  // count * K
  int count;
  uint64_t policy_version;
  uint32_t actor_id;
};

// A FIFO ring of transitions in contiguous float storage, one array per field (structure
// of arrays), with uniform sampling. Data path: Insert (ingest thread) -> ring, evicting the
// oldest beyond capacity -> Sample (trainer thread) copies B uniformly drawn rows into the
// caller's buffers. One mutex makes it safe for one inserting and one sampling thread; the
// sampling thread holds it while its pool copies.
class ReplayTable : public Saveable {
 public:
  ReplayTable(const EnvSpec& shape, int64_t capacity, uint64_t seed);

  void Insert(const TransitionRows& rows);
  // Copies `batch` uniformly sampled transitions (with replacement). Requires size() > 0.
  // The rows are drawn in order on the calling thread; with a pool, its threads copy them
  // (gathers from a table larger than the cache wait on memory, and the trainer's other
  // threads would wait for them). The same rows come out either way.
  void Sample(int batch, const SampleBuffers& out, ParallelFor* pool = nullptr);

  // Writes the stored rows, ring position, counters and sampling RNG state to `out`, so
  // a loaded table inserts, evicts and samples exactly as this one would have.
  void Save(AtomicFile& out) const;
  // Reads what Save() wrote into a new table of this shape and capacity. A file of another
  // shape or capacity, truncated or inconsistent, is refused with a message naming it.
  static Result<std::unique_ptr<ReplayTable>> Load(const std::string& path, const EnvSpec& shape,
                                                   int64_t capacity);

  // Saveable: Save(AtomicFile) into `path`; Restore() replaces this table's contents with
  // a file Load() accepts, or leaves it untouched.
  Status Save(const std::string& path, FileDigest* digest) const override;
  Status Restore(const std::string& path) override;

  int64_t size() const;
  int64_t capacity() const { return capacity_; }
  int64_t inserted() const;  // ever, including evicted ones
  const EnvSpec& shape() const { return shape_; }

 private:
  const EnvSpec shape_;
  const int64_t capacity_;
  const size_t obs_row_, act_row_, agent_row_;
  mutable std::mutex mu_;
  std::vector<float> obs_, actions_, rewards_, next_obs_, terminal_;  // guarded by mu_
  std::vector<uint64_t> version_;                                     // guarded by mu_
  std::vector<uint32_t> actor_;                                       // guarded by mu_
  int64_t next_ = 0;           // guarded by mu_: slot the next insert writes
  int64_t size_ = 0;           // guarded by mu_
  int64_t inserted_ = 0;       // guarded by mu_
  Rng rng_;                    // guarded by mu_
  std::vector<size_t> drawn_;  // guarded by mu_: the slots of the batch being sampled
};

}  // namespace flotilla::learner
