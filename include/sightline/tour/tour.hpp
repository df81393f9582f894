// Robot tour (SPEC 13, Algorithm 8): a clustered TSP. Each target is a cluster of alternative
// configurations (robot joint vectors, or poses); a closed tour starts and ends at a home
// configuration and visits every target once, with one of its configurations. With a `start`
// the tour is the open path start -> targets -> home (e.g. the gaps of a scan, from where the
// robot stopped): the same search on the asymmetric costs of that path. Solvers: the
// randomized greedy VNS of the paper (vns_tour), an exact Held-Karp reference for small
// instances, and a nearest-neighbour baseline. Design notes and complexity: docs/tour.md.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "sightline/core/cancel.hpp"

namespace sightline {

/// Time (s) to move between two configurations. Must be non-negative, pure and thread-safe.
/// It need not be symmetric.
using MoveCost = std::function<double(const Eigen::VectorXd&, const Eigen::VectorXd&)>;

/// All axes move at once at their speeds: max_j |a_j - b_j| / omega_j (omega_j > 0, in units
/// of the axis per second). Throws sightline::Error if an omega_j <= 0.
[[nodiscard]] MoveCost axis_time_cost(Eigen::VectorXd omega);

/// For pose targets given as 7-vectors (x, y, z, qw, qx, qy, qz; the quaternion need not be
/// normalised): max(|dp| / linear_speed, angle(dq) / angular_speed), angle in [0, pi].
/// Speeds in m/s and rad/s, > 0 (throws sightline::Error otherwise).
[[nodiscard]] MoveCost pose_time_cost(double linear_speed, double angular_speed);

/// Packs a pose into the 7-vector layout of pose_time_cost.
[[nodiscard]] Eigen::VectorXd pose_vector(const Eigen::Vector3d& position,
                                          const Eigen::Quaterniond& orientation);

struct TourProblem {
  /// targets[i] = the configurations of target i (at least one each, all of home's size).
  std::vector<std::vector<Eigen::VectorXd>> targets;
  Eigen::VectorXd home;
  /// Where the tour begins; empty = home (a closed tour). Otherwise the tour is the open path
  /// start -> order[0] -> ... -> order.back() -> home.
  Eigen::VectorXd start;
  MoveCost cost;  ///< e.g. axis_time_cost(omega)

  /// The first configuration of the tour: start, or home when start is empty.
  [[nodiscard]] const Eigen::VectorXd& origin() const { return start.size() ? start : home; }

  /// Targets from a flat row-major matrix: row r is one configuration of target cluster[r].
  static TourProblem from_rows(const Eigen::MatrixXd& configurations,
                               std::span<const std::size_t> cluster, std::size_t num_targets,
                               Eigen::VectorXd home, MoveCost cost);

  /// Empty if well formed (a cost, non-empty clusters, consistent sizes, finite values; a start
  /// of home's size).
  [[nodiscard]] std::string validate() const;
};

struct Tour {
  std::vector<std::size_t> order;          ///< target indices in visiting order (home first/last
                                           ///< implied)
  std::vector<std::size_t> configuration;  ///< configuration index chosen, per target index
  std::vector<double> leg_costs;           ///< order.size() + 1 legs: start (or home)->order[0],
                                           ///< ..., order.back()->home (one leg start->home if
                                           ///< empty)
  double cost = 0.0;                       ///< sum of leg_costs
};

/// Recomputes leg_costs and cost of `order` / `configuration` (throws sightline::Error if the
/// tour does not visit every target exactly once or a configuration index is out of range).
[[nodiscard]] Tour make_tour(const TourProblem& problem, std::vector<std::size_t> order,
                             std::vector<std::size_t> configuration);

/// For a fixed visiting order, the best configuration per target: a shortest path through the
/// layered graph start -> R_order[0] -> ... -> R_order[n-1] -> home. Exact, O(sum |R_i||R_i+1|).
[[nodiscard]] Tour optimize_configurations(const TourProblem& problem,
                                           std::vector<std::size_t> order);

/// Baseline: from the start (or home), repeatedly move to the cheapest (target, configuration) not
/// yet visited (ties: lowest target, then configuration index), then return home.
[[nodiscard]] Tour nearest_neighbour_tour(const TourProblem& problem);

/// Exact optimum by Held-Karp over clusters: dynamic programme over (visited subset, last
/// target, its configuration). O(2^n C^2) time, O(2^n C) memory with C the total number of
/// configurations. Throws sightline::Error for more than `max_targets` (<= 20) targets.
[[nodiscard]] Tour held_karp_tour(const TourProblem& problem, std::size_t max_targets = 14);

struct LocalSearchOptions {
  bool two_opt = true;  ///< 2-opt: reverse a segment of the order (configurations kept)
  int max_segment = 3;  ///< or-opt: move 1..max_segment consecutive targets elsewhere, possibly
                        ///< reversed (a single one re-chooses its configuration); 0 = none
  bool optimize_configurations = true;  ///< alternate with the configuration DP while it pays

