#include "sightline/planner/view_selection.hpp"

#include <fmt/core.h>
#include <chrono>
#include <cmath>

#include "sightline/core/child_options.hpp"
#include "sightline/core/error.hpp"

namespace sightline {

std::string ViewSelectionOptions::validate() const {
  if (auto why = cover.validate(); !why.empty()) return why;
  if (auto why = tour.validate(); !why.empty()) return why;
  if (!(linear_speed > 0) || !std::isfinite(linear_speed)) return "linear speed must be > 0";
  if (!(angular_speed > 0) || !std::isfinite(angular_speed)) return "angular speed must be > 0";
  if (certify && !(certify_time_limit >= 0)) return "certify time limit must be >= 0";
  return {};
}

ViewSelection select_views(const ViewCandidates& candidates, const BoundingBox& part_bounds,
                           const ViewSelectionOptions& options) {
  if (auto why = options.validate(); !why.empty()) throw Error("view selection: " + why);
  const auto t0 = std::chrono::steady_clock::now();
  ViewSelection out;
  const SetCoverOptions co =
      child_options(options.cover, options.seed, options.threads, options.cancel);
  out.cover = vns_set_cover(candidates.visibility, co);
  if (!out.cover.feasible()) {
    throw Error(fmt::format(
        "no plan: the coverage target {:.1f} % cannot be met; all {} simulated viewpoints "
        "together cover {:.2f} % of the surface (lower --coverage)",
        100 * co.coverage_target, candidates.views.size(), 100 * out.cover.best_achievable));
  }
  // Against the target searched for (the best achievable one when the asked one is out of reach).
  out.greedy = greedy_set_cover(candidates.visibility, std::numeric_limits<std::size_t>::max(),
                                out.cover.target);
  if (options.certify) {
    ExactCoverOptions eo;
    eo.coverage_target = out.cover.target;
    eo.time_limit = options.certify_time_limit;
    eo.method = options.certify_method;
    eo.threads = options.threads;
    out.exact = exact_set_cover(candidates.visibility, eo);
  }

  // Task-space tour over the selected poses.
  out.home = options.home;
  if (!options.home_given) {
    const Vec3 c = part_bounds.center();
    out.home = Pose(Vec3(c.x(), c.y(), part_bounds.max.z() + 1.0),
                    Quat(Eigen::AngleAxisd(3.14159265358979323846, Vec3::UnitX())));
  }
  TourProblem problem;
  problem.home = pose_vector(out.home.position, out.home.orientation);
  problem.cost = pose_time_cost(options.linear_speed, options.angular_speed);
  for (std::size_t j : out.cover.views) {
    const Pose& v = candidates.views[j];
    problem.targets.push_back({pose_vector(v.position, v.orientation)});
  }
  const TourOptions to = child_options(options.tour, options.seed, options.threads, options.cancel);
  out.tour = vns_tour(problem, to);
  out.nearest_neighbour = nearest_neighbour_tour(problem);
  for (std::size_t i : out.tour.tour.order) out.ordered.push_back(out.cover.views[i]);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace sightline
