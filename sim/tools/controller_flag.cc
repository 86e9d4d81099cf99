#include "sim/tools/controller_flag.h"

#include "sim/apf_controller.h"

namespace flotilla::tools {

Result<std::unique_ptr<sim::Controller>> MakeController(const std::string& name, uint64_t seed) {
  if (name == "apf") return std::unique_ptr<sim::Controller>(new sim::ApfController());
  if (name == "random") return std::unique_ptr<sim::Controller>(new sim::RandomController(seed));
  return Status::Error("--controller: unknown controller '" + name + "' (choose " +
                       kControllerNames + ")");
}

}  // namespace flotilla::tools
