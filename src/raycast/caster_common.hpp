// Private helpers shared by the ray casters (not installed).
#pragma once

#include <cstddef>
#include <string>

#include "sightline/raycast/ray_caster.hpp"

namespace sightline::raycast_detail {

/// Validates the options (throws Error) and returns the end tolerance in metres: the explicit
/// value, or 1e-5 x the mesh bounding-box diagonal when options.end_tolerance == 0.
double resolve_end_tolerance(const TriangleMesh& mesh, const RayCasterOptions& options,
                             const std::string& caster);

/// Throws Error unless the spans have equal sizes.
void check_sizes(const std::string& caster, std::size_t a, std::size_t b, const char* what_a,
                 const char* what_b);

}  // namespace sightline::raycast_detail
