#include "sightline/check/check_run.hpp"

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/io/scan_ply.hpp"
#include "sightline/viewer/check_file.hpp"

namespace sightline {

using json = nlohmann::json;

CheckRun run_scan_check(const std::filesystem::path& mesh, std::span<const std::string> scans,
                        const std::optional<std::filesystem::path>& plan_path,
                        const PartSettings& settings, const CheckOptions& options,
                        const RunControl& control) {
  if (auto why = options.validate(); !why.empty()) throw Error(why);
  if (scans.empty()) throw Error("check: no scan files given");
  std::optional<viewer::PlanFile> plan;
  std::optional<std::vector<Pose>> planned;
  if (plan_path) {
    plan = viewer::read_plan(*plan_path);
    planned.emplace();
    for (std::size_t j : plan->selected) planned->push_back(plan->candidates[j]);
  }
  // The clouds first: a bad scan file fails before the part is prepared.
  std::vector<ViewCloud> clouds = read_view_clouds(scans, planned);
  std::optional<double> planned_coverage;
  std::optional<Part> part;
  if (plan) {
    Part p = Part::load(mesh, plan->settings, control);
    viewer::PlanCoverage cov = viewer::compute_coverage(*plan, std::move(p), control);
    planned_coverage = cov.coverage;
    part.emplace(std::move(cov.part));
  } else {
    part.emplace(Part::load(mesh, settings, control));
  }
  CheckOptions o = options;
  o.cancel = control.cancel;
  control.say(fmt::format("aligning {} views to {} surface points ...", clouds.size(),
                          part->points().size()));
  CheckResult r = check_scans(*part, clouds, o);
  control.say(fmt::format("measured coverage {:.2f} % (before alignment {:.2f} %){}",
                          100 * r.coverage, 100 * r.coverage_before,
                          planned_coverage
                              ? fmt::format("; planned {:.2f} %", 100 * *planned_coverage)
                              : std::string()));
  return CheckRun{std::move(plan), planned_coverage, std::move(*part),
                  std::vector<std::string>(scans.begin(), scans.end()), std::move(r)};
}

namespace {

json pose_json(const Pose& p) {
  const Quat& q = p.orientation;
  return {{"position", {p.position.x(), p.position.y(), p.position.z()}},
          {"orientation", {q.x(), q.y(), q.z(), q.w()}}};
}

json vec_json(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

json runs_of(const std::vector<std::uint8_t>& m) {
  json runs = json::array();
  for (std::size_t i = 0; i < m.size();) {
    if (!m[i]) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < m.size() && m[j]) ++j;
    runs.push_back({i, j - i});
    i = j;
  }
  return runs;
}

}  // namespace

std::string check_document(const CheckRun& run, const std::string& regions_file) {
  const CheckResult& r = run.result;
  const PartSettings& ps = run.part.settings();
  json doc;
  doc["format"] = "sightline-check";
  doc["format_version"] = 1;
  doc["mesh"] = run.part.name();
  doc["scans"] = run.scans;
  doc["part"] = {{"units", ps.units == InputUnits::kMetre ? "m" : "mm"},
                 {"fit_m", ps.fit_length},
                 {"orient", ps.orient},
                 {"sensor", ps.sensor},
                 {"delta_max_m", ps.delta_max},
                 {"theta_max_rad", ps.theta_max},
                 {"seed", ps.seed},
                 {"points", run.part.points().size()},
                 {"area_m2", run.part.mesh_stats().area}};
  if (run.plan) {
    doc["plan"] = {{"file", run.plan->path.string()},
                   {"views", run.plan->selected.size()},
                   {"planned_coverage", run.planned_coverage.value_or(0.0)},
                   {"last_pose", pose_json(run.plan->candidates[run.plan->selected.back()])}};
    if (!run.plan->cell.empty() && !run.plan->configurations.empty()) {
      doc["plan"]["cell"] = run.plan->cell;
      doc["plan"]["last_configuration"] = run.plan->configurations.back();
    }
  }
  doc["tolerance_m"] = r.tolerance;
  json views = json::array();
  for (const ViewAlignment& a : r.views) {
    json v = {{"view", a.view},
              {"source", a.source},
              {"points", a.points},
              {"icp_points", a.icp_points},
              {"initial", pose_json(a.initial)},
              {"aligned", pose_json(a.aligned)},
              {"correction_mm", a.correction_m * 1e3},
              {"correction_deg", a.correction_deg},
              {"fitness", a.fitness},
              {"rmse_mm", a.rmse * 1e3},
              {"converged", a.converged}};
    if (!a.problem.empty()) v["problem"] = a.problem;
    views.push_back(v);
  }
  doc["views"] = views;
  doc["aligned"] = r.aligned;
  doc["joint_correction"] = pose_json(r.joint_correction);
  doc["joint_correction_mm"] = r.joint_correction.position.norm() * 1e3;
  doc["joint_correction_deg"] = rad2deg(Eigen::AngleAxisd(r.joint_correction.orientation).angle());
  doc["coverage"] = {{"measured", r.coverage},
                     {"before_alignment", r.coverage_before},
                     {"min_nn", r.coverage_min_nn},
                     {"planned", run.planned_coverage ? json(*run.planned_coverage) : json()},
                     {"per_view_points", r.view_measured}};
  doc["overlap"] = r.overlaps;
  doc["deviation_mm"] = {{"points", r.deviation.points},   {"far_points", r.deviation.far},
                         {"mean", r.deviation.mean * 1e3}, {"rms", r.deviation.rms * 1e3},
                         {"p95", r.deviation.p95 * 1e3},   {"max", r.deviation.max * 1e3}};
  json regions = json::array();
  double area = 0;
  for (std::size_t k = 0; k < r.regions.size(); ++k) {
    const UnmeasuredRegion& g = r.regions[k];
    area += g.area;
    if (k < 100)
      regions.push_back({{"region", k},
                         {"points", g.points},
                         {"area_mm2", g.area * 1e6},
                         {"centroid", vec_json(g.centroid)},
                         {"normal", vec_json(g.normal)}});
  }
  doc["unmeasured"] = {{"regions", r.regions.size()},
                       {"area_mm2", area * 1e6},
                       {"file", regions_file},
                       {"largest", regions}};
  doc["measured_points"] = {
      {"count", std::count(r.measured.begin(), r.measured.end(), std::uint8_t{1})},
      {"of", r.measured.size()},
      {"first_point", vec_json(run.part.points().positions.front())},
      {"last_point", vec_json(run.part.points().positions.back())},
      {"runs", runs_of(r.measured)}};
  doc["seconds"] = {{"total", r.seconds}, {"icp", r.icp_seconds}};
  return doc.dump(1) + "\n";
}

void write_check(const std::filesystem::path& check_json, const std::filesystem::path& regions_ply,
                 const CheckRun& run) {
  io::check_output_path(check_json);
  io::check_output_path(regions_ply);
  io::ScanCloud cloud;
  cloud.frame = "part";
  const SurfacePoints& sp = run.part.points();
  for (std::size_t k = 0; k < run.result.regions.size(); ++k)
    for (std::uint32_t i : run.result.regions[k].indices) {
      cloud.points.push_back(sp.positions[i]);
      cloud.normals.push_back(sp.normals[i]);
      cloud.views.push_back(static_cast<std::int32_t>(k));
    }
  io::write_scan_ply(regions_ply, cloud);
  io::write_text_atomically(check_json, check_document(run, regions_ply.filename().string()));
}

MeasuredStart read_measured(const std::filesystem::path& check_json, const Part& part) {
  viewer::CheckFile c = viewer::read_check(check_json, part);
  MeasuredStart start;
  start.source = check_json.string();
  start.measured = std::move(c.measured);
  start.last_pose = c.last_pose;
  start.last_cell = std::move(c.last_cell);
  start.last_configuration = std::move(c.last_configuration);
  return start;
}

}  // namespace sightline
