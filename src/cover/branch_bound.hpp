// Internal: the exact partial set cover by branch and bound over bitsets (branch_bound.cpp).
#pragma once

#include <cstddef>
#include <vector>

#include "sightline/visibility/visibility_matrix.hpp"

namespace sightline::detail {

struct BranchAndBoundOptions {
  double time_limit = 0;  // seconds; 0 = none
  bool maximize_coverage = false;
  int threads = 0;
};

struct BranchAndBoundResult {
  std::vector<std::size_t> views;    // best solution found (the incumbent if none better)
  std::size_t lower_bound = 0;       // proved: no fewer views reach the target
  bool optimal = false;              // views.size() == lower_bound
  bool coverage_proved_max = false;  // maximize_coverage: no optimal-count set covers more
  bool timed_out = false;
  std::size_t reduced_columns = 0, dominated_columns = 0;
  std::uint64_t nodes = 0;
  double seconds = 0;
};

/// `required` (>= 1) points must be covered and `incumbent` must reach them (the search only
/// looks for smaller sets). Same result for any thread count unless the time limit stops it.
BranchAndBoundResult branch_and_bound_cover(const VisibilityMatrix& a, std::size_t required,
                                            std::vector<std::size_t> incumbent,
                                            const BranchAndBoundOptions& options);

}  // namespace sightline::detail
