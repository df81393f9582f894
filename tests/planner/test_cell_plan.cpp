// The plan in the bundled abb-dual cell on a generated part: reachable views only, every chosen
// configuration realises its viewpoint, every path leg re-validated, the cycle time adds up.
#include <gtest/gtest.h>

#include "sightline/core/error.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/planner/cell_plan.hpp"
#include "sightline/planner/view_planner.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "sightline/robot/cell.hpp"
#include "sightline/robot/collision.hpp"
#include "testing/published_fk.hpp"
#include "testing/test_part.hpp"

using namespace sightline;

namespace {

// The small budgets of these tests: 80 % coverage, 200 non-improving rounds.
CellPlanOptions quick_options() {
  CellPlanOptions co;
  co.cover.coverage_target = 0.8;
  co.cover.max_no_improve = 200;
  co.tour.max_no_improve = 200;
  return co;
}

}  // namespace

TEST(CellPlan, SphereInAbbDual) {
  const test_data::Part tp = test_data::make_part(shapes::sphere(0.08, 4), 0.003);
  const TriangleMesh& part = tp.mesh;
  const SurfacePoints& pts = tp.points;
  const SimulationScene scene(pts, *tp.caster);
  ViewPlannerOptions vo;
  vo.spec.delta_max = 0.003;
  const ViewPlan views = plan_views(part, scene, ScannerModel::gocator3520(), vo);

  const Cell cell =
      cell_by_name_or_file("abb-dual", std::string(SIGHTLINE_SOURCE_DIR) + "/data", part);
  const CollisionWorld world(cell);
  const CellPlanOptions co = quick_options();
  const CellPlan plan = plan_in_cell(world, views.candidates, co);

  EXPECT_GT(plan.reachable, 0u);
  EXPECT_LE(plan.reachable, plan.candidates);
  EXPECT_GE(plan.cover.coverage, 0.8);
  ASSERT_EQ(plan.ordered_views.size(), plan.configurations.size());
  // Each configuration realises its viewpoint (independent FK through the cell), within limits
  // and collision-free.
  CollisionChecker checker = world.checker();
  for (std::size_t k = 0; k < plan.ordered_views.size(); ++k) {
    const Iso3 got = cell.part_T_scanner(plan.configurations[k]);
    const Iso3 want = views.candidates.views[plan.ordered_views[k]].isometry();
    EXPECT_LT((got.translation() - want.translation()).norm(), 1e-6);
    EXPECT_LT(Eigen::AngleAxisd(got.linear().transpose() * want.linear()).angle(), 1e-6);
    EXPECT_TRUE(cell.within_limits(plan.configurations[k]));
    EXPECT_FALSE(checker.in_collision(plan.configurations[k]));
  }
  // Legs: home -> views -> home, each solved and densely re-validated, joined end to end.
  ASSERT_EQ(plan.legs.size(), plan.ordered_views.size() + 1);
  EXPECT_EQ(plan.failed_legs, 0u);
  for (std::size_t l = 0; l < plan.legs.size(); ++l) {
    const auto& w = plan.legs[l].path.waypoints;
    ASSERT_TRUE(plan.legs[l].valid) << plan.legs[l].problem;
    const auto& start = l == 0 ? cell.home : plan.configurations[l - 1];
    const auto& goal = l + 1 == plan.legs.size() ? cell.home : plan.configurations[l];
    EXPECT_EQ(w.front(), start);
    EXPECT_EQ(w.back(), goal);
  }
  // Cycle time = motion + one capture per view.
  EXPECT_NEAR(plan.cycle.capture_seconds,
              co.timing.capture_time * double(plan.ordered_views.size()), 1e-9);
  EXPECT_NEAR(plan.cycle.total_seconds, plan.cycle.motion_seconds + plan.cycle.capture_seconds,
              1e-9);
  // The tour is no worse than the nearest-neighbour baseline.
  EXPECT_LE(plan.tour.tour.cost, plan.nearest_neighbour.cost + 1e-9);
}

