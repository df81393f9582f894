// Sparse iterative sampling (SPEC 8, paper II-B3, Algorithm 5): picks candidates of the sparse
// visibility greedily, at most one per position bin per iteration, weighting each point of P_sp by
// how far it is from min_cov covers, and simulates the picks densely until nothing is picked.
// Then, optionally, greedy refinement (SPEC 16): while greedily choosing up to `refine_steps`
// views, simulate perturbations of each chosen pose and keep the best.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sightline/viewpoints/sparse_visibility.hpp"
#include "sightline/visibility/simulation.hpp"

namespace sightline {

enum class SamplingStopReason { kNothingPicked, kIterationLimit };

struct SparseSamplingOptions {
  SparseVisibilityOptions sparse;       ///< kappa (0.25), Delta_d, Delta_beta, seed
  double min_cov = 15;                  ///< covers a point of P_sp needs before it stops counting
  int max_iterations = 10000;           ///< safety bound on the selection loop
  int threads = 0;                      ///< 0 = all; the result does not depend on it
  const CancelToken* cancel = nullptr;  ///< polled every iteration and simulated view
  [[nodiscard]] std::string validate() const;
};

struct SparseSamplingStats {
  int iterations = 0;
  std::size_t views_simulated = 0;
  std::size_t rays_cast = 0;  ///< sparse axes + dense simulation
  double sparse_seconds = 0, selection_seconds = 0, simulation_seconds = 0;
  SamplingStopReason stop = SamplingStopReason::kNothingPicked;
};

struct ViewCandidates {
  std::vector<Pose> views;      ///< simulated viewpoints, T_part_scanner
  VisibilityMatrix visibility;  ///< dense: |P| x views
};

struct SparseSamplingResult {
  ViewCandidates candidates;
  SparseVisibilityStats sparse;
  SparseSamplingStats stats;
};

SparseSamplingResult sparse_iterative_sampling(const SimulationScene& scene,
                                               const ScannerModel& scanner,
                                               const MeasurementSpec& spec,
                                               const SparseSamplingOptions& options);

struct RefinementOptions {
  int steps = 20;              ///< greedy views refined (0 = off)
  double shift = 0.080;        ///< m, shifts along the image x and y axes (+-)
  double depth_shift = 0.060;  ///< m, shifts along the optical axis (+-); 0 = none
  std::vector<double> rolls_deg = {30, -30, 60, -60, 90};  ///< rolls about the optical axis
  double tilt_deg = 15.0;  ///< tilts about the image axes through the middle of the DOF (+-)
  /// Hill climbing per step (a compass search): when a perturbation wins, move there and perturb
  /// again at the same scale; when none wins, scale every perturbation by `climb_scale`. A climb
  /// ends at its (climb_shrinks + 1)-th round without a winner (scales 1, 1/2, 1/4 tried by
  /// default), or after 1 + climb_rounds rounds (a safety bound).
  int climb_rounds = 30;
  int climb_shrinks = 2;
  double climb_scale = 0.5;
  /// Perturbations are scored on this seeded random fraction of the uncovered points (the
  /// poses moved to are then simulated on all points); 1 = score on all uncovered points.
  double sample_fraction = 0.25;
  /// At most this many points are scored (0 = no cap, the default): on a part of more than
  /// max_scored / sample_fraction points the fraction becomes max_scored / points, so that a
  /// perturbation's cost stops growing with the part's area. A speed for coverage trade on large
  /// parts: each view then sees fewer scored points (docs/performance.md: the 800 mm dragon).
  std::size_t max_scored = 0;
  /// Climbs per step start from the `starts` best columns by new coverage and race: each climbs
  /// `race_rounds` rounds, then the one with the largest gain (ties: the better start) climbs on
  /// alone. Only its poses become candidates. starts = 1: one climb from the best column.
  int starts = 4;
  int race_rounds = 2;
  std::uint64_t seed = 1;
  int threads = 0;
  const CancelToken* cancel = nullptr;  ///< polled every step and simulated view
  [[nodiscard]] std::string validate() const;
};

struct RefinementStats {
  int steps = 0;
  std::size_t views_simulated = 0;
  std::size_t improved = 0;       ///< steps where a perturbation beat the original pose
  std::size_t views_bounded = 0;  ///< perturbations never cast: their cheap-test bound lost
  std::size_t scored = 0;         ///< points perturbations are scored on (when uncovered)
  std::size_t rays_cast = 0;
  double seconds = 0;
};

/// The perturbations of `view` tried by the refinement, in a fixed order.
std::vector<Pose> refinement_perturbations(const Pose& view, const ScannerModel& scanner,
                                           const RefinementOptions& options);

/// Appends the simulated perturbations to `candidates` (columns are only ever added).
RefinementStats refine_greedy(const SimulationScene& scene, const ScannerModel& scanner,
                              const MeasurementSpec& spec, ViewCandidates& candidates,
                              const RefinementOptions& options);

}  // namespace sightline
