// The HTML viewer: the template (data/viewer/viewer.html) with three.js, OrbitControls and the
// plan's data inlined. Geometry goes as base64 little-endian typed arrays, the rest as JSON.
#include "sightline/viewer/viewer.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sightline/core/error.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/pipeline/plan.hpp"
#include "sightline/robot/cell.hpp"

namespace sightline::viewer {

using json = nlohmann::json;

namespace {

static_assert(std::endian::native == std::endian::little, "typed arrays are little-endian");

std::string base64(const void* data, std::size_t n) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* b = static_cast<const std::uint8_t*>(data);
  std::string out;
  out.reserve((n + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < n; i += 3) {
    const std::uint32_t v = (b[i] << 16) | (b[i + 1] << 8) | b[i + 2];
    out += k[v >> 18];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += k[v & 63];
  }
  if (i + 1 == n) {
    const std::uint32_t v = b[i] << 16;
    out += k[v >> 18];
    out += k[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == n) {
    const std::uint32_t v = (b[i] << 16) | (b[i + 1] << 8);
    out += k[v >> 18];
    out += k[(v >> 12) & 63];
    out += k[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

template <typename T>
std::string base64(const std::vector<T>& v) {
  return base64(v.data(), v.size() * sizeof(T));
}

std::string read_file(const std::filesystem::path& path, const std::string& hint) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(with_file(path.string(), "cannot read it" + hint));
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void replace_once(std::string& text, const std::string& token, const std::string& with,
                  const std::string& file) {
  const auto p = text.find(token);
  if (p == std::string::npos) throw Error(with_file(file, "has no " + token + " placeholder"));
  text.replace(p, token.size(), with);
}

json pose_json(const Pose& p) {
  const Quat& q = p.orientation;
  return json{{"position", {p.position.x(), p.position.y(), p.position.z()}},
              {"orientation", {q.x(), q.y(), q.z(), q.w()}}};
}

json frustum_json(const Frustum& f) {
  return json{{"fov_x", f.fov_x}, {"fov_y", f.fov_y}, {"z_near", f.z_near}, {"z_far", f.z_far}};
}

void push_matrix(const Iso3& t, std::vector<float>& out) {
  const Eigen::Matrix4d m = t.matrix();
  for (int k = 0; k < 16; ++k) out.push_back(float(m.data()[k]));  // column-major, as THREE
}

json mesh_json(const TriangleMesh& mesh) {
  std::vector<float> positions;
  for (const Vec3& v : mesh.vertices)
    for (int c = 0; c < 3; ++c) positions.push_back(float(v[c]));
  std::vector<std::uint32_t> indices;
  for (const auto& t : mesh.triangles) indices.insert(indices.end(), t.begin(), t.end());
  return json{{"positions", base64(positions)}, {"indices", base64(indices)}};
}

json cell_data(const PlanCoverage& cov, const ViewerOptions& options) {
  const CellFrames cf = cell_frames(cov, options.data_dir);
  json links = json::array();
  for (std::size_t l = 0; l < cf.link_meshes.size(); ++l) {
    json j = mesh_json(cf.link_meshes[l]);
    j["robot"] = cf.link_robot[l];
    j["name"] = cf.link_name[l];
    links.push_back(j);
  }
  std::vector<float> link_poses, part_poses;
  BoundingBox bounds;
  const BoundingBox part_box = cov.part.mesh_stats().bounds;
  for (std::size_t f = 0; f < cf.frames.size(); ++f) {
    for (const Iso3& w : cf.world_T_link[f]) {
      push_matrix(w, link_poses);
      bounds.extend(w.translation());
    }
    push_matrix(cf.world_T_part[f], part_poses);
    bounds.extend(cf.world_T_part[f] * part_box.min);
    bounds.extend(cf.world_T_part[f] * part_box.max);
  }
  return json{{"name", cf.name},
              {"links", links},
              {"obstacles", mesh_json(cf.obstacles)},
              {"frames", cf.frames.size()},
              {"link_poses", base64(link_poses)},
              {"part_poses", base64(part_poses)},
              {"capture_frame", cf.capture_frame},
              {"legs", cov.plan.legs.size()},
              {"center", {bounds.center().x(), bounds.center().y(), bounds.center().z()}},
              {"radius", 0.5 * bounds.size().norm()}};
}

json check_data(const CheckFile& c, const Part& part) {
  if (c.measured.size() != part.points().size())
    throw Error(with_file(c.path.string(), fmt::format("has {} measured flags, the plan's part {} "
                                                       "surface points",
                                                       c.measured.size(), part.points().size())));
  json regions = json::array();
  for (const CheckRegion& g : c.regions)
    regions.push_back({{"points", g.points},
                       {"area_mm2", g.area * 1e6},
                       {"centroid", {g.centroid.x(), g.centroid.y(), g.centroid.z()}},
                       {"normal", {g.normal.x(), g.normal.y(), g.normal.z()}}});
  json views = json::array();
  for (const CheckView& v : c.views)
    views.push_back({{"view", v.view},
                     {"source", std::filesystem::path(v.source).filename().string()},
                     {"points", v.points},
                     {"correction_mm", v.correction_mm},
                     {"correction_deg", v.correction_deg},
                     {"rmse_mm", v.rmse_mm},
                     {"converged", v.converged}});
  const auto measured = check_colour(true), unmeasured = check_colour(false);
  return json{{"file", c.path.filename().string()},
              {"measured", base64(c.measured)},
              {"measured_count", c.measured_count},
              {"coverage", c.coverage},
              {"coverage_before", c.coverage_before},
              {"planned", c.planned ? json(*c.planned) : json()},
              {"regions_total", c.regions_total},
              {"regions", regions},
              {"views", views},
              {"colour_measured", {measured[0], measured[1], measured[2]}},
              {"colour_unmeasured", {unmeasured[0], unmeasured[1], unmeasured[2]}}};
}

}  // namespace

CellFrames cell_frames(const PlanCoverage& cov, const std::filesystem::path& data_dir) {
  const PlanFile& plan = cov.plan;
  namespace fs = std::filesystem;
  std::error_code ec;
  const std::string which = !plan.cell_source.empty() && fs::is_regular_file(plan.cell_source, ec)
                                ? plan.cell_source
                                : plan.cell;
  const Cell cell = cell_by_name_or_file(which, data_directory(data_dir), cov.part.mesh());
  CellFrames cf;
  cf.name = cell.name;
  for (std::size_t r = 0; r < cell.robots.size(); ++r) {
    const RobotModel& model = *cell.robots[r].model;
    if (int(r) == cell.scanner.robot) {
      cf.scanner_link = cf.link_meshes.size() + std::size_t(model.tip_link());
      cf.scanner_link_T_scanner = model.tip_link_T_tip() * cell.scanner.tool0_T_scanner;
    }
    for (const RobotLink& link : model.links()) {
      TriangleMesh merged;
      for (const CollisionShape& shape : link.shapes) {
        TriangleMesh m = shape.mesh;
        m.transform(Pose(shape.link_T_shape));
        merged.append(m);
      }
      cf.link_meshes.push_back(std::move(merged));
      cf.link_robot.push_back(cell.robots[r].name);
      cf.link_name.push_back(link.name);
    }
  }
  for (const Obstacle& o : cell.obstacles)
    if (!o.floor) cf.obstacles.append(o.mesh);
  for (std::size_t k = 0; k < std::max(plan.legs.size(), plan.configurations.size()); ++k) {
    // Joint-space straight lines between waypoints (how the paths are executed), in steps of at
    // most 2 degrees per axis so the playback is smooth.
    if (k < plan.legs.size()) {
      const auto& wps = plan.legs[k].waypoints;
      for (std::size_t w = 0; w < wps.size(); ++w) {
        if (w > 0 && wps[w].size() == wps[w - 1].size()) {
          double step = 0;
          for (std::size_t a = 0; a < wps[w].size(); ++a)
            step = std::max(step, std::abs(wps[w][a] - wps[w - 1][a]));
          const int n = std::min(500, int(std::ceil(step / (2.0 * 3.14159265358979 / 180))));
          for (int i = 1; i < n; ++i) {
            std::vector<double> q(wps[w].size());
            for (std::size_t a = 0; a < q.size(); ++a)
              q[a] = wps[w - 1][a] + (wps[w][a] - wps[w - 1][a]) * double(i) / n;
            cf.frames.push_back(q);
          }
        }
        cf.frames.push_back(wps[w]);
      }
    }
    if (k < plan.configurations.size()) {
      if (cf.frames.empty() || cf.frames.back() != plan.configurations[k])
        cf.frames.push_back(plan.configurations[k]);
      cf.capture_frame.push_back(cf.frames.size() - 1);
    }
  }
  std::vector<Iso3> base_T_link;
  for (const auto& q : cf.frames) {
    if (int(q.size()) != cell.num_axes())
      throw Error(
          with_file(plan.path.string(), fmt::format("a waypoint has {} axes, the cell '{}' has {}",
                                                    q.size(), cell.name, cell.num_axes())));
    std::vector<Iso3> links;
    for (std::size_t r = 0; r < cell.robots.size(); ++r) {
      const Joints j = cell.robot_joints(q, int(r));
      cell.robots[r].model->link_poses(j.data(), base_T_link);
      for (const Iso3& t : base_T_link) links.push_back(cell.robots[r].world_T_base * t);
    }
    cf.world_T_link.push_back(std::move(links));
    cf.world_T_part.push_back(cell.world_T_part(q));
  }
  return cf;
}

namespace {

std::string plan_data(const PlanCoverage& cov, const ViewerOptions& options) {
  const Part& part = cov.part;
  const TriangleMesh& mesh = part.mesh();
  std::vector<float> positions;
  positions.reserve(3 * mesh.num_vertices());
  for (const Vec3& v : mesh.vertices)
    for (int c = 0; c < 3; ++c) positions.push_back(float(v[c]));
  std::vector<std::uint32_t> indices;
  indices.reserve(3 * mesh.num_triangles());
  for (const auto& t : mesh.triangles) indices.insert(indices.end(), t.begin(), t.end());
  const SurfacePoints& pts = part.points();
  std::vector<float> points;
  points.reserve(3 * pts.size());
  for (const Vec3& p : pts.positions)
    for (int c = 0; c < 3; ++c) points.push_back(float(p[c]));
  std::vector<std::uint8_t> classes(cov.classes.size());
  for (std::size_t i = 0; i < classes.size(); ++i) classes[i] = std::uint8_t(cov.classes[i]);
  std::vector<std::uint32_t> offsets{0}, members;
  for (const auto& v : cov.view_points) {
    members.insert(members.end(), v.begin(), v.end());
    offsets.push_back(std::uint32_t(members.size()));
  }
  std::vector<float> candidates;
  for (const Pose& c : cov.plan.candidates) {
    const Vec3 z = c.orientation * Vec3::UnitZ();
    for (int k = 0; k < 3; ++k) candidates.push_back(float(c.position[k]));
    for (int k = 0; k < 3; ++k) candidates.push_back(float(z[k]));
  }

  json d;
  d["figures"] = json::parse(cov.plan.figures_json);
  d["mesh_positions"] = base64(positions);
  d["mesh_indices"] = base64(indices);
  d["point_positions"] = base64(points);
  d["point_classes"] = base64(classes);
  d["point_first_view"] = base64(cov.first_view);
  d["view_offsets"] = base64(offsets);
  d["view_points"] = base64(members);
  d["candidates"] = base64(candidates);
  if (!part.point_faces().empty()) d["point_faces"] = base64(part.point_faces());  // CAD faces
  json palette = json::array();
  for (int c = 0; c < kPointClasses; ++c) {
    const auto rgb = class_colour(PointClass(c));
    palette.push_back({rgb[0], rgb[1], rgb[2]});
  }
  d["palette"] = palette;
  d["view_added"] = {0, 188, 212};
  d["view_measured"] = {40, 60, 150};
  d["point_size"] = 2.0 * part.settings().delta_max;  // world units: the points tile the surface
  d["label_size"] = 0.04 * part.mesh_stats().bounds.size().norm();
  d["coverage"] = cov.coverage;
  d["never_area_m2"] = cov.never_area;
  const ScannerModel& s = part.scanner();
  json sensor;
  sensor["name"] = s.name;
  if (s.projector) {
    sensor["volume"] = frustum_json(s.projector->frustum);
    sensor["volume_pose"] = pose_json(s.projector->pose);
  } else {
    sensor["volume"] = frustum_json(s.reference_frustum());
    sensor["volume_pose"] = pose_json(s.cameras.front().pose);
  }
  json cams = json::array();
  for (const Device& c : s.cameras) {
    json j = pose_json(c.pose);
    j["z_far"] = c.frustum.z_far;
    cams.push_back(j);
  }
  sensor["cameras"] = cams;
  d["sensor"] = sensor;
  json views = json::array();
  for (std::size_t k = 0; k < cov.plan.selected.size(); ++k) {
    json v = pose_json(cov.plan.candidates[cov.plan.selected[k]]);
    v["viewpoint"] = cov.plan.selected[k];
    v["measured"] = cov.view_points[k].size();
    v["adds"] = cov.view_adds[k];
    views.push_back(v);
  }
  d["views"] = views;
  if (cov.plan.home) {
    const Vec3& h = cov.plan.home->position;
    d["home"] = {h.x(), h.y(), h.z()};
  }
  if (!cov.plan.cell.empty()) d["cell"] = cell_data(cov, options);
  if (options.check) d["check"] = check_data(*options.check, part);
  return "window.SIGHTLINE_DATA = " + d.dump() + ";";
}

}  // namespace

std::string viewer_html(const PlanCoverage& coverage, const ViewerOptions& options) {
  const std::filesystem::path tpl = data_directory(options.data_dir) / "viewer" / "viewer.html";
  std::string html = read_file(tpl, " (the viewer template; set SIGHTLINE_DATA_DIR)");
  const std::string hint = " (Debian package libjs-three; scripts/setup.sh installs it)";
  const std::string three = read_file(options.three_dir / "three.min.js", hint);
  const std::string orbit =
      read_file(options.three_dir / "examples" / "js" / "controls" / "OrbitControls.js", hint);
  replace_once(html, "/*@@THREE_JS@@*/", three, tpl.string());
  replace_once(html, "/*@@ORBIT_CONTROLS_JS@@*/", orbit, tpl.string());
  replace_once(html, "/*@@PLAN_DATA@@*/", plan_data(coverage, options), tpl.string());
  return html;
}

void write_viewer(const std::filesystem::path& path, const PlanCoverage& coverage,
                  const ViewerOptions& options) {
  io::write_text_atomically(path, viewer_html(coverage, options));
}

}  // namespace sightline::viewer
