#include "sightline/viewer/check_file.hpp"

#include <fmt/core.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sightline/core/error.hpp"

namespace sightline::viewer {

using json = nlohmann::json;

namespace {

Vec3 vec3(const json& a) {
  return Vec3(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>());
}

Pose pose(const json& p) {
  const json& q = p.at("orientation");  // [x, y, z, w]
  return Pose(vec3(p.at("position")), Quat(q.at(3).get<double>(), q.at(0).get<double>(),
                                           q.at(1).get<double>(), q.at(2).get<double>()));
}

}  // namespace

CheckFile read_check(const std::filesystem::path& check_json, const Part& part) {
  const std::string name = check_json.string();
  std::ifstream in(check_json, std::ios::binary);
  if (!in) throw Error(with_file(name, "cannot open the check file"));
  std::stringstream text;
  text << in.rdbuf();
  CheckFile out;
  out.path = check_json;
  try {
    const json doc = json::parse(text.str());
    if (!doc.is_object() || doc.value("format", std::string()) != "sightline-check")
      throw Error("not a sightline check (no \"format\": \"sightline-check\")");
    const json& m = doc.at("measured_points");
    const std::size_t of = m.at("of").get<std::size_t>();
    const SurfacePoints& sp = part.points();
    auto same = [](const json& a, const Vec3& b) { return (vec3(a) - b).norm() < 1e-9; };
    if (of != sp.size() || !same(m.at("first_point"), sp.positions.front()) ||
        !same(m.at("last_point"), sp.positions.back()))
      throw Error(
          fmt::format("made on {} surface points of another preparation; this part has {} "
                      "(use the --fit, --units, --delta and --seed of the check)",
                      of, sp.size()));
    out.measured.assign(of, 0);
    for (const json& run : m.at("runs")) {
      const std::size_t a = run.at(0).get<std::size_t>(), len = run.at(1).get<std::size_t>();
      if (a + len > of) throw Error("a measured run lies beyond the surface points");
      std::fill(out.measured.begin() + std::ptrdiff_t(a),
                out.measured.begin() + std::ptrdiff_t(a + len), std::uint8_t{1});
    }
    out.measured_count = m.at("count").get<std::size_t>();
    if (doc.contains("coverage")) {
      const json& c = doc["coverage"];
      out.coverage = c.value("measured", 0.0);
      out.coverage_before = c.value("before_alignment", 0.0);
      if (c.contains("planned") && c["planned"].is_number())
        out.planned = c["planned"].get<double>();
    }
    if (doc.contains("unmeasured")) {
      const json& u = doc["unmeasured"];
      out.regions_total = u.value("regions", std::size_t{0});
      for (const json& r : u.value("largest", json::array())) {
        CheckRegion g;
        g.points = r.at("points").get<std::size_t>();
        g.area = r.at("area_mm2").get<double>() * 1e-6;
        g.centroid = vec3(r.at("centroid"));
        g.normal = vec3(r.at("normal"));
        out.regions.push_back(g);
      }
    }
    for (const json& v : doc.value("views", json::array())) {
      CheckView cv;
      cv.view = v.at("view").get<std::size_t>();
      cv.source = v.value("source", std::string());
      cv.points = v.value("points", std::size_t{0});
      cv.correction_mm = v.at("correction_mm").get<double>();
      cv.correction_deg = v.at("correction_deg").get<double>();
      cv.rmse_mm = v.value("rmse_mm", 0.0);
      cv.converged = v.at("converged").get<bool>();
      out.views.push_back(cv);
    }
    if (doc.contains("plan") && doc["plan"].contains("last_pose")) {
      out.last_pose = pose(doc["plan"]["last_pose"]);
      if (doc["plan"].contains("last_configuration")) {
        out.last_cell = doc["plan"].at("cell").get<std::string>();
        out.last_configuration = doc["plan"]["last_configuration"].get<std::vector<double>>();
      }
    }
  } catch (const json::exception& e) {
    std::string why = e.what();
    if (const auto p = why.find("] "); p != std::string::npos) why = why.substr(p + 2);
    throw Error(with_file(name, "not a readable sightline check (" + why + ")"));
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.rfind(name + ":", 0) == 0) throw;
    throw Error(with_file(name, what));
  }
  return out;
}

}  // namespace sightline::viewer
