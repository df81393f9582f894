// Partial set cover solved exactly by a combinatorial branch and bound over bitsets (the default
// exact method; the CBC integer program is in exact.cpp). See docs/cover.md, "Exact reference".
//
// The view counts of real plans are small (2 to 6 on the shared models), so the question "can p
// views reach the target?" is answered by a depth-p search over combinations of columns:
//  - points no column sees are dropped; a column whose point set is contained in another's is
//    dropped (dominated: swapping it for the larger one never loses coverage);
//  - at a node with covered set S and r picks left, the remaining candidates are sorted by their
//    marginal gain w.r.t. S (descending); branching on candidate i excludes candidates 0..i-1, so
//    by submodularity the best any completion can reach is |S| + the sum of the r gains starting
//    at i. Once that window falls short of the target, no later i can reach it either;
//  - at the last pick only a candidate whose parent gain reaches the remaining need can work (a
//    marginal gain never grows), so the leaf scans a short prefix.
// The optimum is found by decreasing p from the plain greedy's count until a p is refuted.
#include <algorithm>
#include <atomic>
#include <bit>
#include <chrono>
#include <cstdint>
#include <numeric>
#include <span>
#include <vector>

#include "bit_problem.hpp"
#include "branch_bound.hpp"
#include "sightline/core/parallel.hpp"

namespace sightline::detail {

namespace {

using Clock = std::chrono::steady_clock;

struct Candidate {
  std::uint32_t gain;    // marginal gain w.r.t. the node's covered set
  std::uint32_t column;  // index into the reduced columns
};

bool by_gain(const Candidate& x, const Candidate& y) {
  return x.gain != y.gain ? x.gain > y.gain : x.column < y.column;
}

// The candidates after position `from` of `cands` that still add points to `covered`, with their
// gains w.r.t. it, sorted by gain.
void children(const BitProblem& p, std::span<const Candidate> cands, std::size_t from,
              const std::uint64_t* covered, std::vector<Candidate>& out) {
  out.clear();
  for (std::size_t t = from; t < cands.size(); ++t)
    if (const std::uint32_t g = p.gain(cands[t].column, covered); g > 0)
      out.push_back({g, cands[t].column});
  std::sort(out.begin(), out.end(), by_gain);
}

enum class Outcome { kFound, kRefuted, kTimedOut, kExhausted };

// Shared by the root branches of one decision: the lowest root branch that found a solution
// (so later branches stop and the witness does not depend on scheduling) and the time-out flag.
struct SharedState {
  std::atomic<std::size_t> found_branch{SIZE_MAX};
  std::atomic<bool> timed_out{false};
  std::atomic<std::uint64_t> nodes{0};
  Clock::time_point deadline;
  bool has_deadline = false;
  const CancelToken* cancel = nullptr;
  // The clock and the cancel token are read every (check_mask + 1) nodes. A node costs about
  // columns x words popcounts: every 1024 nodes on small problems, every node on large ones
  // (the 800 mm dragon: 1684 columns x 10 k words, milliseconds a node; checking every 1024
  // nodes overran a 10 s limit by minutes).
  std::uint64_t check_mask = 1023;

  void check_clock() {
    if (has_deadline && Clock::now() > deadline) timed_out = true;
    if (is_cancelled(cancel)) timed_out = true;
  }
};

// Depth-first search inside one root branch; one per task (owns its buffers).
class Searcher {
 public:
  Searcher(const BitProblem& p, std::size_t picks, std::size_t target, SharedState& shared,
           std::size_t branch, std::uint64_t node_budget)
      : p_(p),
        target_(target),
        shared_(shared),
        branch_(branch),
        node_budget_(node_budget),
        covered_(picks + 1),
        lists_(picks + 1),
        prefix_(picks + 1),
        chosen_(picks) {
    for (auto& c : covered_) c.assign(p.words, 0);
  }

  // Extends the set whose covered bitset is covered_[depth] (weight `weight`) by up to `left`
  // picks from `cands` (sorted by gain w.r.t. that set).
  Outcome dfs(std::size_t depth, std::size_t left, std::size_t weight,
              std::span<const Candidate> cands) {
    const std::size_t need = target_ - weight;
    // prefix[i] = sum of the first i gains, for the window bound.
    std::vector<std::uint64_t>& prefix = prefix_[depth];
    prefix.assign(cands.size() + 1, 0);
    for (std::size_t i = 0; i < cands.size(); ++i) prefix[i + 1] = prefix[i] + cands[i].gain;
    for (std::size_t i = 0; i < cands.size(); ++i) {
      if (Outcome stop; should_stop(stop)) return stop;
      const std::size_t end = std::min(cands.size(), i + left);
      if (prefix[end] - prefix[i] < need) break;  // windows only shrink with i
      const Candidate c = cands[i];
      chosen_[depth] = c.column;
      if (weight + c.gain >= target_) return found(depth + 1);
      // left >= 2 here (with one pick left, the window is c.gain itself, which reached need).
      const std::uint64_t* col = p_.column(c.column);
      std::vector<std::uint64_t>& cov = covered_[depth + 1];
      const std::vector<std::uint64_t>& parent = covered_[depth];
      for (std::size_t w = 0; w < p_.words; ++w) cov[w] = parent[w] | col[w];
      const std::size_t weight2 = weight + c.gain, need2 = target_ - weight2;
      if (left == 2) {  // the last pick: its parent gain bounds its gain
        for (std::size_t t = i + 1; t < cands.size() && cands[t].gain >= need2; ++t) {
          if (p_.gain(cands[t].column, cov.data()) >= need2) {
            chosen_[depth + 1] = cands[t].column;
            return found(depth + 2);
          }
        }
        continue;
      }
      std::vector<Candidate>& child = lists_[depth + 1];
      children(p_, cands, i + 1, cov.data(), child);
      const Outcome o = dfs(depth + 1, left - 1, weight2, child);
      if (o != Outcome::kRefuted) return o;
    }
    return Outcome::kRefuted;
  }

