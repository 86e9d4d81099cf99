// A PolicyWeights sample as the DDS reader hands it over: ValidatePolicy accepts it or says
// why not, and an accepted one converts to parameters the Eigen runtime can run.
#include <fuzzer/FuzzedDataProvider.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "common/dds/sequence.h"
#include "common/dds/weights_codec.h"
#include "policy/policy_runtime.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace flotilla;
  FuzzedDataProvider in(data, size);
  const PolicyShape shape{{2, 3, 2}, {4}};
  const char* acts[] = {"relu", "tanh", "linear", "sigmoid"};
  const size_t k = in.ConsumeIntegralInRange<size_t>(0, 3);
  std::vector<flotilla_msg_AgentPolicy> agents(k);
  std::vector<std::vector<flotilla_msg_Layer>> layers(k);
  std::vector<std::vector<float>> arrays;
  arrays.reserve(64);
  for (size_t a = 0; a < k; ++a) {
    layers[a].resize(in.ConsumeIntegralInRange<size_t>(0, 3));
    for (flotilla_msg_Layer& l : layers[a]) {
      l.rows = in.ConsumeBool() ? in.ConsumeIntegralInRange<uint32_t>(0, 6)
                                : in.ConsumeIntegral<uint32_t>();
      l.cols = in.ConsumeBool() ? in.ConsumeIntegralInRange<uint32_t>(0, 6)
                                : in.ConsumeIntegral<uint32_t>();
      for (dds_sequence_float* s : {&l.weight, &l.bias}) {
        arrays.emplace_back(in.ConsumeIntegralInRange<size_t>(0, 40));
        for (float& x : arrays.back()) x = in.ConsumeFloatingPoint<float>();
        dds::BorrowSequence(arrays.back(), s);
      }
    }
    dds::BorrowSequence(layers[a], &agents[a].layers);
    agents[a].hidden_activation = const_cast<char*>(acts[in.ConsumeIntegralInRange(0, 3)]);
    agents[a].output_activation = const_cast<char*>(acts[in.ConsumeIntegralInRange(0, 3)]);
  }
  flotilla_msg_PolicyWeights w;
  std::memset(&w, 0, sizeof(w));
  w.run = const_cast<char*>("fuzz");
  w.version = in.ConsumeIntegral<uint64_t>();
  w.obs_dim = in.ConsumeBool() ? 3 : in.ConsumeIntegral<uint32_t>();
  w.action_dim = in.ConsumeBool() ? 2 : in.ConsumeIntegral<uint32_t>();
  dds::BorrowSequence(agents, &w.agents);
  w.checksum = in.ConsumeBool() ? dds::PolicyChecksum(w) : in.ConsumeIntegral<uint64_t>();
  if (!dds::ValidatePolicy(w, "fuzz", shape).ok()) return 0;
  policy::PolicyRuntime runtime(dds::ParamsFromMessage(w), w.version, 1);
  std::vector<float> obs(2 * 3, 0.25f), out(2 * 2);
  runtime.Act(obs.data(), 1, out.data());
  return 0;
}
