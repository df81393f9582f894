// Tour problem, costs, the layered shortest path over configurations and the baselines.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "cost_table.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/tour/tour.hpp"

namespace sightline {

MoveCost axis_time_cost(Eigen::VectorXd omega) {
  for (Eigen::Index j = 0; j < omega.size(); ++j)
    if (!(omega[j] > 0.0) || !std::isfinite(omega[j]))
      throw Error("axis_time_cost: axis speed " + std::to_string(j) + " must be > 0, got " +
                  std::to_string(omega[j]));
  const Eigen::VectorXd inv = omega.cwiseInverse();
  return [inv](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return ((a - b).cwiseAbs().cwiseProduct(inv)).maxCoeff();
  };
}

MoveCost pose_time_cost(double linear_speed, double angular_speed) {
  if (!(linear_speed > 0.0) || !(angular_speed > 0.0))
    throw Error("pose_time_cost: speeds must be > 0");
  return [v = linear_speed, w = angular_speed](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    const double dp = (a.head<3>() - b.head<3>()).norm();
    const Eigen::Vector4d qa = a.segment<4>(3).normalized(), qb = b.segment<4>(3).normalized();
    const double dot = std::min(1.0, std::abs(qa.dot(qb)));
    return std::max(dp / v, 2.0 * std::acos(dot) / w);
  };
}

Eigen::VectorXd pose_vector(const Eigen::Vector3d& position,
                            const Eigen::Quaterniond& orientation) {
  Eigen::VectorXd v(7);
  v << position.x(), position.y(), position.z(), orientation.w(), orientation.x(), orientation.y(),
      orientation.z();
  return v;
}

TourProblem TourProblem::from_rows(const Eigen::MatrixXd& configurations,
                                   std::span<const std::size_t> cluster, std::size_t num_targets,
                                   Eigen::VectorXd home, MoveCost cost) {
  if (cluster.size() != static_cast<std::size_t>(configurations.rows()))
    throw Error("tour problem: " + std::to_string(cluster.size()) + " cluster labels for " +
                std::to_string(configurations.rows()) + " configurations");
  TourProblem p;
  p.targets.resize(num_targets);
  for (Eigen::Index r = 0; r < configurations.rows(); ++r) {
    const std::size_t t = cluster[static_cast<std::size_t>(r)];
    if (t >= num_targets)
      throw Error("tour problem: configuration " + std::to_string(r) + " names target " +
                  std::to_string(t) + " of " + std::to_string(num_targets));
    p.targets[t].push_back(configurations.row(r).transpose());
  }
  p.home = std::move(home);
  p.cost = std::move(cost);
  return p;
}

std::string TourProblem::validate() const {
  if (!cost) return "no cost function";
  if (!home.allFinite()) return "home configuration has a non-finite value";
  if (start.size() != 0 && start.size() != home.size())
    return "start configuration has " + std::to_string(start.size()) + " axes, home has " +
           std::to_string(home.size());
  if (!start.allFinite()) return "start configuration has a non-finite value";
  for (std::size_t t = 0; t < targets.size(); ++t) {
    if (targets[t].empty()) return "target " + std::to_string(t) + " has no configuration";
    for (std::size_t c = 0; c < targets[t].size(); ++c) {
      if (targets[t][c].size() != home.size())
        return "target " + std::to_string(t) + " configuration " + std::to_string(c) + " has " +
               std::to_string(targets[t][c].size()) + " axes, home has " +
               std::to_string(home.size());
      if (!targets[t][c].allFinite())
        return "target " + std::to_string(t) + " configuration " + std::to_string(c) +
               " has a non-finite value";
    }
  }
  return {};
}

namespace detail {

CostTable::CostTable(const TourProblem& problem, int threads, std::size_t max_entries)
    : cost_(&problem.cost), start_(&problem.origin()) {
  if (const std::string why = problem.validate(); !why.empty()) throw Error("tour problem: " + why);
  configs_.push_back(&problem.home);
  offset_.push_back(1);
  for (const auto& cluster : problem.targets) {
    for (const auto& c : cluster) configs_.push_back(&c);
    offset_.push_back(configs_.size());
  }
  const std::size_t n = configs_.size();
  if (n * n <= max_entries) {
    table_.resize(n * n);
    parallel_for(n, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t a = begin; a < end; ++a)
        for (std::size_t b = 0; b < n; ++b)
          table_[a * n + b] = (*cost_)(a == 0 ? *start_ : *configs_[a], *configs_[b]);
    });
  }
}

