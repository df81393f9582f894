// Internal: the tour's local search (2-opt, or-opt, the configuration DP) on a home-first cycle
// of nodes, used by the VNS of every instance and by the public improve_tour.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "cost_table.hpp"
#include "sightline/tour/tour.hpp"

namespace sightline::detail {

// Per-problem data shared by the searches: the target of every node (home, node 0:
// num_targets) and, when the costs are tabulated and targets have several configurations, the
// cheapest move from every node into each target and out of each target to every node (lower
// bounds that prune the relocation of single targets).
struct NodeInfo {
  std::vector<std::size_t> cluster_of;
  std::vector<double> min_into, min_from;  // [t * num_nodes + u]: min_x c(u, x), min_x c(x, u)
};

NodeInfo node_info(const CostTable& costs, int threads);

// Decodes a home-first cycle into (order, configuration per target), recosted with the
// problem's cost.
Tour decode(const TourProblem& problem, const CostTable& costs,
            const std::vector<std::size_t>& cluster_of, const std::vector<std::size_t>& nodes);

// The local search on a home-first cycle of nodes (nodes[0] == 0, home): 2-opt and or-opt with
// fixed configurations (a relocated single target re-chooses its own), alternated with the
// configuration DP while the cost drops. Deterministic; no randomness.
class LocalSearch {
 public:
  LocalSearch(const CostTable& costs, const NodeInfo& info, const LocalSearchOptions& o,
              bool optimize_configurations)
      : costs_(costs),
        info_(info),
        cluster_of_(info.cluster_of),
        o_(o),
        max_segment_(static_cast<std::size_t>(std::max(0, o.max_segment))),
        dp_(optimize_configurations) {}

  // Improves `nodes` in place and returns its cost: moves to a local optimum, then the
  // configuration DP; again while the DP changed the cycle and the cost dropped (new
  // configurations may open new moves).
  double run(std::vector<std::size_t>& nodes) {
    const bool moves = o_.two_opt || max_segment_ > 0;
    double prev = std::numeric_limits<double>::infinity();
    double cost = cycle_cost(nodes);
    for (int round = 0; round < 10; ++round) {
      if (moves) improve(nodes);
      if (!dp_) return cycle_cost(nodes);
      order_.clear();
      for (std::size_t i = 1; i < nodes.size(); ++i) order_.push_back(cluster_of_[nodes[i]]);
      prev = moves ? cycle_cost(nodes) : cost;
      cost = detail::layered_shortest_path(costs_, order_, configs_);
      bool changed = false;
      for (std::size_t i = 0; i < order_.size(); ++i) {
        const std::size_t node = costs_.node(order_[i], configs_[i]);
        changed |= node != nodes[i + 1];
        nodes[i + 1] = node;
      }
      // Unchanged: the moves are at their local optimum already.
      if (!moves || !changed || !(cost < prev - 1e-12 * std::abs(prev))) break;
    }
    return cost;
  }

  // 2-opt and or-opt alternated until neither changes the cycle. Returns true if it changed.
  bool improve(std::vector<std::size_t>& nodes) {
    bool changed = false;
    for (int round = 0; round < 100; ++round) {
      const bool reversed = o_.two_opt && two_opt(nodes);
      if (round > 0 && !reversed) break;  // or-opt ran last on this very cycle
      changed |= reversed;
      if (max_segment_ == 0 || !or_opt(nodes)) break;
      changed = true;
      if (!o_.two_opt) break;  // or-opt stops at its own local optimum
    }
    return changed;
  }

  // Cost of a closed cycle of nodes.
  double cycle_cost(const std::vector<std::size_t>& nodes) const {
    double c = 0.0;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      c += costs_(nodes[i], nodes[(i + 1) % nodes.size()]);
    return c;
  }

  // 2-opt with fixed configurations: reverse nodes[i..j] (1 <= i < j < len) when it pays. Exact
  // for asymmetric costs: the reversed inner legs come from prefix sums of the forward and
  // backward leg costs along the current sequence, so a move costs O(1) and a pass O(len^2).
  // First improvement: after a move the prefix sums are rebuilt (O(len)) and the scan goes on;
  // passes repeat until one makes no move. Returns true if it changed the cycle.
  bool two_opt(std::vector<std::size_t>& nodes) {
    const std::size_t len = nodes.size();
    if (len < 3) return false;
    const auto prefix_sums = [&] {
      forward_.assign(len, 0.0);
      backward_.assign(len, 0.0);
      for (std::size_t k = 0; k + 1 < len; ++k) {
        forward_[k + 1] = forward_[k] + costs_(nodes[k], nodes[k + 1]);
        backward_[k + 1] = backward_[k] + costs_(nodes[k + 1], nodes[k]);
      }
    };
    prefix_sums();
    const double eps = 1e-12 * (1.0 + forward_[len - 1] + costs_(nodes[len - 1], 0));
    bool changed = false;
    for (int pass = 0; pass < 1000; ++pass) {
      bool improved = false;
      for (std::size_t i = 1; i + 1 < len; ++i) {
        const std::size_t p = nodes[i - 1];
        for (std::size_t j = i + 1; j < len; ++j) {
          // Legs p -> a ... b -> q become p -> b ... a -> q, the inner ones run backwards.
          const std::size_t a = nodes[i], b = nodes[j], q = nodes[(j + 1) % len];
          const double delta = costs_(p, b) + costs_(a, q) - costs_(p, a) - costs_(b, q) +
                               (backward_[j] - backward_[i]) - (forward_[j] - forward_[i]);
          if (delta < -eps) {
            std::reverse(nodes.begin() + static_cast<std::ptrdiff_t>(i),
                         nodes.begin() + static_cast<std::ptrdiff_t>(j) + 1);
            prefix_sums();
            improved = changed = true;
          }
        }
      }
      if (!improved) break;
    }
    return changed;
  }

