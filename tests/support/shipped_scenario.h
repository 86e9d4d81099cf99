#pragma once

#include <gtest/gtest.h>

#include <string>

#include "sim/scenario.h"

namespace flotilla::testing {

// deploy/configs/<name>.textproto, loaded as a run would load it (a failure fails the test).
inline sim::ScenarioConfig ShippedScenario(const std::string& name) {
  auto s = sim::LoadScenario(std::string(FLOTILLA_SOURCE_DIR) + "/deploy/configs/" + name +
                             ".textproto");
  EXPECT_TRUE(s.ok()) << s.status().message();
  return s.ok() ? s.value() : sim::ScenarioConfig();
}

}  // namespace flotilla::testing
