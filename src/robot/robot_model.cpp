// URDF -> RobotModel (urdfdom stays in this file).
#include "sightline/robot/robot_model.hpp"

#include <console_bridge/console.h>

#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include "sightline/core/error.hpp"
#include "sightline/mesh/mesh_io.hpp"
#include "sightline/mesh/shapes.hpp"

namespace sightline {
namespace {

Iso3 to_iso(const urdf::Pose& p) {
  Iso3 t = Iso3::Identity();
  t.translation() = Vec3(p.position.x, p.position.y, p.position.z);
  Quat q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  if (q.norm() > 0) t.linear() = q.normalized().toRotationMatrix();
  return t;
}

// Closed cylinder along z, centred at the origin (the URDF convention).
TriangleMesh cylinder_mesh(double radius, double length, int segments = 24) {
  TriangleMesh m;
  const double h = 0.5 * length;
  m.vertices.emplace_back(0, 0, -h);
  m.vertices.emplace_back(0, 0, h);
  for (int i = 0; i < segments; ++i) {
    const double a = 2.0 * std::numbers::pi * i / segments;
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), -h);
    m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), h);
  }
  for (int i = 0; i < segments; ++i) {
    const auto j = static_cast<std::uint32_t>((i + 1) % segments);
    const auto b0 = static_cast<std::uint32_t>(2 + 2 * i), t0 = b0 + 1;
    const auto b1 = 2 + 2 * j, t1 = b1 + 1;
    m.triangles.push_back({0, b1, b0});
    m.triangles.push_back({1, t0, t1});
    m.triangles.push_back({b0, b1, t1});
    m.triangles.push_back({b0, t1, t0});
  }
  return m;
}

CollisionShape make_shape(const urdf::Collision& c, const std::filesystem::path& directory,
                          const std::string& source, const std::string& link) {
  CollisionShape s;
  s.link_T_shape = to_iso(c.origin);
  if (!c.geometry)
    throw Error(with_file(source, "link '" + link + "': collision without geometry"));
  switch (c.geometry->type) {
    case urdf::Geometry::MESH: {
      const auto& g = static_cast<const urdf::Mesh&>(*c.geometry);
      std::string name = g.filename;
      if (name.rfind("file://", 0) == 0) name = name.substr(7);
      if (name.rfind("package://", 0) == 0) {
        throw Error(with_file(source, "link '" + link + "': mesh '" + g.filename +
                                          "' uses package://; give a path relative to the URDF"));
      }
      std::filesystem::path file = name;
      if (file.is_relative()) file = directory / file;
      if (!std::filesystem::is_regular_file(file)) {
        throw Error(with_file(
            file.string(), "collision mesh of link '" + link + "' (in " + source + ") not found"));
      }
      MeshLoadOptions options;
      options.units = InputUnits::kMetre;
      s.kind = CollisionShape::Kind::kMesh;
      s.mesh = load_mesh(file, options).mesh;
      s.size = Vec3(g.scale.x, g.scale.y, g.scale.z);
      for (Vec3& v : s.mesh.vertices) v = v.cwiseProduct(s.size);
      if (s.size.prod() < 0) {
        for (auto& t : s.mesh.triangles) std::swap(t[1], t[2]);
      }
      s.file = file;
      break;
    }
    case urdf::Geometry::BOX: {
      const auto& g = static_cast<const urdf::Box&>(*c.geometry);
      s.kind = CollisionShape::Kind::kBox;
      s.size = Vec3(g.dim.x, g.dim.y, g.dim.z);
      s.mesh = shapes::box(s.size);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& g = static_cast<const urdf::Cylinder&>(*c.geometry);
      s.kind = CollisionShape::Kind::kCylinder;
      s.size = Vec3(g.radius, g.radius, g.length);
      s.mesh = cylinder_mesh(g.radius, g.length);
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& g = static_cast<const urdf::Sphere&>(*c.geometry);
      s.kind = CollisionShape::Kind::kSphere;
      s.size = Vec3::Constant(g.radius);
      s.mesh = shapes::sphere(g.radius, 2);
      break;
    }
  }
  return s;
}

}  // namespace

