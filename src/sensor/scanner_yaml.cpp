// Sensor files (format in docs/sensors.md): lengths in metres, angles in degrees.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/sensor/scanner.hpp"

namespace sightline {
namespace {

const std::vector<std::string> kTopKeys = {"name",      "delta_min", "fusion",           "frustum",
                                           "projector", "cameras",   "structured_light", "noise"};
const std::vector<std::string> kNoiseKeys = {
    "depth_sigma",    "reference_range",  "depth_exponent", "dropout_start_deg",
    "dropout_at_max", "outlier_fraction", "outlier_range"};
const std::vector<std::string> kFrustumKeys = {"fov_x_deg", "fov_y_deg", "z_near",
                                               "z_far",     "res_x",     "res_y"};
const std::vector<std::string> kDeviceKeys = {"name", "pose", "frustum"};
const std::vector<std::string> kPoseKeys = {"position", "rpy_deg", "quaternion"};
const std::vector<std::string> kQuatKeys = {"w", "x", "y", "z"};
const std::vector<std::string> kShorthandKeys = {"baseline", "vergence_deg"};

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& k : v) s += (s.empty() ? "" : ", ") + k;
  return s;
}

class Loader {
 public:
  explicit Loader(std::string file) : file_(std::move(file)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& problem) const {
    std::string where;
    if (at.IsDefined() && at.Mark().line >= 0) {
      where = "line " + std::to_string(at.Mark().line + 1) + ": ";
    }
    throw Error(with_file(file_, where + problem));
  }
  [[noreturn]] void fail(const std::string& problem) const {
    throw Error(with_file(file_, problem));
  }

  void expect_map(const YAML::Node& node, const std::string& what) const {
    if (!node.IsMap()) fail(node, what + " must be a map");
  }

