// The sparse planner end to end on generated shapes: stated coverage within a stated number of
// views, determinism across thread counts, and the "no plan" errors.
#include <gtest/gtest.h>

#include "sightline/core/error.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/planner/view_planner.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "testing/test_part.hpp"

using namespace sightline;

namespace {

using test_data::Part;

Part make_part(TriangleMesh mesh, double delta) {
  return test_data::make_part(std::move(mesh), delta, 5);
}

ViewPlan plan(const Part& part, double delta, int threads = 0, std::uint64_t seed = 1,
              ViewMethod method = ViewMethod::kSparse) {
  const SimulationScene scene(part.points, *part.caster);
  ViewPlannerOptions o;
  o.method = method;
  o.spec.delta_max = delta;
  o.seed = seed;
  o.threads = threads;
  return plan_views(part.mesh, scene, ScannerModel::gocator3520(), o);
}

}  // namespace

// A sphere of radius 60 mm fits the Gocator's footprint (about 190 x 260 mm at mid-DOF); one view
// sees a cap limited by the 70 deg incidence (a third of the sphere at most), and six caps in
// octahedral directions cover it (their half-angle 70 deg exceeds the 54.7 deg needed).
TEST(SparsePlanner, SphereIsCoveredBySixViews) {
  const Part part = make_part(shapes::sphere(0.06, 4), 0.002);
  const ViewPlan p = plan(part, 0.002);
  ASSERT_EQ(p.evaluation.curve.size(), 20u);
  EXPECT_LE(p.evaluation.curve[0], 0.34);  // one cap: (1 - cos 70deg) / 2 = 0.329 + sampling noise
  EXPECT_GE(p.evaluation.c6, 0.95);
  EXPECT_GE(p.evaluation.curve.back(), 0.99);
  EXPECT_EQ(p.candidates.visibility.validate(), "");
  // Greedy curve is non-decreasing and C_k <= k * C_1 (union bound).
  for (std::size_t k = 1; k < p.evaluation.curve.size(); ++k) {
    EXPECT_GE(p.evaluation.curve[k], p.evaluation.curve[k - 1]);
    EXPECT_LE(p.evaluation.curve[k], double(k + 1) * p.evaluation.curve[0] + 1e-12);
  }
}

// A box with a deep pocket: the pocket floor (50 x 50 mm, 70 mm deep) is seen only from views
// looking nearly straight in; the plan must still reach 90 % within 20 views.
TEST(SparsePlanner, BoxWithDeepCavity) {
  const Part part = make_part(shapes::box_with_cavity(Vec3(0.16, 0.12, 0.1), 0.05, 0.07), 0.002);
  const ViewPlan p = plan(part, 0.002);
  EXPECT_GE(p.evaluation.curve.back(), 0.90);
  EXPECT_GE(p.evaluation.c6, 0.75);
}

// A thin-walled cup: its inside is visible only from above; the plan must cover 90 % in 20 views.
TEST(SparsePlanner, ThinWalledCup) {
  const Part part = make_part(shapes::cup(0.06, 0.12, 0.004, 48), 0.002);
  const ViewPlan p = plan(part, 0.002);
  EXPECT_GE(p.evaluation.curve.back(), 0.90);
}

TEST(SparsePlanner, SameSeedSamePlanAnyThreadCount) {
  const Part part = make_part(shapes::cup(0.06, 0.12, 0.004, 48), 0.003);
  const ViewPlan a = plan(part, 0.003, 1, 9);
  const ViewPlan b = plan(part, 0.003, 2, 9);
  EXPECT_EQ(a.candidates.visibility, b.candidates.visibility);
  ASSERT_EQ(a.candidates.views.size(), b.candidates.views.size());
  for (std::size_t j = 0; j < a.candidates.views.size(); ++j) {
    EXPECT_EQ(a.candidates.views[j].position, b.candidates.views[j].position);
    EXPECT_EQ(a.candidates.views[j].orientation.coeffs(),
              b.candidates.views[j].orientation.coeffs());
  }
  EXPECT_EQ(a.greedy.views, b.greedy.views);
  EXPECT_EQ(a.rays_cast, b.rays_cast);  // the statistics too
  EXPECT_EQ(a.poses_simulated, b.poses_simulated);
}

TEST(SparsePlanner, BaselinesRunAndAreEvaluatedTheSameWay) {
  const Part part = make_part(shapes::sphere(0.06, 4), 0.003);
  for (ViewMethod m : {ViewMethod::kOffsetDof, ViewMethod::kPotentialField}) {
    if (!view_method_available(m)) continue;
    const ViewPlan p = plan(part, 0.003, 0, 1, m);
    // n_cams = area / (20 delta^2) = 4 pi 0.06^2 / (20 * 9e-6) = 251 (decimation may leave fewer).
    EXPECT_NEAR(double(p.baseline_requested), 4 * M_PI * 0.06 * 0.06 / (20 * 9e-6), 2.0);
    EXPECT_GT(p.candidates.views.size(), 100u);
    EXPECT_GE(p.evaluation.c6, 0.9) << to_string(m);
  }
}

TEST(SparsePlanner, NoPlanForAPartSmallerThanDeltaMax) {
  // A 0.8 mm ball at 1 mm spacing: sampling still places a point on it, but there is no surface
  // to measure at that spacing; the error says so (and suggests the units).
  const Part part = make_part(shapes::sphere(0.0004, 2), 0.001);
  ASSERT_GT(part.points.size(), 0u);
  try {
    plan(part, 0.001);
    FAIL() << "a plan for a part smaller than delta_max";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("no plan"), std::string::npos) << what;
    EXPECT_NE(what.find("below delta_max"), std::string::npos) << what;
  }
  // Just above delta_max it plans.
  const Part ok = make_part(shapes::sphere(0.003, 2), 0.001);
  EXPECT_GT(plan(ok, 0.001).evaluation.c6, 0.9);
}

TEST(SparsePlanner, NoPlanWhenNothingIsVisible) {
  // Enclosed in a closed box whose inward-facing walls occlude everything, no scanner pose
  // outside can see the part.
  TriangleMesh enclosed = shapes::sphere(0.02, 3);
  TriangleMesh shell = shapes::box(Vec3(0.3, 0.3, 0.3));
  Part part;
  part.mesh = enclosed;
  SamplingOptions so;
  so.delta_max = 0.003;
  part.points = sample_surface(enclosed, so).points;
  TriangleMesh all = enclosed;
  all.append(shell);
  part.caster = make_embree_caster(all);
  EXPECT_THROW(
      {
        try {
          plan(part, 0.003);
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("no plan"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
}
