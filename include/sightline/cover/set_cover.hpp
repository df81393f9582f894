// Set cover over the visibility matrix (SPEC 10, 12): choose few columns (views) of A_vis whose
// union covers a required fraction of the rows (points). Three solvers:
//  - greedy_set_cover: the plain greedy of the paper's Algorithm 3 (the evaluation protocol);
//  - vns_set_cover: the randomized greedy VNS of Algorithms 6 and 7 (the planner's solver);
//  - exact_set_cover: the partial set cover as an integer program solved by CBC (a reference).
// Design notes, complexity and determinism: docs/cover.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "sightline/core/cancel.hpp"
#include "sightline/visibility/visibility_matrix.hpp"

namespace sightline {

/// The number of points a coverage fraction `target` of `num_points` requires: the smallest
/// integer c with c >= target * num_points (with a 1e-9 tolerance so that 0.9 * 30 asks for 27).
[[nodiscard]] std::size_t required_points(double target, std::size_t num_points);

// ---------------------------------------------------------------------------------------------
// Plain greedy (Algorithm 3)

struct GreedyCoverResult {
  std::vector<std::size_t> views;  ///< selected columns, in selection order
  std::vector<std::size_t> gains;  ///< new points covered by each selected view
  std::vector<double> curve;       ///< coverage fraction after 1..views.size() views
  std::size_t covered_points = 0;  ///< points covered by all selected views
};

/// Repeatedly selects the column covering the most still-uncovered points (ties: lowest column
/// index), until `max_views` views are selected, no column adds coverage, or the coverage reaches
/// `coverage_target` (fraction; 1.0 = run until nothing more can be covered). Lazy greedy with a
/// priority queue (gains only decrease): O(nnz log N) in practice.
[[nodiscard]] GreedyCoverResult greedy_set_cover(
    const VisibilityMatrix& a, std::size_t max_views = std::numeric_limits<std::size_t>::max(),
    double coverage_target = 1.0);

/// The evaluation protocol of SPEC 10 on one matrix.
struct CoverageEvaluation {
  std::vector<double> curve;  ///< C_1..C_views, padded with the last value if the greedy stops
                              ///< early (0 when nothing can be covered)
  double c2 = 0.0, c4 = 0.0, c6 = 0.0;  ///< C_2, C_4, C_6 (of the padded curve)
  double auc = 0.0;                     ///< mean of C_1..C_views
};

/// Runs greedy_set_cover for up to `views` views (>= 1) and summarises its curve.
[[nodiscard]] CoverageEvaluation evaluate_greedy(const VisibilityMatrix& a, int views = 20);

// ---------------------------------------------------------------------------------------------
// Randomized greedy VNS (Algorithms 6 and 7)

struct SetCoverOptions {
  double coverage_target = 0.9;  ///< eta_vis, fraction of points to cover, in (0, 1]
  // Stop rules (docs/cover.md, "Stop rules"). The search ends as soon as its count equals the
  // proved lower bound; otherwise on the count budgets, which make it deterministic.
  std::size_t max_no_improve = 200;  ///< l_max, non-improving VNS rounds per instance; 0 = none
  std::size_t max_iterations = 0;    ///< VNS rounds per instance; 0 = no limit
  double time_limit = 10.0;  ///< safety cap (s) on the whole call, all instances together; 0 =
                             ///< none. Hitting it makes the result machine-dependent (reported)
  /// Lower bound: search nodes per decision of the budgeted branch and bound that tries to
  /// refute one view fewer than the incumbent (0 = only the trivial bound). Deterministic.
  std::uint64_t bound_nodes = 200000;
  /// At the final count, search for more points: the VNS at a fixed count for coverage_rounds
  /// non-improving rounds per instance (0 = skipped), then best-improvement swaps.
  bool polish = true;
  std::size_t coverage_rounds = 50;
  int discard = 2;      ///< g, elements discarded per round (>= 1)
  int max_discard = 4;  ///< if > discard, the discard size grows by one per non-improving
                        ///< round up to this, then cycles back to `discard`; <= discard (e.g.
                        ///< 0) = fixed at `discard`, as in the paper
  int candidates = 4;   ///< k, the insertion picks uniformly among the k best columns (>= 1)
  int instances = 4;    ///< independent runs with seeds derive_seed(seed, i); best kept
  std::uint64_t seed = 0;
  int threads = 0;  ///< threads for the instances (0 = all); never changes the result
  const CancelToken* cancel = nullptr;  ///< polled every round (throws Cancelled)
  /// When the target exceeds what all columns together cover: false = stop at once (kInfeasible);
  /// true = search the fewest views covering everything coverable instead (target_met false).
  bool fall_back_to_achievable = false;

