#include <algorithm>
#include <cmath>
#include <sstream>
#include <vector>

#include "motion/segment.hpp"
#include "sightline/motion/path_planner.hpp"

namespace sightline::motion {

std::string JointSpace::validate() const {
  if (lower.empty()) return "joint space has no axes";
  if (upper.size() != lower.size() || max_speed.size() != lower.size()) {
    return "joint space: lower, upper and max_speed must have the same size";
  }
  for (std::size_t i = 0; i < lower.size(); ++i) {
    if (!std::isfinite(lower[i]) || !std::isfinite(upper[i]) || lower[i] > upper[i]) {
      return "joint space: axis " + std::to_string(i + 1) + " needs finite lower <= upper";
    }
    if (!(max_speed[i] > 0.0) || !std::isfinite(max_speed[i])) {
      return "joint space: axis " + std::to_string(i + 1) + " needs a finite max_speed > 0";
    }
  }
  return {};
}

bool JointSpace::contains(std::span<const double> q) const {
  if (q.size() != lower.size()) return false;
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (!(q[i] >= lower[i] && q[i] <= upper[i])) return false;
  }
  return true;
}

std::string PathPlannerOptions::validate() const {
  if (!(resolution > 0.0) || !std::isfinite(resolution)) return "resolution must be > 0 rad";
  if (!(time_limit > 0.0) || !std::isfinite(time_limit)) return "time_limit must be > 0 s";
  if (max_iterations == 0) return "max_iterations must be > 0";
  if (simplify_rounds == 0) return "simplify_rounds must be >= 1";
  return {};
}

bool segment_valid(const StateValidity& validity, std::span<const double> a,
                   std::span<const double> b, double resolution, std::size_t* states_checked) {
  const std::size_t n = detail::segment_steps(a, b, resolution);
  return detail::first_invalid_state(validity, a, b, n, 0, states_checked) == n + 1;
}

PathValidation validate_path(const JointSpace& space, const StateValidity& validity,
                             const std::vector<std::vector<double>>& waypoints, double resolution) {
  PathValidation r;
  if (waypoints.empty()) {
    r.problem = "the path is empty";
    return r;
  }
  for (std::size_t i = 0; i < waypoints.size(); ++i) {
    if (!space.contains(waypoints[i])) {
      r.first_invalid_segment = i == 0 ? 0 : i - 1;
      r.problem = "waypoint " + std::to_string(i) + " has the wrong size or is out of bounds";
      return r;
    }
  }
  if (waypoints.size() == 1) {
    ++r.states_checked;
    r.valid = validity(waypoints[0]);
    if (!r.valid) r.problem = "waypoint 0 is invalid";
    return r;
  }
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    if (!segment_valid(validity, waypoints[i], waypoints[i + 1], resolution, &r.states_checked)) {
      r.first_invalid_segment = i;
      r.problem =
          "segment " + std::to_string(i) + " -> " + std::to_string(i + 1) + " has an invalid state";
      return r;
    }
  }
  r.valid = true;
  return r;
}

}  // namespace sightline::motion
