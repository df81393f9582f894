// Reachable viewpoints. Oracles: every returned configuration is checked independently: its URDF
// chain FK (not the OPW model the search used) reproduces T_part_scanner, it is within the limits
// and a fresh collision checker finds it free; unreachable cases have geometric reasons.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sightline/core/error.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/robot/reachability.hpp"

using namespace sightline;

namespace {

const std::filesystem::path kData = std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "data";
const TriangleMesh kPart = shapes::box(Vec3(0.2, 0.2, 0.2));

// Viewpoints at the scanner's mid stand-off from the 200 mm part's surface (355 mm, so 455 mm
// from its centre), looking at the centre, directions within `cone` rad of `axis` (part frame).
std::vector<Pose> viewpoints(const Vec3& axis, double cone, int n, double distance = 0.455) {
  std::vector<Pose> out;
  const Pose frame = pose_looking_along(Vec3::Zero(), axis);
  for (int i = 0; i < n; ++i) {
    const double polar = cone * std::sqrt((i + 0.5) / n), az = 2.399963 * i;
    const Vec3 d_local(std::sin(polar) * std::cos(az), std::sin(polar) * std::sin(az),
                       std::cos(polar));
    const Vec3 d = frame.orientation * d_local;
    out.push_back(pose_looking_along(distance * d, -d, 0.7 * i));
  }
  return out;
}

// world_T_tool0 from the URDF chain.
Iso3 chain_tool0(const Cell& c, const CellConfiguration& q, int r) {
  const Joints j = c.robot_joints(q, r);
  return c.robots[static_cast<std::size_t>(r)].world_T_base *
         c.robots[static_cast<std::size_t>(r)].model->tip_pose(j);
}

Iso3 chain_part_T_scanner(const Cell& c, const CellConfiguration& q) {
  Iso3 world_T_part = c.world_T_part(q);
  if (c.part.mount == PartMount::kRobot)
    world_T_part = chain_tool0(c, q, c.part.robot) * c.part.tool0_T_part;
  return world_T_part.inverse() * chain_tool0(c, q, c.scanner.robot) * c.scanner.tool0_T_scanner;
}

void expect_valid(const CollisionWorld& w, const std::vector<Pose>& vps,
                  const ReachabilityResult& r, int max_configurations) {
  const Cell& c = w.cell();
  CollisionChecker ch = w.checker();
  ASSERT_EQ(r.viewpoints.size(), vps.size());
  for (std::size_t i = 0; i < vps.size(); ++i) {
    const auto& v = r.viewpoints[i];
    EXPECT_LE(static_cast<int>(v.configurations.size()), max_configurations);
    EXPECT_EQ(v.stats.configurations, static_cast<int>(v.configurations.size()));
    for (const CellConfiguration& q : v.configurations) {
      ASSERT_EQ(static_cast<int>(q.size()), c.num_axes());
      const Iso3 e = chain_part_T_scanner(c, q), want = vps[i].isometry();
      EXPECT_LT((e.translation() - want.translation()).norm(), 1e-6) << i;
      EXPECT_LT(Eigen::AngleAxisd(e.linear().transpose() * want.linear()).angle(), 1e-6) << i;
      EXPECT_TRUE(c.within_limits(q)) << i;
      CollisionPair hit;
      EXPECT_FALSE(ch.in_collision(q, &hit)) << i << ": " << w.pair_name(hit);
    }
  }
}

}  // namespace

TEST(Reachability, AbbDualSideFacingTheScannerIsReachable) {
  // At the nominal flange orientation tool0 z (and the part's +z) points along world +x, at the
  // 6700, which then only has to reach 0.455 m in front of a part 1.1..1.6 m from its base.
  const Cell c = cell_by_name_or_file("abb-dual", kData, kPart);
  const CollisionWorld w(c);
  const auto vps = viewpoints(Vec3::UnitZ(), 0.5, 40);
  ReachabilityOptions o;
  const ReachabilityResult r = reachable_configurations(w, vps, o);
  EXPECT_EQ(r.reachable, static_cast<int>(vps.size()));
  expect_valid(w, vps, r, o.max_configurations);
  EXPECT_GT(r.totals.configurations, 4 * static_cast<int>(vps.size()));  // clusters, not singletons
  EXPECT_GT(r.totals.part_ik_solutions, 0);
  EXPECT_LE(r.totals.samples, o.max_samples * static_cast<int>(vps.size()));
}

TEST(Reachability, AbbDualAllAroundIsMostlyReachableAndValid) {
  // The part arm turns the part (+-180 deg about the flange axis, +-60 deg tilts), so the
  // scanner reaches most directions; every configuration is re-checked independently.
  const Cell c = cell_by_name_or_file("abb-dual", kData, kPart);
  const CollisionWorld w(c);
  const auto vps = viewpoints(Vec3::UnitZ(), std::numbers::pi, 60);
  ReachabilityOptions o;
  o.max_configurations = 3;
  const ReachabilityResult r = reachable_configurations(w, vps, o);
  EXPECT_GT(r.reachable, static_cast<int>(0.7 * vps.size()));
  expect_valid(w, vps, r, o.max_configurations);
}