double layered_shortest_path(const CostTable& costs, const std::vector<std::size_t>& order,
                             std::vector<std::size_t>& config_per_position) {
  const std::size_t n = order.size();
  config_per_position.assign(n, 0);
  if (n == 0) return costs(0, 0);
  // dist[c] = cheapest path start -> ... -> (order[i], c); parent per layer.
  std::vector<double> dist(costs.size(order[0]));
  for (std::size_t c = 0; c < dist.size(); ++c) dist[c] = costs(0, costs.node(order[0], c));
  std::vector<std::vector<std::uint32_t>> parent(n);
  std::vector<double> next;
  for (std::size_t i = 1; i < n; ++i) {
    const std::size_t tp = order[i - 1], t = order[i];
    next.assign(costs.size(t), std::numeric_limits<double>::infinity());
    parent[i].assign(costs.size(t), 0);
    for (std::size_t d = 0; d < next.size(); ++d) {
      const std::size_t nd = costs.node(t, d);
      for (std::size_t c = 0; c < dist.size(); ++c) {
        const double v = dist[c] + costs(costs.node(tp, c), nd);
        if (v < next[d]) next[d] = v, parent[i][d] = static_cast<std::uint32_t>(c);
      }
    }
    dist.swap(next);
  }
  double best = std::numeric_limits<double>::infinity();
  std::size_t arg = 0;
  for (std::size_t c = 0; c < dist.size(); ++c) {
    const double v = dist[c] + costs(costs.node(order[n - 1], c), 0);
    if (v < best) best = v, arg = c;
  }
  for (std::size_t i = n; i-- > 0;) {
    config_per_position[i] = arg;
    if (i > 0) arg = parent[i][arg];
  }
  return best;
}

}  // namespace detail

Tour make_tour(const TourProblem& problem, std::vector<std::size_t> order,
               std::vector<std::size_t> configuration) {
  const std::size_t n = problem.targets.size();
  if (order.size() != n || configuration.size() != n)
    throw Error("tour: " + std::to_string(order.size()) + " stops and " +
                std::to_string(configuration.size()) + " configurations for " + std::to_string(n) +
                " targets");
  std::vector<std::uint8_t> seen(n, 0);
  for (std::size_t t : order) {
    if (t >= n || seen[t]) throw Error("tour: the order is not a permutation of the targets");
    seen[t] = 1;
  }
  for (std::size_t t = 0; t < n; ++t)
    if (configuration[t] >= problem.targets[t].size())
      throw Error("tour: target " + std::to_string(t) + " has no configuration " +
                  std::to_string(configuration[t]));
  Tour tour;
  const Eigen::VectorXd* prev = &problem.origin();
  for (std::size_t t : order) {
    const Eigen::VectorXd* cur = &problem.targets[t][configuration[t]];
    tour.leg_costs.push_back(problem.cost(*prev, *cur));
    prev = cur;
  }
  tour.leg_costs.push_back(problem.cost(*prev, problem.home));
  for (double c : tour.leg_costs) tour.cost += c;
  tour.order = std::move(order);
  tour.configuration = std::move(configuration);
  return tour;
}

Tour optimize_configurations(const TourProblem& problem, std::vector<std::size_t> order) {
  const detail::CostTable costs(problem, 1, 0);  // evaluate on the fly
  if (order.size() != costs.num_targets())
    throw Error("tour: the order is not a permutation of the targets");
  for (std::size_t t : order)
    if (t >= costs.num_targets())
      throw Error("tour: the order is not a permutation of the targets");
  std::vector<std::size_t> per_position;
  (void)detail::layered_shortest_path(costs, order, per_position);
  std::vector<std::size_t> configuration(order.size(), 0);
  for (std::size_t i = 0; i < order.size(); ++i) configuration[order[i]] = per_position[i];
  return make_tour(problem, std::move(order), std::move(configuration));
}

Tour nearest_neighbour_tour(const TourProblem& problem) {
  const detail::CostTable costs(problem, 1, 0);
  const std::size_t n = costs.num_targets();
  std::vector<std::uint8_t> visited(n, 0);
  std::vector<std::size_t> order, configuration(n, 0);
  std::size_t at = 0;  // node
  for (std::size_t step = 0; step < n; ++step) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t bt = n, bc = 0;
    for (std::size_t t = 0; t < n; ++t) {
      if (visited[t]) continue;
      for (std::size_t c = 0; c < costs.size(t); ++c) {
        const double v = costs(at, costs.node(t, c));
        if (bt == n || v < best) best = v, bt = t, bc = c;
      }
    }
    visited[bt] = 1;
    order.push_back(bt);
    configuration[bt] = bc;
    at = costs.node(bt, bc);
  }
  return make_tour(problem, std::move(order), std::move(configuration));
}

}  // namespace sightline
