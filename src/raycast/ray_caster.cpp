#include <cmath>

#include "raycast/caster_common.hpp"
#include "sightline/core/error.hpp"
#include "sightline/raycast/ray_caster.hpp"

namespace sightline {

std::string RayCasterOptions::validate() const {
  if (!std::isfinite(end_tolerance) || end_tolerance < 0.0) {
    return "end_tolerance must be finite and >= 0 (0 = automatic), got " +
           std::to_string(end_tolerance);
  }
  return {};
}

namespace raycast_detail {

double resolve_end_tolerance(const TriangleMesh& mesh, const RayCasterOptions& options,
                             const std::string& caster) {
  if (std::string problem = options.validate(); !problem.empty()) {
    throw Error(caster + " ray caster: " + problem);
  }
  if (std::string problem = mesh.validate(); !problem.empty()) {
    throw Error(caster + " ray caster: invalid mesh: " + problem);
  }
  if (options.end_tolerance > 0.0) return options.end_tolerance;
  return 1e-5 * mesh.bounds().diagonal();
}

void check_sizes(const std::string& caster, std::size_t a, std::size_t b, const char* what_a,
                 const char* what_b) {
  if (a != b) {
    throw Error(caster + " ray caster: " + std::to_string(a) + " " + what_a + " but " +
                std::to_string(b) + " " + what_b);
  }
}

}  // namespace raycast_detail
}  // namespace sightline
