// Cell files (YAML, docs/cell.md): yaml-cpp stays in this translation unit. Every map rejects
// unknown keys, so a typo is an error naming the file, the line and the key.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <initializer_list>
#include <map>

#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/mesh/mesh_io.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/robot/cell.hpp"

namespace sightline {

namespace {

struct Reader {
  std::string file;
  std::filesystem::path dir;

  [[noreturn]] void fail(const YAML::Node& n, const std::string& what) const {
    std::string where;
    if (n.IsDefined() && n.Mark().line >= 0)
      where = " (line " + std::to_string(n.Mark().line + 1) + ")";
    throw Error(with_file(file, what + where));
  }
  double number(const YAML::Node& n, const std::string& what) const {
    try {
      const double v = n.as<double>();
      if (!std::isfinite(v)) fail(n, what + ": not a finite number");
      return v;
    } catch (const YAML::Exception&) {
      fail(n, what + ": expected a number");
    }
  }
  std::string text(const YAML::Node& n, const std::string& what) const {
    if (!n.IsScalar()) fail(n, what + ": expected a string");
    return n.as<std::string>();
  }
  std::vector<double> numbers(const YAML::Node& n, std::size_t count,
                              const std::string& what) const {
    if (!n.IsSequence() || (count > 0 && n.size() != count)) {
      fail(n,
           what + ": expected a list of " + (count ? std::to_string(count) + " " : "") + "numbers");
    }
    std::vector<double> v;
    for (std::size_t i = 0; i < n.size(); ++i) v.push_back(number(n[i], what));
    return v;
  }
  Vec3 vec3(const YAML::Node& n, const std::string& what) const {
    const auto v = numbers(n, 3, what);
    return Vec3(v[0], v[1], v[2]);
  }
  // {position: [x,y,z] m, rpy_deg: [r,p,y] deg}; both optional.
  Iso3 pose(const YAML::Node& n, const std::string& what) const {
    if (!n.IsDefined() || n.IsNull()) return Iso3::Identity();
    if (!n.IsMap()) fail(n, what + ": expected {position: [x, y, z], rpy_deg: [r, p, y]}");
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (k != "position" && k != "rpy_deg") fail(kv.first, what + ": unknown key '" + k + "'");
    }
    const Vec3 p = n["position"] ? vec3(n["position"], what + ".position") : Vec3::Zero();
    Vec3 rpy = n["rpy_deg"] ? vec3(n["rpy_deg"], what + ".rpy_deg") : Vec3::Zero();
    rpy *= deg2rad(1.0);
    return pose_from_xyz_rpy(p, rpy);
  }
  // Every key of the map `n` is one of `keys` (a typo is an error, not a silent default).
  void only_keys(const YAML::Node& n, std::initializer_list<const char*> keys,
                 const std::string& what) const {
    if (!n.IsMap()) return;
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (std::none_of(keys.begin(), keys.end(), [&](const char* key) { return k == key; })) {
        std::string list;
        for (const char* key : keys) list += (list.empty() ? "" : ", ") + std::string(key);
        fail(kv.first, what + ": unknown key '" + k + "' (" + list + ")");
      }
    }
  }
  std::filesystem::path path(const YAML::Node& n, const std::string& what) const {
    std::filesystem::path p = text(n, what);
    if (p.is_relative()) p = dir / p;
    return p.lexically_normal();
  }
};

OpwParameters opw_preset(const std::string& name, bool& found) {
  found = true;
  if (name == "irb6700_235_265") return OpwParameters::irb6700_235_265();
  if (name == "irb4600_60_205") return OpwParameters::irb4600_60_205();
  if (name == "irb2600_12_165") return OpwParameters::irb2600_12_165();
  if (name == "kr16_2") return OpwParameters::kr16_2();
  if (name == "m20ia") return OpwParameters::m20ia();
  found = false;
  return {};
}

// Largest tool0 position difference (m) between the OPW model and the URDF chain over a few
// fixed configurations.
double opw_chain_mismatch(const OpwParameters& p, const RobotModel& m) {
  const Joints qs[] = {{0, 0, 0, 0, 0, 0},
                       {0.1, 0.2, 0.3, 0.4, 0.5, 0.6},
                       {-0.5, 0.4, -0.9, 1.2, -0.7, 2.0},
                       {1.0, -0.3, 0.2, -2.5, 1.1, -1.5}};
  double worst = 0.0;
  for (const Joints& q : qs) {
    const Iso3 a = forward_kinematics(p, q), b = m.tip_pose(q);
    worst = std::max(worst, (a.translation() - b.translation()).norm());
    worst = std::max(worst, (a.linear() - b.linear()).norm());
  }
  return worst;
}

