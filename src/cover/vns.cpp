// The planner's set cover: the plain greedy, a budgeted branch and bound for a proved lower bound,
// the randomized greedy VNS of Algorithms 6 and 7 while the count is above the bound, then a
// coverage search and swaps at the final count. All on the bitset form of the problem
// (bit_problem.hpp). See docs/cover.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "bit_problem.hpp"
#include "branch_bound.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"
#include "sightline/core/search_budget.hpp"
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

const char* to_string(CoverBound bound) {
  switch (bound) {
    case CoverBound::kTrivial:
      return "largest columns";
    case CoverBound::kBranchAndBound:
      return "branch and bound";
  }
  return "?";
}

std::string SetCoverOptions::validate() const {
  if (!(coverage_target > 0.0 && coverage_target <= 1.0))
    return "coverage_target must be in (0, 1], got " + std::to_string(coverage_target);
  if (auto why = validate_budget(max_no_improve, max_iterations, time_limit); !why.empty())
    return why;
  if (discard < 1) return "discard must be >= 1";
  if (max_discard < 0) return "max_discard must be >= 0";
  if (candidates < 1) return "candidates must be >= 1";
  if (instances < 1) return "instances must be >= 1";
  if (threads < 0) return "threads must be >= 0";
  return {};
}

namespace {

using Clock = std::chrono::steady_clock;
using detail::BitProblem;
using Columns = std::vector<std::uint32_t>;  // reduced column indices

struct Solution {
  Columns views;
  std::size_t covered = 0;
};

// What a VNS instance optimises. kFewestViews (Algorithms 6, 7): reinsert until the target is
// met; better = fewer views, or as many and more points. kMostPoints (at a fixed count): reinsert
// up to the count; better = more points.
enum class Goal { kFewestViews, kMostPoints };

bool better(Goal goal, const Solution& x, const Solution& y) {
  if (goal == Goal::kFewestViews && x.views.size() != y.views.size())
    return x.views.size() < y.views.size();
  return x.covered > y.covered;
}

// The union of the selected columns, and per column its gain w.r.t. it or an upper bound of that
// gain (a gain computed for a smaller union: gains only shrink as the union grows).
class BitState {
 public:
  explicit BitState(const BitProblem& p)
      : p_(p), covered_(p.words, 0), gains_(p.original.size(), 0), exact_(p.original.size(), 0) {}

  void assign(const Columns& views) {
    std::fill(covered_.begin(), covered_.end(), 0);
    count_ = 0;
    for (std::uint32_t c : views) add(c);
    have_bounds_ = false;
  }
  void add(std::uint32_t c) {
    const std::uint64_t* col = p_.column(c);
    for (std::size_t w = 0; w < p_.words; ++w) {
      const std::uint64_t fresh = col[w] & ~covered_[w];
      count_ += static_cast<std::size_t>(std::popcount(fresh));
      covered_[w] |= fresh;
    }
    std::fill(exact_.begin(), exact_.end(), 0);  // the gains so far are now upper bounds
  }
  // The k columns of largest gain (ties: lowest index; only positive gains), in rank order, by
  // lazy evaluation: a column's gain is recomputed only while its bound could still rank it.
  void top(std::size_t k, Columns& out) {
    out.clear();
    if (!have_bounds_) {
      for (std::size_t c = 0; c < gains_.size(); ++c) gains_[c] = p_.gain(c, covered_.data());
      std::fill(exact_.begin(), exact_.end(), 1);
      have_bounds_ = true;
    }
    const auto below = [&](std::uint32_t x, std::uint32_t y) {  // heap order: y ranks first
      return gains_[x] != gains_[y] ? gains_[x] < gains_[y] : x > y;
    };
    heap_.resize(gains_.size());
    for (std::uint32_t c = 0; c < heap_.size(); ++c) heap_[c] = c;
    std::make_heap(heap_.begin(), heap_.end(), below);
    while (out.size() < k && !heap_.empty()) {
      const std::uint32_t c = heap_.front();
      if (gains_[c] == 0) break;  // every bound left is 0
      std::pop_heap(heap_.begin(), heap_.end(), below);
      heap_.pop_back();
      if (exact_[c]) {
        out.push_back(c);
      } else {
        gains_[c] = p_.gain(c, covered_.data());
        exact_[c] = 1;
        heap_.push_back(c);
        std::push_heap(heap_.begin(), heap_.end(), below);
      }
    }
  }
  [[nodiscard]] std::size_t covered() const { return count_; }