  [[nodiscard]] const std::vector<std::uint32_t>& solution() const { return solution_; }
  std::vector<std::uint64_t>& cover(std::size_t depth) { return covered_[depth]; }
  std::vector<Candidate>& list(std::size_t depth) { return lists_[depth]; }
  void choose(std::size_t depth, std::uint32_t column) { chosen_[depth] = column; }
  Outcome found(std::size_t count) {
    solution_.assign(chosen_.begin(), chosen_.begin() + static_cast<std::ptrdiff_t>(count));
    return Outcome::kFound;
  }

 private:
  bool should_stop(Outcome& why) {
    if (node_budget_ != 0 && nodes_ >= node_budget_) {
      why = Outcome::kExhausted;  // this branch's own count: the same on every run
      return true;
    }
    if ((++nodes_ & shared_.check_mask) == 0) shared_.check_clock();
    if (shared_.timed_out.load(std::memory_order_relaxed)) {
      why = Outcome::kTimedOut;
      return true;
    }
    if (shared_.found_branch.load(std::memory_order_relaxed) < branch_) {
      why = Outcome::kRefuted;  // an earlier branch has a solution; this one no longer matters
      return true;
    }
    return false;
  }

  const BitProblem& p_;
  std::size_t target_;
  SharedState& shared_;
  std::size_t branch_;
  std::uint64_t node_budget_;
  std::vector<std::vector<std::uint64_t>> covered_;
  std::vector<std::vector<Candidate>> lists_;
  std::vector<std::vector<std::uint64_t>> prefix_;
  std::vector<std::uint32_t> chosen_;
  std::vector<std::uint32_t> solution_;
  std::uint64_t nodes_ = 0;

 public:
  [[nodiscard]] std::uint64_t nodes() const { return nodes_; }
};

struct Decision {
  Outcome outcome = Outcome::kRefuted;
  std::vector<std::uint32_t> solution;  // reduced columns, when found
  std::uint64_t nodes = 0;              // nodes searched
};

// Can `picks` columns cover `target` points? Root branches run in parallel; the witness is the
// one of the lowest successful root branch, found by a sequential search inside it. With a node
// limit each root branch gets an equal share, counted by itself: whether a branch finds, refutes
// or exhausts its share does not depend on the scheduling, nor then does the decision.
Decision decide(const BitProblem& p, std::size_t picks, std::size_t target, int threads,
                std::uint64_t node_limit, SharedState& shared) {
  Decision d;
  if (picks == 0) return d;
  std::vector<Candidate> root;
  for (std::size_t c = 0; c < p.original.size(); ++c)
    root.push_back({p.size[c], static_cast<std::uint32_t>(c)});
  std::sort(root.begin(), root.end(), by_gain);
  std::vector<std::uint64_t> prefix(root.size() + 1, 0);
  for (std::size_t i = 0; i < root.size(); ++i) prefix[i + 1] = prefix[i] + root[i].gain;
  std::size_t branches = 0;  // root branches whose window reaches the target
  while (branches < root.size() &&
         prefix[std::min(root.size(), branches + picks)] - prefix[branches] >= target)
    ++branches;
  std::vector<Decision> per_branch(branches);
  shared.found_branch = SIZE_MAX;
  const std::uint64_t share =
      node_limit == 0 || branches == 0 ? 0 : std::max<std::uint64_t>(1, node_limit / branches);
  parallel_for(
      branches, threads,
      [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
          shared.check_clock();  // a root branch's first children list is a node's work too
          if (shared.timed_out || shared.found_branch.load() < i) return;
          Searcher s(p, picks, target, shared, i, share);
          s.choose(0, root[i].column);
          Outcome o;
          if (root[i].gain >= target) {
            o = s.found(1);
          } else if (picks == 1) {
            o = Outcome::kRefuted;
          } else {
            std::vector<std::uint64_t>& cov = s.cover(1);
            const std::uint64_t* col = p.column(root[i].column);
            std::copy(col, col + p.words, cov.begin());
            std::vector<Candidate>& child = s.list(1);
            children(p, root, i + 1, cov.data(), child);
            o = s.dfs(1, picks - 1, root[i].gain, child);
          }
          per_branch[i].outcome = o;
          per_branch[i].nodes = s.nodes();
          if (o == Outcome::kFound) {
            per_branch[i].solution = s.solution();
            std::size_t cur = shared.found_branch.load();
            while (i < cur && !shared.found_branch.compare_exchange_weak(cur, i)) {
            }
          }
        }
      },
      1);
  // Without a time-out every branch before f ran to completion without a solution, so f's
  // witness does not depend on scheduling; after one it is still a valid (smaller) solution.
  // Nodes are counted over the branches that ran to their end whatever the scheduling: all of
  // them, or those up to the successful one (later ones may have been cut at any point).
  const std::size_t f = shared.found_branch.load();
  for (std::size_t i = 0; i < branches && i <= f; ++i) d.nodes += per_branch[i].nodes;
  shared.nodes += d.nodes;
  if (f != SIZE_MAX) {
    d.outcome = Outcome::kFound;
    d.solution = per_branch[f].solution;
    return d;
  }
  // No branch found a solution: refuted only if every branch was searched to the end.
  d.outcome = Outcome::kRefuted;
  for (const Decision& b : per_branch)
    if (b.outcome == Outcome::kExhausted) d.outcome = Outcome::kExhausted;
  if (shared.timed_out) d.outcome = Outcome::kTimedOut;
  return d;
}

}  // namespace

