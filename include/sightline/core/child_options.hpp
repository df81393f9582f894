// The one place where a stage hands its seed, thread count and cancel token to the stages it
// runs. A child gets the parent's seed (each stage derives its own streams from it with
// derive_seed: per instance, point, view or leg), or derive_seed(seed, stream) when it is one of
// several runs of the same stage (e.g. the k-th path leg).
#pragma once

#include <cstdint>

#include "sightline/core/cancel.hpp"
#include "sightline/core/random.hpp"

namespace sightline {

/// A copy of `child` with the parent's run settings; `Options` has `seed` and `cancel`, and
/// `threads` unless the stage is serial.
template <typename Options>
[[nodiscard]] Options child_options(Options child, std::uint64_t seed, int threads,
                                    const CancelToken* cancel) {
  child.seed = seed;
  if constexpr (requires { child.threads; }) child.threads = threads;
  child.cancel = cancel;
  return child;
}

/// The same for the `stream`-th of several runs of one stage: seed derive_seed(seed, stream).
template <typename Options>
[[nodiscard]] Options child_options(Options child, std::uint64_t seed, std::uint64_t stream,
                                    int threads, const CancelToken* cancel) {
  return child_options(std::move(child), derive_seed(seed, stream), threads, cancel);
}

}  // namespace sightline
