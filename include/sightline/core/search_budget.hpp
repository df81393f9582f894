// Stop rules shared by the randomized searches (the set cover VNS, the tour VNS). The default rules
// are counts (rounds without improvement, rounds in all), so a search's result depends only on its
// seed and input; the wall-clock limit is a safety cap over the whole call (all instances
// together), and when it is what stops a search the result depends on machine speed and load, so
// callers report it. Rationale: docs/cover.md, "Stop rules".
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sightline/core/cancel.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"

namespace sightline {

/// Why one search instance stopped its rounds.
enum class BudgetStop {
  kNone,            ///< still running
  kNoImprovement,   ///< max_no_improve rounds in a row without improvement
  kIterationLimit,  ///< max_iterations rounds
  kTimeLimit,       ///< the wall-clock cap (machine-dependent)
  kCancelled,       ///< the caller's token was cancelled
};

/// A point in wall-clock time shared by the instances of one call; `seconds` <= 0: never expires.
class Deadline {
 public:
  explicit Deadline(double seconds)
      : active_(seconds > 0),
        at_(std::chrono::steady_clock::now() +
            std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                std::chrono::duration<double>(seconds > 0 ? seconds : 0))) {}
  [[nodiscard]] bool active() const { return active_; }
  [[nodiscard]] bool expired() const { return active_ && std::chrono::steady_clock::now() >= at_; }
  /// Seconds left (a large number when inactive, 0 when expired).
  [[nodiscard]] double remaining() const {
    if (!active_) return 1e300;
    const double s = std::chrono::duration<double>(at_ - std::chrono::steady_clock::now()).count();
    return s > 0 ? s : 0;
  }

 private:
  bool active_;
  std::chrono::steady_clock::time_point at_;
};

/// The round counter of one instance against the count budgets and the shared cap. Budgets of 0
/// are disabled.
class RoundBudget {
 public:
  RoundBudget(std::size_t max_no_improve, std::size_t max_iterations, const Deadline& cap,
              const CancelToken* cancel = nullptr)
      : max_no_improve_(max_no_improve),
        max_iterations_(max_iterations),
        cap_(cap),
        cancel_(cancel) {}

  /// Checked before each round: the reason to stop, or kNone to run one more round.
  [[nodiscard]] BudgetStop check() const {
    if (max_iterations_ != 0 && rounds_ >= max_iterations_) return BudgetStop::kIterationLimit;
    if (max_no_improve_ != 0 && no_improve_ >= max_no_improve_) return BudgetStop::kNoImprovement;
    if (is_cancelled(cancel_)) return BudgetStop::kCancelled;
    if (cap_.expired()) return BudgetStop::kTimeLimit;
    return BudgetStop::kNone;
  }
  /// Records one round and whether it improved the instance's best.
  void record(bool improved) {
    ++rounds_;
    no_improve_ = improved ? 0 : no_improve_ + 1;
  }
  [[nodiscard]] std::size_t rounds() const { return rounds_; }

 private:
  std::size_t max_no_improve_, max_iterations_;
  const Deadline& cap_;
  const CancelToken* cancel_;
  std::size_t rounds_ = 0, no_improve_ = 0;
};

/// The instance loop shared by the VNS searches: runs instance i = 0..count-1 with the seed
/// derive_seed(seed, stream + i) on up to `threads` threads (each instance writes only its own
/// slot), then returns the index of the best by `better` (a strict order; ties keep the lowest
/// index), so the choice does not depend on the thread count or the scheduling.
template <typename Result, typename Run, typename Better>
std::vector<Result> run_instances(std::size_t count, int threads, std::uint64_t seed,
                                  std::uint64_t stream, const Run& run, const Better& better,
                                  std::size_t& best) {
  std::vector<Result> runs(count);
  parallel_for(count, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) runs[i] = run(derive_seed(seed, stream + i));
  });
  best = 0;
  for (std::size_t i = 1; i < runs.size(); ++i)
    if (better(runs[i], runs[best])) best = i;
  return runs;
}

/// The shared validation of the budgets: empty if usable, else the problem in words. `what`
/// names the search in the message (e.g. "set cover").
[[nodiscard]] inline std::string validate_budget(std::size_t max_no_improve,
                                                 std::size_t max_iterations, double time_limit) {
  if (!(time_limit >= 0.0) || time_limit > 1e9) return "time_limit must be between 0 and 1e9 s";
  if (max_no_improve == 0 && max_iterations == 0)
    return "no deterministic stopping rule: set max_no_improve or max_iterations (time_limit is "
           "only a safety cap)";
  return {};
}

}  // namespace sightline
