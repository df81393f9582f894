// Reading a scan check back (check.json, docs/scan.md): what `view --check` and `render --check`
// draw beside the plan (measured and unmeasured surface points, the unmeasured regions, each
// view's ICP correction) and what `plan --measured` starts from. The measured flags index the
// part's surface points; they are checked against the part they are read for.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sightline/core/geometry.hpp"
#include "sightline/pipeline/part.hpp"

namespace sightline::viewer {

/// An unmeasured region as check.json lists it (the largest first, at most 100 listed).
struct CheckRegion {
  std::size_t points = 0;
  double area = 0;  ///< m^2
  Vec3 centroid = Vec3::Zero();
  Vec3 normal = Vec3::Zero();  ///< mean normal (unit, or zero)
};

/// One view's registration as check.json reports it.
struct CheckView {
  std::size_t view = 0;
  std::string source;  ///< the scan file
  std::size_t points = 0;
  double correction_mm = 0, correction_deg = 0;
  double rmse_mm = 0;
  bool converged = false;
};

struct CheckFile {
  std::filesystem::path path;
  std::vector<std::uint8_t> measured;  ///< per surface point of the part: 1 = measured
  std::size_t measured_count = 0;      ///< measured_points.count as the file says it
  double coverage = 0;                 ///< coverage.measured
  double coverage_before = 0;          ///< coverage.before_alignment
  std::optional<double> planned;       ///< coverage.planned (a check with a plan)
  std::size_t regions_total = 0;       ///< unmeasured.regions (all of them)
  std::vector<CheckRegion> regions;    ///< unmeasured.largest (those listed)
  std::vector<CheckView> views;
  std::optional<Pose>
      last_pose;          ///< plan.last_pose: T_part_scanner of the checked plan's last view
  std::string last_cell;  ///< plan.cell ("" without a cell)
  std::optional<std::vector<double>> last_configuration;  ///< plan.last_configuration, rad
};

/// Reads check.json for `part` (the measured flags must index its surface points: same count and
/// the same first and last point). Throws Error "CHECK: problem" (one line).
[[nodiscard]] CheckFile read_check(const std::filesystem::path& check_json, const Part& part);

}  // namespace sightline::viewer
