// Ingest journals of a checkpoint (what a resumed learner replays): IngestJournal::Replay
// hands over only batches that pass ValidateBatch, cuts the rest off, and never crashes.
#include <cstdint>

#include "learner/ingest_journal.h"
#include "tests/fuzz/fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace flotilla;
  const EnvSpec spec{2, 6, 2};
  uint64_t seen = 0;
  auto r = learner::IngestJournal::Replay(
      fuzz::WriteInput(data, size, "journal.bin"), "fuzz", spec,
      [&seen](const flotilla_msg_TransitionBatch& b) { seen += b.count; });
  if (r.ok() && r.value().transitions != seen) __builtin_trap();
  return 0;
}