TriangleMesh transformed(TriangleMesh m, const Iso3& t) {
  m.transform(Pose(t));
  return m;
}

// One entry of `robots`: its URDF chain, OPW parameters (checked against the chain), soft limits
// and base pose.
CellRobot read_robot(const Reader& rd, const YAML::Node& r, std::size_t i) {
  const std::string w = "robots[" + std::to_string(i) + "]";
  if (!r.IsMap()) rd.fail(r, w + ": expected a map");
  CellRobot cr;
  cr.name = r["name"] ? rd.text(r["name"], w + ".name") : "robot" + std::to_string(i + 1);
  if (!r["urdf"]) rd.fail(r, w + ": missing 'urdf'");
  cr.urdf = rd.path(r["urdf"], w + ".urdf");
  cr.model = std::make_shared<RobotModel>(RobotModel::load(cr.urdf));
  if (cr.model->dof() != 6)
    rd.fail(r, w + ": the URDF chain has " + std::to_string(cr.model->dof()) + " axes, not 6");
  cr.limits = cr.model->limits();
  for (const auto& kv : r) {
    static const char* kRobotKeys[] = {"name", "urdf",       "opw",
                                       "base", "limits_deg", "acceleration_deg"};
    const std::string k = kv.first.as<std::string>();
    if (std::find(std::begin(kRobotKeys), std::end(kRobotKeys), k) == std::end(kRobotKeys))
      rd.fail(kv.first, w + ": unknown key '" + k + "'");
  }
  // Optional soft limits (the controller's configured stroke limits): [[lower, upper] x 6]
  // degrees, each inside the URDF range (within 1e-5 rad, then clamped to it).
  if (const YAML::Node lim = r["limits_deg"]) {
    if (!lim.IsSequence() || lim.size() != 6)
      rd.fail(lim, w + ".limits_deg: expected 6 [lower, upper] pairs (degrees)");
    for (std::size_t a = 0; a < 6; ++a) {
      const std::string wa = w + ".limits_deg[" + std::to_string(a) + "]";
      const auto v = rd.numbers(lim[a], 2, wa);
      const double lo = deg2rad(v[0]), hi = deg2rad(v[1]);
      if (!(lo <= hi)) rd.fail(lim[a], wa + ": lower above upper");
      // 1e-5 rad of slack: URDF values are rounded (M-20iA J4: 3.490658 for 200 deg).
      if (lo < cr.limits.lower[a] - 1e-5 || hi > cr.limits.upper[a] + 1e-5) {
        rd.fail(lim[a], wa + ": outside the URDF range [" +
                            std::to_string(rad2deg(cr.limits.lower[a])) + ", " +
                            std::to_string(rad2deg(cr.limits.upper[a])) + "] deg");
      }
      cr.limits.lower[a] = std::max(lo, cr.limits.lower[a]);
      cr.limits.upper[a] = std::min(hi, cr.limits.upper[a]);
    }
  }
  // Optional axis accelerations (deg/s^2, > 0); default max_speed / kDefaultRampSeconds.
  if (const YAML::Node acc = r["acceleration_deg"]) {
    const auto v = rd.numbers(acc, 6, w + ".acceleration_deg (deg/s^2, 6 axes)");
    for (std::size_t a = 0; a < 6; ++a) {
      if (!(v[a] > 0)) rd.fail(acc, w + ".acceleration_deg: values must be > 0 deg/s^2");
      cr.max_acceleration[a] = deg2rad(v[a]);
    }
    cr.acceleration_given = true;
  }
  const YAML::Node opw = r["opw"];
  if (!opw) rd.fail(r, w + ": missing 'opw' (a preset name or the parameters)");
  if (opw.IsScalar()) {
    bool found = false;
    cr.opw_preset = opw.as<std::string>();
    cr.opw = opw_preset(cr.opw_preset, found);
    if (!found) {
      rd.fail(opw, w + ".opw: unknown preset '" + cr.opw_preset +
                       "' (irb6700_235_265, irb4600_60_205, irb2600_12_165, kr16_2, m20ia)");
    }
  } else if (opw.IsMap()) {
    OpwParameters& p = cr.opw;
    const std::pair<const char*, double*> fields[] = {{"a1", &p.a1}, {"a2", &p.a2}, {"b", &p.b},
                                                      {"c1", &p.c1}, {"c2", &p.c2}, {"c3", &p.c3},
                                                      {"c4", &p.c4}};
    for (const auto& [key, dst] : fields) {
      if (!opw[key]) rd.fail(opw, w + ".opw: missing '" + key + "'");
      *dst = rd.number(opw[key], w + ".opw." + key);
    }
    if (opw["offsets_deg"]) {
      const auto v = rd.numbers(opw["offsets_deg"], 6, w + ".opw.offsets_deg");
      for (int k = 0; k < 6; ++k) p.offsets[k] = deg2rad(v[k]);
    }
    if (opw["signs"]) {
      const auto v = rd.numbers(opw["signs"], 6, w + ".opw.signs");
      for (int k = 0; k < 6; ++k) p.signs[k] = v[k] < 0 ? -1 : 1;
    }
  } else {
    rd.fail(opw, w + ".opw: expected a preset name or a map");
  }
  if (auto e = cr.opw.validate(); !e.empty()) rd.fail(opw, w + ".opw: " + e);
  if (const double d = opw_chain_mismatch(cr.opw, *cr.model); d > 1e-6) {
    rd.fail(opw, w + ".opw: the OPW model disagrees with the URDF chain by " + std::to_string(d) +
                     " m at tool0");
  }
  cr.world_T_base = rd.pose(r["base"], w + ".base");
  return cr;
}

