#pragma once

#include <type_traits>

namespace flotilla::sim {

// The step's loops over USVs run 2-4 times, and with K known at compile time the compiler
// unrolls them and keeps positions in registers: +28 % env-steps/s on mpe_simple_spread
// (K = 3) measured against K read from the config. So each hot function switches once on K
// to a copy compiled for that K; other fleet sizes take the copy that reads K at run time.
template <int kFixed>
using FixedCount = std::integral_constant<int, kFixed>;

// The loop bound: the constant when there is one, else the runtime count.
template <int kFixed>
constexpr int Count(FixedCount<kFixed>, int runtime) {
  return kFixed > 0 ? kFixed : runtime;
}

// Calls fn(FixedCount<n>{}) for n in 2..4 and fn(FixedCount<0>{}) for any other n.
template <class Fn>
decltype(auto) WithFixedCount(int n, Fn&& fn) {
  switch (n) {
    case 2:
      return fn(FixedCount<2>{});
    case 3:
      return fn(FixedCount<3>{});
    case 4:
      return fn(FixedCount<4>{});
    default:
      return fn(FixedCount<0>{});
  }
}

}  // namespace flotilla::sim
