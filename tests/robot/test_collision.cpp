// Collision model of a cell. Each case states an independent geometric reason (from the robots'
// dimensions in robots/README.md and the cell files) why it must or must not collide.
#include <gtest/gtest.h>

#include <map>

#include <numbers>

#include "sightline/core/random.hpp"
#include "sightline/core/units.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/robot/collision.hpp"

using namespace sightline;

namespace {

const std::filesystem::path kData = std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "data";

Cell dual() {
  return cell_by_name_or_file("abb-dual", kData, shapes::box(Vec3(0.2, 0.2, 0.2)));
}

int body(const CollisionWorld& w, const std::string& name) {
  for (std::size_t i = 0; i < w.bodies().size(); ++i) {
    if (w.bodies()[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

bool pair_is(const CollisionWorld& w, const CollisionPair& p, const std::string& a,
             const std::string& b) {
  return (p.a == body(w, a) && p.b == body(w, b)) || (p.a == body(w, b) && p.b == body(w, a));
}

void set_robot(CellConfiguration& q, int r, const Joints& j) {
  for (int i = 0; i < 6; ++i) q[static_cast<std::size_t>(6 * r + i)] = j[i];
}

}  // namespace

TEST(Collision, AllowedCollisionMatrix) {
  const CollisionWorld w(dual());
  // 4600: base + 6 links; 6700: base + 6 links + cylinder + piston; scanner; part; floor.
  EXPECT_EQ(w.stats().bodies, 7 + 9 + 3);
  // Parent-child pairs: 6 (4600) + 8 (6700: link_1..6, cylinder on link_1, piston on cylinder).
  EXPECT_EQ(w.stats().allowed_adjacent, 14);
  EXPECT_TRUE(w.allowed(body(w, "part_arm/link_2"), body(w, "part_arm/link_3")));
  EXPECT_TRUE(w.allowed(body(w, "scanner_arm/cylinder"), body(w, "scanner_arm/piston")));
  // Mounting: the part on the 4600's link_6, the scanner on the 6700's link_6, bases on the floor.
  EXPECT_TRUE(w.allowed(body(w, "part"), body(w, "part_arm/link_6")));
  EXPECT_TRUE(w.allowed(body(w, "scanner"), body(w, "scanner_arm/link_6")));
  EXPECT_TRUE(w.allowed(body(w, "part_arm/base_link"), body(w, "floor")));
  // The piston rod is built into link_2's bracket: in contact at the zero pose.
  EXPECT_TRUE(w.allowed(body(w, "scanner_arm/piston"), body(w, "scanner_arm/link_2")));
  // Never exempt: the scanner against the part, links two apart, the arms against each other.
  EXPECT_FALSE(w.allowed(body(w, "scanner"), body(w, "part")));
  EXPECT_FALSE(w.allowed(body(w, "part_arm/link_1"), body(w, "part_arm/link_3")));
  EXPECT_FALSE(w.allowed(body(w, "part_arm/link_3"), body(w, "scanner_arm/link_3")));
  EXPECT_FALSE(w.allowed(body(w, "part_arm/link_2"), body(w, "floor")));
  EXPECT_FALSE(w.allowed(body(w, "part"), body(w, "part_arm/link_5")));
}

// Contact exemptions beyond adjacent links need evidence: contact at the zero pose AND either
// contact over the whole sampled joint range, or a pinned linkage (the 6700's piston and link_2,
// driven by the joint it mimics). In abb-dual exactly three pairs qualify; with no sampling the
// wrist pair (4600 link_4/link_6) loses its exemption and is checked, the linkage keeps its own.
TEST(Collision, ContactExemptionsNeedContactOverTheWholeRangeOrALinkage) {
  const CollisionWorld w(dual());
  std::map<std::string, ContactExemption> ex;
  for (const auto& e : w.stats().contact_exemptions) ex[e.name] = e;
  ASSERT_EQ(ex.size(), 3u);
  EXPECT_EQ(w.stats().allowed_contact, 3);
  EXPECT_TRUE(w.stats().zero_pose_contacts_checked.empty());
  for (const auto& [name, e] : ex) {
    SCOPED_TRACE(name);
    EXPECT_TRUE(e.at_zero_pose);
    EXPECT_EQ(e.sampled, CollisionWorldOptions{}.acm_random_configurations);
    EXPECT_TRUE(e.sampled_in_contact == e.sampled || e.linkage);
    EXPECT_TRUE(w.allowed(e.pair.a, e.pair.b));
    EXPECT_FALSE(e.reason.empty());
  }
  ASSERT_TRUE(ex.count("part_arm/link_4 / part_arm/link_6"));
  EXPECT_EQ(ex["part_arm/link_4 / part_arm/link_6"].sampled_in_contact,
            ex["part_arm/link_4 / part_arm/link_6"].sampled);
  ASSERT_TRUE(ex.count("scanner_arm/link_2 / scanner_arm/piston"));
  EXPECT_TRUE(ex["scanner_arm/link_2 / scanner_arm/piston"].linkage);
  EXPECT_LT(ex["scanner_arm/link_2 / scanner_arm/piston"].sampled_in_contact,
            ex["scanner_arm/link_2 / scanner_arm/piston"].sampled);  // pinned, not overlapping

  CollisionWorldOptions none;
  none.acm_random_configurations = 0;
  const CollisionWorld unsampled(dual(), none);
  EXPECT_FALSE(
      unsampled.allowed(body(unsampled, "part_arm/link_4"), body(unsampled, "part_arm/link_6")));
  EXPECT_TRUE(unsampled.allowed(body(unsampled, "scanner_arm/link_2"),
                                body(unsampled, "scanner_arm/piston")));
  EXPECT_EQ(unsampled.stats().zero_pose_contacts_checked.size(), 2u);  // link_4/6, link_1/piston
}

TEST(Collision, HomeOfAbbDualIsFree) {
  // At home both arms lean back (q2 = -30 / -40 deg): the 4600's tool0 is at x = 0.82 m and the
  // 6700's at x = 1.78 m (computed by FK below); the part reaches 0.35 m past the 4600's flange
  // and the scanner 0.15 m past the 6700's, leaving > 0.4 m between them, and every link is
  // above the floor.
  const Cell c = dual();
  const CollisionWorld w(c);
  EXPECT_LT(c.world_T_tool0(c.home, 0).translation().x(), 0.85);
  EXPECT_GT(c.world_T_tool0(c.home, 1).translation().x(), 1.75);
  CollisionPair hit;
  EXPECT_FALSE(w.in_collision(c.home, &hit)) << w.pair_name(hit);
}

TEST(Collision, StretchedUpIsFree) {
  // q = (0, 0, -90, 0, 0, 0) deg points both arms straight up (theta3 = q3 + 90 deg = 0): axes 1
  // stand 2.6 m apart and each arm stays within 0.5 m of its axis 1, far from the floor.
  const Cell c = dual();
  const CollisionWorld w(c);
  CellConfiguration q(12, 0.0);
  q[2] = q[8] = deg2rad(-90);
  EXPECT_GT(c.world_T_tool0(q, 0).translation().z(), 2.4);  // 0.495 + 0.9 + 0.96 + 0.135
  CollisionPair hit;
  EXPECT_FALSE(w.in_collision(q, &hit)) << w.pair_name(hit);
}

TEST(Collision, ForearmFoldedIntoTheFloor) {
  // The 4600 at q2 = +149.9 deg (its URDF limit is 2.617 rad): axis 3 is at
  // z = 0.495 + 0.9 cos(149.9 deg) = -0.28 m,
  // below the floor's top face, so link_2 (or link_3) crosses the floor. The 6700 stays at home.
  const Cell c = dual();
  const CollisionWorld w(c);
  CellConfiguration q = c.home;
  set_robot(q, 0, {0, deg2rad(149.9), 0, 0, 0, 0});
  EXPECT_TRUE(c.within_limits(q));
  CollisionPair hit;
  EXPECT_TRUE(w.in_collision(q, &hit));
  // Staged: the part arm alone against the static world finds the floor.
  CollisionChecker ch = w.checker();
  ASSERT_TRUE(ch.robot_in_collision(0, c.robot_joints(q, 0), &hit));
  EXPECT_TRUE(pair_is(w, hit, "part_arm/link_2", "floor") ||
              pair_is(w, hit, "part_arm/link_3", "floor") ||
              pair_is(w, hit, "part_arm/link_4", "floor"))
      << w.pair_name(hit);
}

TEST(Collision, ScannerPushedIntoThePart) {
  // The scanner 50 mm from the centre of the 200 mm part, looking at it along the part's z: the
  // scanner box spans 10 mm in front to 140 mm behind the scanner origin, i.e. 40..190 mm from the
  // centre, so it crosses the part's face at 100 mm. At 455 mm the same direction is free.
  const Cell c = dual();
  const CollisionWorld w(c);
  const int sr = c.scanner.robot;
  const CellRobot& arm = c.robots[static_cast<std::size_t>(sr)];
  const Iso3 world_T_part = c.world_T_part(c.home);
  int collided = 0, free_far = 0, tried = 0;
  for (double distance : {0.05, 0.455}) {
    const Iso3 part_T_scanner = pose_looking_along(Vec3(0, 0, distance), -Vec3::UnitZ()).isometry();
    const Iso3 base_T_tool0 = arm.world_T_base.inverse() * world_T_part * part_T_scanner *
                              c.scanner.tool0_T_scanner.inverse();
    const auto sols = solve_ik(arm.opw, arm.limits, base_T_tool0);
    ASSERT_FALSE(sols.empty()) << distance;
    for (const Joints& s : sols) {
      CellConfiguration q = c.home;
      set_robot(q, sr, s);
      CollisionPair hit;
      CollisionChecker ch = w.checker();
      if (distance < 0.1) {
        ++tried;
        // Checking the scanner arm against the part arm (holding the part) finds the pair.
        (void)ch.robot_in_collision(0, c.robot_joints(q, 0));
        ch.set_robot(sr, s);
        if (ch.robot_vs_others(sr, &hit) && pair_is(w, hit, "scanner", "part")) ++collided;
        EXPECT_TRUE(w.in_collision(q));
      } else if (!w.in_collision(q)) {
        ++free_far;
      }
    }
  }
  EXPECT_GT(tried, 0);
  EXPECT_GT(collided, 0);
  EXPECT_GT(free_far, 0);
}

TEST(Collision, BasesHalfAMetreApart) {
  // Move the 6700 to x = 0.5 m (still facing the 4600). The base castings (collision meshes,
  // 0..0.21 m high) overlap by 0.4 m: the 4600's base reaches x = +0.275 m, the turned 6700's
  // reaches back to x = 0.5 - 0.627 = -0.13 m, both spanning y = +-0.26 m around the axis. Their
  // links 1 (0.5 m across, rotating about axes 0.5 m apart) overlap as well.
  Cell c = dual();
  c.robots[1].world_T_base.translation() = Vec3(0.5, 0, 0);
  const CollisionWorld w(c);
  CollisionPair hit;
  ASSERT_TRUE(w.in_collision(CellConfiguration(12, 0.0), &hit));
  const auto& a = w.bodies()[static_cast<std::size_t>(hit.a)];
  const auto& b = w.bodies()[static_cast<std::size_t>(hit.b)];
  EXPECT_EQ(a.kind, CollisionBody::Kind::kLink) << w.pair_name(hit);
  EXPECT_EQ(b.kind, CollisionBody::Kind::kLink) << w.pair_name(hit);
  EXPECT_NE(a.robot, b.robot) << w.pair_name(hit);
  // Each arm alone is free there (so the hit is between the robots).
  CollisionChecker ch = w.checker();
  EXPECT_FALSE(ch.robot_in_collision(0, Joints{}));
  CollisionPair h2;
  EXPECT_FALSE(ch.robot_in_collision(1, Joints{}, &h2)) << w.pair_name(h2);
  EXPECT_TRUE(ch.robot_vs_others(1));
}

TEST(Collision, TurntableCell) {
  // single-turntable: home is free (the arm leans back, 0.8 m from the table's edge); turning the
  // table does not move the part into anything (the pedestal stays 30 mm below the disc).
  const Cell c = cell_by_name_or_file("single-turntable", kData, shapes::box(Vec3(0.2, 0.2, 0.2)));
  const CollisionWorld w(c);
  CollisionPair hit;
  EXPECT_FALSE(w.in_collision(c.home, &hit)) << w.pair_name(hit);
  CollisionChecker ch = w.checker();
  for (double a : {-3.0, -1.0, 0.5, 2.5}) EXPECT_FALSE(ch.turntable_in_collision(a));
  // The arm reaching down through the table: tool0 pointing down at the table centre, 5 cm below
  // its top face, puts the scanner box (and link_6) inside the disc.
  const CellRobot& arm = c.robots[0];
  Iso3 t = Iso3::Identity();
  t.linear() = Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitY()).toRotationMatrix();
  t.translation() = Vec3(1.6, 0, 0.68);
  const auto sols = solve_ik(arm.opw, arm.limits, arm.world_T_base.inverse() * t);
  ASSERT_FALSE(sols.empty());
  CellConfiguration q = c.home;
  for (int i = 0; i < 6; ++i) q[static_cast<std::size_t>(i)] = sols[0][i];
  EXPECT_TRUE(w.in_collision(q, &hit));
}

TEST(Collision, BroadPhaseAgreesWithExhaustivePairs) {
  // Random within-limits configurations (many collide): the broad phase (AABB trees) must give the
  // same answer as running every non-exempt pair through the narrow phase.
  const Cell c = dual();
  const CollisionWorld w(c);
  CollisionChecker fast = w.checker(), slow = w.checker();
  const auto lo = c.axis_lower(), hi = c.axis_upper();
  Rng rng(derive_seed(3, 0));
  int collided = 0;
  const int n = 150;
  for (int k = 0; k < n; ++k) {
    CellConfiguration q(12);
    for (std::size_t i = 0; i < q.size(); ++i) q[i] = lo[i] + uniform01(rng) * (hi[i] - lo[i]);
    const bool a = fast.in_collision(q), b = slow.in_collision_exhaustive(q);
    EXPECT_EQ(a, b) << k;
    collided += b ? 1 : 0;
  }
  EXPECT_GT(collided, 0);
  EXPECT_LT(collided, n);
}