Iso3 joint_motion(RobotLink::JointType type, const Vec3& axis, double value) {
  Iso3 t = Iso3::Identity();
  if (type == RobotLink::JointType::kRevolute) {
    t.linear() = Eigen::AngleAxisd(value, axis).toRotationMatrix();
  } else if (type == RobotLink::JointType::kPrismatic) {
    t.translation() = value * axis;
  }
  return t;
}

RobotModel RobotModel::load(const std::filesystem::path& urdf, const std::string& base,
                            const std::string& tip) {
  std::ifstream in(urdf, std::ios::binary);
  if (!in) throw Error(with_file(urdf.string(), "cannot open the URDF file"));
  std::stringstream ss;
  ss << in.rdbuf();
  return from_string(ss.str(), urdf.parent_path(), urdf.string(), base, tip);
}

RobotModel RobotModel::from_string(const std::string& xml, const std::filesystem::path& directory,
                                   const std::string& source, const std::string& base,
                                   const std::string& tip) {
  // urdfdom reports parse errors through console_bridge; the library does not print, and the
  // failure is reported below as an Error.
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_NONE);
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) throw Error(with_file(source, "not a valid URDF (urdfdom could not parse it)"));
  const urdf::LinkConstSharedPtr base_link = model->getLink(base);
  const urdf::LinkConstSharedPtr tip_link = model->getLink(tip);
  if (!base_link) throw Error(with_file(source, "no link named '" + base + "'"));
  if (!tip_link) throw Error(with_file(source, "no link named '" + tip + "'"));

  // The joints on the path base..tip, found from the tip upwards.
  std::vector<urdf::JointConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr l = tip_link; l->name != base;) {
    const urdf::JointConstSharedPtr j = l->parent_joint;
    if (!j)
      throw Error(with_file(source, "link '" + tip + "' does not descend from '" + base + "'"));
    path.push_back(j);
    l = model->getLink(j->parent_link_name);
    if (!l) throw Error(with_file(source, "joint '" + j->name + "' has no parent link"));
  }
  std::reverse(path.begin(), path.end());

  RobotModel m;
  m.name_ = model->getName();
  std::map<std::string, int> actuated;  // joint name -> index
  for (const auto& j : path) {
    if (j->type == urdf::Joint::FIXED) continue;
    if (j->type != urdf::Joint::REVOLUTE && j->type != urdf::Joint::CONTINUOUS &&
        j->type != urdf::Joint::PRISMATIC) {
      throw Error(with_file(
          source, "joint '" + j->name + "' on the chain is not revolute, prismatic or fixed"));
    }
    if (j->mimic) throw Error(with_file(source, "joint '" + j->name + "' on the chain is a mimic"));
    actuated[j->name] = static_cast<int>(m.joint_names_.size());
    m.joint_names_.push_back(j->name);
    double lo = -2.0 * std::numbers::pi, hi = 2.0 * std::numbers::pi, v = 1.0;
    if (j->limits) {
      if (j->type != urdf::Joint::CONTINUOUS) {
        lo = j->limits->lower;
        hi = j->limits->upper;
      }
      if (j->limits->velocity > 0) v = j->limits->velocity;
    }
    m.lower_.push_back(lo);
    m.upper_.push_back(hi);
    m.speed_.push_back(v);
  }

  // Walk the subtree of base depth-first: movable joints start a new link, fixed joints fold.
  struct Item {
    urdf::LinkConstSharedPtr link;
    int kept;          // index of the kept link it belongs to
    Iso3 kept_T_link;  // fixed offset of this URDF link in the kept link's frame
  };
  RobotLink root;
  root.name = base;
  m.links_.push_back(root);
  std::vector<Item> stack{{base_link, 0, Iso3::Identity()}};
  bool tip_found = false;
  while (!stack.empty()) {
    const Item it = stack.back();
    stack.pop_back();
    for (const auto& c : it.link->collision_array) {
      if (!c) continue;
      CollisionShape s = make_shape(*c, directory, source, it.link->name);
      s.link_T_shape = it.kept_T_link * s.link_T_shape;
      m.links_[it.kept].shapes.push_back(std::move(s));
    }
    if (it.link->name == tip) {
      tip_found = true;
      m.tip_link_ = it.kept;
      m.tip_offset_ = it.kept_T_link;
    }
    // Children in reverse so that the first child is processed first (stable order).
    for (auto ji = it.link->child_joints.rbegin(); ji != it.link->child_joints.rend(); ++ji) {
      const urdf::JointConstSharedPtr& j = *ji;
      const urdf::LinkConstSharedPtr child = model->getLink(j->child_link_name);
      if (!child) throw Error(with_file(source, "joint '" + j->name + "' has no child link"));
      const Iso3 origin = it.kept_T_link * to_iso(j->parent_to_joint_origin_transform);
      if (j->type == urdf::Joint::FIXED) {
        stack.push_back({child, it.kept, origin});
        continue;
      }
      RobotLink l;
      l.name = child->name;
      l.joint = j->name;
      l.parent = it.kept;
      l.parent_T_joint = origin;
      l.axis = Vec3(j->axis.x, j->axis.y, j->axis.z);
      if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
        l.type = RobotLink::JointType::kRevolute;
      } else if (j->type == urdf::Joint::PRISMATIC) {
        l.type = RobotLink::JointType::kPrismatic;
      } else {
        throw Error(
            with_file(source, "joint '" + j->name + "' is neither revolute, prismatic nor fixed"));
      }
      if (l.axis.norm() < 1e-12)
        throw Error(with_file(source, "joint '" + j->name + "' has a zero axis"));
      l.axis.normalize();
      if (const auto a = actuated.find(j->name); a != actuated.end()) {
        l.actuated = a->second;
      } else if (j->mimic) {
        const auto t = actuated.find(j->mimic->joint_name);
        if (t == actuated.end()) {
          throw Error(with_file(source, "mimic joint '" + j->name + "' follows '" +
                                            j->mimic->joint_name + "', which is not on the chain"));
        }
        l.actuated = t->second;
        l.mimic = true;
        l.multiplier = j->mimic->multiplier;
        l.offset = j->mimic->offset;
      } else {
        throw Error(with_file(source, "joint '" + j->name + "' is off the chain " + base + ".." +
                                          tip + " and is not a mimic joint"));
      }
      m.links_.push_back(std::move(l));
      stack.push_back({child, static_cast<int>(m.links_.size()) - 1, Iso3::Identity()});
    }
  }
  if (!tip_found)
    throw Error(with_file(source, "link '" + tip + "' not found under '" + base + "'"));
  return m;
}

int RobotModel::link_index(const std::string& name) const {
  for (std::size_t i = 0; i < links_.size(); ++i) {
    if (links_[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

JointLimits RobotModel::limits() const {
  if (dof() != 6)
    throw Error(name_ + ": JointLimits needs 6 axes, the chain has " + std::to_string(dof()));
  JointLimits l;
  for (int i = 0; i < 6; ++i) {
    l.lower[i] = lower_[i];
    l.upper[i] = upper_[i];
    l.max_speed[i] = speed_[i];
  }
  return l;
}

void RobotModel::link_poses(const double* q, std::vector<Iso3>& out) const {
  out.resize(links_.size());
  out[0] = Iso3::Identity();
  for (std::size_t i = 1; i < links_.size(); ++i) {
    const RobotLink& l = links_[i];
    const double v = l.multiplier * q[l.actuated] + l.offset;
    out[i] = out[l.parent] * l.parent_T_joint * joint_motion(l.type, l.axis, v);
  }
}

Iso3 RobotModel::tip_pose(const double* q) const {
  std::vector<Iso3> poses;
  link_poses(q, poses);
  return poses[tip_link_] * tip_offset_;
}

}  // namespace sightline
