#include "local_search.hpp"

#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"

namespace sightline {
namespace detail {

NodeInfo node_info(const CostTable& costs, int threads) {
  NodeInfo info;
  const std::size_t n = costs.num_targets(), nodes = costs.num_nodes();
  info.cluster_of.assign(nodes, n);
  for (std::size_t t = 0; t < n; ++t)
    for (std::size_t c = 0; c < costs.size(t); ++c) info.cluster_of[costs.node(t, c)] = t;
  // Only worth it (and then no larger than the cost table) with two configurations per target
  // on average.
  if (!costs.tabulated() || 2 * n > nodes) return info;
  info.min_into.assign(n * nodes, std::numeric_limits<double>::infinity());
  info.min_from.assign(n * nodes, std::numeric_limits<double>::infinity());
  parallel_for(n, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t t = begin; t < end; ++t)
      for (std::size_t c = 0; c < costs.size(t); ++c) {
        const std::size_t x = costs.node(t, c);
        for (std::size_t u = 0; u < nodes; ++u) {
          double& in = info.min_into[t * nodes + u];
          double& out = info.min_from[t * nodes + u];
          in = std::min(in, costs(u, x));
          out = std::min(out, costs(x, u));
        }
      }
  });
  return info;
}

// Decodes a home-first cycle into (order, configuration per target), recosted with the
// problem's cost.
Tour decode(const TourProblem& problem, const CostTable& costs,
            const std::vector<std::size_t>& cluster_of, const std::vector<std::size_t>& nodes) {
  std::vector<std::size_t> order, configuration(costs.num_targets(), 0);
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    const std::size_t t = cluster_of[nodes[i]];
    order.push_back(t);
    configuration[t] = nodes[i] - costs.node(t, 0);
  }
  return make_tour(problem, std::move(order), std::move(configuration));
}

}  // namespace detail

std::string LocalSearchOptions::validate() const {
  if (max_segment < 0) return "max_segment must be >= 0";
  return {};
}

Tour improve_tour(const TourProblem& problem, const Tour& tour, const LocalSearchOptions& options) {
  if (const std::string why = options.validate(); !why.empty())
    throw Error("local search options: " + why);
  const Tour start = make_tour(problem, tour.order, tour.configuration);  // checks the tour
  const detail::CostTable costs(problem, 0);
  const detail::NodeInfo info = detail::node_info(costs, 0);
  std::vector<std::size_t> nodes{0};
  for (std::size_t t : start.order) nodes.push_back(costs.node(t, start.configuration[t]));
  detail::LocalSearch local(costs, info, options, options.optimize_configurations);
  (void)local.run(nodes);
  return detail::decode(problem, costs, info.cluster_of, nodes);
}

}  // namespace sightline
