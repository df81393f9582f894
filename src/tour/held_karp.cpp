// Exact clustered TSP by Held-Karp over (visited subset, last target, its configuration).
#include <limits>

#include "cost_table.hpp"
#include "sightline/core/error.hpp"
#include "sightline/tour/tour.hpp"

namespace sightline {

Tour held_karp_tour(const TourProblem& problem, std::size_t max_targets) {
  if (max_targets > 20) throw Error("held_karp_tour: max_targets must be <= 20");
  const std::size_t n = problem.targets.size();
  if (n > max_targets)
    throw Error("held_karp_tour: " + std::to_string(n) + " targets exceed the limit of " +
                std::to_string(max_targets));
  const detail::CostTable costs(problem, 1);
  if (n == 0) return make_tour(problem, {}, {});
  const std::size_t nodes = costs.num_nodes();  // home + all configurations
  const std::size_t masks = std::size_t{1} << n;
  if (masks * nodes > (std::size_t{1} << 25))
    throw Error("held_karp_tour: " + std::to_string(masks) + " x " + std::to_string(nodes) +
                " states exceed the memory limit");
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // dp[mask * nodes + node]: cheapest path from home visiting exactly `mask`, ending at `node`
  // (a configuration of a target in mask).
  std::vector<double> dp(masks * nodes, kInf);
  std::vector<std::size_t> target_of(nodes, n);
  for (std::size_t t = 0; t < n; ++t)
    for (std::size_t c = 0; c < costs.size(t); ++c) {
      const std::size_t v = costs.node(t, c);
      target_of[v] = t;
      dp[(std::size_t{1} << t) * nodes + v] = costs(0, v);
    }
  for (std::size_t mask = 1; mask < masks; ++mask) {
    const double* row = &dp[mask * nodes];
    for (std::size_t v = 1; v < nodes; ++v) {
      const double base = row[v];
      if (base == kInf) continue;
      for (std::size_t u = 0; u < n; ++u) {
        if (mask >> u & 1u) continue;
        double* out = &dp[(mask | (std::size_t{1} << u)) * nodes];
        for (std::size_t d = 0; d < costs.size(u); ++d) {
          const std::size_t w = costs.node(u, d);
          const double val = base + costs(v, w);
          if (val < out[w]) out[w] = val;
        }
      }
    }
  }
  // Close the tour, then walk back choosing the argmin predecessor (reproduces dp exactly).
  const std::size_t full = masks - 1;
  double best = kInf;
  std::size_t last = 0;
  for (std::size_t v = 1; v < nodes; ++v) {
    const double val = dp[full * nodes + v] + costs(v, 0);
    if (last == 0 || val < best) best = val, last = v;
  }
  std::vector<std::size_t> order(n), configuration(n, 0);
  std::size_t mask = full, v = last;
  for (std::size_t pos = n; pos-- > 0;) {
    const std::size_t t = target_of[v];
    order[pos] = t;
    configuration[t] = v - costs.node(t, 0);
    const std::size_t prev_mask = mask & ~(std::size_t{1} << t);
    if (prev_mask == 0) break;
    double pbest = kInf;
    std::size_t pv = 0;
    for (std::size_t w = 1; w < nodes; ++w) {
      if (!(prev_mask >> target_of[w] & 1u)) continue;
      const double val = dp[prev_mask * nodes + w] + costs(w, v);
      if (pv == 0 || val < pbest) pbest = val, pv = w;
    }
    mask = prev_mask;
    v = pv;
  }
  return make_tour(problem, std::move(order), std::move(configuration));
}

}  // namespace sightline