  void check_keys(const YAML::Node& node, const std::vector<std::string>& allowed,
                  const std::string& where) const {
    for (const auto& kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        fail(kv.first, "unknown key '" + key + "'" + (where.empty() ? "" : " in " + where) +
                           " (allowed: " + join(allowed) + ")");
      }
    }
  }

  double number(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) fail(node, what + " must be a number");
    double v = 0.0;
    try {
      v = node.as<double>();
    } catch (const YAML::Exception&) {
      fail(node, what + " must be a number (got '" + node.Scalar() + "')");
    }
    if (!std::isfinite(v)) fail(node, what + " must be finite (got '" + node.Scalar() + "')");
    return v;
  }

  int integer(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) fail(node, what + " must be an integer");
    try {
      return node.as<int>();
    } catch (const YAML::Exception&) {
      fail(node, what + " must be an integer (got '" + node.Scalar() + "')");
    }
  }

  std::string text(const YAML::Node& node, const std::string& what) const {
    if (!node.IsScalar()) fail(node, what + " must be a string");
    return node.Scalar();
  }

  Vec3 vec3(const YAML::Node& node, const std::string& what) const {
    if (!node.IsSequence() || node.size() != 3) fail(node, what + " must be a list of 3 numbers");
    return {number(node[0], what + "[0]"), number(node[1], what + "[1]"),
            number(node[2], what + "[2]")};
  }

  /// Frustum keys given in `node` override `base` (keys present in the returned map).
  std::map<std::string, YAML::Node> frustum_keys(const YAML::Node& node, const std::string& where,
                                                 std::map<std::string, YAML::Node> base) const {
    if (!node) return base;
    expect_map(node, where);
    check_keys(node, kFrustumKeys, where);
    for (const auto& kv : node) {
      // Not base[k] = v: assigning to a YAML::Node rebinds the node it shares with the defaults.
      const std::string key = kv.first.as<std::string>();
      base.erase(key);
      base.emplace(key, kv.second);
    }
    return base;
  }

  Frustum frustum(const std::map<std::string, YAML::Node>& keys, const std::string& device) const {
    for (const auto& k : kFrustumKeys) {
      if (!keys.count(k)) {
        fail("device '" + device + "': frustum key '" + k +
             "' is missing (give it in the top-level frustum or in the device's own)");
      }
    }
    const std::string w = "frustum of '" + device + "': ";
    Frustum f;
    f.fov_x = deg2rad(number(keys.at("fov_x_deg"), w + "fov_x_deg"));
    f.fov_y = deg2rad(number(keys.at("fov_y_deg"), w + "fov_y_deg"));
    f.z_near = number(keys.at("z_near"), w + "z_near");
    f.z_far = number(keys.at("z_far"), w + "z_far");
    f.res_x = integer(keys.at("res_x"), w + "res_x");
    f.res_y = integer(keys.at("res_y"), w + "res_y");
    return f;
  }

  Pose pose(const YAML::Node& node, const std::string& where) const {
    if (!node) return Pose();
    expect_map(node, where);
    check_keys(node, kPoseKeys, where);
    Vec3 position = Vec3::Zero();
    if (node["position"]) position = vec3(node["position"], where + ".position");
    Quat q = Quat::Identity();
    if (node["rpy_deg"] && node["quaternion"]) {
      fail(node, where + " gives both rpy_deg and quaternion (give one)");
    }
    if (node["rpy_deg"]) {
      const Vec3 rpy = vec3(node["rpy_deg"], where + ".rpy_deg");
      // URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll), angles about the fixed axes.
      q = Quat(Eigen::AngleAxisd(deg2rad(rpy.z()), Vec3::UnitZ()) *
               Eigen::AngleAxisd(deg2rad(rpy.y()), Vec3::UnitY()) *
               Eigen::AngleAxisd(deg2rad(rpy.x()), Vec3::UnitX()));
    }
    if (const YAML::Node qn = node["quaternion"]) {
      const std::string w = where + ".quaternion";
      expect_map(qn, w + " ({w, x, y, z})");
      check_keys(qn, kQuatKeys, w);
      for (const auto& k : kQuatKeys) {
        if (!qn[k]) fail(qn, w + " is missing '" + k + "'");
      }
      q = Quat(number(qn["w"], w + ".w"), number(qn["x"], w + ".x"), number(qn["y"], w + ".y"),
               number(qn["z"], w + ".z"));
      const double norm = q.norm();
      if (std::abs(norm - 1.0) > 1e-3) {
        fail(qn, w + " is not a unit quaternion (norm " + std::to_string(norm) + ")");
      }
    }
    return Pose(position, q);
  }

  Device device(const YAML::Node& node, const std::string& where, const std::string& default_name,
                const std::map<std::string, YAML::Node>& defaults) const {
    Device d;
    d.name = default_name;
    if (node.IsNull()) {  // "projector:" with nothing: at the origin, default frustum
      d.frustum = frustum(defaults, d.name);
      return d;
    }
    expect_map(node, where);
    check_keys(node, kDeviceKeys, where);
    if (node["name"]) d.name = text(node["name"], where + ".name");
    d.pose = pose(node["pose"], where + ".pose");
    d.frustum = frustum(frustum_keys(node["frustum"], where + ".frustum", defaults), d.name);
    return d;
  }

  ScanNoise noise(const YAML::Node& node) const {
    ScanNoise n;
    if (!node) return n;
    expect_map(node, "noise");
    check_keys(node, kNoiseKeys, "noise");
    if (node["depth_sigma"]) n.depth_sigma = number(node["depth_sigma"], "noise.depth_sigma");
    if (node["reference_range"])
      n.reference_range = number(node["reference_range"], "noise.reference_range");
    if (node["depth_exponent"])
      n.depth_exponent = number(node["depth_exponent"], "noise.depth_exponent");
    if (node["dropout_start_deg"])
      n.dropout_start = deg2rad(number(node["dropout_start_deg"], "noise.dropout_start_deg"));
    if (node["dropout_at_max"])
      n.dropout_at_max = number(node["dropout_at_max"], "noise.dropout_at_max");
    if (node["outlier_fraction"])
      n.outlier_fraction = number(node["outlier_fraction"], "noise.outlier_fraction");
    if (node["outlier_range"])
      n.outlier_range = number(node["outlier_range"], "noise.outlier_range");
    if (const std::string why = n.validate(); !why.empty()) fail(node, why);
    return n;
  }

  ScannerModel scanner(const YAML::Node& root, const std::string& default_name) const {
    if (!root || root.IsNull())
      fail("the file is empty (expected a sensor map, see docs/sensors.md)");
    expect_map(root, "the sensor file");
    check_keys(root, kTopKeys, "");
    ScannerModel s;
    s.name = root["name"] ? text(root["name"], "name") : default_name;
    if (root["delta_min"]) s.delta_min = number(root["delta_min"], "delta_min");
    if (root["fusion"]) {
      const std::string f = text(root["fusion"], "fusion");
      if (f == "any") {
        s.fusion = CameraFusion::kAny;
      } else if (f == "all") {
        s.fusion = CameraFusion::kAll;
      } else {
        fail(root["fusion"], "fusion must be 'any' or 'all' (got '" + f + "')");
      }
    }
    const auto defaults = frustum_keys(root["frustum"], "frustum", {});

    if (const YAML::Node sl = root["structured_light"]) {
      if (root["projector"] || root["cameras"]) {
        fail(sl,
             "structured_light is a shorthand for projector and cameras: give one or the other");
      }
      expect_map(sl, "structured_light");
      check_keys(sl, kShorthandKeys, "structured_light");
      for (const auto& k : kShorthandKeys) {
        if (!sl[k]) fail(sl, "structured_light is missing '" + k + "'");
      }
      const double baseline = number(sl["baseline"], "structured_light.baseline");
      const double vergence = deg2rad(number(sl["vergence_deg"], "structured_light.vergence_deg"));
      if (!(baseline > 0.0)) fail(sl["baseline"], "structured_light.baseline must be positive");
      if (!(vergence >= 0.0 && vergence < deg2rad(90.0))) {
        fail(sl["vergence_deg"], "structured_light.vergence_deg must be in [0, 90)");
      }
      const CameraFusion fusion = s.fusion;
      s = ScannerModel::structured_light(s.name, frustum(defaults, "projector"), baseline, vergence,
                                         s.delta_min);
      s.fusion = fusion;
      s.noise = noise(root["noise"]);
      return s;
    }

    if (root["projector"])
      s.projector = device(root["projector"], "projector", "projector", defaults);
    const YAML::Node cams = root["cameras"];
    if (!cams) fail("no cameras (give a 'cameras' list or the 'structured_light' shorthand)");
    if (!cams.IsSequence()) fail(cams, "cameras must be a list");
    for (std::size_t i = 0; i < cams.size(); ++i) {
      const std::string where = "cameras[" + std::to_string(i) + "]";
      s.cameras.push_back(device(cams[i], where, "camera_" + std::to_string(i), defaults));
    }
    s.noise = noise(root["noise"]);
    std::set<std::string> names;
    for (const Device* d : s.devices()) {
      if (!names.insert(d->name).second) fail("two devices are named '" + d->name + "'");
    }
    return s;
  }

 private:
  std::string file_;
};

}  // namespace

