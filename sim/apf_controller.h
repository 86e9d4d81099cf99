#pragma once

#include "sim/apf.h"
#include "sim/controller.h"

namespace flotilla::sim {

// Classical baseline (ApfActions) as a controller.
class ApfController : public Controller {
 public:
  explicit ApfController(ApfParams params = ApfParams()) : p_(params) {}
  void Act(const Env& env, const float* obs, float* actions) override;

 private:
  ApfParams p_;
};

}  // namespace flotilla::sim
