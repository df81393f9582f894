// From simulated candidates to the views a cell will take (SPEC 12, 13): the fewest views reaching
// the coverage target (randomized greedy VNS, optionally certified by the CBC integer program),
// then their visiting order. Without a robot cell the order minimises a task-space time: moving
// the scanner between poses at a linear and an angular speed, from and back to a home pose.
// The plain greedy (Algorithm 3 to the same target) and a nearest-neighbour tour are computed
// beside it, so every report shows the gain.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "sightline/cover/set_cover.hpp"
#include "sightline/tour/tour.hpp"
#include "sightline/viewpoints/sparse_sampling.hpp"

namespace sightline {

struct ViewSelectionOptions {
  SetCoverOptions cover;           ///< eta_vis 0.9, t_scp 10 s, g 2, k 4 (Table III)
  bool certify = false;            ///< also solve the set cover exactly (optimum or bound)
  double certify_time_limit = 60;  ///< s, for the exact solver
  ExactCoverMethod certify_method = ExactCoverMethod::kBranchAndBound;
  TourOptions tour;                           ///< t_rtsp 10 s, g 2, k 4 (Table III)
  double linear_speed = 0.25;                 ///< m/s, task-space tour without a cell
  double angular_speed = 1.5707963267948966;  ///< rad/s (90 deg/s)
  Pose home;                ///< task-space home pose (default: set from the part, see below)
  bool home_given = false;  ///< false: 1 m above the part's centre, looking down
  std::uint64_t seed = 1;
  int threads = 0;
  const CancelToken* cancel = nullptr;  ///< passed to the set cover and the tour
  [[nodiscard]] std::string validate() const;
};

struct ViewSelection {
  SetCoverResult cover;                   ///< the VNS solution (columns of the candidates)
  std::optional<ExactCoverResult> exact;  ///< when certify
  GreedyCoverResult greedy;               ///< plain greedy to the same target
  std::vector<std::size_t> ordered;       ///< selected columns in tour order
  TourResult tour;                        ///< order over `cover.views` (indices into it)
  Tour nearest_neighbour;                 ///< baseline tour over the same views
  Pose home;
  double seconds = 0;
};

/// When the target is out of reach: with options.cover.fall_back_to_achievable, the selection
/// covers everything coverable (cover.target_met false); otherwise throws Error saying what
/// coverage is achievable.
ViewSelection select_views(const ViewCandidates& candidates, const BoundingBox& part_bounds,
                           const ViewSelectionOptions& options);

}  // namespace sightline
