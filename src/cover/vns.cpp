// Randomized greedy VNS set cover (Algorithms 6 and 7). See docs/cover.md.
#include <algorithm>
#include <chrono>
#include <cmath>

#include "point_columns.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"
#include "sightline/cover/set_cover.hpp"

namespace sightline {

const char* to_string(CoverStop stop) {
  switch (stop) {
    case CoverStop::kInfeasible:
      return "infeasible";
    case CoverStop::kOptimal:
      return "optimal";
    case CoverStop::kTimeLimit:
      return "time limit";
    case CoverStop::kNoImprovement:
      return "no improvement";
    case CoverStop::kIterationLimit:
      return "iteration limit";
  }
  return "?";
}

std::string SetCoverOptions::validate() const {
  if (!(coverage_target > 0.0 && coverage_target <= 1.0))
    return "coverage_target must be in (0, 1], got " + std::to_string(coverage_target);
  if (!(time_limit >= 0.0)) return "time_limit must be >= 0 s";
  if (discard < 1) return "discard must be >= 1";
  if (max_discard < 0) return "max_discard must be >= 0";
  if (candidates < 1) return "candidates must be >= 1";
  if (instances < 1) return "instances must be >= 1";
  if (threads < 0) return "threads must be >= 0";
  if (time_limit == 0.0 && max_no_improve == 0 && max_iterations == 0)
    return "no stopping criterion: set time_limit, max_no_improve or max_iterations";
  return {};
}

namespace {

using Clock = std::chrono::steady_clock;

// Incremental cover state: per-point cover counts and per-column counts of uncovered points.
class CoverState {
 public:
  CoverState(const VisibilityMatrix& a, const detail::PointColumns& pc)
      : a_(a), pc_(pc), count_(a.num_points(), 0), gain_(a.num_views()) {
    for (std::size_t j = 0; j < a.num_views(); ++j)
      gain_[j] = static_cast<std::uint32_t>(a.column(j).size());
  }

  void insert(std::size_t j) {
    for (std::uint32_t r : a_.column(j)) {
      if (count_[r]++ == 0) {
        ++covered_;
        for (std::uint32_t c : pc_.of(r)) --gain_[c];
      }
    }
  }
  void remove(std::size_t j) {
    for (std::uint32_t r : a_.column(j)) {
      if (--count_[r] == 0) {
        --covered_;
        for (std::uint32_t c : pc_.of(r)) ++gain_[c];
      }
    }
  }
  [[nodiscard]] std::size_t covered() const { return covered_; }
  [[nodiscard]] const std::vector<std::uint32_t>& gains() const { return gain_; }

