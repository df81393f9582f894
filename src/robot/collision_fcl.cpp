// The one translation unit that uses FCL: geometry of the cell, allowed-collision matrix,
// broad phase (dynamic AABB trees, one per group of bodies that move together) and narrow phase.
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>

#include <cstdint>

#include "sightline/core/error.hpp"
#include "sightline/core/random.hpp"
#include "sightline/robot/collision.hpp"

namespace sightline {

namespace {

using Bvh = fcl::BVHModel<fcl::OBBRSSd>;

std::shared_ptr<fcl::CollisionGeometryd> make_bvh(const TriangleMesh& mesh) {
  auto m = std::make_shared<Bvh>();
  std::vector<fcl::Vector3d> pts(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> tris;
  tris.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) tris.emplace_back(t[0], t[1], t[2]);
  m->beginModel(static_cast<int>(tris.size()), static_cast<int>(pts.size()));
  m->addSubModel(pts, tris);
  m->endModel();
  m->computeLocalAABB();
  return m;
}

Iso3 rot_z(double a) {
  Iso3 t = Iso3::Identity();
  t.linear() = Eigen::AngleAxisd(a, Vec3::UnitZ()).toRotationMatrix();
  return t;
}

}  // namespace

struct CollisionWorld::Impl {
  std::vector<std::shared_ptr<fcl::CollisionGeometryd>> geometry;  // per body
  std::vector<Iso3> offset;  // body geometry frame in its carrier frame (see pose_bodies)
  std::vector<int> group;    // 0 static, 1 + r robot r, 1 + n the turntable
  int groups = 1;
  std::vector<std::vector<int>> robot_link_body;  // [robot][link] -> body or -1
  int scanner_body = -1, part_body = -1, table_body = -1;
};

std::string CollisionWorldOptions::validate() const {
  if (acm_random_configurations < 0) return "acm_random_configurations must be >= 0";
  return {};
}

struct CollisionChecker::State {
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;                   // per body
  std::vector<std::unique_ptr<fcl::DynamicAABBTreeCollisionManagerd>> managers;  // per group
  std::vector<std::vector<int>> members;                                         // per group
  std::vector<Iso3> link_poses;
};

namespace {

struct CallbackData {
  const CollisionWorld* world = nullptr;
  fcl::CollisionRequestd request;
  bool found = false;
  CollisionPair hit;
};

bool narrow(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, CallbackData& d) {
  const int a = static_cast<int>(reinterpret_cast<std::intptr_t>(o1->getUserData()));
  const int b = static_cast<int>(reinterpret_cast<std::intptr_t>(o2->getUserData()));
  if (a == b || d.world->allowed(a, b)) return false;
  fcl::CollisionResultd result;
  fcl::collide(o1, o2, d.request, result);
  if (result.isCollision()) {
    d.found = true;
    d.hit = {std::min(a, b), std::max(a, b)};
    return true;
  }
  return false;
}

bool broad_callback(fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
  auto& d = *static_cast<CallbackData*>(data);
  if (d.found) return true;
  return narrow(o1, o2, d);
}

}  // namespace

// -------------------------------------------------------------------------------------------
// Checker.

CollisionChecker::CollisionChecker(const CollisionWorld& world)
    : world_(&world), state_(std::make_unique<State>()) {
  const auto& impl = world.impl();
  State& s = *state_;
  s.members.resize(static_cast<std::size_t>(impl.groups));
  for (std::size_t b = 0; b < impl.geometry.size(); ++b) {
    auto o = std::make_unique<fcl::CollisionObjectd>(impl.geometry[b]);
    o->setUserData(reinterpret_cast<void*>(static_cast<std::intptr_t>(b)));
    if (impl.group[b] == 0) {
      o->setTransform(impl.offset[b]);
      o->computeAABB();
    }
    s.members[static_cast<std::size_t>(impl.group[b])].push_back(static_cast<int>(b));
    s.objects.push_back(std::move(o));
  }
  for (int g = 0; g < impl.groups; ++g) {
    auto m = std::make_unique<fcl::DynamicAABBTreeCollisionManagerd>();
    for (int b : s.members[static_cast<std::size_t>(g)])
      m->registerObject(s.objects[static_cast<std::size_t>(b)].get());
    m->setup();
    s.managers.push_back(std::move(m));
  }
}

CollisionChecker::~CollisionChecker() = default;
CollisionChecker::CollisionChecker(CollisionChecker&&) noexcept = default;
CollisionChecker& CollisionChecker::operator=(CollisionChecker&&) noexcept = default;

namespace {

// Poses robot r's bodies for joints q; updates its broad-phase tree.
void pose_robot(const CollisionWorld& w, CollisionChecker::State& s, int r, const Joints& q) {
  const auto& impl = w.impl();
  const Cell& cell = w.cell();
  const CellRobot& robot = cell.robots[static_cast<std::size_t>(r)];
  robot.model->link_poses(q.data(), s.link_poses);
  const auto& lb = impl.robot_link_body[static_cast<std::size_t>(r)];
  for (std::size_t l = 0; l < lb.size(); ++l) {
    if (lb[l] < 0) continue;
    auto& o = *s.objects[static_cast<std::size_t>(lb[l])];
    o.setTransform(robot.world_T_base * s.link_poses[l]);
    o.computeAABB();
  }
  const Iso3 world_T_tool0 = robot.world_T_base *
                             s.link_poses[static_cast<std::size_t>(robot.model->tip_link())] *
                             robot.model->tip_link_T_tip();
  auto carried = [&](int body) {
    auto& o = *s.objects[static_cast<std::size_t>(body)];
    o.setTransform(world_T_tool0 * impl.offset[static_cast<std::size_t>(body)]);
    o.computeAABB();
  };
  if (cell.scanner.robot == r && impl.scanner_body >= 0) carried(impl.scanner_body);
  if (cell.part.mount == PartMount::kRobot && cell.part.robot == r && impl.part_body >= 0) {
    carried(impl.part_body);
  }
  s.managers[static_cast<std::size_t>(1 + r)]->update();
}

void pose_turntable(const CollisionWorld& w, CollisionChecker::State& s, double angle) {
  const auto& impl = w.impl();
  const Iso3 world_T_table = w.cell().part.turntable.world_T_axis * rot_z(angle);
  for (int b : {impl.part_body, impl.table_body}) {
    if (b < 0) continue;
    auto& o = *s.objects[static_cast<std::size_t>(b)];
    o.setTransform(world_T_table * impl.offset[static_cast<std::size_t>(b)]);
    o.computeAABB();
  }
  s.managers.back()->update();
}

bool check_groups(const CollisionWorld& w, CollisionChecker::State& s, int g, int h,
                  CollisionPair* hit) {
  if (s.members[static_cast<std::size_t>(g)].empty() ||
      s.members[static_cast<std::size_t>(h)].empty())
    return false;
  CallbackData d;
  d.world = &w;
  if (g == h) {
    s.managers[static_cast<std::size_t>(g)]->collide(&d, broad_callback);
  } else {
    s.managers[static_cast<std::size_t>(g)]->collide(s.managers[static_cast<std::size_t>(h)].get(),
                                                     &d, broad_callback);
  }
  if (d.found && hit) *hit = d.hit;
  return d.found;
}

}  // namespace

bool CollisionChecker::robot_in_collision(int robot, const Joints& q, CollisionPair* hit) {
  pose_robot(*world_, *state_, robot, q);
  const int g = 1 + robot;
  return check_groups(*world_, *state_, g, g, hit) || check_groups(*world_, *state_, g, 0, hit);
}

void CollisionChecker::set_robot(int robot, const Joints& q) {
  pose_robot(*world_, *state_, robot, q);
}

bool CollisionChecker::turntable_in_collision(double angle, CollisionPair* hit) {
  const int g = world_->impl().groups - 1;
  if (world_->cell().part.mount != PartMount::kTurntable) return false;
  pose_turntable(*world_, *state_, angle);
  return check_groups(*world_, *state_, g, g, hit) || check_groups(*world_, *state_, g, 0, hit);
}

bool CollisionChecker::robot_vs_others(int robot, CollisionPair* hit) {
  const int g = 1 + robot;
  for (int h = 1; h < world_->impl().groups; ++h) {
    if (h != g && check_groups(*world_, *state_, g, h, hit)) return true;
  }
  return false;
}

bool CollisionChecker::in_collision(const CellConfiguration& q, CollisionPair* hit) {
  const Cell& cell = world_->cell();
  if (static_cast<int>(q.size()) != cell.num_axes()) {
    throw Error("in_collision: configuration has " + std::to_string(q.size()) + " axes, the cell " +
                std::to_string(cell.num_axes()));
  }
  const int n = static_cast<int>(cell.robots.size());
  for (int r = 0; r < n; ++r) {
    if (robot_in_collision(r, cell.robot_joints(q, r), hit)) return true;
  }
  if (cell.turntable_axis() >= 0 &&
      turntable_in_collision(q[static_cast<std::size_t>(cell.turntable_axis())], hit)) {
    return true;
  }
  for (int g = 1; g < world_->impl().groups; ++g) {
    for (int h = g + 1; h < world_->impl().groups; ++h) {
      if (check_groups(*world_, *state_, g, h, hit)) return true;
    }
  }
  return false;
}

bool CollisionChecker::in_collision_exhaustive(const CellConfiguration& q, CollisionPair* hit) {
  const Cell& cell = world_->cell();
  if (static_cast<int>(q.size()) != cell.num_axes())
    throw Error("in_collision_exhaustive: wrong number of axes");
  for (int r = 0; r < static_cast<int>(cell.robots.size()); ++r)
    pose_robot(*world_, *state_, r, cell.robot_joints(q, r));
  if (cell.turntable_axis() >= 0)
    pose_turntable(*world_, *state_, q[static_cast<std::size_t>(cell.turntable_axis())]);
  const auto& group = world_->impl().group;
  CallbackData d;
  d.world = world_;
  const int nb = static_cast<int>(state_->objects.size());
  for (int a = 0; a < nb; ++a) {
    for (int b = a + 1; b < nb; ++b) {
      if (group[static_cast<std::size_t>(a)] == 0 && group[static_cast<std::size_t>(b)] == 0)
        continue;
      if (narrow(state_->objects[static_cast<std::size_t>(a)].get(),
                 state_->objects[static_cast<std::size_t>(b)].get(), d)) {
        if (hit) *hit = d.hit;
        return true;
      }
    }
  }
  return false;
}

// -------------------------------------------------------------------------------------------
// World.

CollisionWorld::CollisionWorld(const Cell& cell, const CollisionWorldOptions& options)
    : cell_(cell), impl_(std::make_unique<Impl>()) {
  if (auto e = options.validate(); !e.empty()) throw Error("CollisionWorldOptions: " + e);
  if (auto e = cell.validate(); !e.empty()) throw Error(with_file(cell.source.string(), e));
  const std::vector<int> floors = add_bodies();
  const int nb = static_cast<int>(bodies_.size());
  stats_.bodies = nb;
  allowed_.assign(static_cast<std::size_t>(nb * nb), 0);
  allow_mounting_and_adjacent(floors);
  allow_contact_pairs(options);
}

bool CollisionWorld::allow(int a, int b) {
  const int nb = static_cast<int>(bodies_.size());
  if (a < 0 || b < 0 || a == b) return false;
  if (allowed_[static_cast<std::size_t>(a * nb + b)]) return false;
  allowed_[static_cast<std::size_t>(a * nb + b)] = allowed_[static_cast<std::size_t>(b * nb + a)] =
      1;
  return true;
}

// The bodies: robot links (shapes merged per link), the scanner box, the part, the turntable and
// the obstacles. Returns the floor obstacles.
std::vector<int> CollisionWorld::add_bodies() {
  const Cell& cell = cell_;
  Impl& impl = *impl_;
  const int n = static_cast<int>(cell.robots.size());
  impl.groups = 1 + n + (cell.part.mount == PartMount::kTurntable ? 1 : 0);
  auto add = [&](CollisionBody body, std::shared_ptr<fcl::CollisionGeometryd> geom,
                 const Iso3& offset, int group, int triangles) {
    bodies_.push_back(std::move(body));
    impl.geometry.push_back(std::move(geom));
    impl.offset.push_back(offset);
    impl.group.push_back(group);
    stats_.triangles += triangles;
    return static_cast<int>(bodies_.size()) - 1;
  };

  // Robot links (shapes merged per link, in the link frame).
  impl.robot_link_body.resize(static_cast<std::size_t>(n));
  for (int r = 0; r < n; ++r) {
    const CellRobot& robot = cell.robots[static_cast<std::size_t>(r)];
    const auto& links = robot.model->links();
    impl.robot_link_body[static_cast<std::size_t>(r)].assign(links.size(), -1);
    for (std::size_t l = 0; l < links.size(); ++l) {
      TriangleMesh merged;
      for (const CollisionShape& sh : links[l].shapes) {
        TriangleMesh m = sh.mesh;
        m.transform(Pose(sh.link_T_shape));
        merged.append(m);
      }
      if (merged.triangles.empty()) continue;
      CollisionBody b{CollisionBody::Kind::kLink, robot.name + "/" + links[l].name, r,
                      static_cast<int>(l)};
      impl.robot_link_body[static_cast<std::size_t>(r)][l] = add(
          b, make_bvh(merged), Iso3::Identity(), 1 + r, static_cast<int>(merged.triangles.size()));
    }
  }
  // Scanner box on its robot's tool0.
  if (cell.scanner.box_size.minCoeff() > 0) {
    const Vec3& s = cell.scanner.box_size;
    impl.scanner_body = add({CollisionBody::Kind::kScanner, "scanner", cell.scanner.robot, -1},
                            std::make_shared<fcl::Boxd>(s.x(), s.y(), s.z()),
                            cell.scanner.tool0_T_box, 1 + cell.scanner.robot, 12);
  }
  // Part.
  if (!cell.part_mesh.triangles.empty()) {
    auto geom = make_bvh(cell.part_mesh);
    const int tri = static_cast<int>(cell.part_mesh.triangles.size());
    switch (cell.part.mount) {
      case PartMount::kRobot:
        impl.part_body = add({CollisionBody::Kind::kPart, "part", cell.part.robot, -1}, geom,
                             cell.part.tool0_T_part, 1 + cell.part.robot, tri);
        break;
      case PartMount::kTable:
        impl.part_body =
            add({CollisionBody::Kind::kPart, "part", -1, -1}, geom, cell.part.world_T_part, 0, tri);
        break;
      case PartMount::kTurntable:
        impl.part_body = add({CollisionBody::Kind::kPart, "part", -1, -1}, geom,
                             cell.part.turntable.table_T_part, impl.groups - 1, tri);
        break;
    }
  }
  if (cell.part.mount == PartMount::kTurntable && cell.part.turntable.radius > 0 &&
      cell.part.turntable.thickness > 0) {
    const Turntable& t = cell.part.turntable;
    Iso3 off = Iso3::Identity();
    off.translation() = Vec3(0, 0, -0.5 * t.thickness);
    impl.table_body =
        add({CollisionBody::Kind::kTurntable, "turntable", -1, -1},
            std::make_shared<fcl::Cylinderd>(t.radius, t.thickness), off, impl.groups - 1, 0);
  }
  // Obstacles (static).
  std::vector<int> floors;
  for (const Obstacle& o : cell.obstacles) {
    CollisionBody b{CollisionBody::Kind::kObstacle, o.name, -1, -1};
    int id;
    if (o.box) {
      id = add(b, std::make_shared<fcl::Boxd>(o.box_size.x(), o.box_size.y(), o.box_size.z()),
               o.world_T_box, 0, 12);
    } else {
      id = add(b, make_bvh(o.mesh), Iso3::Identity(), 0, static_cast<int>(o.mesh.triangles.size()));
    }
    if (o.floor) floors.push_back(id);
  }
  return floors;
}

// Pairs that touch by construction: mounts (base-floor, scanner and part on their flanges,
// part-turntable) and parent-child links.
void CollisionWorld::allow_mounting_and_adjacent(const std::vector<int>& floors) {
  const Cell& cell = cell_;
  Impl& impl = *impl_;
  const int n = static_cast<int>(cell.robots.size());
  // Mounting exemptions.
  for (int r = 0; r < n; ++r) {
    const auto& lb = impl.robot_link_body[static_cast<std::size_t>(r)];
    const int tip = cell.robots[static_cast<std::size_t>(r)].model->tip_link();
    for (int f : floors) stats_.allowed_mounting += allow(lb[0], f);
    if (cell.scanner.robot == r)
      stats_.allowed_mounting += allow(impl.scanner_body, lb[static_cast<std::size_t>(tip)]);
    if (cell.part.mount == PartMount::kRobot && cell.part.robot == r) {
      stats_.allowed_mounting += allow(impl.part_body, lb[static_cast<std::size_t>(tip)]);
    }
  }
  stats_.allowed_mounting += allow(impl.part_body, impl.table_body);
  for (int f : floors) stats_.allowed_mounting += allow(impl.table_body, f);

  // Adjacent links.
  for (int r = 0; r < n; ++r) {
    const auto& links = cell.robots[static_cast<std::size_t>(r)].model->links();
    const auto& lb = impl.robot_link_body[static_cast<std::size_t>(r)];
    for (std::size_t l = 1; l < links.size(); ++l) {
      stats_.allowed_adjacent += allow(lb[l], lb[static_cast<std::size_t>(links[l].parent)]);
    }
  }
}

// Same-robot link pairs in contact at the zero pose and at every random configuration.
void CollisionWorld::allow_contact_pairs(const CollisionWorldOptions& options) {
  const Cell& cell = cell_;
  Impl& impl = *impl_;
  const int n = static_cast<int>(cell.robots.size());
  CollisionChecker checker(*this);
  CollisionChecker::State& s = *checker.state_;
  CallbackData d;
  d.world = this;
  for (int r = 0; r < n; ++r) {
    const auto& lb = impl.robot_link_body[static_cast<std::size_t>(r)];
    const JointLimits& lim = cell.robots[static_cast<std::size_t>(r)].limits;
    std::vector<std::pair<int, int>> candidates;
    for (std::size_t i = 0; i < lb.size(); ++i) {
      for (std::size_t j = i + 1; j < lb.size(); ++j) {
        if (lb[i] >= 0 && lb[j] >= 0 && !allowed(lb[i], lb[j]))
          candidates.emplace_back(lb[i], lb[j]);
      }
    }
    auto touching = [&](int a, int b) {
      fcl::CollisionResultd result;
      fcl::collide(s.objects[static_cast<std::size_t>(a)].get(),
                   s.objects[static_cast<std::size_t>(b)].get(), d.request, result);
      return result.isCollision();
    };
    // Evidence per pair: contact at the zero pose (the robot's calibration pose, collision-free
    // by construction) and in each of a few random within-limits configurations.
    std::vector<ContactExemption> evidence(candidates.size());
    pose_robot(*this, s, r, Joints{});
    for (std::size_t c = 0; c < candidates.size(); ++c) {
      evidence[c].pair = {candidates[c].first, candidates[c].second};
      evidence[c].at_zero_pose = touching(candidates[c].first, candidates[c].second);
    }
    Rng rng(derive_seed(options.seed, static_cast<std::uint64_t>(r)));
    for (int k = 0; k < options.acm_random_configurations; ++k) {
      Joints q{};
      for (int a = 0; a < 6; ++a)
        q[a] = lim.lower[a] + uniform01(rng) * (lim.upper[a] - lim.lower[a]);
      pose_robot(*this, s, r, q);
      for (std::size_t c = 0; c < candidates.size(); ++c) {
        evidence[c].sampled += 1;
        evidence[c].sampled_in_contact += touching(candidates[c].first, candidates[c].second);
      }
    }
    // A pair in contact at the zero pose is exempt only (1) if it stays in contact in every
    // sampled configuration over the joint range (the meshes overlap where the links are built
    // together, whatever the joints do), or (2) if it is a linkage: a mimic link (the IRB 6700's
    // counterbalance piston) and the link driven by the joint it mimics, pinned together. Contact
    // at the zero pose alone does not exempt a pair: it could hide a real wrist collision.
    const auto& links = cell.robots[static_cast<std::size_t>(r)].model->links();
    const auto link_of_body = [&](int body) {
      for (std::size_t l = 0; l < lb.size(); ++l)
        if (lb[l] == body) return l;
      return lb.size();
    };
    const auto linkage = [&](std::size_t i, std::size_t j) {
      const auto pinned = [&](const RobotLink& m, const RobotLink& driven) {
        return m.mimic && !driven.mimic && driven.actuated == m.actuated && m.actuated >= 0;
      };
      return i < links.size() && j < links.size() &&
             (pinned(links[i], links[j]) || pinned(links[j], links[i]));
    };
    for (ContactExemption& e : evidence) {
      if (!e.at_zero_pose) continue;
      e.name = pair_name(e.pair);
      const bool always = e.sampled > 0 && e.sampled_in_contact == e.sampled;
      e.linkage = linkage(link_of_body(e.pair.a), link_of_body(e.pair.b));
      if (!always && !e.linkage) {
        stats_.zero_pose_contacts_checked.push_back(std::move(e));
        continue;
      }
      e.reason = always ? "in contact at the zero pose and in all " + std::to_string(e.sampled) +
                              " sampled configurations"
                        : "linkage (pinned): in contact at the zero pose and in " +
                              std::to_string(e.sampled_in_contact) + " of " +
                              std::to_string(e.sampled) + " sampled configurations";
      if (allow(e.pair.a, e.pair.b)) {
        ++stats_.allowed_contact;
        stats_.contact_exemptions.push_back(std::move(e));
      }
    }
  }
}

CollisionWorld::~CollisionWorld() = default;

bool CollisionWorld::allowed(int a, int b) const {
  const auto nb = bodies_.size();
  return allowed_[static_cast<std::size_t>(a) * nb + static_cast<std::size_t>(b)] != 0;
}

std::string CollisionWorld::pair_name(const CollisionPair& p) const {
  if (p.a < 0 || p.b < 0) return "none";
  return bodies_[static_cast<std::size_t>(p.a)].name + " / " +
         bodies_[static_cast<std::size_t>(p.b)].name;
}

CollisionChecker CollisionWorld::checker() const {
  return CollisionChecker(*this);
}

bool CollisionWorld::in_collision(const CellConfiguration& q, CollisionPair* hit) const {
  CollisionChecker c(*this);
  return c.in_collision(q, hit);
}

}  // namespace sightline
