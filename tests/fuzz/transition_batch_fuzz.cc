// A TransitionBatch sample as the DDS reader hands it over (sequences whose lengths match
// their buffers, anything in them): ValidateBatch accepts it or names a reason, and an
// accepted batch has arrays of exactly the sizes its header promises.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "common/dds/sequence.h"
#include "common/dds/transition_codec.h"

namespace {

template <typename T>
std::vector<T> Array(FuzzedDataProvider& in) {
  std::vector<T> v(in.ConsumeIntegralInRange<size_t>(0, 512));
  for (T& x : v) {
    if constexpr (std::is_same_v<T, float>) {
      x = in.ConsumeFloatingPoint<float>();
    } else {
      x = in.ConsumeIntegral<T>();
    }
  }
  return v;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace flotilla;
  FuzzedDataProvider in(data, size);
  const EnvSpec spec{2, 6, 2};
  std::string run = in.ConsumeBool() ? "fuzz" : in.ConsumeRandomLengthString(16);
  flotilla_msg_TransitionBatch m;
  std::memset(&m, 0, sizeof(m));
  m.run = run.data();
  m.num_agents = in.ConsumeBool() ? 2 : in.ConsumeIntegral<uint32_t>();
  m.obs_dim = in.ConsumeBool() ? 6 : in.ConsumeIntegral<uint32_t>();
  m.action_dim = in.ConsumeBool() ? 2 : in.ConsumeIntegral<uint32_t>();
  m.count = in.ConsumeIntegralInRange<uint32_t>(0, 64);
  m.num_envs = in.ConsumeIntegral<uint32_t>();
  m.first_env = in.ConsumeIntegral<uint32_t>();
  auto obs = Array<float>(in), actions = Array<float>(in), rewards = Array<float>(in),
       next_obs = Array<float>(in);
  auto terminal = Array<uint8_t>(in), truncated = Array<uint8_t>(in),
       next_obs_rows = Array<uint8_t>(in);
  dds::BorrowSequence(obs, &m.obs);
  dds::BorrowSequence(actions, &m.actions);
  dds::BorrowSequence(rewards, &m.rewards);
  dds::BorrowSequence(next_obs, &m.next_obs);
  dds::BorrowSequence(terminal, &m.terminal);
  dds::BorrowSequence(truncated, &m.truncated);
  dds::BorrowSequence(next_obs_rows, &m.next_obs_rows);
  // Half the inputs carry the right checksum, so the checks behind it are reached too.
  m.checksum = in.ConsumeBool() ? dds::PayloadChecksum(m) : in.ConsumeIntegral<uint64_t>();
  if (!dds::ValidateBatch(m, "fuzz", spec)) {
    const size_t rows = static_cast<size_t>(m.count) * 2;
    if (obs.size() != rows * 6 || actions.size() != rows * 2 || rewards.size() != rows ||
        terminal.size() != rows || truncated.size() != rows) {
      __builtin_trap();  // accepted a batch whose arrays do not match its header
    }
    // Every row's next_obs must be rebuildable from what came.
    std::vector<float> scratch;
    const float* next = dds::NextObservations(m, &scratch);
    volatile float sum = 0;
    for (size_t i = 0; i < rows * 6; ++i) sum = sum + next[i];
    (void)sum;
  }
  return 0;
}
