#include "sightline/core/parallel.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <tbb/task_group.h>

#include <algorithm>
#include <thread>
#include <vector>

namespace sightline {

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

void parallel_for(std::size_t n, int threads,
                  const std::function<void(std::size_t, std::size_t)>& body, std::size_t grain) {
  if (n == 0) return;
  const std::size_t g = std::max<std::size_t>(1, grain);
  const int t = resolve_threads(threads);
  if (t == 1 || n <= g) {
    body(0, n);
    return;
  }
  // Isolated: a thread waiting for the loop's chunks runs none of the tasks outside it (say a
  // run_with_helpers task, which could hold it far longer than the loop).
  const auto loop = [&] {
    tbb::this_task_arena::isolate([&] {
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, n, g),
          [&](const tbb::blocked_range<std::size_t>& r) { body(r.begin(), r.end()); });
    });
  };
  // All the machine's threads: TBB's implicit arena, which its workers already serve (creating
  // an arena per call costs more than a small loop). Fewer: an arena of that size.
  if (t >= tbb::this_task_arena::max_concurrency()) {
    loop();
    return;
  }
  tbb::task_arena arena(t);
  arena.execute(loop);
}

void run_with_helpers(int threads, const std::function<void(const Spawn& spawn)>& main) {
  const int t = resolve_threads(threads);
  if (t == 1) {
    std::vector<std::function<void()>> tasks;
    main([&](std::function<void()> task) { tasks.push_back(std::move(task)); });
    for (const auto& task : tasks) task();
    return;
  }
  const auto run = [&] {
    tbb::task_group group;
    try {
      main([&](std::function<void()> task) { group.run(std::move(task)); });
    } catch (...) {
      group.cancel();
      group.wait();
      throw;
    }
    group.wait();
  };
  if (t >= tbb::this_task_arena::max_concurrency()) {
    run();
    return;
  }
  tbb::task_arena arena(t);
  arena.execute(run);
}

}  // namespace sightline