using RobotRef = std::function<int(const YAML::Node&, const std::string&)>;

void read_scanner(const Reader& rd, const YAML::Node& root, const RobotRef& robot_ref, Cell& cell) {
  const YAML::Node sc = root["scanner"];
  if (!sc || !sc.IsMap()) rd.fail(root, "missing 'scanner' (robot, T_tool0_scanner, box)");
  rd.only_keys(sc, {"robot", "T_tool0_scanner", "box"}, "scanner");
  if (!sc["robot"]) rd.fail(sc, "scanner: missing 'robot'");
  cell.scanner.robot = robot_ref(sc["robot"], "scanner.robot");
  cell.scanner.tool0_T_scanner = rd.pose(sc["T_tool0_scanner"], "scanner.T_tool0_scanner");
  if (const YAML::Node box = sc["box"]) {
    rd.only_keys(box, {"size", "pose"}, "scanner.box");
    if (box["size"]) cell.scanner.box_size = rd.vec3(box["size"], "scanner.box.size");
    cell.scanner.tool0_T_box =
        box["pose"] ? rd.pose(box["pose"], "scanner.box.pose")
                    : pose_from_xyz_rpy(Vec3(0, 0, 0.5 * cell.scanner.box_size.z()), Vec3::Zero());
  } else {
    cell.scanner.tool0_T_box =
        pose_from_xyz_rpy(Vec3(0, 0, 0.5 * cell.scanner.box_size.z()), Vec3::Zero());
  }
}

