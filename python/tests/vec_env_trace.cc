// Steps the C++ VecEnv with actions read from a file and writes what it returned, so that
// the Python tests compare the bindings with the C++ env on the same seeded episodes.
//   flotilla-vec-env-trace SCENARIO NUM_ENVS SEED ACTIONS OUT
// ACTIONS: float32 [steps, E, K, 2]. OUT: float32, the reset's obs, then per step obs,
// rewards, terminated and truncated (0/1).
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "sim/scenario.h"
#include "sim/vec_env.h"

int main(int argc, char** argv) {
  using flotilla::sim::VecEnv;
  if (argc != 6) {
    std::cerr << "usage: flotilla-vec-env-trace SCENARIO NUM_ENVS SEED ACTIONS OUT\n";
    return 2;
  }
  auto cfg = flotilla::sim::LoadScenario(argv[1]);
  if (!cfg.ok()) {
    std::cerr << "flotilla-vec-env-trace: " << cfg.status().message() << "\n";
    return 2;
  }
  const int e_count = std::atoi(argv[2]);
  VecEnv env(cfg.value(), e_count, std::strtoull(argv[3], nullptr, 10));
  std::ifstream in(argv[4], std::ios::binary);
  if (!in) {
    std::cerr << "flotilla-vec-env-trace: " << argv[4] << ": cannot open\n";
    return 2;
  }
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t per_step = static_cast<size_t>(e_count) * env.num_agents() * env.action_dim();
  if (bytes.size() % (per_step * sizeof(float)) != 0) {
    std::cerr << "flotilla-vec-env-trace: " << argv[4] << ": not a whole number of steps\n";
    return 2;
  }
  std::vector<float> actions(bytes.size() / sizeof(float));
  std::copy_n(bytes.data(), bytes.size(), reinterpret_cast<char*>(actions.data()));
  std::ofstream out(argv[5], std::ios::binary);
  auto put = [&](const float* p, size_t n) {
    out.write(reinterpret_cast<const char*>(p), static_cast<std::streamsize>(n * sizeof(float)));
  };
  const size_t obs_size = static_cast<size_t>(e_count) * env.num_agents() * env.obs_dim();
  env.Reset();
  put(env.obs(), obs_size);
  for (size_t s = 0; s < actions.size() / per_step; ++s) {
    env.Step(actions.data() + s * per_step);
    put(env.obs(), obs_size);
    put(env.rewards(), static_cast<size_t>(e_count) * env.num_agents());
    std::vector<float> flags;
    for (int e = 0; e < e_count; ++e) flags.push_back(env.terminal()[e]);
    for (int e = 0; e < e_count; ++e) flags.push_back(env.truncated()[e]);
    put(flags.data(), flags.size());
  }
  return out.good() ? 0 : 1;
}
