// `sightline scan PLAN.json -o DIR`: the virtual scanner over a plan's selected views
// (docs/scan.md).
#include <fmt/core.h>

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/scan/scan_plan.hpp"

namespace sightline::cli {

int run_scan(const CommonOptions& common, const ScanCommandOptions& s, const CancelToken* cancel) {
  ScanOptions o;
  o.subsample = s.subsample;
  o.noise = !s.no_noise;
  o.seed = common.seed;
  o.threads = common.threads;
  try {
    o.pose_error_position = parse_length(s.pose_error);
  } catch (const Error& e) {
    throw Error(std::string("--pose-error: ") + e.what());
  }
  try {
    o.pose_error_angle = parse_angle(s.pose_error_angle);
  } catch (const Error& e) {
    throw Error(std::string("--pose-error-angle: ") + e.what());
  }
  if (!(o.pose_error_position >= 0 && o.pose_error_position <= 1))
    throw Error("--pose-error must be a length in [0, 1 m], got " + s.pose_error);
  if (!(o.pose_error_angle >= 0 && o.pose_error_angle <= deg2rad(180)))
    throw Error("--pose-error-angle must be an angle in [0, 180] deg, got " + s.pose_error_angle);
  if (o.subsample < 1 || o.subsample > 1000)
    throw Error("--subsample must be an integer from 1 to 1000, got " +
                std::to_string(o.subsample));
  {  // the output folder's parent must exist before any work
    namespace fs = std::filesystem;
    const fs::path dir(s.output);
    std::error_code ec;
    if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
      throw Error(with_file(s.output, "exists and is not a folder"));
    const fs::path parent = dir.parent_path().empty() ? fs::path(".") : dir.parent_path();
    if (!fs::is_directory(parent, ec))
      throw Error(with_file(s.output, "its parent folder does not exist"));
  }
  const RunControl control = run_control(common.quiet, cancel);
  const PlanScan scan = scan_plan(s.plan, o, control);
  const auto files = write_plan_scan(s.output, scan);
  control.say(fmt::format("wrote {} files into {}", files.size(), s.output));
  if (common.json) {
    std::cout << scan_document(scan, files);
  } else {
    std::cout << fmt::format(
        "scan: {} ({} views, {} points, {:.2f} M points/s; planned coverage {:.2f} %)\n", s.output,
        scan.scan.views.size(), scan.scan.totals.points, scan.scan.points_per_second * 1e-6,
        100 * scan.planned_coverage);
  }
  return 0;
}

}  // namespace sightline::cli