TEST(CellPlan, UnreachableTargetIsReported) {
  const test_data::Part tp = test_data::make_part(shapes::sphere(0.08, 3), 0.004);
  const TriangleMesh& part = tp.mesh;
  const SurfacePoints& pts = tp.points;
  const SimulationScene scene(pts, *tp.caster);
  ViewPlannerOptions vo;
  vo.spec.delta_max = 0.004;
  vo.refinement.steps = 0;
  ViewPlan views = plan_views(part, scene, ScannerModel::gocator3520(), vo);
  // Move every candidate 5 m away: nothing is reachable.
  for (Pose& v : views.candidates.views) v.position += Vec3(5, 0, 0);
  const Cell cell =
      cell_by_name_or_file("abb-dual", std::string(SIGHTLINE_SOURCE_DIR) + "/data", part);
  const CollisionWorld world(cell);
  try {
    (void)plan_in_cell(world, views.candidates, CellPlanOptions{});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no plan"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("reachable"), std::string::npos) << e.what();
  }
}

// The KUKA and FANUC cells plan the generated cup and cavity box: every view reachable through
// the cell's chain, every leg solved and re-validated, and the published FK values hold through
// the cell (its robot at the world origin: world_T_tool0 = the README's base_link -> tool0).
TEST(CellPlan, KukaAndFanucCellsPlanTheCupAndTheCavityBox) {
  const std::string data = std::string(SIGHTLINE_SOURCE_DIR) + "/data";
  const TriangleMesh parts[] = {shapes::cup(0.06, 0.12, 0.004, 32),
                                shapes::box_with_cavity(Vec3(0.16, 0.12, 0.1), 0.05, 0.07)};
  for (const char* name : {"kuka-turntable", "fanuc-fixed"}) {
    for (int k = 0; k < 2; ++k) {
      SCOPED_TRACE(std::string(name) + (k == 0 ? " cup" : " cavity box"));
      const test_data::Part tp = test_data::make_part(parts[k], 0.004);
      const SimulationScene scene(tp.points, *tp.caster);
      ViewPlannerOptions vo;
      vo.spec.delta_max = 0.004;
      vo.refinement.steps = 0;
      const ViewPlan views = plan_views(tp.mesh, scene, ScannerModel::gocator3520(), vo);
      const Cell cell = cell_by_name_or_file(name, data, tp.mesh);
      EXPECT_NE(cell.controller, io::ControllerFamily::kAbb);
      const CollisionWorld world(cell);
      const CellPlanOptions co = quick_options();
      const CellPlan plan = plan_in_cell(world, views.candidates, co);
      EXPECT_GE(plan.cover.coverage, 0.8);
      ASSERT_EQ(plan.legs.size(), plan.ordered_views.size() + 1);
      EXPECT_EQ(plan.failed_legs, 0u);
      for (const auto& leg : plan.legs) EXPECT_TRUE(leg.valid) << leg.problem;
      CollisionChecker checker = world.checker();
      for (std::size_t v = 0; v < plan.ordered_views.size(); ++v) {
        const CellConfiguration& q = plan.configurations[v];
        // Through the URDF chain (not the OPW model the search used).
        const CellRobot& r = cell.robots[0];
        const Iso3 tool0 = r.world_T_base * r.model->tip_pose(cell.robot_joints(q, 0));
        const Iso3 got = cell.world_T_part(q).inverse() * tool0 * cell.scanner.tool0_T_scanner;
        const Iso3 want = views.candidates.views[plan.ordered_views[v]].isometry();
        EXPECT_LT((got.translation() - want.translation()).norm(), 1e-6);
        EXPECT_LT(Eigen::AngleAxisd(got.linear().transpose() * want.linear()).angle(), 1e-6);
        EXPECT_TRUE(cell.within_limits(q));
        EXPECT_FALSE(checker.in_collision(q));
      }
    }
  }
}

