// URDF chain. Oracles: the OPW forward kinematics (an independent closed form), the published FK
// values of robots/README.md, joint transforms written out by hand from the URDF text, and
// primitive geometry of a hand-written URDF.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "sightline/core/error.hpp"
#include "sightline/core/random.hpp"
#include "sightline/robot/robot_model.hpp"
#include "testing/published_fk.hpp"

using namespace sightline;

namespace {

const std::filesystem::path kData = std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "data" / "robots";
const std::filesystem::path k6700 = kData / "abb_irb6700_235_265" / "abb_irb6700_235_265.urdf";
const std::filesystem::path k4600 = kData / "abb_irb4600_60_205" / "abb_irb4600_60_205.urdf";

double pose_error(const Iso3& a, const Iso3& b) {
  return std::max((a.translation() - b.translation()).norm(), (a.linear() - b.linear()).norm());
}

Iso3 trans(double x, double y, double z) {
  Iso3 t = Iso3::Identity();
  t.translation() = Vec3(x, y, z);
  return t;
}
Iso3 rot(const Vec3& axis, double a) {
  Iso3 t = Iso3::Identity();
  t.linear() = Eigen::AngleAxisd(a, axis).toRotationMatrix();
  return t;
}

std::filesystem::path temp_dir() {
  auto d = std::filesystem::temp_directory_path() /
           ("sightline_robot_model_" +
            std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace

TEST(RobotModel, ChainStructureOfBothArms) {
  const RobotModel m6700 = RobotModel::load(k6700);
  const RobotModel m4600 = RobotModel::load(k4600);
  EXPECT_EQ(m6700.dof(), 6);
  EXPECT_EQ(m4600.dof(), 6);
  // Fixed frames (base, flange, tool0) are folded: tool0 hangs on link_6 by rpy(0, pi/2, 0).
  EXPECT_EQ(m6700.link_index("flange"), -1);
  EXPECT_EQ(m6700.link_index("tool0"), -1);
  EXPECT_EQ(m6700.links()[static_cast<std::size_t>(m6700.tip_link())].name, "link_6");
  EXPECT_LT(pose_error(m6700.tip_link_T_tip(), rot(Vec3::UnitY(), 1.570796327)), 1e-9);
  // The 6700 has 6 chain links + base + the two counterbalance links driven by mimic joints.
  EXPECT_EQ(m6700.links().size(), 9u);
  EXPECT_EQ(m4600.links().size(), 7u);
  const RobotLink& cyl = m6700.links()[static_cast<std::size_t>(m6700.link_index("cylinder"))];
  const RobotLink& pis = m6700.links()[static_cast<std::size_t>(m6700.link_index("piston"))];
  EXPECT_TRUE(cyl.mimic);
  EXPECT_EQ(cyl.actuated, 1);
  EXPECT_DOUBLE_EQ(cyl.multiplier, -0.25);
  EXPECT_EQ(cyl.type, RobotLink::JointType::kRevolute);
  EXPECT_TRUE(pis.mimic);
  EXPECT_DOUBLE_EQ(pis.multiplier, 0.15);
  EXPECT_EQ(pis.type, RobotLink::JointType::kPrismatic);
  EXPECT_EQ(m6700.links()[static_cast<std::size_t>(pis.parent)].name, "cylinder");
  // Every link has its collision mesh, loaded (216..1968 triangles per link, robots/README.md).
  for (const RobotModel* m : {&m6700, &m4600}) {
    for (const RobotLink& l : m->links()) {
      ASSERT_EQ(l.shapes.size(), 1u) << l.name;
      EXPECT_EQ(l.shapes[0].kind, CollisionShape::Kind::kMesh);
      EXPECT_GE(l.shapes[0].mesh.num_triangles(), 200u) << l.name;
      EXPECT_LE(l.shapes[0].mesh.num_triangles(), 2000u) << l.name;
      EXPECT_TRUE(std::filesystem::exists(l.shapes[0].file));
    }
  }
}

TEST(RobotModel, LimitsFromTheUrdfMatchTheDatasheet) {
  // The URDF values (rounded to 1e-3 rad in the 4600's file) against ABB's degrees.
  const JointLimits a = RobotModel::load(k6700).limits(), b = JointLimits::irb6700_235_265();
  const JointLimits c = RobotModel::load(k4600).limits(), d = JointLimits::irb4600_60_205();
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(a.lower[i], b.lower[i], 1e-6);
    EXPECT_NEAR(a.upper[i], b.upper[i], 1e-6);
    EXPECT_NEAR(a.max_speed[i], b.max_speed[i], 1e-6);
    EXPECT_NEAR(c.lower[i], d.lower[i], 2e-3);
    EXPECT_NEAR(c.upper[i], d.upper[i], 2e-3);
    EXPECT_NEAR(c.max_speed[i], d.max_speed[i], 2e-3);
  }
}

TEST(RobotModel, ChainFkEqualsOpwFkForRandomConfigurations) {
  const RobotModel m6700 = RobotModel::load(k6700);
  const RobotModel m4600 = RobotModel::load(k4600);
  Rng rng(derive_seed(42, 0));
  for (int k = 0; k < 500; ++k) {
    Joints q;
    for (double& v : q) v = (2.0 * uniform01(rng) - 1.0) * 2.0 * std::numbers::pi;
    EXPECT_LT(
        pose_error(m6700.tip_pose(q), forward_kinematics(OpwParameters::irb6700_235_265(), q)),
        1e-9);
    EXPECT_LT(pose_error(m4600.tip_pose(q), forward_kinematics(OpwParameters::irb4600_60_205(), q)),
              1e-9);
  }
}

TEST(RobotModel, ChainFkEqualsPublishedValues) {
  // robots/README.md: zero pose and the three tabulated configurations.
  const RobotModel m6700 = RobotModel::load(k6700);
  const RobotModel m4600 = RobotModel::load(k4600);
  Mat3 r0;
  r0 << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  const Iso3 z67 = m6700.tip_pose(Joints{}), z46 = m4600.tip_pose(Joints{});
  EXPECT_LT((z67.translation() - Vec3(1.7025, 0, 2.115)).norm(), 1e-9);
  EXPECT_LT((z46.translation() - Vec3(1.270, 0, 1.570)).norm(), 1e-9);
  EXPECT_LT((z67.linear() - r0).norm(), 1e-9);
  EXPECT_LT((z46.linear() - r0).norm(), 1e-9);
  using Case = test_data::PublishedFk;
  const auto& cases = test_data::kPublishedFk;
  for (const Case& c : cases) {
    const Iso3 a = m6700.tip_pose(c.q), b = m4600.tip_pose(c.q);
    EXPECT_LT((a.translation() - c.p6700).norm(), 1e-9);
    EXPECT_LT((b.translation() - c.p4600).norm(), 1e-9);
    EXPECT_LT((a.linear() - c.quat.toRotationMatrix()).norm(), 1e-9);
    EXPECT_LT((b.linear() - c.quat.toRotationMatrix()).norm(), 1e-9);
  }
}

// KUKA KR 16-2 and FANUC M-20iA (data/robots, copied from ../shared/robots): the URDF chain
// against the published values and against the OPW presets on random configurations.
TEST(RobotModel, KukaAndFanucChainsMatchPublishedValuesAndOpw) {
  const std::pair<std::filesystem::path, const test_data::PublishedFkOne*> robots[] = {
      {kData / "kuka_kr16_2" / "kuka_kr16_2.urdf", test_data::kPublishedFkKr16},
      {kData / "fanuc_m20ia" / "fanuc_m20ia.urdf", test_data::kPublishedFkM20ia}};
  const OpwParameters opw[] = {OpwParameters::kr16_2(), OpwParameters::m20ia()};
  const JointLimits limits[] = {JointLimits::kr16_2(), JointLimits::m20ia()};
  for (int r = 0; r < 2; ++r) {
    const RobotModel m = RobotModel::load(robots[r].first);
    ASSERT_EQ(m.dof(), 6);
    for (int k = 0; k < 5; ++k) {
      const auto& c = robots[r].second[k];
      const Iso3 t = m.tip_pose(c.q);
      EXPECT_LT((t.translation() - c.p).norm(), 1e-9) << robots[r].first << " case " << k;
      EXPECT_LT((t.linear() - c.quat.toRotationMatrix()).norm(), 1e-9);
    }
    Rng rng(derive_seed(43, static_cast<std::uint64_t>(r)));
    for (int k = 0; k < 500; ++k) {
      Joints q;
      for (double& v : q) v = (2.0 * uniform01(rng) - 1.0) * 2.0 * std::numbers::pi;
      EXPECT_LT(pose_error(m.tip_pose(q), forward_kinematics(opw[r], q)), 1e-9);
    }
    // The URDF limits are the datasheet values of the README (URDF rounding: 1e-5 rad).
    const JointLimits u = m.limits();
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(u.lower[i], limits[r].lower[i], 1e-5) << i;
      EXPECT_NEAR(u.upper[i], limits[r].upper[i], 1e-5) << i;
      EXPECT_NEAR(u.max_speed[i], limits[r].max_speed[i], 1e-5) << i;
    }
  }
}

TEST(RobotModel, MimicLinksFollowJoint2) {
  // Written out from the URDF text: joint_1 at z 0.78 about z; cylinder_joint at
  // (-0.349, -0.194, -0.142) in link_1 about y by -0.25 q2; piston_joint at rpy(0.20897, 0, -pi/2)
  // in the cylinder frame, sliding along y by 0.15 q2.
  const RobotModel m = RobotModel::load(k6700);
  const Joints q{0.3, 0.5, -0.2, 0.1, 0.4, 0.7};
  std::vector<Iso3> poses;
  m.link_poses(q.data(), poses);
  const Iso3 link1 = trans(0, 0, 0.78) * rot(Vec3::UnitZ(), q[0]);
  const Iso3 cyl = link1 * trans(-0.349, -0.194, -0.142) * rot(Vec3::UnitY(), -0.25 * q[1]);
  const Iso3 pis_origin =
      rot(Vec3::UnitZ(), -1.570796327) * rot(Vec3::UnitY(), 0.0) * rot(Vec3::UnitX(), 0.20897);
  const Iso3 pis = cyl * pis_origin * trans(0, 0.15 * q[1], 0);
  EXPECT_LT(pose_error(poses[static_cast<std::size_t>(m.link_index("link_1"))], link1), 1e-9);
  EXPECT_LT(pose_error(poses[static_cast<std::size_t>(m.link_index("cylinder"))], cyl), 1e-9);
  EXPECT_LT(pose_error(poses[static_cast<std::size_t>(m.link_index("piston"))], pis), 1e-9);
}

TEST(RobotModel, PrimitiveShapesAndFoldedFixedJoints) {
  const std::string xml = R"(<?xml version="1.0"?>
<robot name="toy">
  <link name="base_link"/>
  <link name="arm">
    <collision><origin xyz="0 0 0.5" rpy="0 0 0"/><geometry><box size="0.1 0.2 1.0"/></geometry></collision>
  </link>
  <link name="hand">
    <collision><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.1"/></geometry></collision>
  </link>
  <link name="tool0"/>
  <joint name="j1" type="revolute"><parent link="base_link"/><child link="arm"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="0" velocity="2"/></joint>
  <joint name="fix" type="fixed"><parent link="arm"/><child link="hand"/><origin xyz="0 0 1.0" rpy="0 0 0"/></joint>
  <joint name="t" type="fixed"><parent link="hand"/><child link="tool0"/><origin xyz="0 0 0.1" rpy="0 0 0"/></joint>
</robot>)";
  const RobotModel m = RobotModel::from_string(xml, temp_dir(), "toy.urdf");
  ASSERT_EQ(m.dof(), 1);
  ASSERT_EQ(m.links().size(), 2u);  // base_link, arm (hand folded into arm)
  const RobotLink& arm = m.links()[1];
  ASSERT_EQ(arm.shapes.size(), 2u);
  EXPECT_EQ(arm.shapes[0].kind, CollisionShape::Kind::kBox);
  EXPECT_LT((arm.shapes[0].mesh.bounds().size() - Vec3(0.1, 0.2, 1.0)).norm(), 1e-12);
  EXPECT_LT((arm.shapes[0].link_T_shape.translation() - Vec3(0, 0, 0.5)).norm(), 1e-12);
  EXPECT_EQ(arm.shapes[1].kind, CollisionShape::Kind::kCylinder);
  EXPECT_LT((arm.shapes[1].link_T_shape.translation() - Vec3(0, 0, 1.05)).norm(), 1e-12);
  EXPECT_NEAR(arm.shapes[1].mesh.bounds().size().z(), 0.1, 1e-12);
  EXPECT_NEAR(arm.shapes[1].mesh.bounds().size().x(), 0.08, 1e-12);
  // tool0 = 0.2 + 1.0 + 0.1 above the base, rotated with j1.
  const double q = 0.3;
  const Iso3 t = m.tip_pose(&q);
  EXPECT_LT((t.translation() - Vec3(0, 0, 1.3)).norm(), 1e-12);
  EXPECT_LT((t.linear() - rot(Vec3::UnitZ(), 0.3).linear()).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(m.upper()[0], 1.0);
  EXPECT_DOUBLE_EQ(m.max_speed()[0], 2.0);
}

TEST(RobotModel, ErrorsNameTheFile) {
  const auto dir = temp_dir();
  // Not a URDF.
  const auto bad = dir / "bad.urdf";
  std::ofstream(bad) << "<robot name='x'><link name='a'></robot";
  try {
    (void)RobotModel::load(bad);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(bad.string() + ": ", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  // A missing mesh file: the message names that file.
  const auto missing = dir / "missing.urdf";
  std::ofstream(missing) << R"(<robot name="x"><link name="base_link"><collision><geometry>
      <mesh filename="meshes/nothere.stl"/></geometry></collision></link><link name="tool0"/>
      <joint name="j" type="revolute"><parent link="base_link"/><child link="tool0"/><axis xyz="0 0 1"/>
      <limit lower="-1" upper="1" effort="0" velocity="1"/></joint></robot>)";
  try {
    (void)RobotModel::load(missing);
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind((dir / "meshes/nothere.stl").string() + ": ", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
  }
  // No such tip link; no such file.
  EXPECT_THROW((void)RobotModel::load(k4600, "base_link", "no_link"), Error);
  EXPECT_THROW((void)RobotModel::load(dir / "absent.urdf"), Error);
  std::filesystem::remove_all(dir);
}