void read_part_mount(const Reader& rd, const YAML::Node& root, const RobotRef& robot_ref,
                     Cell& cell) {
  const YAML::Node pt = root["part"];
  if (!pt || !pt.IsMap()) rd.fail(root, "missing 'part' (robot, table or turntable)");
  rd.only_keys(pt, {"robot", "T_tool0_part", "table", "turntable"}, "part");
  const int kinds = (pt["robot"] ? 1 : 0) + (pt["table"] ? 1 : 0) + (pt["turntable"] ? 1 : 0);
  if (kinds != 1) rd.fail(pt, "part: give exactly one of 'robot', 'table', 'turntable'");
  if (pt["robot"]) {
    cell.part.mount = PartMount::kRobot;
    cell.part.robot = robot_ref(pt["robot"], "part.robot");
    cell.part.tool0_T_part = rd.pose(pt["T_tool0_part"], "part.T_tool0_part");
  } else if (pt["table"]) {
    cell.part.mount = PartMount::kTable;
    cell.part.world_T_part = rd.pose(pt["table"], "part.table");
  } else {
    cell.part.mount = PartMount::kTurntable;
    const YAML::Node t = pt["turntable"];
    rd.only_keys(t,
                 {"pose", "limits_deg", "speed_deg", "acceleration_deg", "T_table_part", "radius",
                  "thickness"},
                 "part.turntable");
    Turntable& tt = cell.part.turntable;
    tt.world_T_axis = rd.pose(t["pose"], "part.turntable.pose");
    if (t["limits_deg"]) {
      const auto v = rd.numbers(t["limits_deg"], 2, "part.turntable.limits_deg");
      tt.lower = deg2rad(v[0]);
      tt.upper = deg2rad(v[1]);
    }
    if (t["speed_deg"])
      tt.max_speed = deg2rad(rd.number(t["speed_deg"], "part.turntable.speed_deg"));
    if (t["acceleration_deg"]) {
      tt.max_acceleration =
          deg2rad(rd.number(t["acceleration_deg"], "part.turntable.acceleration_deg"));
      if (!(tt.max_acceleration > 0))
        rd.fail(t["acceleration_deg"], "part.turntable.acceleration_deg: must be > 0 deg/s^2");
    }
    tt.table_T_part = rd.pose(t["T_table_part"], "part.turntable.T_table_part");
    if (t["radius"]) tt.radius = rd.number(t["radius"], "part.turntable.radius");
    if (t["thickness"]) tt.thickness = rd.number(t["thickness"], "part.turntable.thickness");
  }
}

void read_obstacles(const Reader& rd, const YAML::Node& ob, Cell& cell) {
  if (!ob.IsMap()) rd.fail(ob, "obstacles: expected a map (floor, boxes, meshes)");
  rd.only_keys(ob, {"floor", "boxes", "meshes"}, "obstacles");
  if (const YAML::Node f = ob["floor"]; f && !(f.IsScalar() && !f.as<bool>(true))) {
    rd.only_keys(f, {"z", "size", "thickness"}, "obstacles.floor");
    const double z = f["z"] ? rd.number(f["z"], "obstacles.floor.z") : 0.0;
    const double side = f["size"] ? rd.number(f["size"], "obstacles.floor.size") : 20.0;
    const double th =
        f["thickness"] ? rd.number(f["thickness"], "obstacles.floor.thickness") : 0.05;
    if (!(side > 0 && th > 0)) rd.fail(f, "obstacles.floor: size and thickness must be > 0");
    Obstacle o;
    o.name = "floor";
    o.floor = true;
    o.box = true;
    o.box_size = Vec3(side, side, th);
    o.world_T_box = pose_from_xyz_rpy(Vec3(0, 0, z - 0.5 * th), Vec3::Zero());
    o.mesh = transformed(shapes::box(o.box_size), o.world_T_box);
    cell.obstacles.push_back(std::move(o));
  }
  if (const YAML::Node boxes = ob["boxes"]) {
    for (std::size_t i = 0; i < boxes.size(); ++i) {
      const std::string w = "obstacles.boxes[" + std::to_string(i) + "]";
      rd.only_keys(boxes[i], {"name", "size", "pose"}, w);
      Obstacle o;
      o.name =
          boxes[i]["name"] ? rd.text(boxes[i]["name"], w + ".name") : "box" + std::to_string(i + 1);
      if (!boxes[i]["size"]) rd.fail(boxes[i], w + ": missing 'size'");
      const Vec3 size = rd.vec3(boxes[i]["size"], w + ".size");
      if (!(size.array() > 0).all()) rd.fail(boxes[i], w + ".size: sides must be > 0");
      o.box = true;
      o.box_size = size;
      o.world_T_box = rd.pose(boxes[i]["pose"], w + ".pose");
      o.mesh = transformed(shapes::box(size), o.world_T_box);
      cell.obstacles.push_back(std::move(o));
    }
  }
  if (const YAML::Node meshes = ob["meshes"]) {
    for (std::size_t i = 0; i < meshes.size(); ++i) {
      const std::string w = "obstacles.meshes[" + std::to_string(i) + "]";
      rd.only_keys(meshes[i], {"name", "file", "units", "pose"}, w);
      Obstacle o;
      o.name = meshes[i]["name"] ? rd.text(meshes[i]["name"], w + ".name")
                                 : "mesh" + std::to_string(i + 1);
      if (!meshes[i]["file"]) rd.fail(meshes[i], w + ": missing 'file'");
      MeshLoadOptions lo;
      lo.units = InputUnits::kMetre;
      if (meshes[i]["units"]) {
        const std::string u = rd.text(meshes[i]["units"], w + ".units");
        if (u == "mm") {
          lo.units = InputUnits::kMillimetre;
        } else if (u != "m") {
          rd.fail(meshes[i]["units"], w + ".units: 'm' or 'mm'");
        }
      }
      o.mesh = transformed(load_mesh(rd.path(meshes[i]["file"], w + ".file"), lo).mesh,
                           rd.pose(meshes[i]["pose"], w + ".pose"));
      cell.obstacles.push_back(std::move(o));
    }
  }
}

