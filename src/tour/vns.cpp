// Randomized greedy insertion (Algorithm 8) and VNS with the contiguous-gap neighbourhood
// (Algorithm 6) for the clustered TSP. See docs/tour.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "cost_table.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"
#include "sightline/tour/tour.hpp"

namespace sightline {

const char* to_string(TourStop stop) {
  switch (stop) {
    case TourStop::kTrivial:
      return "trivial";
    case TourStop::kTimeLimit:
      return "time limit";
    case TourStop::kNoImprovement:
      return "no improvement";
    case TourStop::kIterationLimit:
      return "iteration limit";
  }
  return "?";
}

std::string TourOptions::validate() const {
  if (!(time_limit >= 0.0)) return "time_limit must be >= 0 s";
  if (gap < 1) return "gap must be >= 1";
  if (max_gap != 0 && max_gap < gap) return "max_gap must be 0 or >= gap";
  if (candidates < 1) return "candidates must be >= 1";
  if (instances < 1) return "instances must be >= 1";
  if (threads < 0) return "threads must be >= 0";
  if (time_limit == 0.0 && max_no_improve == 0 && max_iterations == 0)
    return "no stopping criterion: set time_limit, max_no_improve or max_iterations";
  return {};
}

namespace {

using Clock = std::chrono::steady_clock;

// A closed tour as a circular sequence of nodes (home = node 0 included once).
struct Cycle {
  std::vector<std::size_t> nodes;  // rotated so that nodes[0] == 0 (home)
  double cost = std::numeric_limits<double>::infinity();
};

class Search {
 public:
  Search(const detail::CostTable& costs, const TourOptions& o)
      : costs_(costs), o_(o), n_(costs.num_targets()), cluster_of_(costs.num_nodes(), n_) {
    for (std::size_t t = 0; t < n_; ++t)
      for (std::size_t c = 0; c < costs.size(t); ++c) cluster_of_[costs.node(t, c)] = t;
  }

  // Algorithm 8 on a path: extends `path` (a circular sequence cut at its gap) until every
  // cluster (the n targets and home, cluster n) is in it. `in` flags the clusters present.
  void randomized_greedy_insertion(std::vector<std::size_t>& path, std::vector<std::uint8_t>& in,
                                   Rng& rng) {
    if (path.empty()) {
      const std::size_t cl = uniform_index(rng, n_ + 1);
      const std::size_t node = cl == n_ ? 0 : costs_.node(cl, uniform_index(rng, costs_.size(cl)));
      path.push_back(node);
      in[cl] = 1;
    }
    const std::size_t k = static_cast<std::size_t>(o_.candidates);
    while (path.size() < n_ + 1) {
      const std::size_t last = path.back();
      best_.clear();
      const auto consider = [&](std::size_t node) {
        const double c = costs_(last, node);
        const auto before = [](const std::pair<double, std::size_t>& x,
                               const std::pair<double, std::size_t>& y) { return x < y; };
        const std::pair<double, std::size_t> e{c, node};
        if (best_.size() < k) {
          best_.insert(std::upper_bound(best_.begin(), best_.end(), e, before), e);
        } else if (before(e, best_.back())) {
          best_.pop_back();
          best_.insert(std::upper_bound(best_.begin(), best_.end(), e, before), e);
        }
      };
      if (!in[n_]) consider(0);
      for (std::size_t t = 0; t < n_; ++t)
        if (!in[t])
          for (std::size_t c = 0; c < costs_.size(t); ++c) consider(costs_.node(t, c));
      const std::size_t node = best_[uniform_index(rng, best_.size())].second;
      path.push_back(node);
      in[cluster_of_[node]] = 1;
    }
  }

  // Cost of a closed cycle of nodes.
  double cycle_cost(const std::vector<std::size_t>& nodes) const {
    double c = 0.0;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      c += costs_(nodes[i], nodes[(i + 1) % nodes.size()]);
    return c;
  }

