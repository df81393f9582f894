// Thread-count control. The library never changes a global pool setting: each stage takes a
// `threads` option (0 = all hardware threads); a loop asking for all of them runs in TBB's implicit
// arena, one asking for fewer in a tbb::task_arena of that size.
#pragma once

#include <cstddef>
#include <functional>

namespace sightline {

/// Runs body(begin, end) over [0, n) in chunks on at most `threads` threads (0 = all). The
/// partition of work into chunks may vary; callers must make results independent of it.
void parallel_for(std::size_t n, int threads,
                  const std::function<void(std::size_t, std::size_t)>& body, std::size_t grain = 1);

/// Number of threads `threads` stands for (0 -> hardware concurrency).
int resolve_threads(int threads);

}  // namespace sightline
