// Internal: the nodes of a tour problem (home = node 0, then every (target, configuration)) and
// their move costs, tabulated when the table is small enough. Node 0 stands for both ends of the
// tour: a move from node 0 leaves the problem's start (home when none), a move to node 0 returns
// home; the open path start -> ... -> home is then a closed tour through node 0 with asymmetric
// costs, which every solver here handles exactly.
#pragma once

#include <cstddef>
#include <vector>

#include "sightline/tour/tour.hpp"

namespace sightline::detail {

class CostTable {
 public:
  /// Tabulates all node-to-node costs when nodes^2 <= max_entries (on `threads` threads).
  CostTable(const TourProblem& problem, int threads, std::size_t max_entries = 4u << 20);

  [[nodiscard]] std::size_t num_targets() const { return offset_.size() - 1; }
  [[nodiscard]] std::size_t num_nodes() const { return configs_.size(); }
  /// Configurations of target t.
  [[nodiscard]] std::size_t size(std::size_t t) const { return offset_[t + 1] - offset_[t]; }
  /// Node of configuration c of target t (home is node 0).
  [[nodiscard]] std::size_t node(std::size_t t, std::size_t c) const { return offset_[t] + c; }
  /// True if all node-to-node costs are in the table (operator() is a lookup).
  [[nodiscard]] bool tabulated() const { return !table_.empty(); }
  [[nodiscard]] double operator()(std::size_t a, std::size_t b) const {
    return table_.empty() ? (*cost_)(a == 0 ? *start_ : *configs_[a], *configs_[b])
                          : table_[a * configs_.size() + b];
  }

 private:
  const MoveCost* cost_;
  const Eigen::VectorXd* start_;  // the configuration a move from node 0 leaves
  std::vector<const Eigen::VectorXd*> configs_;
  std::vector<std::size_t> offset_;  // num_targets + 1, offset_[0] = 1
  std::vector<double> table_;
};

/// Best configurations for a fixed order: layered shortest path. `order` holds target indices;
/// returns the chosen configuration per position and the cost of the closed tour.
double layered_shortest_path(const CostTable& costs, const std::vector<std::size_t>& order,
                             std::vector<std::size_t>& config_per_position);

}  // namespace sightline::detail