  // Relocation local search on a home-first cycle: move one target (choosing its best
  // configuration for the new place) to the position of largest saving; repeat while a move
  // saves something. Works for asymmetric costs. Returns true if it changed the cycle.
  bool relocate(std::vector<std::size_t>& nodes) const {
    const std::size_t len = nodes.size();
    bool changed = false;
    for (int pass = 0; pass < 100; ++pass) {
      bool improved = false;
      for (std::size_t i = 1; i < len; ++i) {
        const std::size_t x = nodes[i], a = nodes[i - 1], b = nodes[(i + 1) % len];
        const double removal = costs_(a, x) + costs_(x, b) - costs_(a, b);
        const std::size_t t = cluster_of_[x];
        double best = removal - 1e-12 * (1.0 + std::abs(removal));
        std::size_t best_j = len, best_node = x;
        // Edge (nodes[j], nodes[j+1]) of the cycle without x; j = i - 1 reinserts in place.
        for (std::size_t j = 0; j < len; ++j) {
          if (j == i) continue;
          const std::size_t u = nodes[j];
          const std::size_t jn = (j + 1) % len == i ? (i + 1) % len : (j + 1) % len;
          const std::size_t v = nodes[jn];
          const double base = costs_(u, v);
          for (std::size_t d = 0; d < costs_.size(t); ++d) {
            const std::size_t w = costs_.node(t, d);
            const double ins = costs_(u, w) + costs_(w, v) - base;
            if (ins < best) best = ins, best_j = j, best_node = w;
          }
        }
        if (best_j == len) continue;
        // Apply: remove x at i, insert best_node after the element that was at best_j.
        const std::size_t u = nodes[best_j];
        nodes.erase(nodes.begin() + static_cast<std::ptrdiff_t>(i));
        const auto at = std::find(nodes.begin(), nodes.end(), u);
        nodes.insert(at + 1, best_node);
        improved = changed = true;
      }
      if (!improved) break;
    }
    return changed;
  }

  // Rotates the cycle to start at home and costs it, after the local search (if asked) and
  // the configuration DP (if asked), alternated until neither improves.
  Cycle evaluate(const std::vector<std::size_t>& cycle) {
    const std::size_t h =
        static_cast<std::size_t>(std::find(cycle.begin(), cycle.end(), 0) - cycle.begin());
    Cycle out;
    out.nodes.resize(cycle.size());
    for (std::size_t i = 0; i < cycle.size(); ++i) out.nodes[i] = cycle[(h + i) % cycle.size()];
    double prev = cycle_cost(out.nodes);
    for (int round = 0; round < 10; ++round) {
      if (o_.local_search) relocate(out.nodes);
      if (o_.optimize_configurations) {
        order_.clear();
        for (std::size_t i = 1; i < out.nodes.size(); ++i)
          order_.push_back(cluster_of_[out.nodes[i]]);
        out.cost = detail::layered_shortest_path(costs_, order_, configs_);
        for (std::size_t i = 0; i < order_.size(); ++i)
          out.nodes[i + 1] = costs_.node(order_[i], configs_[i]);
      } else {
        out.cost = cycle_cost(out.nodes);
      }
      // New configurations may open new relocations: alternate while both are on and it pays.
      if (!(o_.local_search && o_.optimize_configurations) ||
          !(out.cost < prev - 1e-12 * std::abs(prev)))
        break;
      prev = out.cost;
    }
    return out;
  }

  struct Outcome {
    Cycle best;
    TourStop stop = TourStop::kNoImprovement;
    std::size_t iterations = 0;
  };

