// Experiment .textproto files: LoadExperiment either refuses the text with a message or
// returns settings that passed validation.
#include <cstdint>

#include "common/experiment.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  auto exp =
      flotilla::LoadExperiment(flotilla::fuzz::WriteInput(data, size, "experiment.textproto"));
  if (exp.ok() && exp.value().actor.envs <= 0) __builtin_trap();  // validation let it through
  return 0;
}
