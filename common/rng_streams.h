#pragma once

#include <cstdint>

namespace flotilla::rng_stream {

// Every Rng is seeded (seed, stream). The streams are named here, in one place, so no two
// users can draw the same numbers from one seed: entity-indexed streams (env e of a VecEnv,
// network of agent k) get ranges of their own, the single-use streams one id each.
inline constexpr uint64_t kIndexRange = uint64_t{1} << 32;

// Env e of a VecEnv (e < kIndexRange); Evaluate() runs env 0.
constexpr uint64_t Env(uint64_t index) { return index; }
// The initial weights of agent k's networks (learner).
constexpr uint64_t NetworkInit(uint64_t agent) { return 1 * kIndexRange + agent; }

// The target-policy smoothing noise of learner update u (TD3 options), so a resumed run draws
// what the killed one would have.
constexpr uint64_t TargetNoise(uint64_t update) { return 3 * kIndexRange + update % kIndexRange; }

inline constexpr uint64_t kExploration = 2 * kIndexRange + 0;       // actor noise and warm-up
inline constexpr uint64_t kRandomController = 2 * kIndexRange + 1;  // --controller random
inline constexpr uint64_t kRandomPolicy = 2 * kIndexRange + 2;      // RandomPolicy()
inline constexpr uint64_t kReplaySampling = 2 * kIndexRange + 3;    // ReplayTable::Sample
inline constexpr uint64_t kBenchActions = 2 * kIndexRange + 4;      // bench sim's actions
inline constexpr uint64_t kBenchData = 2 * kIndexRange + 5;         // bench transport/learner data
inline constexpr uint64_t kBootstrap = 2 * kIndexRange + 6;         // confidence intervals

}  // namespace flotilla::rng_stream
