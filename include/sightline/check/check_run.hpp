// `sightline check MESH SCAN... [--plan PLAN.json] -o check.json` as one library call, the
// check document (docs/scan.md) and what `plan --measured` reads back from it.
#pragma once

#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sightline/check/scan_check.hpp"
#include "sightline/pipeline/plan.hpp"
#include "sightline/viewer/plan_file.hpp"

namespace sightline {

struct CheckRun {
  std::optional<viewer::PlanFile> plan;
  std::optional<double> planned_coverage;  ///< the plan's selected views, recomputed on the part
  Part part;
  std::vector<std::string> scans;
  CheckResult result;
};

/// Prepares the part (with the plan's recorded settings when a plan is given, refusing a mesh
/// that does not match it; else with `settings`), reads the clouds and checks them.
[[nodiscard]] CheckRun run_scan_check(const std::filesystem::path& mesh,
                                      std::span<const std::string> scans,
                                      const std::optional<std::filesystem::path>& plan,
                                      const PartSettings& settings, const CheckOptions& options,
                                      const RunControl& control = {});

/// The check document as JSON text; `regions_file` is named in it.
[[nodiscard]] std::string check_document(const CheckRun& run, const std::string& regions_file);

/// Writes the unmeasured regions (PLY, part frame, the region index as `view`) and then the
/// check document, each atomically.
void write_check(const std::filesystem::path& check_json, const std::filesystem::path& regions_ply,
                 const CheckRun& run);

/// What `plan --measured check.json` starts from: the measured surface points, checked against
/// the part they index (same count and the same first and last point), and the scanner's last
/// pose when the check had a plan. Throws Error "CHECK: problem".
[[nodiscard]] MeasuredStart read_measured(const std::filesystem::path& check_json,
                                          const Part& part);

}  // namespace sightline