void read_sampling(const Reader& rd, const YAML::Node& root, Cell& cell) {
  if (const YAML::Node s = root["sampling"]) {
    rd.only_keys(s, {"center", "size", "rpy_deg", "range_deg"}, "sampling");
    if (s["center"]) cell.sampling.center = rd.vec3(s["center"], "sampling.center");
    if (s["size"]) cell.sampling.size = rd.vec3(s["size"], "sampling.size");
    if (s["rpy_deg"]) cell.sampling.rpy = rd.vec3(s["rpy_deg"], "sampling.rpy_deg") * deg2rad(1.0);
    if (s["range_deg"])
      cell.sampling.range = rd.vec3(s["range_deg"], "sampling.range_deg") * deg2rad(1.0);
  } else if (cell.part.mount == PartMount::kRobot) {
    rd.fail(root, "missing 'sampling' (the part arm's flange box)");
  }
}

void read_controller(const Reader& rd, const YAML::Node& root, Cell& cell) {
  if (const YAML::Node c = root["controller"]) {
    const std::string f = rd.text(c, "controller");
    if (!io::parse_controller_family(f, cell.controller))
      rd.fail(c, "controller: unknown family '" + f + "' (abb, kuka, fanuc)");
  }
  if (const YAML::Node t = root["capture_trigger"]) {
    if (!t.IsMap())
      rd.fail(t, "capture_trigger: expected a map (output, pulse_s, settle_s, wait_s, done_input)");
    io::CaptureTrigger& tr = cell.trigger;
    for (const auto& kv : t) {
      const std::string k = kv.first.as<std::string>();
      const std::string w = "capture_trigger." + k;
      const auto integer = [&](const YAML::Node& n) {
        const double v = rd.number(n, w);
        if (v != std::floor(v) || std::abs(v) > 1e6) rd.fail(n, w + ": expected an integer");
        return static_cast<int>(v);
      };
      if (k == "output") {
        tr.output = integer(kv.second);
      } else if (k == "done_input") {
        tr.done_input = integer(kv.second);
      } else if (k == "pulse_s") {
        tr.pulse = rd.number(kv.second, w);
      } else if (k == "settle_s") {
        tr.settle = rd.number(kv.second, w);
      } else if (k == "wait_s") {
        tr.wait = rd.number(kv.second, w);
      } else {
        rd.fail(kv.first, "capture_trigger: unknown key '" + k +
                              "' (output, pulse_s, settle_s, wait_s, done_input)");
      }
    }
    if (auto e = tr.validate(); !e.empty()) rd.fail(t, e);
  }
  if (const YAML::Node m = root["motion"]) {
    if (!m.IsMap())
      rd.fail(m, "motion: expected a map (speed_percent, acceleration_percent, blend)");
    rd.only_keys(m, {"speed_percent", "acceleration_percent", "blend"}, "motion");
    CellMotion& mo = cell.motion;
    if (m["speed_percent"])
      mo.speed_fraction = rd.number(m["speed_percent"], "motion.speed_percent") / 100;
    if (m["acceleration_percent"]) {
      mo.acceleration_fraction =
          rd.number(m["acceleration_percent"], "motion.acceleration_percent") / 100;
    }
    if (m["blend"]) {
      try {
        mo.blend = m["blend"].as<bool>();
      } catch (const YAML::Exception&) {
        rd.fail(m["blend"], "motion.blend: expected true or false");
      }
    }
    if (auto e = mo.validate(); !e.empty()) rd.fail(m, e);
  }
}

}  // namespace

namespace {
Cell read_cell(const std::filesystem::path& path, const TriangleMesh& part_mesh);
}  // namespace

