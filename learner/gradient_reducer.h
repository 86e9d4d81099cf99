#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/status.h"

namespace flotilla::learner {

// What a trainer needs of a data-parallel group of learners: each rank computes its share of
// the global batch's loss gradient on the rows it sampled from its own replay shard, and
// every rank then steps with their sum, so the networks stay identical. Without a group (one
// learner) a trainer has none. A failure stays: every later call returns it at once, and the
// trainer leaves its networks as they are, for the loop to stop on status().
class GradientReducer {
 public:
  virtual ~GradientReducer() = default;
  virtual int rank() const = 0;
  virtual int world_size() const = 0;
  // Replaces data[0, n) on every rank by its sum over the ranks, the same bits on each. A
  // rank gone or silent past the group's timeout is an error naming it; the run must stop.
  virtual Status AllReduceSum(float* data, size_t n) = 0;
  // Whether every rank holds the same `digest` (of its parameters, after `updates`
  // updates); an error names the first rank whose digest differs from rank 0's.
  virtual Status CheckAgreement(uint64_t digest, int64_t updates) = 0;
  // Every rank's `value`, in rank order.
  virtual Result<std::vector<int64_t>> AllGather(int64_t value) = 0;
  // Replaces `bytes` on every rank by rank 0's (e.g. its networks, for ranks that resumed
  // from an older checkpoint).
  virtual Status Broadcast(std::string* bytes) = 0;
  // The first failure of any call, or ok.
  virtual Status status() const = 0;
};

// Passes every call on to another reducer (`inner`, which must outlive it): the base of
// wrappers that change or watch some of the calls.
class ForwardingReducer : public GradientReducer {
 public:
  explicit ForwardingReducer(GradientReducer* inner) : inner_(inner) {}
  int rank() const override { return inner_->rank(); }
  int world_size() const override { return inner_->world_size(); }
  Status AllReduceSum(float* data, size_t n) override { return inner_->AllReduceSum(data, n); }
  Status CheckAgreement(uint64_t digest, int64_t updates) override {
    return inner_->CheckAgreement(digest, updates);
  }
  Result<std::vector<int64_t>> AllGather(int64_t value) override {
    return inner_->AllGather(value);
  }
  Status Broadcast(std::string* bytes) override { return inner_->Broadcast(bytes); }
  Status status() const override { return inner_->status(); }

 protected:
  GradientReducer* inner() const { return inner_; }

 private:
  GradientReducer* inner_;
};

}  // namespace flotilla::learner