BranchAndBoundResult branch_and_bound_cover(const VisibilityMatrix& a, std::size_t required,
                                            std::vector<std::size_t> incumbent,
                                            const BranchAndBoundOptions& options) {
  std::size_t dominated = 0;
  const BitProblem p = reduce(a, required, dominated);
  BranchAndBoundResult r = branch_and_bound_cover(a, p, std::move(incumbent), options);
  r.dominated_columns = dominated;
  return r;
}

BranchAndBoundResult branch_and_bound_cover(const VisibilityMatrix& a, const BitProblem& p,
                                            std::vector<std::size_t> incumbent,
                                            const BranchAndBoundOptions& options) {
  const auto start = Clock::now();
  const std::size_t required = p.required;
  BranchAndBoundResult r;
  r.views = std::move(incumbent);
  r.reduced_columns = p.original.size();
  SharedState shared;
  shared.cancel = options.cancel;
  if (static_cast<double>(p.words) * static_cast<double>(p.original.size()) > 65536.0)
    shared.check_mask = 0;
  if (options.time_limit > 0) {
    shared.has_deadline = true;
    shared.deadline = start + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(options.time_limit));
  }
  // Trivial lower bound: the p largest columns must together reach the target.
  std::vector<std::uint32_t> sizes = p.size;
  std::sort(sizes.begin(), sizes.end(), std::greater<>());
  std::size_t lower = 0, sum = 0;
  while (lower < sizes.size() && sum < required) sum += sizes[lower++];
  r.lower_bound = std::max<std::size_t>(lower, required > 0 ? 1 : 0);
  r.trivial_bound = r.lower_bound;
  const auto to_original = [&](const std::vector<std::uint32_t>& cols) {
    std::vector<std::size_t> v;
    for (std::uint32_t c : cols) v.push_back(p.original[c]);
    return v;
  };
  while (r.views.size() > r.lower_bound) {
    const Decision d =
        decide(p, r.views.size() - 1, required, options.threads, options.node_limit, shared);
    if (d.outcome == Outcome::kFound) {
      r.views = to_original(d.solution);
    } else {
      if (d.outcome == Outcome::kRefuted) r.lower_bound = r.views.size();
      if (d.outcome == Outcome::kExhausted) r.exhausted = true;
      break;
    }
  }
  r.optimal = r.views.size() == r.lower_bound;
  r.timed_out = shared.timed_out;
  if (r.optimal && options.maximize_coverage && !r.views.empty()) {
    // Among the optimal counts, the most points: raise the target past each solution found.
    const auto covered = [&](const std::vector<std::size_t>& views) {
      std::vector<std::uint8_t> seen(a.num_points(), 0);
      std::size_t n = 0;
      for (std::size_t j : views)
        for (std::uint32_t row : a.column(j)) n += seen[row] == 0, seen[row] = 1;
      return n;
    };
    for (;;) {
      const std::size_t best = covered(r.views);
      const Decision d =
          decide(p, r.views.size(), best + 1, options.threads, options.node_limit, shared);
      if (d.outcome != Outcome::kFound) {
        r.coverage_proved_max = d.outcome == Outcome::kRefuted;
        break;
      }
      r.views = to_original(d.solution);
    }
  }
  r.nodes = shared.nodes;
  r.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return r;
}

}  // namespace sightline::detail
