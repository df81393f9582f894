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
#include "sightline/core/search_budget.hpp"
#include "sightline/tour/tour.hpp"

namespace sightline {

const char* to_string(TourStop stop) {
  switch (stop) {
    case TourStop::kTrivial:
      return "trivial";
    case TourStop::kOptimal:
      return "optimal";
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
  if (auto why = validate_budget(max_no_improve, max_iterations, time_limit); !why.empty())
    return why;
  if (exact_targets > 14) return "exact_targets must be <= 14 (Held-Karp's memory)";
  if (gap < 1) return "gap must be >= 1";
  if (max_gap != 0 && max_gap < gap) return "max_gap must be 0 or >= gap";
  if (candidates < 1) return "candidates must be >= 1";
  if (instances < 1) return "instances must be >= 1";
  if (threads < 0) return "threads must be >= 0";
  return {};
}

namespace {

using Clock = std::chrono::steady_clock;

// A closed tour as a circular sequence of nodes (home = node 0 included once).
struct Cycle {
  std::vector<std::size_t> nodes;  // rotated so that nodes[0] == 0 (home)
  double cost = std::numeric_limits<double>::infinity();
};

// Per-problem data shared by the searches: the target of every node (home, node 0:
// num_targets) and, when the costs are tabulated and targets have several configurations, the
// cheapest move from every node into each target and out of each target to every node (lower
// bounds that prune the relocation of single targets).
struct NodeInfo {
  std::vector<std::size_t> cluster_of;
  std::vector<double> min_into, min_from;  // [t * num_nodes + u]: min_x c(u, x), min_x c(x, u)
};

NodeInfo node_info(const detail::CostTable& costs, int threads) {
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

LocalSearchOptions no_moves() {
  LocalSearchOptions o;
  o.two_opt = false;
  o.max_segment = 0;
  return o;
}

// The local search on a home-first cycle of nodes (nodes[0] == 0, home): 2-opt and or-opt with
// fixed configurations (a relocated single target re-chooses its own), alternated with the
// configuration DP while the cost drops. Deterministic; no randomness.
class LocalSearch {
 public:
  LocalSearch(const detail::CostTable& costs, const NodeInfo& info, const LocalSearchOptions& o,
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
  const detail::CostTable& costs_;
  const NodeInfo& info_;
  const std::vector<std::size_t>& cluster_of_;
  LocalSearchOptions o_;
  std::size_t max_segment_;
  bool dp_;
  std::vector<std::size_t> order_, configs_;
  std::vector<double> forward_, backward_;  // 2-opt prefix sums of leg costs
  std::vector<std::size_t> segment_;        // or-opt: the segment being moved
};

class Search {
 public:
  Search(const detail::CostTable& costs, const NodeInfo& info, const TourOptions& o)
      : costs_(costs),
        o_(o),
        n_(costs.num_targets()),
        cluster_of_(info.cluster_of),
        local_(costs, info, o.local_search ? LocalSearchOptions{} : no_moves(),
               o.optimize_configurations) {}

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

  // Rotates the cycle to start at home, then improves and costs it (local search and
  // configuration DP as asked).
  Cycle evaluate(const std::vector<std::size_t>& cycle) {
    const std::size_t h =
        static_cast<std::size_t>(std::find(cycle.begin(), cycle.end(), 0) - cycle.begin());
    Cycle out;
    out.nodes.resize(cycle.size());
    for (std::size_t i = 0; i < cycle.size(); ++i) out.nodes[i] = cycle[(h + i) % cycle.size()];
    out.cost = local_.run(out.nodes);
    return out;
  }

  struct Outcome {
    Cycle best;
    TourStop stop = TourStop::kNoImprovement;
    std::size_t iterations = 0;
  };

  Outcome run(std::uint64_t seed, const Deadline& cap) {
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
    RoundBudget budget(o_.max_no_improve, o_.max_iterations, cap, o_.cancel);
    while (true) {
      if (const BudgetStop why = budget.check(); why != BudgetStop::kNone) {
        out.stop = why == BudgetStop::kIterationLimit ? TourStop::kIterationLimit
                   : why == BudgetStop::kTimeLimit    ? TourStop::kTimeLimit
                                                      : TourStop::kNoImprovement;
        break;
      }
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
      const bool improved = cand.cost + 1e-12 * std::abs(out.best.cost) < out.best.cost;
      budget.record(improved);
      if (improved) {
        out.best = std::move(cand);
        g = gmin;
      } else {
        g = g >= gmax ? gmin : g + 1;
      }
    }
    out.iterations = budget.rounds();
    return out;
  }

 private:
  const detail::CostTable& costs_;
  const TourOptions& o_;
  std::size_t n_;
  const std::vector<std::size_t>& cluster_of_;  // node -> target (home: n_)
  LocalSearch local_;
  std::vector<std::pair<double, std::size_t>> best_;
};

// Decodes a home-first cycle into (order, configuration per target), recosted with the
// problem's cost.
Tour decode(const TourProblem& problem, const detail::CostTable& costs,
            const std::vector<std::size_t>& cluster_of, const std::vector<std::size_t>& nodes) {
  std::vector<std::size_t> order, configuration(costs.num_targets(), 0);
  for (std::size_t i = 1; i < nodes.size(); ++i) {
    const std::size_t t = cluster_of[nodes[i]];
    order.push_back(t);
    configuration[t] = nodes[i] - costs.node(t, 0);
  }
  return make_tour(problem, std::move(order), std::move(configuration));
}

}  // namespace

std::string LocalSearchOptions::validate() const {
  if (max_segment < 0) return "max_segment must be >= 0";
  return {};
}

Tour improve_tour(const TourProblem& problem, const Tour& tour, const LocalSearchOptions& options) {
  if (const std::string why = options.validate(); !why.empty())
    throw Error("local search options: " + why);
  const Tour start = make_tour(problem, tour.order, tour.configuration);  // checks the tour
  const detail::CostTable costs(problem, 0);
  const NodeInfo info = node_info(costs, 0);
  std::vector<std::size_t> nodes{0};
  for (std::size_t t : start.order) nodes.push_back(costs.node(t, start.configuration[t]));
  LocalSearch local(costs, info, options, options.optimize_configurations);
  (void)local.run(nodes);
  return decode(problem, costs, info.cluster_of, nodes);
}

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
  // Held-Karp costs about 2^n x nodes^2 steps: exact only while that stays small (~0.1 s).
  const double hk_steps = std::ldexp(1.0, static_cast<int>(std::min<std::size_t>(n, 60))) *
                          static_cast<double>(costs.num_nodes()) *
                          static_cast<double>(costs.num_nodes());
  if (n <= options.exact_targets && hk_steps <= 1e8) {
    result.tour = held_karp_tour(problem, options.exact_targets);
    result.stop = TourStop::kOptimal;
    result.seconds = seconds();
    return result;
  }
  const Deadline cap(options.time_limit);
  const NodeInfo info = node_info(costs, options.threads);
  std::vector<Search::Outcome> runs(static_cast<std::size_t>(options.instances));
  parallel_for(runs.size(), options.threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i) {
      Search search(costs, info, options);
      runs[i] = search.run(derive_seed(options.seed, i), cap);
    }
  });
  throw_if_cancelled(options.cancel);
  std::size_t best = 0;
  for (std::size_t i = 1; i < runs.size(); ++i)
    if (runs[i].best.cost < runs[best].best.cost) best = i;
  for (const auto& r : runs) result.total_iterations += r.iterations;
  result.best_instance = static_cast<int>(best);
  result.iterations = runs[best].iterations;
  result.stop = runs[best].stop;
  result.tour = decode(problem, costs, info.cluster_of, runs[best].best.nodes);
  result.seconds = seconds();
  return result;
}

}  // namespace sightline
