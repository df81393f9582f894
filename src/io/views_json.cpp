#include "sightline/io/views_json.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "sightline/core/error.hpp"
#include "sightline/io/atomic_file.hpp"

namespace sightline::io {
namespace {

std::vector<double> read_numbers(const nlohmann::json& j, std::size_t n, const std::string& where,
                                 const std::string& file) {
  if (!j.is_array() || j.size() != n) {
    throw Error(with_file(file, where + " must be an array of " + std::to_string(n) + " numbers"));
  }
  std::vector<double> v;
  for (const auto& x : j) {
    if (!x.is_number()) throw Error(with_file(file, where + " holds a non-number"));
    const double d = x.get<double>();
    if (!std::isfinite(d)) throw Error(with_file(file, where + " holds a non-finite number"));
    v.push_back(d);
  }
  return v;
}

}  // namespace

std::vector<Pose> read_views_json(const std::filesystem::path& path) {
  const std::string file = path.string();
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw Error(with_file(file, "no such views file"));
  if (!std::filesystem::is_regular_file(path, ec))
    throw Error(with_file(file, "not a regular file (a folder, device or pipe), not a views file"));
  std::ifstream in(path);
  if (!in) throw Error(with_file(file, "cannot open views file (unreadable)"));
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(with_file(file, std::string("not valid JSON (") + e.what() + ")"));
  } catch (const nlohmann::json::exception& e) {  // e.g. out_of_range.406 for 1e999
    throw Error(with_file(
        file, std::string("not usable JSON: a number out of range or similar (") + e.what() + ")"));
  }
  if (!doc.is_object() || !doc.contains("views") || !doc["views"].is_array()) {
    throw Error(with_file(file, "expected an object with a \"views\" array"));
  }
  std::vector<Pose> views;
  std::size_t i = 0;
  for (const auto& v : doc["views"]) {
    const std::string where = "views[" + std::to_string(i) + "]";
    if (!v.is_object() || !v.contains("position") || !v.contains("orientation")) {
      throw Error(with_file(file, where + " needs \"position\" and \"orientation\""));
    }
    const auto p = read_numbers(v["position"], 3, where + ".position", file);
    const auto q = read_numbers(v["orientation"], 4, where + ".orientation", file);
    const Quat quat(q[3], q[0], q[1], q[2]);
    if (std::abs(quat.norm() - 1.0) > 0.1) {
      throw Error(
          with_file(file, where + ".orientation is not a unit quaternion [qx, qy, qz, qw]"));
    }
    views.emplace_back(Vec3(p[0], p[1], p[2]), quat);
    ++i;
  }
  return views;
}

void write_views_json(const std::filesystem::path& path, const std::vector<Pose>& views) {
  nlohmann::json doc;
  doc["views"] = nlohmann::json::array();
  for (const Pose& v : views) {
    const Quat& q = v.orientation;
    doc["views"].push_back({{"position", {v.position.x(), v.position.y(), v.position.z()}},
                            {"orientation", {q.x(), q.y(), q.z(), q.w()}}});
  }
  write_text_atomically(path, doc.dump(2) + "\n");
}

}  // namespace sightline::io