Cell load_cell(const std::filesystem::path& path, const TriangleMesh& part_mesh) {
  try {
    return read_cell(path, part_mesh);
  } catch (const YAML::Exception& e) {  // e.g. a key that is a list, not a word (found by fuzzing)
    throw Error(with_file(path.string(),
                          "YAML error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg));
  }
}

namespace {

Cell read_cell(const std::filesystem::path& path, const TriangleMesh& part_mesh) {
  const Reader rd{path.string(), path.parent_path()};
  YAML::Node root;
  try {
    if (!std::filesystem::is_regular_file(path))
      throw Error(with_file(path.string(), "no such cell file"));
    root = YAML::LoadFile(path.string());
  } catch (const YAML::Exception& e) {
    throw Error(with_file(path.string(),
                          "YAML error at line " + std::to_string(e.mark.line + 1) + ": " + e.msg));
  }
  if (!root.IsMap()) throw Error(with_file(path.string(), "expected a map at the top level"));
  for (const auto& kv : root) {
    static const char* kKeys[] = {
        "name",     "robots",     "scanner",         "part",  "home", "obstacles",
        "sampling", "controller", "capture_trigger", "motion"};
    const std::string k = kv.first.as<std::string>();
    if (std::find(std::begin(kKeys), std::end(kKeys), k) == std::end(kKeys)) {
      rd.fail(kv.first, "unknown key '" + k + "'");
    }
  }

  Cell cell;
  cell.source = path;
  cell.name = root["name"] ? rd.text(root["name"], "name") : path.stem().string();
  cell.part_mesh = part_mesh;

  // Robots.
  const YAML::Node robots = root["robots"];
  if (!robots || !robots.IsSequence() || robots.size() == 0)
    rd.fail(root, "'robots' must be a non-empty list");
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < robots.size(); ++i) {
    const std::string w = "robots[" + std::to_string(i) + "]";
    CellRobot cr = read_robot(rd, robots[i], i);
    if (index.count(cr.name)) rd.fail(robots[i], w + ": duplicate robot name '" + cr.name + "'");
    index[cr.name] = static_cast<int>(i);
    cell.robots.push_back(std::move(cr));
  }
  const RobotRef robot_ref = [&](const YAML::Node& n, const std::string& w) {
    const std::string name = rd.text(n, w);
    const auto it = index.find(name);
    if (it == index.end()) rd.fail(n, w + ": no robot named '" + name + "'");
    return it->second;
  };

  read_scanner(rd, root, robot_ref, cell);
  read_part_mount(rd, root, robot_ref, cell);
  // Home (degrees), default all zero.
  cell.home.assign(static_cast<std::size_t>(cell.num_axes()), 0.0);
  if (root["home"]) {
    const auto v = rd.numbers(root["home"], cell.home.size(), "home (degrees, all axes)");
    for (std::size_t k = 0; k < v.size(); ++k) cell.home[k] = deg2rad(v[k]);
  }

  if (const YAML::Node ob = root["obstacles"]) read_obstacles(rd, ob, cell);
  read_sampling(rd, root, cell);
  read_controller(rd, root, cell);
  if (auto e = cell.validate(); !e.empty()) throw Error(with_file(path.string(), e));
  return cell;
}

}  // namespace

std::vector<std::string> bundled_cells(const std::filesystem::path& data_dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : std::filesystem::directory_iterator(data_dir / "cells", ec)) {
    if (e.path().extension() == ".yaml") out.push_back(e.path().stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

Cell cell_by_name_or_file(const std::string& name_or_path, const std::filesystem::path& data_dir,
                          const TriangleMesh& part_mesh) {
  const std::filesystem::path bundled = data_dir / "cells" / (name_or_path + ".yaml");
  const bool looks_like_name = name_or_path.find('/') == std::string::npos &&
                               std::filesystem::path(name_or_path).extension() != ".yaml";
  if (looks_like_name) {
    if (std::filesystem::is_regular_file(bundled)) return load_cell(bundled, part_mesh);
    std::string names;
    for (const auto& n : bundled_cells(data_dir)) names += (names.empty() ? "" : ", ") + n;
    throw Error(with_file(name_or_path, "no such cell (bundled in " +
                                            (data_dir / "cells").string() + ": " +
                                            (names.empty() ? "none" : names) + ")"));
  }
  return load_cell(name_or_path, part_mesh);
}

}  // namespace sightline
