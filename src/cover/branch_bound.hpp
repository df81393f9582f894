// Internal: the exact partial set cover by branch and bound over bitsets (branch_bound.cpp).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sightline/core/cancel.hpp"
#include "sightline/visibility/visibility_matrix.hpp"

namespace sightline::detail {

struct BranchAndBoundOptions {
  double time_limit =
      0;  // seconds; 0 = none (a cap: hitting it makes the result machine-dependent)
  // Search nodes per decision ("can p views reach the target?"), split evenly over its root
  // branches, each branch counting its own nodes, so that exhausting it is deterministic; 0 = none.
  std::uint64_t node_limit = 0;
  bool maximize_coverage = false;
  int threads = 0;
  const CancelToken* cancel = nullptr;  // stops the search like the time limit (caller throws)
};

struct BranchAndBoundResult {
  std::vector<std::size_t> views;    // best solution found (the incumbent if none better)
  std::size_t lower_bound = 0;       // proved: no fewer views reach the target
  std::size_t trivial_bound = 0;     // the fewest largest columns reaching the target
  bool optimal = false;              // views.size() == lower_bound
  bool coverage_proved_max = false;  // maximize_coverage: no optimal-count set covers more
  bool timed_out = false;
  bool exhausted = false;  // a decision ran out of node_limit (bound not proved; deterministic)
  std::size_t reduced_columns = 0, dominated_columns = 0;
  std::uint64_t nodes = 0;
  double seconds = 0;
};

/// `required` (>= 1) points must be covered and `incumbent` must reach them (the search only
/// looks for smaller sets). Same result for any thread count unless the time limit stops it (the
/// node limit keeps it deterministic).
BranchAndBoundResult branch_and_bound_cover(const VisibilityMatrix& a, std::size_t required,
                                            std::vector<std::size_t> incumbent,
                                            const BranchAndBoundOptions& options);

struct BitProblem;
/// The same on an already reduced problem (its `required`); dominated_columns is left 0.
BranchAndBoundResult branch_and_bound_cover(const VisibilityMatrix& a, const BitProblem& p,
                                            std::vector<std::size_t> incumbent,
                                            const BranchAndBoundOptions& options);

}  // namespace sightline::detail
