// policy.pb files: LoadPolicy refuses a damaged file with a message or returns parameters
// the Eigen runtime can run on the observation size it declares.
#include <cstdint>
#include <vector>

#include "policy/policy_file.h"
#include "policy/policy_runtime.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace flotilla;
  policy::PolicyMeta meta;
  auto params = policy::LoadPolicy(fuzz::WriteInput(data, size, "policy.pb"), &meta);
  if (!params.ok()) return 0;
  const PolicyParams& p = params.value();
  if (p.agents.empty() || p.obs_dim > 4096) return 0;
  policy::PolicyRuntime runtime(p, 1, 1);
  std::vector<float> obs(p.agents.size() * p.obs_dim, 0.25f), out(p.agents.size() * p.action_dim);
  runtime.Act(obs.data(), 1, out.data());
  return 0;
}
