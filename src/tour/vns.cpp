// Randomized greedy insertion (Algorithm 8) and VNS with the contiguous-gap neighbourhood
// (Algorithm 6) for the clustered TSP. See docs/tour.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "cost_table.hpp"
#include "local_search.hpp"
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

using detail::decode;
using detail::LocalSearch;
using detail::node_info;
using detail::NodeInfo;
using Clock = std::chrono::steady_clock;

// A closed tour as a circular sequence of nodes (home = node 0 included once).
struct Cycle {
  std::vector<std::size_t> nodes;  // rotated so that nodes[0] == 0 (home)
  double cost = std::numeric_limits<double>::infinity();
};

LocalSearchOptions no_moves() {
  LocalSearchOptions o;
  o.two_opt = false;
  o.max_segment = 0;
  return o;
}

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
  std::size_t best = 0;
  const std::vector<Search::Outcome> runs = run_instances<Search::Outcome>(
      static_cast<std::size_t>(options.instances), options.threads, options.seed, 0,
      [&](std::uint64_t seed) { return Search(costs, info, options).run(seed, cap); },
      [](const Search::Outcome& x, const Search::Outcome& y) { return x.best.cost < y.best.cost; },
      best);
  throw_if_cancelled(options.cancel);
  for (const auto& r : runs) result.total_iterations += r.iterations;
  result.best_instance = static_cast<int>(best);
  result.iterations = runs[best].iterations;
  result.stop = runs[best].stop;
  result.tour = decode(problem, costs, info.cluster_of, runs[best].best.nodes);
  result.seconds = seconds();
  return result;
}

}  // namespace sightline
