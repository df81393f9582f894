#include "sightline/scan/scan_plan.hpp"

#include <fmt/core.h>

#include <nlohmann/json.hpp>

#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/units.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/io/scan_ply.hpp"

namespace sightline {

using json = nlohmann::json;

PlanScan scan_plan(const std::filesystem::path& plan_json, const ScanOptions& options,
                   const RunControl& control) {
  if (auto why = options.validate(); !why.empty()) throw Error(why);
  viewer::PlanFile plan = viewer::read_plan(plan_json);
  control.say(fmt::format("plan {}: {} selected views of {}", plan_json.string(),
                          plan.selected.size(), plan.mesh.string()));
  viewer::PlanCoverage cov = viewer::compute_coverage(plan, control);
  PlanScan out{std::move(cov.plan), std::move(cov.part), cov.coverage, options, {}};
  out.options.spec = out.part.spec();
  out.options.cancel = control.cancel;
  std::vector<Pose> views;
  for (std::size_t j : out.plan.selected) views.push_back(out.plan.candidates[j]);
  control.say(fmt::format("scanning {} views (1 ray per {} x {} pixels) ...", views.size(),
                          options.subsample, options.subsample));
  out.scan = scan_views(out.part.mesh(), out.part.scene().caster(), out.part.scanner(), views,
                        out.options);
  control.say(fmt::format("{} points in {:.3f} s ({:.2f} M points/s)", out.scan.totals.points,
                          out.scan.seconds, out.scan.points_per_second * 1e-6));
  return out;
}

namespace {

json pose_json(const Pose& p) {
  const Quat& q = p.orientation;
  return {{"position", {p.position.x(), p.position.y(), p.position.z()}},
          {"orientation", {q.x(), q.y(), q.z(), q.w()}}};
}

json counts_json(const ScanCounts& c) {
  return {{"rays", c.rays},
          {"misses", c.misses},
          {"camera_rejects", c.camera_rejects},
          {"projector_rejects", c.projector_rejects},
          {"shadowed", c.shadowed},
          {"dropouts", c.dropouts},
          {"outliers", c.outliers},
          {"points", c.points}};
}

std::string view_file(std::size_t v, const char* frame) {
  return fmt::format("view_{:03d}_{}.ply", v, frame);
}

}  // namespace

std::string scan_document(const PlanScan& s, const std::vector<std::filesystem::path>& files) {
  json doc;
  doc["format"] = "sightline-scan";
  doc["format_version"] = 1;
  doc["plan"] = s.plan.path.string();
  doc["mesh"] = s.plan.mesh.string();
  doc["sensor"] = s.part.scanner().name;
  const ScanNoise& n = s.part.scanner().noise;
  const ScanOptions& o = s.options;
  doc["settings"] = {{"subsample", o.subsample},
                     {"noise", o.noise},
                     {"pose_error_m", o.pose_error_position},
                     {"pose_error_deg", rad2deg(o.pose_error_angle)},
                     {"seed", o.seed},
                     {"delta_max_m", o.spec.delta_max},
                     {"theta_max_deg", rad2deg(o.spec.theta_max)}};
  doc["noise_model"] = {
      {"depth_sigma_m", n.depth_sigma},     {"reference_range_m", n.reference_range},
      {"depth_exponent", n.depth_exponent}, {"dropout_start_deg", rad2deg(n.dropout_start)},
      {"dropout_at_max", n.dropout_at_max}, {"outlier_fraction", n.outlier_fraction},
      {"outlier_range_m", n.outlier_range}};
  doc["planned_coverage"] = s.planned_coverage;
  json views = json::array();
  for (std::size_t v = 0; v < s.scan.views.size(); ++v) {
    const ViewScan& vs = s.scan.views[v];
    const Pose err = vs.planned.inverse() * vs.actual;
    views.push_back({{"view", v},
                     {"viewpoint", s.plan.selected[v]},
                     {"planned", pose_json(vs.planned)},
                     {"actual", pose_json(vs.actual)},
                     {"error_m", err.position.norm()},
                     {"error_deg", rad2deg(Eigen::AngleAxisd(err.orientation).angle())},
                     {"counts", counts_json(vs.counts)},
                     {"scanner_file", view_file(v, "scanner")},
                     {"part_file", view_file(v, "part")}});
  }
  doc["views"] = views;
  doc["totals"] = counts_json(s.scan.totals);
  doc["merged_file"] = "merged_part.ply";
  doc["seconds"] = s.scan.seconds;
  doc["points_per_second"] = s.scan.points_per_second;
  doc["cpu_seconds"] = s.scan.cpu_seconds;
  doc["threads"] = resolve_threads(s.options.threads);
  json fl = json::array();
  for (const auto& f : files) fl.push_back(f.filename().string());
  if (!files.empty()) doc["files"] = fl;
  return doc.dump(2) + "\n";
}

std::vector<std::filesystem::path> write_plan_scan(const std::filesystem::path& dir,
                                                   const PlanScan& s) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw Error(with_file(dir.string(), "exists and is not a folder"));
  if (!fs::exists(dir, ec)) {
    const fs::path parent = dir.parent_path().empty() ? fs::path(".") : dir.parent_path();
    if (!fs::is_directory(parent, ec))
      throw Error(with_file(dir.string(), "its parent folder does not exist"));
    fs::create_directory(dir, ec);
    if (ec) throw Error(with_file(dir.string(), "cannot create the folder (" + ec.message() + ")"));
  }
  std::vector<fs::path> files;
  io::ScanCloud merged;
  merged.frame = "part";
  for (std::size_t v = 0; v < s.scan.views.size(); ++v) {
    const ViewScan& vs = s.scan.views[v];
    io::ScanCloud cloud;
    cloud.frame = "scanner";
    cloud.points = vs.points;
    cloud.normals = vs.normals;
    cloud.views.assign(vs.points.size(), static_cast<std::int32_t>(v));
    cloud.cameras = vs.cameras;
    files.push_back(dir / view_file(v, "scanner"));
    io::write_scan_ply(files.back(), cloud);
    cloud.frame = "part";
    const Mat3 R = vs.planned.rotation();
    for (std::size_t i = 0; i < cloud.points.size(); ++i) {
      cloud.points[i] = vs.planned.apply(cloud.points[i]);
      cloud.normals[i] = R * cloud.normals[i];
    }
    files.push_back(dir / view_file(v, "part"));
    io::write_scan_ply(files.back(), cloud);
    merged.points.insert(merged.points.end(), cloud.points.begin(), cloud.points.end());
    merged.normals.insert(merged.normals.end(), cloud.normals.begin(), cloud.normals.end());
    merged.views.insert(merged.views.end(), cloud.views.begin(), cloud.views.end());
    merged.cameras.insert(merged.cameras.end(), cloud.cameras.begin(), cloud.cameras.end());
  }
  files.push_back(dir / "merged_part.ply");
  io::write_scan_ply(files.back(), merged);
  files.push_back(dir / "scan.json");
  io::write_text_atomically(files.back(), scan_document(s, files));
  return files;
}

}  // namespace sightline
