#pragma once

#include <string>

#include "common/atomic_file.h"
#include "common/policy_params.h"
#include "common/status.h"

namespace flotilla::policy {

// What a policy file says about where its policy belongs.
struct PolicyMeta {
  uint64_t version = 0;
  std::string scenario_name;
  std::string observation;
  uint32_t num_usvs = 0;
  // The learner's evaluation of this version (best_policy.pb); -1 where none is recorded.
  double eval_success_rate = -1;
  double eval_usv_collision_rate = -1;
};

// Writes `path` atomically (temporary file, fsync, rename): a crash mid-write leaves the
// previous file intact. Errors name the file and the failing step.
Status SavePolicy(const std::string& path, const PolicyParams& params, const PolicyMeta& meta);

// Reads a policy file; a missing, truncated or inconsistent file is an error naming it.
Result<PolicyParams> LoadPolicy(const std::string& path, PolicyMeta* meta);

}  // namespace flotilla::policy
