// Internal: the one interpolation rule shared by segment_valid and OMPL's motion validator.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <span>
#include <vector>

#include "sightline/motion/path_planner.hpp"

namespace sightline::motion::detail {

/// Number of steps n of the segment a->b at `resolution`: max(1, ceil(max_j |b_j - a_j| / r)).
inline std::size_t segment_steps(std::span<const double> a, std::span<const double> b,
                                 double resolution) {
  double longest = 0.0;
  for (std::size_t j = 0; j < a.size(); ++j) longest = std::max(longest, std::abs(b[j] - a[j]));
  return static_cast<std::size_t>(std::max(1.0, std::ceil(longest / resolution)));
}

/// State i of n on a->b (exactly b for i == n).
inline void segment_state(std::span<const double> a, std::span<const double> b, std::size_t i,
                          std::size_t n, std::vector<double>& q) {
  const double t = static_cast<double>(i) / static_cast<double>(n);
  q.resize(a.size());
  for (std::size_t j = 0; j < a.size(); ++j) q[j] = i == n ? b[j] : a[j] + (b[j] - a[j]) * t;
}

/// Index of the first invalid state i in [first, n] of the n-step segment, or n + 1 if none.
inline std::size_t first_invalid_state(const StateValidity& validity, std::span<const double> a,
                                       std::span<const double> b, std::size_t n, std::size_t first,
                                       std::size_t* states_checked) {
  std::vector<double> q;
  for (std::size_t i = first; i <= n; ++i) {
    segment_state(a, b, i, n, q);
    if (states_checked != nullptr) ++*states_checked;
    if (!validity(q)) return i;
  }
  return n + 1;
}

}  // namespace sightline::motion::detail
