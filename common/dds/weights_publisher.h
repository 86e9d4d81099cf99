#pragma once

#include <memory>
#include <string>

#include "common/dds/topics.h"
#include "common/dds/weights_codec.h"

namespace flotilla::dds {

// The learner's side of the PolicyWeights topic (the actors' side: weights_client.h).
// Publishes PolicyWeights versions of one run (RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1: the
// newest version waits in the writer's history for actors that join later).
class WeightsPublisher {
 public:
  // `incarnation`: this learner life's id, sent with every version.
  static Result<std::unique_ptr<WeightsPublisher>> Create(const Domain& domain,
                                                          const std::string& run,
                                                          uint64_t incarnation);
  // Errors name the failing call.
  Status Publish(const PolicyParams& params, uint64_t version);

 private:
  WeightsPublisher() = default;
  std::string run_;
  uint64_t incarnation_ = 0;
  Endpoint writer_;
};

}  // namespace flotilla::dds
