// The HTML viewer: the template (data/viewer/viewer.html) with three.js, OrbitControls and the
// plan's data inlined. Geometry goes as base64 little-endian typed arrays, the rest as JSON.
#include "sightline/viewer/viewer.hpp"

#include <fmt/core.h>

#include <bit>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sightline/core/error.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/pipeline/plan.hpp"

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

std::string plan_data(const PlanCoverage& cov) {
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
  replace_once(html, "/*@@PLAN_DATA@@*/", plan_data(coverage), tpl.string());
  return html;
}

void write_viewer(const std::filesystem::path& path, const PlanCoverage& coverage,
                  const ViewerOptions& options) {
  io::write_text_atomically(path, viewer_html(coverage, options));
}

}  // namespace sightline::viewer
