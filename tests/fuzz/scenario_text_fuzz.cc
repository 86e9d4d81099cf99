// Scenario .textproto files: LoadScenario either refuses the text with a message or returns
// a scenario that the simulator can build, reset and step.
#include <cstdint>
#include <vector>

#include "sim/env_spec.h"
#include "sim/scenario.h"
#include "sim/vec_env.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace flotilla;
  auto cfg = sim::LoadScenario(fuzz::WriteInput(data, size, "scenario.textproto"));
  if (!cfg.ok()) return 0;
  sim::VecEnv env(cfg.value(), 2, 1);
  env.Reset();
  std::vector<float> actions(2 * env.num_agents() * env.action_dim(), 0.5f);
  for (int t = 0; t < 4; ++t) env.Step(actions.data());
  return 0;
}