  Outcome run(std::uint64_t seed) {
    const auto start = Clock::now();
    Rng rng(seed);
    Outcome out;
    std::vector<std::size_t> path;
    std::vector<std::uint8_t> in(n_ + 1, 0);
    randomized_greedy_insertion(path, in, rng);
    out.best = evaluate(path);
    const std::size_t len = n_ + 1;
    const std::size_t gmax =
        std::min(len - 1, o_.max_gap == 0 ? len - 1 : static_cast<std::size_t>(o_.max_gap));
    const std::size_t gmin = std::min(gmax, static_cast<std::size_t>(o_.gap));
    std::size_t g = gmin;
    std::size_t no_improve = 0;
    while (true) {
      if (o_.max_iterations != 0 && out.iterations >= o_.max_iterations) {
        out.stop = TourStop::kIterationLimit;
        break;
      }
      if (o_.max_no_improve != 0 && no_improve >= o_.max_no_improve) {
        out.stop = TourStop::kNoImprovement;
        break;
      }
      if (o_.time_limit > 0.0 &&
          std::chrono::duration<double>(Clock::now() - start).count() >= o_.time_limit) {
        out.stop = TourStop::kTimeLimit;
        break;
      }
      ++out.iterations;
      // Erase g contiguous elements starting at a random position of the circular sequence;
      // the kept path runs from just after the gap to just before it; refill from its end.
      const std::size_t p = uniform_index(rng, len);
      path.clear();
      std::fill(in.begin(), in.end(), 0);
      for (std::size_t i = g; i < len; ++i) {
        const std::size_t node = out.best.nodes[(p + i) % len];
        path.push_back(node);
        in[cluster_of_[node]] = 1;
      }
      randomized_greedy_insertion(path, in, rng);
      Cycle cand = evaluate(path);
      if (cand.cost + 1e-12 * std::abs(out.best.cost) < out.best.cost) {
        out.best = std::move(cand);
        no_improve = 0;
        g = gmin;
      } else {
        ++no_improve;
        g = g >= gmax ? gmin : g + 1;
      }
    }
    return out;
  }

 private:
  const detail::CostTable& costs_;
  const TourOptions& o_;
  std::size_t n_;
  std::vector<std::size_t> cluster_of_;  // node -> target (home: n_)
  std::vector<std::pair<double, std::size_t>> best_;
  std::vector<std::size_t> order_, configs_;
};

}  // namespace

TourResult vns_tour(const TourProblem& problem, const TourOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) throw Error("tour options: " + why);
  const auto start = Clock::now();
  const detail::CostTable costs(problem, options.threads);
  const std::size_t n = costs.num_targets();
  TourResult result;
  const auto seconds = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  if (n <= 1) {
    result.tour = optimize_configurations(
        problem, n == 0 ? std::vector<std::size_t>{} : std::vector<std::size_t>{0});
    result.stop = TourStop::kTrivial;
    result.seconds = seconds();
    return result;
  }
  std::vector<Search::Outcome> runs(static_cast<std::size_t>(options.instances));
  parallel_for(runs.size(), options.threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      Search search(costs, options);
      runs[i] = search.run(derive_seed(options.seed, i));
    }
  });
  std::size_t best = 0;
  for (std::size_t i = 1; i < runs.size(); ++i)
    if (runs[i].best.cost < runs[best].best.cost) best = i;
  for (const auto& r : runs) result.total_iterations += r.iterations;
  result.best_instance = static_cast<int>(best);
  result.iterations = runs[best].iterations;
  result.stop = runs[best].stop;
  // Decode nodes into (order, configuration per target) and recost with the problem's cost.
  std::vector<std::size_t> order, configuration(n, 0);
  const auto& nodes = runs[best].best.nodes;
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    std::size_t t = 0;
    while (!(nodes[i] >= costs.node(t, 0) && nodes[i] < costs.node(t, 0) + costs.size(t))) ++t;
    order.push_back(t);
    configuration[t] = nodes[i] - costs.node(t, 0);
  }
  result.tour = make_tour(problem, std::move(order), std::move(configuration));
  result.seconds = seconds();
  return result;
}

}  // namespace sightline
