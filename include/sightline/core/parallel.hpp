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

/// Hands a task to the threads helping run_with_helpers' main function.
using Spawn = std::function<void(std::function<void()>)>;

/// Runs main(spawn) on the calling thread while the tasks it passes to spawn run on the other
/// threads (at most `threads` in all, 0 = all); returns when main and every task are done. With
/// one thread the tasks run after main returns, in the order spawned. main must not wait on a
/// task; its parallel_for loops are isolated (a thread waiting in one runs only that loop's
/// chunks), so a task never holds them up. Tasks must write only their own results. The first
/// exception, from main or a task, is rethrown once every task has finished or been cancelled.
void run_with_helpers(int threads, const std::function<void(const Spawn& spawn)>& main);

/// Number of threads `threads` stands for (0 -> hardware concurrency).
int resolve_threads(int threads);

}  // namespace sightline