  /// Empty if the options are usable, otherwise the problem in words.
  [[nodiscard]] std::string validate() const;
};

enum class CoverStop {
  kInfeasible,      ///< the target exceeds what all columns together cover; nothing searched
  kOptimal,         ///< the count equals the proved lower bound
  kTimeLimit,       ///< the safety cap elapsed (result depends on machine speed and load)
  kNoImprovement,   ///< l_max non-improving rounds in a row (count not proved optimal)
  kIterationLimit,  ///< max_iterations rounds (count not proved optimal)
};
[[nodiscard]] const char* to_string(CoverStop stop);

/// Where the lower bound comes from.
enum class CoverBound {
  kTrivial,         ///< the fewest largest columns whose sizes reach the target
  kBranchAndBound,  ///< the budgeted branch and bound refuted one view fewer
};
[[nodiscard]] const char* to_string(CoverBound bound);

struct SetCoverResult {
  std::vector<std::size_t> views;  ///< selected columns, in insertion order
  std::size_t covered_points = 0;
  double coverage = 0.0;         ///< covered fraction of all points
  double best_achievable = 0.0;  ///< fraction covered by all columns together
  double target = 0.0;           ///< the fraction searched for: coverage_target, or best_achievable
  bool target_met = true;        ///< false: coverage_target was out of reach (see fall_back_...)
  std::size_t required = 0;      ///< points the target asks for
  CoverStop stop = CoverStop::kNoImprovement;  ///< why the search stopped
  std::size_t lower_bound = 0;                 ///< proved: no fewer views reach the target
  CoverBound bound = CoverBound::kTrivial;
  bool bound_exhausted = false;      ///< the branch and bound ran out of bound_nodes
  std::uint64_t bound_nodes = 0;     ///< nodes the branch and bound searched
  std::size_t greedy_views = 0;      ///< the plain greedy's count (the first incumbent)
  bool vns_ran = false;              ///< false when the bound proved the incumbent optimal first
  int best_instance = -1;            ///< VNS instance of the solution (-1: the branch and bound's)
  std::size_t iterations = 0;        ///< VNS rounds of the best instance
  std::size_t total_iterations = 0;  ///< VNS rounds of all instances
  std::size_t polish_swaps = 0;      ///< coverage-improving swaps applied at the final count
  bool time_capped = false;          ///< the safety cap stopped something: not reproducible
  double bound_seconds = 0.0;        ///< wall time of the lower bound
  double seconds = 0.0;              ///< wall time