TEST(Reachability, InsideThePartOr5mAwayIsUnreachable) {
  // Inside: the scanner origin at the part centre; the scanner box's 250 mm side exceeds the
  // 200 mm part, so the box always crosses the part's faces. Far: 5 m from the part centre is
  // beyond the 6700's 2.65 m reach from any part position in the sampling box (the box centre is
  // 1.5 m from the 6700's base).
  const Cell c = cell_by_name_or_file("abb-dual", kData, kPart);
  const CollisionWorld w(c);
  std::vector<Pose> vps{pose_looking_along(Vec3::Zero(), -Vec3::UnitZ()),
                        pose_looking_along(Vec3(0, 0, 5.0), -Vec3::UnitZ())};
  const ReachabilityResult r = reachable_configurations(w, vps, {});
  EXPECT_FALSE(r.viewpoints[0].reachable());
  EXPECT_FALSE(r.viewpoints[1].reachable());
  EXPECT_GT(r.viewpoints[0].stats.rejected_collision, 0);  // it was reached, but collided
  EXPECT_EQ(r.viewpoints[1].stats.scanner_ik_solutions, 0);
  EXPECT_EQ(r.viewpoints[1].stats.samples, ReachabilityOptions{}.max_samples);
}

TEST(Reachability, SameResultForAnyThreadCount) {
  const Cell c = cell_by_name_or_file("abb-dual", kData, kPart);
  const CollisionWorld w(c);
  const auto vps = viewpoints(Vec3::UnitX(), std::numbers::pi, 24);
  ReachabilityOptions o;
  o.threads = 1;
  const auto a = reachable_configurations(w, vps, o);
  o.threads = 2;
  const auto b = reachable_configurations(w, vps, o);
  o.seed = 2;
  const auto d = reachable_configurations(w, vps, o);
  bool differs = false;
  for (std::size_t i = 0; i < vps.size(); ++i) {
    EXPECT_EQ(a.viewpoints[i].configurations, b.viewpoints[i].configurations) << i;
    EXPECT_EQ(a.viewpoints[i].stats.samples, b.viewpoints[i].stats.samples);
    differs = differs || a.viewpoints[i].configurations != d.viewpoints[i].configurations;
  }
  EXPECT_TRUE(differs);  // the seed matters
}

TEST(Reachability, TurntableCell) {
  // The part on the turntable, seen from above and from the sides: the arm stands 1.6 m from the
  // table axis. From below the table disc (radius 0.3 m, 0.1 m under the part centre) is in the
  // way of a scanner 0.455 m below the centre.
  const Cell c = cell_by_name_or_file("single-turntable", kData, kPart);
  const CollisionWorld w(c);
  const auto top = viewpoints(Vec3::UnitZ(), 0.6, 20);
  ReachabilityOptions o;
  const auto r = reachable_configurations(w, top, o);
  EXPECT_EQ(r.reachable, static_cast<int>(top.size()));
  expect_valid(w, top, r, o.max_configurations);
  const auto below =
      reachable_configurations(w, {pose_looking_along(Vec3(0, 0, -0.455), Vec3::UnitZ())}, o);
  EXPECT_FALSE(below.viewpoints[0].reachable());
}

TEST(Reachability, FixedTableHasNoRedundancy) {
  Cell c = cell_by_name_or_file("single-turntable", kData, kPart);
  c.part.mount = PartMount::kTable;
  c.part.world_T_part = Iso3::Identity();
  c.part.world_T_part.translation() = Vec3(1.6, 0, 0.8);
  c.home.pop_back();
  const CollisionWorld w(c);
  const auto vps = viewpoints(Vec3::UnitZ(), 0.4, 10);
  const auto r = reachable_configurations(w, vps, {});
  EXPECT_EQ(r.reachable, 10);
  EXPECT_EQ(r.totals.samples, 10);
  expect_valid(w, vps, r, 8);
}

TEST(Reachability, OptionsValidate) {
  EXPECT_EQ(ReachabilityOptions{}.validate(), "");
  ReachabilityOptions o;
  o.max_configurations = 0;
  EXPECT_NE(o.validate(), "");
  o = {};
  o.max_samples = 0;
  EXPECT_NE(o.validate(), "");
  o = {};
  o.fk_tolerance = 0;
  EXPECT_NE(o.validate(), "");
  const Cell c = cell_by_name_or_file("abb-dual", kData, kPart);
  const CollisionWorld w(c);
  o.fk_tolerance = -1;
  EXPECT_THROW((void)reachable_configurations(w, {}, o), Error);
}
