// Cell description. Oracles: the values written in the bundled YAML files, the README's zero
// poses of both arms placed by hand-computed base transforms, and error cases.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/robot/cell.hpp"

using namespace sightline;

namespace {

const std::filesystem::path kData = std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "data";
const TriangleMesh kPart = shapes::box(Vec3(0.2, 0.2, 0.2));

std::filesystem::path temp_dir() {
  auto d = std::filesystem::temp_directory_path() /
           ("sightline_cell_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  std::filesystem::create_directories(d);
  return d;
}

// A minimal valid cell YAML (absolute URDF paths) with `part` and extra text appended.
std::string yaml_cell(const std::string& part, const std::string& extra = "") {
  const auto u = (kData / "robots/abb_irb6700_235_265/abb_irb6700_235_265.urdf").string();
  return "robots:\n  - name: arm\n    urdf: " + u + "\n    opw: irb6700_235_265\n" +
         "scanner: {robot: arm, T_tool0_scanner: {position: [0, 0, 0.14]}}\n" + part + "\n" + extra;
}

std::string error_of(const std::filesystem::path& p) {
  try {
    (void)load_cell(p, kPart);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Cell, AbbDualAsWritten) {
  const Cell c = cell_by_name_or_file("abb-dual", kData, kPart);
  EXPECT_EQ(c.name, "abb-dual");
  ASSERT_EQ(c.robots.size(), 2u);
  EXPECT_EQ(c.num_axes(), 12);
  EXPECT_EQ(c.turntable_axis(), -1);
  EXPECT_EQ(c.robots[0].opw_preset, "irb4600_60_205");
  EXPECT_EQ(c.robots[1].opw_preset, "irb6700_235_265");
  EXPECT_EQ(c.part.mount, PartMount::kRobot);
  EXPECT_EQ(c.part.robot, 0);
  EXPECT_EQ(c.scanner.robot, 1);
  EXPECT_LT((c.scanner.tool0_T_scanner.translation() - Vec3(0, 0, 0.14)).norm(), 1e-12);
  EXPECT_LT((c.scanner.box_size - Vec3(0.25, 0.12, 0.15)).norm(), 1e-12);
  EXPECT_LT((c.part.tool0_T_part.translation() - Vec3(0, 0, 0.15)).norm(), 1e-12);
  ASSERT_EQ(c.home.size(), 12u);
  EXPECT_NEAR(c.home[1], deg2rad(-30), 1e-12);
  EXPECT_NEAR(c.home[7], deg2rad(-40), 1e-12);
  ASSERT_EQ(c.obstacles.size(), 1u);
  EXPECT_TRUE(c.obstacles[0].floor);
  EXPECT_NEAR(c.obstacles[0].mesh.bounds().max.z(), 0.0, 1e-12);  // floor top at z = 0
  EXPECT_LT((c.sampling.center - Vec3(1.1, 0, 1.3)).norm(), 1e-12);
  EXPECT_LT((c.sampling.size - Vec3::Constant(0.5)).norm(), 1e-12);
  EXPECT_NEAR(c.sampling.range.z(), std::numbers::pi, 1e-12);
  EXPECT_EQ(c.part_mesh.num_triangles(), kPart.num_triangles());
  EXPECT_EQ(c.axis_names()[6], "scanner_arm/joint_1");
  EXPECT_NEAR(c.axis_speeds()[0], deg2rad(175), 2e-3);
  EXPECT_NEAR(c.axis_speeds()[6], deg2rad(100), 1e-6);
  EXPECT_TRUE(c.within_limits(c.home));
  EXPECT_EQ(c.validate(), "");
}

TEST(Cell, BasePosesPlaceTheZeroPoses) {
  // README zero poses: 4600 tool0 at (1.270, 0, 1.570), 6700 at (1.7025, 0, 2.115), both with z
  // along base x. The 4600 stands at the origin; the 6700 at (2.6, 0, 0) turned by 180 deg, so its
  // tool0 is at (2.6 - 1.7025, 0, 2.115) pointing along -x.
  const Cell c = cell_by_name_or_file("abb-dual", kData, kPart);
  const CellConfiguration zero(12, 0.0);
  const Iso3 a = c.world_T_tool0(zero, 0), b = c.world_T_tool0(zero, 1);
  EXPECT_LT((a.translation() - Vec3(1.270, 0, 1.570)).norm(), 1e-9);
  EXPECT_LT((b.translation() - Vec3(0.8975, 0, 2.115)).norm(), 1e-9);
  EXPECT_LT((a.linear().col(2) - Vec3::UnitX()).norm(), 1e-9);
  EXPECT_LT((b.linear().col(2) + Vec3::UnitX()).norm(), 1e-9);
  // The part 0.15 m along tool0 z, the scanner 0.14 m along the 6700's tool0 z.
  EXPECT_LT((c.world_T_part(zero).translation() - Vec3(1.42, 0, 1.57)).norm(), 1e-9);
  EXPECT_LT((c.world_T_scanner(zero).translation() - Vec3(0.7575, 0, 2.115)).norm(), 1e-9);
  const Iso3 ps = c.part_T_scanner(zero);
  EXPECT_LT((ps.translation() - c.world_T_part(zero).inverse() * Vec3(0.7575, 0, 2.115)).norm(),
            1e-9);
}

TEST(Cell, SingleTurntable) {
  const Cell c = cell_by_name_or_file("single-turntable", kData, kPart);
  ASSERT_EQ(c.robots.size(), 1u);
  EXPECT_EQ(c.num_axes(), 7);
  EXPECT_EQ(c.turntable_axis(), 6);
  EXPECT_EQ(c.part.mount, PartMount::kTurntable);
  EXPECT_NEAR(c.part.turntable.max_speed, deg2rad(90), 1e-12);
  EXPECT_NEAR(c.axis_upper()[6], std::numbers::pi, 1e-12);
  EXPECT_EQ(c.axis_names()[6], "turntable");
  // Part at the table axis (1.6, 0, 0.7) + 0.1 up, rotated about z by the axis value; a point
  // at (0.1, 0, 0) in the part frame turns with it.
  CellConfiguration q = c.home;
  q[6] = std::numbers::pi / 2;
  const Iso3 wp = c.world_T_part(q);
  EXPECT_LT((wp.translation() - Vec3(1.6, 0, 0.8)).norm(), 1e-12);
  EXPECT_LT((wp * Vec3(0.1, 0, 0) - Vec3(1.6, 0.1, 0.8)).norm(), 1e-12);
}

// The KUKA and FANUC cells as their YAML files say: controller family, capture trigger, the
// turntable as the 7th axis, the URDF's limits (FANUC narrowed by the soft limits), KUKA HOME.
TEST(Cell, KukaTurntableAndFanucFixedAsWritten) {
  const Cell k = cell_by_name_or_file("kuka-turntable", kData, kPart);
  EXPECT_EQ(k.controller, io::ControllerFamily::kKuka);
  EXPECT_EQ(k.num_axes(), 7);
  EXPECT_EQ(k.robots[0].opw_preset, "kr16_2");
  EXPECT_EQ(k.robots[0].model->joint_names()[0], "joint_a1");
  EXPECT_EQ(k.trigger.output, 1);
  EXPECT_NEAR(k.trigger.wait, 0.8, 1e-15);
  EXPECT_NEAR(k.home[1], deg2rad(-90), 1e-12);  // KUKA HOME {A2 -90, A3 90}
  EXPECT_NEAR(k.home[2], deg2rad(90), 1e-12);
  // KR 16-2 limits from its URDF (README: -155/+35 on A2, 615 deg/s on A6).
  EXPECT_NEAR(k.axis_lower()[1], deg2rad(-155), 1e-9);
  EXPECT_NEAR(k.axis_upper()[1], deg2rad(35), 1e-9);
  EXPECT_NEAR(k.axis_speeds()[5], deg2rad(615), 1e-6);
  io::RobotProgram prog;
  describe_program_axes(k, 0, true, prog);
  ASSERT_EQ(prog.joint_names.size(), 7u);
  EXPECT_EQ(prog.joint_names[5], "joint_a6");
  EXPECT_EQ(prog.joint_names[6], "turntable");
  EXPECT_NEAR(prog.upper[6], std::numbers::pi, 1e-12);

  const Cell f = cell_by_name_or_file("fanuc-fixed", kData, kPart);
  EXPECT_EQ(f.controller, io::ControllerFamily::kFanuc);
  EXPECT_EQ(f.num_axes(), 6);
  EXPECT_EQ(f.part.mount, PartMount::kTable);
  EXPECT_NEAR(f.axis_upper()[1], deg2rad(90), 1e-9);    // soft limit (URDF: 160)
  EXPECT_NEAR(f.axis_lower()[2], deg2rad(-100), 1e-9);  // soft limit (URDF: -185)
  EXPECT_NEAR(f.axis_upper()[2], 4.766843, 1e-9);       // the URDF's own value kept
  EXPECT_NEAR(f.axis_speeds()[0], deg2rad(195), 1e-5);
  // The views in the scanner robot's base frame: the base is at the origin, so they equal
  // world_T_scanner; in the part frame they equal part_T_scanner.
  const auto lists = view_pose_lists(f, {f.home});
  ASSERT_EQ(lists.size(), 2u);
  EXPECT_EQ(lists[0].frame_id, "part");
  EXPECT_EQ(lists[1].frame_id, "base_link");
  EXPECT_TRUE(lists[0].poses[0].isApprox(f.part_T_scanner(f.home), 1e-12));
  EXPECT_TRUE(lists[1].poses[0].isApprox(f.world_T_scanner(f.home), 1e-12));
  // Bundled defaults: a cell without the new keys is ABB with the default trigger.
  const Cell a = cell_by_name_or_file("abb-dual", kData, kPart);
  EXPECT_EQ(a.controller, io::ControllerFamily::kAbb);
  EXPECT_EQ(a.trigger.output, io::CaptureTrigger{}.output);
}

TEST(Cell, ControllerTriggerAndSoftLimitErrors) {
  const auto dir = temp_dir();
  struct Case {
    std::string name, extra, expect;
  };
  const Case cases[] = {
      {"family.yaml", "controller: yaskawa", "unknown family 'yaskawa'"},
      {"trigkey.yaml", "capture_trigger: {output: 2, wiat_s: 1}", "unknown key 'wiat_s'"},
      {"trigmap.yaml", "capture_trigger: 3", "expected a map"},
      {"trigout.yaml", "capture_trigger: {output: 0}", "output must be >= 1"},
      {"trigint.yaml", "capture_trigger: {output: 1.5}", "expected an integer"},
      {"trigwait.yaml", "capture_trigger: {wait_s: -1}", "wait must be >= 0"},
      {"trigok.yaml", "controller: fanuc\ncapture_trigger: {output: 7, done_input: 3, wait_s: 0.5}",
       ""},
  };
  for (const Case& c : cases) {
    const auto p = dir / c.name;
    const std::string& extra = c.extra;
    std::ofstream(p) << yaml_cell("part: {table: {}}", extra);
    const std::string msg = error_of(p);
    if (c.expect.empty()) {
      EXPECT_EQ(msg, "") << c.name;
      const Cell cell = load_cell(p, kPart);
      EXPECT_EQ(cell.controller, io::ControllerFamily::kFanuc);
      EXPECT_EQ(cell.trigger.output, 7);
      EXPECT_EQ(cell.trigger.done_input, 3);
      EXPECT_NEAR(cell.trigger.wait, 0.5, 1e-15);
      EXPECT_NEAR(cell.trigger.pulse, io::CaptureTrigger{}.pulse, 1e-15);  // default kept
      continue;
    }
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    EXPECT_EQ(msg.rfind(p.string() + ": ", 0), 0u) << msg;
  }
  // Soft limits: inside the URDF range, six pairs; robot entries reject unknown keys.
  const auto u = (kData / "robots/abb_irb6700_235_265/abb_irb6700_235_265.urdf").string();
  const auto robot = [&](const std::string& more) {
    return "robots:\n  - {name: arm, urdf: " + u + ", opw: irb6700_235_265" + more +
           "}\nscanner: {robot: arm}\npart: {table: {}}\n";
  };
  const Case limits[] = {
      {"wide.yaml",
       ", limits_deg: [[-180, 170], [-65, 85], [-180, 70], [-300, 300], [-130, 130], "
       "[-360, 360]]",
       "outside the URDF range"},
      {"five.yaml", ", limits_deg: [[-10, 10], [-10, 10], [-10, 10], [-10, 10], [-10, 10]]",
       "6 [lower, upper] pairs"},
      {"order.yaml",
       ", limits_deg: [[10, -10], [-10, 10], [-10, 10], [-10, 10], [-10, 10], [-10, 10]]",
       "lower above upper"},
      {"robotkey.yaml", ", limit_deg: 3", "unknown key 'limit_deg'"},
  };
  for (const Case& c : limits) {
    const auto p = dir / c.name;
    std::ofstream(p) << robot(c.extra);
    const std::string msg = error_of(p);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
  }
  const auto p = dir / "narrow.yaml";
  std::ofstream(p) << robot(
      ", limits_deg: [[-90, 90], [-65, 85], [-180, 70], [-300, 300], [-130, 130], [-360, 360]]");
  const Cell c = load_cell(p, kPart);
  EXPECT_NEAR(c.axis_lower()[0], deg2rad(-90), 1e-12);
  EXPECT_NEAR(c.axis_upper()[0], deg2rad(90), 1e-12);
  std::filesystem::remove_all(dir);
}

TEST(Cell, TableMountAndFileLookup) {
  const auto dir = temp_dir();
  const auto p = dir / "table.yaml";
  std::ofstream(p) << yaml_cell(
      "part: {table: {position: [1.5, 0, 0.5], rpy_deg: [0, 0, 90]}}",
      "obstacles: {boxes: [{name: bench, size: [1, 1, 0.4], pose: {position: [1.5, 0, 0.2]}}]}");
  const Cell c = cell_by_name_or_file(p.string(), kData, kPart);
  EXPECT_EQ(c.part.mount, PartMount::kTable);
  EXPECT_EQ(c.num_axes(), 6);
  const CellConfiguration q(6, 0.0);
  EXPECT_LT((c.world_T_part(q) * Vec3(1, 0, 0) - Vec3(1.5, 1, 0.5)).norm(), 1e-12);
  ASSERT_EQ(c.obstacles.size(), 1u);
  EXPECT_TRUE(c.obstacles[0].box);
  EXPECT_NEAR(c.obstacles[0].mesh.bounds().max.z(), 0.4, 1e-12);
  EXPECT_EQ(c.name, "table");  // defaults to the file stem
  std::filesystem::remove_all(dir);
}

TEST(Cell, BundledNames) {
  const auto names = bundled_cells(kData);
  EXPECT_NE(std::find(names.begin(), names.end(), "abb-dual"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "single-turntable"), names.end());
  try {
    (void)cell_by_name_or_file("no-such-cell", kData, kPart);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("abb-dual"), std::string::npos) << e.what();
  }
}

TEST(Cell, ErrorsNameTheFileOnOneLine) {
  const auto dir = temp_dir();
  struct Case {
    std::string name, text, expect;
  };
  const auto u46 = (kData / "robots/abb_irb4600_60_205/abb_irb4600_60_205.urdf").string();
  const Case cases[] = {
      {"syntax.yaml", "robots: [\n", "YAML error"},
      {"norobot.yaml", yaml_cell("part: {robot: nobody, T_tool0_part: {}}"),
       "no robot named 'nobody'"},
      {"twoparts.yaml", yaml_cell("part: {table: {}, turntable: {}}"), "exactly one"},
      {"home.yaml", yaml_cell("part: {table: {}}", "home: [0, 0, 0]"), "home"},
      {"homelimits.yaml", yaml_cell("part: {table: {}}", "home: [0, 100, 0, 0, 0, 0]"), "limits"},
      {"key.yaml", yaml_cell("part: {table: {}}", "obstacle: {}"), "unknown key 'obstacle'"},
      {"valid.yaml", yaml_cell("part: {table: {}}"), ""},
      // A typo in a nested map is an error, not a silent default.
      {"turntable.yaml", yaml_cell("part: {turntable: {sped_deg: 90}}"),
       "part.turntable: unknown key 'sped_deg'"},
      {"scannerkey.yaml",
       [] {
         std::string t = yaml_cell("part: {table: {}}");
         t.replace(t.find("scanner: {"), 10, "scanner: {bx: 1, ");
         return t;
       }(),
       "scanner: unknown key 'bx'"},
      {"floor.yaml", yaml_cell("part: {table: {}}", "obstacles: {floor: {zz: 0}}"),
       "obstacles.floor: unknown key 'zz'"},
      {"opw.yaml",
       "robots:\n  - {name: a, urdf: " + u46 +
           ", opw: irb6700_235_265}\nscanner: {robot: a}\npart: {table: {}}\n",
       "disagrees with the URDF chain"},
      {"urdf.yaml", "robots:\n  - {name: a, urdf: nothere.urdf, opw: irb6700_235_265}\n",
       "nothere.urdf"},
  };
  for (const Case& c : cases) {
    const auto p = dir / c.name;
    std::ofstream(p) << c.text;
    const std::string msg = error_of(p);
    if (c.expect.empty()) {
      EXPECT_EQ(msg, "") << c.name;  // the valid control case
      continue;
    }
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    if (c.name != "urdf.yaml") {
      EXPECT_EQ(msg.rfind(p.string() + ": ", 0), 0u) << msg;
    }
  }
  std::filesystem::remove_all(dir);
}

// Accelerations and the motion options: as written (deg/s^2 -> rad/s^2), the documented default
// max_speed / kDefaultRampSeconds where the YAML gives none, and errors naming the key.
TEST(Cell, AccelerationsAndMotionOptions) {
  const Cell abb = cell_by_name_or_file("abb-dual", kData, kPart);
  const auto acc = abb.axis_accelerations();
  ASSERT_EQ(acc.size(), 12u);
  const double written[12] = {440, 440, 440, 830, 830, 1200, 200, 180, 180, 490, 340, 540};
  for (int j = 0; j < 12; ++j) EXPECT_NEAR(acc[j], deg2rad(written[j]), 1e-12) << j;
  EXPECT_TRUE(abb.robots[0].acceleration_given);
  EXPECT_DOUBLE_EQ(abb.motion.speed_fraction, 1.0);
  EXPECT_TRUE(abb.motion.blend);
  const Cell kuka = cell_by_name_or_file("kuka-turntable", kData, kPart);
  EXPECT_NEAR(kuka.axis_accelerations()[6], deg2rad(180), 1e-12);  // the turntable

  const auto dir = temp_dir();
  const auto p = dir / "default.yaml";
  std::ofstream(p) << yaml_cell("part: {table: {}}",
                                "motion: {speed_percent: 50, acceleration_percent: 25, "
                                "blend: false}");
  const Cell d = load_cell(p, kPart);
  EXPECT_FALSE(d.robots[0].acceleration_given);
  for (int j = 0; j < 6; ++j) {
    EXPECT_NEAR(d.axis_accelerations()[j], d.axis_speeds()[j] / kDefaultRampSeconds, 1e-12);
  }
  EXPECT_DOUBLE_EQ(d.motion.speed_fraction, 0.5);
  EXPECT_DOUBLE_EQ(d.motion.acceleration_fraction, 0.25);
  EXPECT_FALSE(d.motion.blend);

  const auto u = (kData / "robots/abb_irb6700_235_265/abb_irb6700_235_265.urdf").string();
  struct Case {
    std::string name, text, expect;
  };
  const Case cases[] = {
      {"acc5.yaml",
       "robots:\n  - {name: arm, urdf: " + u +
           ", opw: irb6700_235_265, acceleration_deg: [1, 2, 3, 4, 5]}\nscanner: {robot: arm}\n"
           "part: {table: {}}\n",
       "acceleration_deg"},
      {"acc0.yaml",
       "robots:\n  - {name: arm, urdf: " + u +
           ", opw: irb6700_235_265, acceleration_deg: [1, 2, 0, 4, 5, 6]}\nscanner: {robot: arm}"
           "\npart: {table: {}}\n",
       "must be > 0"},
      {"speed.yaml", yaml_cell("part: {table: {}}", "motion: {speed_percent: 120}"),
       "speed_percent must be in (0, 100]"},
      {"blend.yaml", yaml_cell("part: {table: {}}", "motion: {blend: maybe}"),
       "motion.blend: expected true or false"},
      {"mkey.yaml", yaml_cell("part: {table: {}}", "motion: {zone: z10}"), "unknown key 'zone'"},
  };
  for (const Case& c : cases) {
    const auto f = dir / c.name;
    std::ofstream(f) << c.text;
    const std::string msg = error_of(f);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.name << ": " << msg;
    EXPECT_EQ(msg.rfind(f.string() + ": ", 0), 0u) << msg;
  }
  std::filesystem::remove_all(dir);
}