  [[nodiscard]] bool feasible() const { return stop != CoverStop::kInfeasible; }
  [[nodiscard]] bool optimal() const { return feasible() && views.size() == lower_bound; }
};

/// Fewest views reaching options.coverage_target: the plain greedy's solution, a budgeted branch
/// and bound for a lower bound (and a better solution when it finds one), the randomized greedy
/// VNS while the count is above the bound, then swaps for coverage at that count. Throws
/// sightline::Error on invalid options. When the target is infeasible the result has stop ==
/// kInfeasible and holds the plain greedy cover of everything coverable. Deterministic for a
/// seed (any thread count, any machine load) unless time_capped.
[[nodiscard]] SetCoverResult vns_set_cover(const VisibilityMatrix& a,
                                           const SetCoverOptions& options);

/// Swap local search at a fixed count: while replacing one view of `views` by a column not in
/// it covers more points, apply the best such swap (ties: earliest view, lowest column). Never
/// lowers coverage; deterministic. Returns the number of swaps made.
std::size_t polish_cover(const VisibilityMatrix& a, std::vector<std::size_t>& views);

// ---------------------------------------------------------------------------------------------
// Exact reference: branch and bound over bitsets (default) or the integer program (CBC)

enum class ExactCoverMethod {
  /// Combinatorial branch and bound over the columns (dominated columns dropped, submodular
  /// window bound); fast when the optimum is a handful of views, as on real plans.
  kBranchAndBound,
  /// The integer program solved by CBC (identical points merged into weighted rows). Its root LP
  /// cannot be interrupted by the time limit: see max_entries.
  kIntegerProgram,
};
[[nodiscard]] const char* to_string(ExactCoverMethod method);

struct ExactCoverOptions {
  double coverage_target = 0.9;  ///< fraction of points to cover, in (0, 1]
  double time_limit = 60.0;      ///< seconds; 0 = no limit
  ExactCoverMethod method = ExactCoverMethod::kBranchAndBound;
  /// Among the optimal view counts, prefer the set covering the most points (CBC: a secondary
  /// reward of covered/(M+1) in the objective; branch and bound: a second search that raises the
  /// target past each solution found). Never trades a view.
  bool maximize_coverage = false;
  /// kIntegerProgram only: programs with more covering entries (merged rows x views) are not
  /// handed to CBC, whose root LP ignores the time limit and took minutes on real plans (e.g.
  /// the 200 mm dragon: 268 views x 30k merged rows, over 400 s). Status kTooLarge then. 0 = no
  /// limit.
  std::size_t max_entries = 400000;
  int threads = 0;  ///< kBranchAndBound: threads for the root branches (0 = all)

  [[nodiscard]] std::string validate() const;
};

enum class ExactCoverStatus {
  kTooLarge,    ///< not attempted: more than max_entries covering entries
  kOptimal,     ///< proved optimal
  kTimeLimit,   ///< stopped on time with a solution; lower_bound is the best proved bound
  kNoSolution,  ///< stopped (time / numerics) before any solution was found
  kInfeasible,  ///< the target exceeds what all columns together cover
};
[[nodiscard]] const char* to_string(ExactCoverStatus status);

struct ExactCoverResult {
  ExactCoverStatus status = ExactCoverStatus::kNoSolution;
  std::vector<std::size_t> views;  ///< best solution's columns, ascending
  std::size_t covered_points = 0;
  double coverage = 0.0;
  std::size_t lower_bound = 0;        ///< proved lower bound on the number of views
  std::size_t merged_rows = 0;        ///< rows of the program after merging identical points
  std::size_t variables = 0;          ///< kIntegerProgram: variables of the program
  std::size_t dominated_columns = 0;  ///< kBranchAndBound: columns dropped as dominated
  std::uint64_t nodes = 0;            ///< kBranchAndBound: search nodes (approximate, per 1024)
  ExactCoverMethod method = ExactCoverMethod::kBranchAndBound;
  double seconds = 0.0;
};

/// Minimum number of views reaching the target, starting from the plain greedy's solution; on a
/// time limit, the best solution found and the proved lower bound. Throws sightline::Error on
/// invalid options. The view count and bound do not depend on the thread count (nor does the
/// solution, unless the time limit stopped the search). CBC calls are serialised inside the
/// library (CBC keeps global state).
[[nodiscard]] ExactCoverResult exact_set_cover(const VisibilityMatrix& a,
                                               const ExactCoverOptions& options);

}  // namespace sightline