  [[nodiscard]] std::string validate() const;
};

/// The local search of vns_tour on a given tour: 2-opt and or-opt moves (exact for asymmetric
/// costs) to a local optimum, alternated with the configuration DP while the cost drops.
/// Deterministic; never returns a costlier tour. Throws sightline::Error if the tour is invalid.
[[nodiscard]] Tour improve_tour(const TourProblem& problem, const Tour& tour,
                                const LocalSearchOptions& options = {});

struct TourOptions {
  /// Tours of at most this many targets are solved exactly (Held-Karp, <= 14) and need no search;
  /// 0 = always search.
  std::size_t exact_targets = 10;
  std::size_t max_no_improve = 1000;  ///< l_max, non-improving rounds per instance; 0 = none
  std::size_t max_iterations = 0;     ///< VNS rounds per instance; 0 = no limit
  double time_limit = 10.0;  ///< safety cap (s) on the whole call, all instances together; 0 =
                             ///< none. Hitting it makes the result machine-dependent (reported)
  int gap = 2;               ///< g, contiguous elements erased per round (>= 1)
  int max_gap = 10;    ///< the gap grows by one per non-improving round up to this, then cycles
                       ///< back to `gap` (0 = up to the tour length; = gap: fixed, as in the
                       ///< paper); docs/tour.md has the measurements behind 10
  int candidates = 4;  ///< k, the insertion picks uniformly among the k cheapest successors
  int instances = 4;   ///< independent runs with seeds derive_seed(seed, i); best kept
  bool local_search = true;  ///< improve every candidate by the moves of improve_tour (2-opt,
                             ///< or-opt of 1-3 targets) with the default LocalSearchOptions
  bool optimize_configurations = true;  ///< re-choose configurations of every candidate by the
                                        ///< layered shortest path (exact for its order)
  std::uint64_t seed = 0;
  int threads = 0;  ///< threads for the instances (0 = all); never changes the result
  const CancelToken* cancel = nullptr;  ///< polled every round (throws Cancelled)

  [[nodiscard]] std::string validate() const;
};

enum class TourStop {
  kTrivial,         ///< at most one target: the tour is optimal by construction
  kOptimal,         ///< solved exactly (Held-Karp, at most exact_targets targets)
  kTimeLimit,       ///< the safety cap elapsed (result depends on machine speed and load)
  kNoImprovement,   ///< l_max non-improving rounds in a row
  kIterationLimit,  ///< max_iterations rounds
};
[[nodiscard]] const char* to_string(TourStop stop);

struct TourResult {
  Tour tour;
  TourStop stop = TourStop::kNoImprovement;  ///< why the best instance stopped
  int best_instance = 0;
  std::size_t iterations = 0;        ///< VNS rounds of the best instance
  std::size_t total_iterations = 0;  ///< VNS rounds of all instances
  double seconds = 0.0;              ///< wall time
  [[nodiscard]] bool time_capped() const { return stop == TourStop::kTimeLimit; }
};

/// Randomized greedy insertion (Algorithm 8) + VNS with the contiguous-gap neighbourhood
/// (Algorithm 6), or Held-Karp for small tours. Throws sightline::Error on invalid options or
/// problem. Deterministic for a seed (any thread count, any load) unless the cap stopped it.
[[nodiscard]] TourResult vns_tour(const TourProblem& problem, const TourOptions& options);

}  // namespace sightline
