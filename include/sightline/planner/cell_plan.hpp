// The plan in a robot cell (SPEC 11, 13, 14): reachable configuration clusters for the simulated
// candidates (checked up front, before the set cover: unreachable candidates are dropped), the
// fewest reachable views for the coverage target, the clustered robot tour over their
// configurations from the cell's home (or a given start, e.g. where an earlier plan stopped) and
// back to the home, RRT-Connect joint paths between consecutive
// configurations (every segment re-validated), and the estimated cycle time.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sightline/cover/set_cover.hpp"
#include "sightline/motion/cycle_time.hpp"
#include "sightline/motion/path_planner.hpp"
#include "sightline/robot/reachability.hpp"
#include "sightline/tour/tour.hpp"
#include "sightline/viewpoints/sparse_sampling.hpp"

namespace sightline {

struct CellPlanOptions {
  ReachabilityOptions reach;         ///< up to 8 configurations per viewpoint, 64 samples
  SetCoverOptions cover;             ///< eta_vis 0.9, t_scp 10 s (Table III)
  TourOptions tour;                  ///< t_rtsp 10 s, g 2, k 4 (Table III)
  motion::PathPlannerOptions paths;  ///< resolution 0.01 rad, 5 s per leg
  motion::TimingOptions timing;      ///< 1 s capture per view
  /// true: the timing model takes the cell's accelerations and `motion` (speed and acceleration
  /// fractions, blending) over `timing`'s; false: `timing` as given (empty max_acceleration =
  /// the speed-only lower bound).
  bool cell_timing = true;
  /// The tour's cost between configurations: false = the timing model's rest-to-rest move
  /// (what the robot takes), true = the speed-only max_j |dq_j| / v_j (earlier versions; kept
  /// for comparisons).
  bool tour_speed_only = false;
  /// Where the robots are when the plan begins (all axes, the cell's order): the tour and the
  /// first path leg start here instead of at the cell's home (the last leg still returns home).
  /// Empty = the cell's home. E.g. the last view's configuration of an earlier plan, when the
  /// gaps of its scans are planned (docs/scan.md).
  std::optional<CellConfiguration> start;
  std::uint64_t seed = 1;
  int threads = 0;
  const CancelToken* cancel = nullptr;  ///< passed to every stage (throws Cancelled)
  [[nodiscard]] std::string validate() const;
};

struct CellLeg {
  std::optional<std::size_t> from_view, to_view;  ///< candidate indices; empty = home (or, for the
                                                  ///< first leg's from_view, CellPlan::start)
  motion::JointPath path;
  bool valid = false;   ///< every segment re-checked densely
  std::string problem;  ///< why not solved or not valid
};

struct CellPlan {
  std::size_t candidates = 0;
  std::size_t reachable = 0;      ///< candidates with a valid configuration
  double coverage_all = 0;        ///< union coverage of all candidates
  double coverage_reachable = 0;  ///< union coverage of the reachable ones
  ReachabilityStats reach_totals;
  SetCoverResult cover;                           ///< columns index `reachable_views`
  std::vector<std::size_t> reachable_views;       ///< candidate index of each reachable column
  std::vector<std::size_t> ordered_views;         ///< selected candidates in tour order
  std::vector<CellConfiguration> configurations;  ///< chosen configuration per ordered view
  TourResult tour;                                ///< robot-time tour (cost in s)
  Tour nearest_neighbour;                         ///< baseline tour
  std::vector<CellLeg> legs;                      ///< start -> v1 -> ... -> vn -> home
  std::optional<CellConfiguration> start;         ///< options.start (empty: legs start at home)
  std::size_t failed_legs = 0;
  motion::TimingOptions timing;  ///< the model the cycle was timed with
  std::string tour_cost_model;   ///< what the tour minimised, in words
  motion::CycleTime cycle;
  std::size_t blend_collisions = 0;  ///< legs timed stopping at every waypoint: a blend collided
  double reach_seconds = 0, cover_seconds = 0, tour_seconds = 0, path_seconds = 0;
};

/// Throws Error "no plan: ..." when no candidate is reachable, or when the target cannot be met
/// with the reachable ones and options.cover.fall_back_to_achievable is false (saying how many
/// were unreachable and what coverage stays achievable); with it, the plan covers everything the
/// reachable viewpoints cover (cover.target_met false).
CellPlan plan_in_cell(const CollisionWorld& world, const ViewCandidates& candidates,
                      const CellPlanOptions& options);

}  // namespace sightline