  // Or-opt: move a segment of 1..max_segment consecutive targets to the edge of the rest of the
  // cycle where it saves the most, forward or reversed; a single target also takes its best
  // configuration for the new place (the relocation move), longer segments keep theirs. The
  // start position cycles through the sequence; at each, the best move over lengths, places and
  // orientations is applied (O(len s) per position, plus the configurations of a single target:
  // those are skipped at places where the cheapest moves into and out of its target, a lower
  // bound, already cannot beat the best move); it stops after a full sweep without a move.
  // Works for asymmetric costs. Returns true if it changed the cycle.
  bool or_opt(std::vector<std::size_t>& nodes) {
    const std::size_t len = nodes.size();
    if (len < 3) return false;
    const std::size_t num_nodes = costs_.num_nodes();
    const bool bounded = !info_.min_into.empty();
    bool changed = false;
    std::size_t i = 1, quiet = 0;  // quiet: positions in a row without a move
    for (std::size_t moves = 0; quiet < len - 1 && moves < 1000 * len;) {
      double best = 0.0;
      std::size_t best_s = 0, best_j = len, best_node = 0;
      bool best_reversed = false;
      for (std::size_t s = 1; s <= max_segment_ && i + s <= len && s + 2 <= len; ++s) {
        const std::size_t first = nodes[i], last = nodes[i + s - 1];
        const std::size_t a = nodes[i - 1], b = nodes[(i + s) % len];
        double inner = 0.0, inner_rev = 0.0;
        for (std::size_t k = i; k + 1 < i + s; ++k) {
          inner += costs_(nodes[k], nodes[k + 1]);
          inner_rev += costs_(nodes[k + 1], nodes[k]);
        }
        const double removal = costs_(a, first) + inner + costs_(last, b) - costs_(a, b);
        // A move is taken when it saves more than the margin.
        const double gain = removal - 1e-12 * (1.0 + std::abs(removal));
        const std::size_t t = cluster_of_[first];
        const double* min_into = bounded ? &info_.min_into[t * num_nodes] : nullptr;
        const double* min_from = bounded ? &info_.min_from[t * num_nodes] : nullptr;
        // Edge (nodes[j], next) of the cycle without the segment; j = i - 1 is (a, b).
        for (std::size_t j = 0; j < len; ++j) {
          if (j >= i && j < i + s) continue;
          const std::size_t u = nodes[j], v = j + 1 == i ? b : nodes[(j + 1) % len];
          const double base = costs_(u, v) + gain;
          if (s == 1) {
            if (bounded && min_into[u] + min_from[v] - base >= best) continue;
            for (std::size_t d = 0; d < costs_.size(t); ++d) {
              const std::size_t w = costs_.node(t, d);
              const double delta = costs_(u, w) + costs_(w, v) - base;
              if (delta < best) best = delta, best_s = 1, best_j = j, best_node = w;
            }
            continue;
          }
          const double fwd = costs_(u, first) + inner + costs_(last, v) - base;
          if (fwd < best) best = fwd, best_s = s, best_j = j, best_reversed = false;
          const double rev = costs_(u, last) + inner_rev + costs_(first, v) - base;
          if (rev < best) best = rev, best_s = s, best_j = j, best_reversed = true;
        }
      }
      if (best_j == len) {
        ++quiet;
        i = i + 1 == len ? 1 : i + 1;
        continue;
      }
      // Apply: cut the segment out, insert it after the element that was at best_j; position i
      // now holds another target and is scanned again.
      segment_.assign(nodes.begin() + static_cast<std::ptrdiff_t>(i),
                      nodes.begin() + static_cast<std::ptrdiff_t>(i + best_s));
      if (best_s == 1) segment_[0] = best_node;
      if (best_reversed) std::reverse(segment_.begin(), segment_.end());
      nodes.erase(nodes.begin() + static_cast<std::ptrdiff_t>(i),
                  nodes.begin() + static_cast<std::ptrdiff_t>(i + best_s));
      const std::size_t at = best_j < i ? best_j + 1 : best_j + 1 - best_s;
      nodes.insert(nodes.begin() + static_cast<std::ptrdiff_t>(at), segment_.begin(),
                   segment_.end());
      changed = true;
      quiet = 0;
      ++moves;
    }
    return changed;
  }

 private:
  const CostTable& costs_;
  const NodeInfo& info_;
  const std::vector<std::size_t>& cluster_of_;
  LocalSearchOptions o_;
  std::size_t max_segment_;
  bool dp_;
  std::vector<std::size_t> order_, configs_;
  std::vector<double> forward_, backward_;  // 2-opt prefix sums of leg costs
  std::vector<std::size_t> segment_;        // or-opt: the segment being moved
};

}  // namespace sightline::detail
