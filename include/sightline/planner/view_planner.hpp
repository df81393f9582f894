// The view-planning pipeline of the paper's synthetic benchmark (SPEC 7-10): candidate viewpoints
// by one of three methods, each simulated densely over the same surface points, then the plain
// greedy evaluation (C_1..C_20, AUC). The set cover and the tour run on its candidates.
#pragma once

#include <string>
#include <vector>

#include "sightline/baselines/baselines.hpp"
#include "sightline/cover/set_cover.hpp"
#include "sightline/viewpoints/sparse_sampling.hpp"

namespace sightline {

enum class ViewMethod { kSparse, kOffsetDof, kPotentialField };
[[nodiscard]] const char* to_string(ViewMethod method);
/// "sparse", "offset-dof", "potential-field"; throws Error otherwise.
[[nodiscard]] ViewMethod parse_view_method(const std::string& name);
/// False when the library was built without the VTK baselines.
[[nodiscard]] bool view_method_available(ViewMethod method);

struct ViewPlannerOptions {
  ViewMethod method = ViewMethod::kSparse;
  MeasurementSpec spec;                 ///< delta_max 1 mm, theta_max 70 deg
  SparseSamplingOptions sparse;         ///< kappa 0.25, min_cov 15 (the paper's synthetic defaults)
  RefinementOptions refinement;         ///< 20 refined greedy steps (sparse only); steps = 0: off
  BaselineOptions baseline;             ///< n_cams = area / (20 delta_max^2)
  int evaluation_views = 20;            ///< length of the greedy coverage curve
  std::uint64_t seed = 1;               ///< overrides the seeds of the sub-options
  int threads = 0;                      ///< 0 = all; the result does not depend on it
  const CancelToken* cancel = nullptr;  ///< polled throughout (throws Cancelled)
  [[nodiscard]] std::string validate() const;
};

struct ViewPlanTimings {  ///< seconds
  double candidates = 0;  ///< sparse visibility + selection, or decimation + baseline sampling
  double simulation = 0;  ///< dense simulation of all candidates (refinement included)
  double refinement = 0;
  double evaluation = 0;  ///< the greedy evaluation
  double total = 0;       ///< everything but surface sampling (the protocol's T)
};

struct ViewPlan {
  ViewCandidates candidates;  ///< simulated viewpoints and A_vis
  GreedyCoverResult greedy;   ///< greedy sequence up to evaluation_views
  CoverageEvaluation evaluation;
  SparseVisibilityStats sparse_stats;  ///< sparse only
  SparseSamplingStats sampling_stats;  ///< sparse only
  RefinementStats refinement_stats;    ///< sparse only
  std::size_t baseline_requested = 0;  ///< baselines only: n_cams
  std::size_t decimated_faces = 0;     ///< baselines only
  std::size_t rays_cast = 0;
  /// Every pose whose rays were cast densely: the candidates plus, with the sparse method, the
  /// poses the selection simulated and the refinement's climbs tried (more than the candidates).
  std::size_t poses_simulated = 0;
  ViewPlanTimings timings;
};

/// Throws Error with the reason when no plan can exist (no candidate sees any point).
ViewPlan plan_views(const TriangleMesh& mesh, const SimulationScene& scene,
                    const ScannerModel& scanner, const ViewPlannerOptions& options);

}  // namespace sightline