 private:
  const VisibilityMatrix& a_;
  const detail::PointColumns& pc_;
  std::vector<std::uint32_t> count_;
  std::vector<std::uint32_t> gain_;
  std::size_t covered_ = 0;
};

struct Solution {
  std::vector<std::size_t> views;
  std::size_t covered = 0;
};

// Better = fewer views, or as many views and more points covered.
bool better(const Solution& x, const Solution& y) {
  if (x.views.size() != y.views.size()) return x.views.size() < y.views.size();
  return x.covered > y.covered;
}

// Algorithm 7: while coverage < required, pick uniformly among the k columns of largest gain
// (ties by lowest index); only columns of positive gain are candidates.
void randomized_greedy_insertion(CoverState& state, std::vector<std::size_t>& views,
                                 std::size_t required, int k, Rng& rng,
                                 std::vector<std::size_t>& best) {
  const auto& gains = state.gains();
  const auto ranks_before = [&](std::size_t x, std::size_t y) {
    return gains[x] != gains[y] ? gains[x] > gains[y] : x < y;
  };
  while (state.covered() < required) {
    best.clear();
    for (std::size_t j = 0; j < gains.size(); ++j) {
      if (gains[j] == 0) continue;
      if (best.size() < static_cast<std::size_t>(k)) {
        best.insert(std::upper_bound(best.begin(), best.end(), j, ranks_before), j);
      } else if (ranks_before(j, best.back())) {
        best.pop_back();
        best.insert(std::upper_bound(best.begin(), best.end(), j, ranks_before), j);
      }
    }
    if (best.empty()) return;  // cannot happen when required is feasible
    const std::size_t pick = best[uniform_index(rng, best.size())];
    state.insert(pick);
    views.push_back(pick);
  }
}

struct InstanceResult {
  Solution best;
  CoverStop stop = CoverStop::kNoImprovement;
  std::size_t iterations = 0;
};

InstanceResult run_instance(const VisibilityMatrix& a, const detail::PointColumns& pc,
                            std::size_t required, const SetCoverOptions& o, std::uint64_t seed) {
  const auto start = Clock::now();
  Rng rng(seed);
  CoverState state(a, pc);
  std::vector<std::size_t> scratch;
  InstanceResult out;
  randomized_greedy_insertion(state, out.best.views, required, o.candidates, rng, scratch);
  out.best.covered = state.covered();
  // `state` always holds the current best solution between rounds.
  std::size_t no_improve = 0;
  std::size_t g = static_cast<std::size_t>(o.discard);
  Solution cand;
  while (true) {
    if (out.best.views.size() <= 1) {
      out.stop = CoverStop::kOptimal;
      break;
    }
    if (o.max_iterations != 0 && out.iterations >= o.max_iterations) {
      out.stop = CoverStop::kIterationLimit;
      break;
    }
    if (o.max_no_improve != 0 && no_improve >= o.max_no_improve) {
      out.stop = CoverStop::kNoImprovement;
      break;
    }
    if (o.time_limit > 0.0 &&
        std::chrono::duration<double>(Clock::now() - start).count() >= o.time_limit) {
      out.stop = CoverStop::kTimeLimit;
      break;
    }
    ++out.iterations;
    // discardGRandom: remove min(g, |S|) uniformly chosen elements (partial Fisher-Yates on
    // positions), keep the rest in their order, then reinsert randomized-greedily.
    const std::size_t n = out.best.views.size();
    const std::size_t drop = std::min(g, n);
    std::vector<std::size_t> pos(n);
    for (std::size_t i = 0; i < n; ++i) pos[i] = i;
    std::vector<std::uint8_t> dropped(n, 0);
    for (std::size_t i = 0; i < drop; ++i) {
      const std::size_t r = i + uniform_index(rng, n - i);
      std::swap(pos[i], pos[r]);
      dropped[pos[i]] = 1;
    }
    cand.views.clear();
    for (std::size_t i = 0; i < n; ++i) {
      if (dropped[i])
        state.remove(out.best.views[i]);
      else
        cand.views.push_back(out.best.views[i]);
    }
    randomized_greedy_insertion(state, cand.views, required, o.candidates, rng, scratch);
    cand.covered = state.covered();
    if (better(cand, out.best)) {
      out.best = cand;
      no_improve = 0;
      g = static_cast<std::size_t>(o.discard);
    } else {
      // Revert the state to the best solution.
      for (std::size_t i = n - drop; i < cand.views.size(); ++i) state.remove(cand.views[i]);
      for (std::size_t i = 0; i < n; ++i)
        if (dropped[i]) state.insert(out.best.views[i]);
      ++no_improve;
      const auto gmax = static_cast<std::size_t>(std::max(o.discard, o.max_discard));
      g = g >= gmax ? static_cast<std::size_t>(o.discard) : g + 1;
    }
  }
  return out;
}

}  // namespace

SetCoverResult vns_set_cover(const VisibilityMatrix& a, const SetCoverOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty())
    throw Error("set cover options: " + problem);
  const auto start = Clock::now();
  const detail::PointColumns pc(a);
  const std::size_t m = a.num_points();
  const std::size_t coverable = pc.coverable();
  SetCoverResult result;
  result.required = required_points(options.coverage_target, m);
  result.best_achievable = m == 0 ? 0.0 : static_cast<double>(coverable) / static_cast<double>(m);
  const auto finish = [&](std::vector<std::size_t> views) {
    result.views = std::move(views);
    std::vector<std::uint8_t> seen(m, 0);
    result.covered_points = 0;
    for (std::size_t j : result.views)
      for (std::uint32_t r : a.column(j)) result.covered_points += seen[r] == 0, seen[r] = 1;
    result.coverage =
        m == 0 ? 0.0 : static_cast<double>(result.covered_points) / static_cast<double>(m);
    result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  };
  if (result.required > coverable) {
    result.stop = CoverStop::kInfeasible;
    finish(greedy_set_cover(a).views);
    return result;
  }

  std::vector<InstanceResult> runs(static_cast<std::size_t>(options.instances));
  parallel_for(runs.size(), options.threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t i = begin; i < end; ++i)
      runs[i] = run_instance(a, pc, result.required, options, derive_seed(options.seed, i));
  });
  std::size_t best = 0;
  for (std::size_t i = 1; i < runs.size(); ++i)
    if (better(runs[i].best, runs[best].best)) best = i;
  for (const auto& r : runs) result.total_iterations += r.iterations;
  result.best_instance = static_cast<int>(best);
  result.iterations = runs[best].iterations;
  result.stop = runs[best].stop;
  finish(std::move(runs[best].best.views));
  return result;
}

}  // namespace sightline
