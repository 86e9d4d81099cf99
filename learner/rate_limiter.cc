#include "learner/rate_limiter.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace flotilla::learner {

Status RateLimiter::Validate(const RateLimiterSettings& o, int64_t batch) {
  if (!(o.samples_per_insert > 0)) {
    return Status::BadInput("samples_per_insert: must be > 0");
  }
  if (o.min_size_to_sample < 1) return Status::BadInput("min_size_to_sample: must be >= 1");
  if (batch < 1) return Status::BadInput("batch_size: must be >= 1");
  // Between the two limits there must be room for one batch to be sampled and one insert
  // to land, or sampler and inserters can each wait for the other forever.
  const double need = std::max(static_cast<double>(batch), o.samples_per_insert);
  if (o.error_buffer < need) {
    return Status::BadInput(
        "error_buffer: " + std::to_string(o.error_buffer) +
        " can deadlock: it must be at least max(batch_size, samples_per_insert) "
        "= " +
        std::to_string(need));
  }
  return Status::Ok();
}

RateLimiter::RateLimiter(const RateLimiterSettings& o, int64_t batch) : o_(o), batch_(batch) {
  if (Status v = Validate(o, batch); !v.ok()) {
    throw std::invalid_argument("RateLimiter: " + v.message());
  }
}

double RateLimiter::DiffLocked() const {
  return static_cast<double>(inserted_) * o_.samples_per_insert - static_cast<double>(sampled_);
}

bool RateLimiter::CanSampleLocked(int64_t pending) const {
  if (inserted_ < o_.min_size_to_sample) return false;
  const double min_diff =
      static_cast<double>(o_.min_size_to_sample) * o_.samples_per_insert - o_.error_buffer;
  return DiffLocked() - static_cast<double>((pending + 1) * batch_) >= min_diff;
}

bool RateLimiter::CanSampleAfter(int64_t pending) const {
  std::lock_guard<std::mutex> lock(mu_);
  return !cancelled_ && CanSampleLocked(pending);
}

void RateLimiter::Inserted(int64_t n) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    inserted_ += n;
  }
  cv_.notify_all();
}

bool RateLimiter::AwaitSample(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(mu_);
  ++waiting_;
  const bool ready =
      cv_.wait_for(lock, timeout, [this] { return cancelled_ || CanSampleLocked(); });
  --waiting_;
  return ready && !cancelled_;
}

int RateLimiter::waiting() const {
  std::lock_guard<std::mutex> lock(mu_);
  return waiting_;
}

void RateLimiter::Sampled() {
  std::lock_guard<std::mutex> lock(mu_);
  sampled_ += batch_;
}

double RateLimiter::MaxDiff() const {
  return static_cast<double>(o_.min_size_to_sample) * o_.samples_per_insert + o_.error_buffer;
}

bool RateLimiter::InsertsAhead() const {
  std::lock_guard<std::mutex> lock(mu_);
  return DiffLocked() > MaxDiff();
}

double RateLimiter::PaceInsertsPerS(double sampled_per_s) const {
  std::lock_guard<std::mutex> lock(mu_);
  if (!o_.pace || sampled_ == 0 || !(sampled_per_s > 0)) return 0;
  const double below = MaxDiff() - DiffLocked();
  const double zone = o_.error_buffer / 2;
  if (below > zone) return 0;
  const double factor = std::clamp(0.5 + below / zone, 0.5, 1.5);
  return factor * sampled_per_s / o_.samples_per_insert;
}

void RateLimiter::Cancel() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    cancelled_ = true;
  }
  cv_.notify_all();
}

int64_t RateLimiter::inserted() const {
  std::lock_guard<std::mutex> lock(mu_);
  return inserted_;
}

int64_t RateLimiter::sampled() const {
  std::lock_guard<std::mutex> lock(mu_);
  return sampled_;
}

void RateLimiter::Restore(int64_t inserted, int64_t sampled) {
  std::lock_guard<std::mutex> lock(mu_);
  inserted_ = inserted;
  sampled_ = sampled;
}

void RateLimiter::SaveTo(proto::CheckpointManifest* manifest) const {
  std::lock_guard<std::mutex> lock(mu_);
  manifest->set_limiter_inserted(inserted_);
  manifest->set_limiter_sampled(sampled_);
}

void RateLimiter::RestoreFrom(const proto::CheckpointManifest& manifest) {
  Restore(manifest.limiter_inserted(), manifest.limiter_sampled());
}

}  // namespace flotilla::learner
