// `sightline scan PLAN.json -o DIR`: the plan read back (viewer stage), its part prepared again,
// every selected view scanned in tour order, and the clouds written (docs/scan.md).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sightline/scan/virtual_scan.hpp"
#include "sightline/viewer/plan_file.hpp"

namespace sightline {

struct PlanScan {
  viewer::PlanFile plan;
  Part part;
  double planned_coverage = 0;  ///< the selected views' coverage, recomputed on the part
  ScanOptions options;          ///< as used (spec from the plan)
  ScanResult scan;              ///< views in tour order
};

/// Reads the plan, prepares its part (refusing a changed mesh), and scans the selected views.
/// `options.spec` is replaced by the plan's. Throws Error "PLAN: problem" or Cancelled.
[[nodiscard]] PlanScan scan_plan(const std::filesystem::path& plan_json, const ScanOptions& options,
                                 const RunControl& control = {});

/// Writes DIR/view_NNN_scanner.ply (scanner frame, as a real scanner delivers it),
/// DIR/view_NNN_part.ply (part frame at the planned pose), DIR/merged_part.ply and, last,
/// DIR/scan.json (poses, counts, settings). DIR is created when missing (its parent must exist).
/// Each file is written atomically. Returns the files written.
std::vector<std::filesystem::path> write_plan_scan(const std::filesystem::path& dir,
                                                   const PlanScan& scan);

/// The scan.json document as text.
[[nodiscard]] std::string scan_document(const PlanScan& scan,
                                        const std::vector<std::filesystem::path>& files = {});

}  // namespace sightline