 private:
  const BitProblem& p_;
  std::vector<std::uint64_t> covered_;
  std::vector<std::uint32_t> gains_;
  std::vector<std::uint8_t> exact_;
  std::vector<std::uint32_t> heap_;
  std::size_t count_ = 0;
  bool have_bounds_ = false;
};

// Algorithm 7: pick uniformly among the k columns of largest gain (ties by lowest index; only
// columns of positive gain) until `required` points are covered (kFewestViews) or the solution
// has `count` views (kMostPoints).
void randomized_greedy_insertion(BitState& state, Columns& views, Goal goal, std::size_t required,
                                 std::size_t count, int k, Rng& rng, Columns& best) {
  while (goal == Goal::kFewestViews ? state.covered() < required : views.size() < count) {
    state.top(static_cast<std::size_t>(k), best);
    if (best.empty()) return;  // nothing adds a point (kFewestViews: cannot happen if feasible)
    const std::uint32_t pick = best[uniform_index(rng, best.size())];
    state.add(pick);
    views.push_back(pick);
  }
}

struct InstanceResult {
  Solution best;
  CoverStop stop = CoverStop::kNoImprovement;
  std::size_t iterations = 0;
};

CoverStop to_cover_stop(BudgetStop why) {
  return why == BudgetStop::kIterationLimit ? CoverStop::kIterationLimit
         : why == BudgetStop::kTimeLimit    ? CoverStop::kTimeLimit
                                            : CoverStop::kNoImprovement;
}

// One VNS instance (Algorithm 6 with the growing discard). kFewestViews starts from the
// randomized greedy and stops as soon as its count reaches `lower_bound` (proved optimal);
// kMostPoints starts from `start`. Both stop on the count budgets or the shared cap.
InstanceResult run_instance(const BitProblem& p, Goal goal, const Solution& start,
                            std::size_t lower_bound, std::size_t max_no_improve,
                            const SetCoverOptions& o, const Deadline& cap, std::uint64_t seed) {
  Rng rng(seed);
  BitState state(p);
  Columns scratch;
  InstanceResult out;
  if (goal == Goal::kFewestViews) {
    randomized_greedy_insertion(state, out.best.views, goal, p.required, 0, o.candidates, rng,
                                scratch);
    out.best.covered = state.covered();
  } else {
    out.best = start;
  }
  const std::size_t count = out.best.views.size();
  RoundBudget budget(max_no_improve, o.max_iterations, cap, o.cancel);
  std::size_t g = static_cast<std::size_t>(o.discard);
  const auto gmax = static_cast<std::size_t>(std::max(o.discard, o.max_discard));
  Solution cand;
  std::vector<std::size_t> pos;
  std::vector<std::uint8_t> dropped;
  while (true) {
    if (goal == Goal::kFewestViews &&
        out.best.views.size() <= std::max<std::size_t>(lower_bound, 1)) {
      out.stop = CoverStop::kOptimal;
      break;
    }
    if (const BudgetStop why = budget.check(); why != BudgetStop::kNone) {
      out.stop = to_cover_stop(why);
      break;
    }
    // discardGRandom: remove min(g, |S|) uniformly chosen elements (partial Fisher-Yates on
    // positions), keep the rest in their order, then reinsert randomized-greedily.
    const std::size_t n = out.best.views.size();
    const std::size_t drop = std::min(g, n);
    pos.resize(n);
    for (std::size_t i = 0; i < n; ++i) pos[i] = i;
    dropped.assign(n, 0);
    for (std::size_t i = 0; i < drop; ++i) {
      const std::size_t r = i + uniform_index(rng, n - i);
      std::swap(pos[i], pos[r]);
      dropped[pos[i]] = 1;
    }
    cand.views.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (!dropped[i]) cand.views.push_back(out.best.views[i]);
    state.assign(cand.views);
    randomized_greedy_insertion(state, cand.views, goal, p.required, count, o.candidates, rng,
                                scratch);
    cand.covered = state.covered();
    const bool improved =
        (goal == Goal::kFewestViews || cand.covered >= p.required) && better(goal, cand, out.best);
    budget.record(improved);
    if (improved) {
      out.best = cand;
      g = static_cast<std::size_t>(o.discard);
    } else {
      g = g >= gmax ? static_cast<std::size_t>(o.discard) : g + 1;
    }
  }
  out.iterations = budget.rounds();
  return out;
}

// Runs `instances` instances in parallel and keeps the best by (goal order, lowest instance).
struct Runs {
  InstanceResult best;
  int instance = 0;
  std::size_t total_iterations = 0;
  bool capped = false;
};
Runs run_instances(const BitProblem& p, Goal goal, const Solution& start, std::size_t lower_bound,
                   std::size_t max_no_improve, const SetCoverOptions& o, const Deadline& cap) {
  const std::uint64_t stream = goal == Goal::kFewestViews ? 0 : 1000;
  std::size_t bi = 0;
  std::vector<InstanceResult> runs = sightline::run_instances<InstanceResult>(
      static_cast<std::size_t>(o.instances), o.threads, o.seed, stream,
      [&](std::uint64_t seed) {
        return run_instance(p, goal, start, lower_bound, max_no_improve, o, cap, seed);
      },
      [&](const InstanceResult& x, const InstanceResult& y) {
        return better(goal, x.best, y.best);
      },
      bi);
  Runs out;
  for (const auto& r : runs) {
    out.total_iterations += r.iterations;
    out.capped = out.capped || r.stop == CoverStop::kTimeLimit;
  }
  out.instance = static_cast<int>(bi);
  out.best = std::move(runs[bi]);
  throw_if_cancelled(o.cancel);
  return out;
}

// Best-improvement swaps at a fixed count (see polish_cover). Returns the swaps made.
std::size_t polish(const BitProblem& p, Solution& s) {
  std::vector<std::uint64_t> others(p.words);
  std::size_t swaps = 0;
  std::vector<std::uint8_t> chosen(p.original.size(), 0);
  for (std::uint32_t c : s.views) chosen[c] = 1;
  while (true) {  // each swap covers at least one more point: at most M swaps
    std::int64_t best_delta = 0;
    std::size_t best_pos = 0;
    std::uint32_t best_col = 0;
    for (std::size_t i = 0; i < s.views.size(); ++i) {
      std::fill(others.begin(), others.end(), 0);
      for (std::size_t t = 0; t < s.views.size(); ++t) {
        if (t == i) continue;
        const std::uint64_t* col = p.column(s.views[t]);
        for (std::size_t w = 0; w < p.words; ++w) others[w] |= col[w];
      }
      const auto own = static_cast<std::int64_t>(p.gain(s.views[i], others.data()));
      for (std::uint32_t c = 0; c < p.original.size(); ++c) {
        if (chosen[c]) continue;
        const std::int64_t delta = static_cast<std::int64_t>(p.gain(c, others.data())) - own;
        if (delta > best_delta) best_delta = delta, best_pos = i, best_col = c;
      }
    }
    if (best_delta <= 0) break;
    chosen[s.views[best_pos]] = 0;
    chosen[best_col] = 1;
    s.views[best_pos] = best_col;
    s.covered += static_cast<std::size_t>(best_delta);
    ++swaps;
  }
  return swaps;
}

std::size_t covered_by(const VisibilityMatrix& a, const std::vector<std::size_t>& views) {
  std::vector<std::uint8_t> seen(a.num_points(), 0);
  std::size_t n = 0;
  for (std::size_t j : views)
    for (std::uint32_t r : a.column(j)) n += seen[r] == 0, seen[r] = 1;
  return n;
}

// Columns of A -> reduced columns: a dominated column becomes its first dominator (never fewer
// points); duplicates are merged.
Columns to_reduced(const VisibilityMatrix& a, const BitProblem& p,
                   const std::vector<std::size_t>& views) {
  std::vector<std::int64_t> bit(a.num_points(), -1);
  {
    std::int64_t next = 0;
    std::vector<std::uint8_t> seen(a.num_points(), 0);
    for (std::uint32_t r : a.row_indices()) seen[r] = 1;
    for (std::size_t r = 0; r < a.num_points(); ++r)
      if (seen[r]) bit[r] = next++;
  }
  Columns out;
  std::vector<std::uint64_t> scratch(p.words);
  for (std::size_t j : views) {
    std::uint32_t mapped = 0;
    bool found = false;
    for (std::uint32_t c = 0; c < p.original.size() && !found; ++c)
      if (p.original[c] == j) mapped = c, found = true;
    if (!found) {
      std::fill(scratch.begin(), scratch.end(), 0);
      for (std::uint32_t r : a.column(j)) {
        const auto b = static_cast<std::size_t>(bit[r]);
        scratch[b / 64] |= std::uint64_t{1} << (b % 64);
      }
      for (std::uint32_t c = 0; c < p.original.size() && !found; ++c) {
        const std::uint64_t* col = p.column(c);
        bool subset = true;
        for (std::size_t w = 0; w < p.words && subset; ++w) subset = (scratch[w] & ~col[w]) == 0;
        if (subset) mapped = c, found = true;
      }
    }
    if (found && std::find(out.begin(), out.end(), mapped) == out.end()) out.push_back(mapped);
  }
  return out;
}

std::size_t covered_bits(const BitProblem& p, const Columns& views) {
  BitState s(p);
  s.assign(views);
  return s.covered();
}

}  // namespace

