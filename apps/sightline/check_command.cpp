// `sightline check MESH SCAN... [--plan PLAN.json] -o check.json` and `plan --measured`
// (docs/scan.md).
#include <fmt/core.h>

#include <iostream>

#include "commands.hpp"
#include "sightline/check/check_run.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/io/atomic_file.hpp"

namespace sightline::cli {

int run_check(const CommonOptions& common, const CheckCommandOptions& c,
              const CancelToken* cancel) {
  CheckOptions o;
  o.threads = common.threads;
  if (!c.tolerance.empty()) {
    try {
      o.tolerance = parse_length(c.tolerance);
    } catch (const Error& e) {
      throw Error(std::string("--tolerance: ") + e.what());
    }
    if (!(o.tolerance > 0)) throw Error("--tolerance must be a length > 0, got " + c.tolerance);
  }
  const PartSettings settings = part_settings_of(common);
  io::check_output_path(c.output);
  std::filesystem::path regions = c.regions;
  if (regions.empty()) {
    regions = std::filesystem::path(c.output);
    regions.replace_filename(regions.stem().string() + "_unmeasured.ply");
  }
  io::check_output_path(regions);
  const RunControl control = run_control(common.quiet, cancel);
  std::optional<std::filesystem::path> plan;
  if (!c.plan.empty()) plan = c.plan;
  const CheckRun run = run_scan_check(c.mesh, c.scans, plan, settings, o, control);
  write_check(c.output, regions, run);
  control.say(fmt::format("wrote {} and {}", c.output, regions.string()));
  const CheckResult& r = run.result;
  if (common.json) {
    std::cout << check_document(run, regions.filename().string());
  } else {
    std::cout << fmt::format(
        "check: {} views, measured coverage {:.2f} % (before alignment {:.2f} %{}), deviation "
        "RMS {:.4f} mm, p95 {:.4f} mm, {} unmeasured regions\n",
        r.views.size(), 100 * r.coverage, 100 * r.coverage_before,
        run.planned_coverage ? fmt::format(", planned {:.2f} %", 100 * *run.planned_coverage)
                             : std::string(),
        r.deviation.rms * 1e3, r.deviation.p95 * 1e3, r.regions.size());
  }
  for (const ViewAlignment& a : r.views)
    if (!a.converged)
      throw Error(with_file(
          a.source, fmt::format("view {}: {} (reported in {})", a.view, a.problem, c.output)));
  return 0;
}

PartPlan plan_measured(const Part& part, const PlanSettings& settings, const std::string& check,
                       const RunControl& control) {
  const MeasuredStart start = read_measured(check, part);
  return plan_gaps(part, settings, start, control);
}

}  // namespace sightline::cli
