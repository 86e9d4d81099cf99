#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <mutex>

#include "common/experiment.h"
#include "common/status.h"
#include "learner/saveable.h"

namespace flotilla::learner {

// Keeps training and data collection in step, in the manner of Reverb's SampleToInsertRatio:
// with diff = inserted * samples_per_insert - sampled (items), sampling waits while
// fewer than min_size_to_sample items were inserted or diff would drop below
// min_size_to_sample * samples_per_insert - error_buffer, and the actors are asked to slow
// down while diff exceeds min_size_to_sample * samples_per_insert + error_buffer.
class RateLimiter : public ManifestPart {
 public:
  // Errors name the option; a configuration that can deadlock (error_buffer smaller than
  // one insert's or one batch's worth) is refused.
  static Status Validate(const RateLimiterSettings& o, int64_t batch);
  RateLimiter(const RateLimiterSettings& o, int64_t batch);

  // Records n inserted items and wakes a waiting sampler.
  void Inserted(int64_t n);
  // Waits until a batch may be sampled, or the timeout passes (false), or Cancel() (false).
  bool AwaitSample(std::chrono::milliseconds timeout);
  // Records one sampled batch.
  void Sampled();
  // Whether a batch could be sampled now, were `pending` more batches recorded first (a
  // learner group votes on its next update during the current one, before its Sampled()).
  bool CanSampleAfter(int64_t pending) const;
  // True while the inserters are so far ahead that they should slow down.
  bool InsertsAhead() const;
  // The insert rate (items/s, all inserters together) to hold at a measured sampling rate
  // (items/s), so inserters pace themselves rather than burst into the slow-down line: from
  // 1.5 x the rate that keeps diff level, half an error_buffer below the line, down to 0.5 x
  // at it, so they settle a quarter error_buffer below it. 0 (insert at will) when pacing is
  // off, before sampling starts, or further below the line.
  double PaceInsertsPerS(double sampled_per_s) const;
  void Cancel();
  // Continues from a checkpoint's counters.
  void Restore(int64_t inserted, int64_t sampled);
  // ManifestPart: the inserted and sampled counts (limiter_inserted, limiter_sampled).
  void SaveTo(proto::CheckpointManifest* manifest) const override;
  void RestoreFrom(const proto::CheckpointManifest& manifest) override;

  int64_t inserted() const;
  int64_t sampled() const;
  // Threads inside AwaitSample now: lets a caller (and the tests) act once a sampler waits.
  int waiting() const;

 private:
  bool CanSampleLocked(int64_t pending = 0) const;
  double DiffLocked() const;
  double MaxDiff() const;  // the slow-down line

  const RateLimiterSettings o_;
  const int64_t batch_;
  mutable std::mutex mu_;
  std::condition_variable cv_;
  int64_t inserted_ = 0;  // guarded by mu_
  int64_t sampled_ = 0;   // guarded by mu_ (items)
  bool cancelled_ = false;
  int waiting_ = 0;  // guarded by mu_
};

}  // namespace flotilla::learner