std::size_t polish_cover(const VisibilityMatrix& a, std::vector<std::size_t>& views) {
  for (std::size_t j : views)
    if (j >= a.num_views()) throw Error("polish_cover: view index out of range");
  std::size_t dominated = 0;
  const BitProblem p = detail::reduce(a, 0, dominated);
  Solution s{to_reduced(a, p, views), 0};
  s.covered = covered_bits(p, s.views);
  const std::size_t before = covered_by(a, views);
  if (s.views.size() != views.size() || s.covered < before) return 0;  // cannot happen
  const std::size_t swaps = polish(p, s);
  if (swaps == 0 && s.covered == before) return 0;  // keep the caller's columns as they are
  views.clear();
  for (std::uint32_t c : s.views) views.push_back(p.original[c]);
  return swaps;
}

SetCoverResult vns_set_cover(const VisibilityMatrix& a, const SetCoverOptions& options) {
  if (const std::string problem = options.validate(); !problem.empty())
    throw Error("set cover options: " + problem);
  const auto start = Clock::now();
  const Deadline cap(options.time_limit);
  const std::size_t m = a.num_points();
  SetCoverResult result;
  result.target = options.coverage_target;
  result.required = required_points(options.coverage_target, m);
  std::size_t coverable = 0;
  {
    std::vector<std::uint8_t> seen(m, 0);
    for (std::uint32_t r : a.row_indices()) coverable += seen[r] == 0, seen[r] = 1;
  }
  result.best_achievable = m == 0 ? 0.0 : static_cast<double>(coverable) / static_cast<double>(m);
  if (result.required > coverable && options.fall_back_to_achievable) {
    // Out of reach: the fewest views covering every coverable point (required_points of this
    // fraction is exactly `coverable`).
    result.target_met = false;
    result.target = result.best_achievable;
    result.required = coverable;
  }
  const auto finish = [&](std::vector<std::size_t> views) {
    result.views = std::move(views);
    result.covered_points = covered_by(a, result.views);
    result.coverage =
        m == 0 ? 0.0 : static_cast<double>(result.covered_points) / static_cast<double>(m);
    result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  };
  if (result.required > coverable) {
    result.target_met = false;
    result.stop = CoverStop::kInfeasible;
    finish(greedy_set_cover(a).views);
    return result;
  }
  if (result.required == 0) {
    result.stop = CoverStop::kOptimal;
    finish({});
    return result;
  }

  // 1. The plain greedy is the first incumbent; the budgeted branch and bound tries to refute one
  //    view fewer (and finds smaller sets on the way when they exist).
  const GreedyCoverResult greedy =
      greedy_set_cover(a, std::numeric_limits<std::size_t>::max(), result.target);
  result.greedy_views = greedy.views.size();
  std::size_t dominated = 0;
  const BitProblem p = detail::reduce(a, result.required, dominated);
  Solution best;
  {
    const auto tb = Clock::now();
    detail::BranchAndBoundOptions bo;
    bo.node_limit = options.bound_nodes == 0 ? 1 : options.bound_nodes;  // 1: no real search
    bo.threads = options.threads;
    bo.time_limit = cap.active() ? std::max(cap.remaining(), 1e-3) : 0.0;
    bo.cancel = options.cancel;
    const detail::BranchAndBoundResult bb = detail::branch_and_bound_cover(a, p, greedy.views, bo);
    throw_if_cancelled(options.cancel);
    result.lower_bound = bb.lower_bound;
    result.bound =
        bb.lower_bound > bb.trivial_bound ? CoverBound::kBranchAndBound : CoverBound::kTrivial;
    result.bound_exhausted = bb.exhausted && options.bound_nodes != 0;
    result.bound_nodes = bb.nodes;
    result.time_capped = bb.timed_out;
    best.views = to_reduced(a, p, bb.views);
    best.covered = covered_bits(p, best.views);
    result.bound_seconds = std::chrono::duration<double>(Clock::now() - tb).count();
  }

  // 2. The VNS while the incumbent's count is above the bound.
  result.stop = CoverStop::kOptimal;
  if (best.views.size() > result.lower_bound) {
    result.vns_ran = true;
    const Runs runs = run_instances(p, Goal::kFewestViews, best, result.lower_bound,
                                    options.max_no_improve, options, cap);
    result.total_iterations += runs.total_iterations;
    result.iterations = runs.best.iterations;
    result.stop = runs.best.stop;
    result.time_capped = result.time_capped || runs.capped;
    if (better(Goal::kFewestViews, runs.best.best, best)) {
      best = runs.best.best;
      result.best_instance = runs.instance;
    }
    if (best.views.size() <= result.lower_bound) result.stop = CoverStop::kOptimal;
  }

  // 3. More points at the final count: the VNS at a fixed count, then swaps.
  if (options.polish && best.views.size() > 0 && options.coverage_rounds > 0) {
    const Runs runs = run_instances(p, Goal::kMostPoints, best, result.lower_bound,
                                    options.coverage_rounds, options, cap);
    result.total_iterations += runs.total_iterations;
    result.time_capped = result.time_capped || runs.capped;
    if (better(Goal::kMostPoints, runs.best.best, best)) best = runs.best.best;
  }
  if (options.polish && !cap.expired()) result.polish_swaps = polish(p, best);
  std::vector<std::size_t> views;
  for (std::uint32_t c : best.views) views.push_back(p.original[c]);
  finish(std::move(views));
  return result;
}

}  // namespace sightline
