#include "tests/sim/test_worlds.h"

#include <gtest/gtest.h>

namespace flotilla::sim::testing {

ScenarioConfig LoadDeployConfig(const std::string& name) {
  const std::string path = std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/" + name;
  Result<ScenarioConfig> cfg = LoadScenario(path);
  if (!cfg.ok()) {
    ADD_FAILURE() << cfg.status().message();
    return ScenarioConfig();
  }
  return cfg.value();
}

ScenarioConfig SimpleScenario(int k) {
  ScenarioConfig c = DefaultScenario();
  c.name = "simple";
  c.num_usvs = k;
  c.start = {0.0f, -0.6f};
  for (int i = 0; i < k; ++i) c.targets.push_back({-0.6f + 1.2f * (i + 0.5f) / k, 0.5f});
  c.target_size = 0.5f / k;
  return c;
}

}  // namespace flotilla::sim::testing