ScannerModel load_scanner_yaml(const std::filesystem::path& path) {
  const std::string file = path.string();
  const Loader loader(file);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) loader.fail("no such sensor file");
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::ParserException& e) {
    loader.fail("line " + std::to_string(e.mark.line + 1) + ", column " +
                std::to_string(e.mark.column + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    loader.fail(e.what());
  }
  ScannerModel s;
  try {
    s = loader.scanner(root, path.stem().string());
  } catch (const YAML::Exception& e) {  // e.g. a key that is a list, not a word (found by fuzzing)
    loader.fail("line " + std::to_string(e.mark.line + 1) + ", column " +
                std::to_string(e.mark.column + 1) + ": " + e.msg);
  }
  if (const std::string why = s.validate(); !why.empty()) loader.fail(why);
  return s;
}

std::vector<std::string> scanner_presets() {
  return {"gocator3520"};
}

ScannerModel scanner_by_name_or_file(const std::string& name_or_path) {
  if (name_or_path == "gocator3520") return ScannerModel::gocator3520();
  std::error_code ec;
  if (std::filesystem::is_regular_file(name_or_path, ec)) return load_scanner_yaml(name_or_path);
  throw Error("unknown sensor '" + name_or_path + "': not a preset (" + join(scanner_presets()) +
              ") and not a file");
}

}  // namespace sightline
