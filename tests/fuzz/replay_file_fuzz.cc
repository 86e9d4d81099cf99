// Replay-table files of a checkpoint: ReplayTable::Load refuses a damaged file naming it or
// returns a table that can be sampled.
#include <cstdint>

#include "learner/replay_table.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace flotilla;
  auto table =
      learner::ReplayTable::Load(fuzz::WriteInput(data, size, "replay.bin"), EnvSpec{2, 6, 2}, 64);
  if (!table.ok()) return 0;
  (void)table.value()->size();
  return 0;
}