TEST(CellPlan, PublishedFkHoldsThroughTheKukaAndFanucCells) {
  const std::string data = std::string(SIGHTLINE_SOURCE_DIR) + "/data";
  const TriangleMesh part = shapes::box(Vec3(0.1, 0.1, 0.1));
  const std::pair<const char*, const test_data::PublishedFkOne*> cells[] = {
      {"kuka-turntable", test_data::kPublishedFkKr16},
      {"fanuc-fixed", test_data::kPublishedFkM20ia}};
  for (const auto& [name, cases] : cells) {
    const Cell cell = cell_by_name_or_file(name, data, part);
    for (int k = 0; k < 5; ++k) {
      CellConfiguration q = cell.home;
      for (int j = 0; j < 6; ++j) q[std::size_t(j)] = cases[k].q[std::size_t(j)];
      const Iso3 opw = cell.world_T_tool0(q, 0);
      const Iso3 chain = cell.robots[0].world_T_base * cell.robots[0].model->tip_pose(cases[k].q);
      for (const Iso3& t : {opw, chain}) {
        EXPECT_LT((t.translation() - cases[k].p).norm(), 1e-9) << name << " case " << k;
        const Quat qt(t.linear());
        EXPECT_LT(std::min((qt.coeffs() - cases[k].quat.coeffs()).norm(),
                           (qt.coeffs() + cases[k].quat.coeffs()).norm()),
                  1e-9)
            << name << " case " << k;
      }
    }
  }
}

// The cell plan times its legs with the cell's accelerations, and the tour minimises the same
// model's rest-to-rest move time (recomputed here leg by leg); the cycle lies between the
// speed-only lower bound and stopping at every waypoint.
TEST(CellPlan, TourAndCycleUseTheAccelerationModel) {
  const test_data::Part tp = test_data::make_part(shapes::cup(0.06, 0.12, 0.004, 32), 0.004);
  const SimulationScene scene(tp.points, *tp.caster);
  ViewPlannerOptions vo;
  vo.spec.delta_max = 0.004;
  vo.refinement.steps = 0;
  const ViewPlan views = plan_views(tp.mesh, scene, ScannerModel::gocator3520(), vo);
  const Cell cell =
      cell_by_name_or_file("abb-dual", std::string(SIGHTLINE_SOURCE_DIR) + "/data", tp.mesh);
  const CollisionWorld world(cell);
  const CellPlanOptions co = quick_options();
  const CellPlan plan = plan_in_cell(world, views.candidates, co);
  ASSERT_EQ(plan.timing.max_acceleration, cell.axis_accelerations());
  const motion::JointSpace space{cell.axis_lower(), cell.axis_upper(), cell.axis_speeds()};
  std::vector<CellConfiguration> stops{cell.home};
  stops.insert(stops.end(), plan.configurations.begin(), plan.configurations.end());
  stops.push_back(cell.home);
  ASSERT_EQ(plan.tour.tour.leg_costs.size(), stops.size() - 1);
  for (std::size_t k = 0; k + 1 < stops.size(); ++k) {
    EXPECT_NEAR(plan.tour.tour.leg_costs[k],
                motion::segment_time(space, stops[k], stops[k + 1], plan.timing), 1e-9);
    // A straight leg is timed as the tour costed it.
    if (plan.legs[k].path.straight_line) {
      EXPECT_NEAR(plan.cycle.legs[k].motion_seconds, plan.tour.tour.leg_costs[k], 1e-9);
    }
  }
  EXPECT_GE(plan.cycle.total_seconds, plan.cycle.lower_bound_seconds);
  EXPECT_LE(plan.cycle.total_seconds, plan.cycle.stop_seconds + 1e-9);
  EXPECT_GT(plan.cycle.total_seconds, plan.cycle.lower_bound_seconds + 0.1 * plan.legs.size());

  // The speed-only options reproduce the earlier model exactly: cycle = its lower bound.
  CellPlanOptions old = co;
  old.cell_timing = false;
  old.tour_speed_only = true;
  const CellPlan before = plan_in_cell(world, views.candidates, old);
  EXPECT_FALSE(before.timing.accelerated());
  EXPECT_NEAR(before.cycle.total_seconds, before.cycle.lower_bound_seconds, 1e-12);
}
