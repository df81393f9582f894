// The scan check: ICP recovers known rigid motions (the virtual scanner's pose errors, so the
// truth is known exactly), the check of a plan's own noiseless scans gives the plan's coverage,
// gap planning covers a region the first scans left out, and bad input gives one-line errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "sightline/check/check_run.hpp"
#include "sightline/core/error.hpp"
#include "sightline/io/scan_ply.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/pipeline/plan.hpp"
#include "sightline/scan/virtual_scan.hpp"

namespace sightline {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

PartSettings settings_mm() {
  PartSettings s;
  s.units = InputUnits::kMetre;
  s.delta_max = 1e-3;
  return s;
}

// An asymmetric block (no continuous symmetry, every view sees three faces), 120 x 80 x 50 mm.
Part block_part() {
  return Part::from_mesh(shapes::box(Vec3(0.12, 0.08, 0.05), 4), settings_mm(), "block");
}

std::vector<Pose> corner_views() {
  std::vector<Pose> v;
  // Along the cube diagonals: every view sees three faces at about 55 deg of incidence, so each
  // view alone fixes all six degrees of freedom (a face near 70 deg drops out, see ScanNoise).
  for (const Vec3& d : {Vec3(1, 1, 1), Vec3(-1, 1, 1), Vec3(1, -1, 1), Vec3(-1, -1, -1)}) {
    const Vec3 dir = d.normalized();
    v.push_back(pose_looking_along(0.36 * dir, -dir));
  }
  return v;
}

std::vector<ViewCloud> clouds_of(const ScanResult& r) {
  std::vector<ViewCloud> c;
  for (std::size_t v = 0; v < r.views.size(); ++v)
    c.push_back({r.views[v].points, r.views[v].normals, r.views[v].planned,
                 "view " + std::to_string(v), int(v)});
  return c;
}

double angle_between(const Pose& a, const Pose& b) {
  return Eigen::AngleAxisd((a.inverse() * b).orientation).angle();
}

TEST(ScanCheck, IcpRecoversAKnownRigidMotionExactlyWithoutNoise) {
  const Part part = block_part();
  const auto views = corner_views();
  ScanOptions so;
  so.spec = part.spec();
  so.subsample = 3;
  so.noise = false;
  so.pose_error_position = 6e-3;
  so.pose_error_angle = 0.4 * kDeg;
  so.seed = 4;
  const ScanResult scan = scan_views(part.mesh(), part.scene().caster(), part.scanner(), views, so);
  const CheckResult r = check_scans(part, clouds_of(scan), CheckOptions{});
  ASSERT_EQ(r.views.size(), views.size());
  for (std::size_t v = 0; v < views.size(); ++v) {
    SCOPED_TRACE(v);
    EXPECT_TRUE(r.views[v].converged) << r.views[v].problem;
    // Where the scanner really was (the pose error the scan drew): recovered to 10 um, 0.002 deg.
    EXPECT_LT((r.views[v].aligned.position - scan.views[v].actual.position).norm(), 1e-5);
    EXPECT_LT(angle_between(r.views[v].aligned, scan.views[v].actual), 0.002 * kDeg);
    EXPECT_GT(r.views[v].correction_m, 1e-3);  // it did have to move
  }
  EXPECT_LT(r.coverage_before, r.coverage);
  EXPECT_LT(r.deviation.rms, 1e-5);
}

TEST(ScanCheck, IcpRecoversAKnownRigidMotionWithinTheNoiseBound) {
  const Part part = block_part();
  const auto views = corner_views();
  ScanOptions so;
  so.spec = part.spec();
  so.subsample = 3;
  so.pose_error_position = 6e-3;
  so.pose_error_angle = 0.4 * kDeg;
  so.seed = 5;
  const ScanResult scan = scan_views(part.mesh(), part.scene().caster(), part.scanner(), views, so);
  const CheckResult r = check_scans(part, clouds_of(scan), CheckOptions{});
  const double sigma = part.scanner().noise.sigma(0.36);  // about 20 um
  for (std::size_t v = 0; v < views.size(); ++v) {
    SCOPED_TRACE(v);
    EXPECT_TRUE(r.views[v].converged) << r.views[v].problem;
    // Tens of thousands of points of sigma 20 um: the pose is far better than one sigma.
    EXPECT_LT((r.views[v].aligned.position - scan.views[v].actual.position).norm(), sigma)
        << (r.views[v].aligned.position - scan.views[v].actual.position).transpose() << " fit "
        << r.views[v].fitness << " rmse " << r.views[v].rmse << " pts " << r.views[v].icp_points
        << " drop " << scan.views[v].counts.dropouts << " out " << scan.views[v].counts.outliers;
    EXPECT_LT(angle_between(r.views[v].aligned, scan.views[v].actual), 0.01 * kDeg);
  }
  // The deviation is the model's noise: RMS about sigma (outliers beyond the tolerance excluded).
  EXPECT_NEAR(r.deviation.rms, sigma, 0.5 * sigma);
}

TEST(ScanCheck, NoiselessScansOfAPlanMeasureThePlansCoverage) {
  const Part part =
      Part::from_mesh(shapes::sphere(0.06, 5), settings_mm(), "sphere");  // 60 mm radius
  PlanSettings ps;
  ps.coverage = 0.9;
  const PartPlan plan = plan_part(part, ps);
  ASSERT_TRUE(plan.selection);
  std::vector<Pose> views;
  for (std::size_t j : plan.selection->ordered) views.push_back(plan.views.candidates.views[j]);
  ScanOptions so;
  so.spec = part.spec();
  so.noise = false;
  const ScanResult scan = scan_views(part.mesh(), part.scene().caster(), part.scanner(), views, so);
  const CheckResult r = check_scans(part, clouds_of(scan), CheckOptions{});
  EXPECT_TRUE(r.aligned);
  EXPECT_NEAR(r.coverage, plan.selection->cover.coverage, 0.005);
  EXPECT_NEAR(r.coverage_before, plan.selection->cover.coverage, 0.005);
  EXPECT_EQ(r.overlaps.size(), views.size() - 1);
}

TEST(ScanCheck, GapPlanningCoversARegionTheFirstScansLeftOut) {
  const Part part = block_part();
  // The first scans: three views, none of which sees the -z face.
  const auto all = corner_views();
  const std::vector<Pose> first(all.begin(), all.begin() + 3);
  ScanOptions so;
  so.spec = part.spec();
  so.subsample = 3;
  so.noise = false;
  const ScanResult scan = scan_views(part.mesh(), part.scene().caster(), part.scanner(), first, so);
  const CheckResult r = check_scans(part, clouds_of(scan), CheckOptions{});
  const SurfacePoints& sp = part.points();
  std::size_t bottom = 0, bottom_measured = 0;
  for (std::size_t i = 0; i < sp.size(); ++i)
    if (sp.normals[i].z() < -0.99) {
      ++bottom;
      bottom_measured += r.measured[i];
    }
  ASSERT_GT(bottom, 1000u);
  ASSERT_EQ(bottom_measured, 0u);
  ASSERT_LT(r.coverage, 0.9);
  // The largest unmeasured region is the bottom face (or contains it), facing -z.
  ASSERT_FALSE(r.regions.empty());
  EXPECT_LT(r.regions[0].normal.z(), -0.5);
  MeasuredStart start;
  start.measured = r.measured;
  start.last_pose = first.back();
  start.source = "check";
  PlanSettings ps;
  ps.coverage = 0.95;
  const PartPlan gaps = plan_gaps(part, ps, start);
  ASSERT_TRUE(gaps.selection);
  ASSERT_TRUE(gaps.gaps);
  EXPECT_GE(gaps.gaps->coverage_total, 0.95);
  EXPECT_TRUE(gaps.gaps->tour_from_last_pose);
  // Simulated on the whole part, the new views measure most of the bottom face.
  std::vector<Pose> added;
  for (std::size_t j : gaps.selection->ordered) added.push_back(gaps.views.candidates.views[j]);
  const SimulationResult sim = part.simulate(added);
  std::vector<std::uint8_t> seen(sp.size(), 0);
  for (std::size_t v = 0; v < added.size(); ++v)
    for (std::uint32_t i : sim.visibility.column(v)) seen[i] = 1;
  std::size_t bottom_new = 0;
  for (std::size_t i = 0; i < sp.size(); ++i)
    if (sp.normals[i].z() < -0.99) bottom_new += seen[i];
  EXPECT_GT(double(bottom_new), 0.8 * double(bottom));
  // Nothing left to plan: a one-line error.
  std::fill(start.measured.begin(), start.measured.end(), std::uint8_t{1});
  EXPECT_THAT([&] { (void)plan_gaps(part, ps, start); },
              ::testing::ThrowsMessage<Error>(HasSubstr("already meets")));
}

// check.json records the checked plan's last view: its pose, and for a cell plan the cell and the
// robots' configuration there, which plan --measured reads back exactly (the gap tour's start).
TEST(ScanCheck, RecordsTheCheckedPlansLastConfiguration) {
  viewer::PlanFile plan;
  plan.path = "plan.json";
  plan.candidates = corner_views();
  plan.selected = {2, 0};
  plan.cell = "abb-dual";
  plan.configurations = {{0.1, -0.2, 0.3, 0.4, -0.5, 0.6}, {0.1 / 3, -2.0 / 7, 1e-17, 0.5, 1, -1}};
  CheckResult r;
  const Part part = block_part();
  r.measured.assign(part.points().size(), 0);
  r.measured[3] = 1;
  CheckRun run{plan, 0.5, block_part(), {"a.ply"}, r};
  const fs::path file =
      fs::temp_directory_path() / ("sightline_check_last_" + std::to_string(getpid()) + ".json");
  { std::ofstream(file) << check_document(run, "regions.ply"); }
  const MeasuredStart start = read_measured(file, run.part);
  fs::remove(file);
  ASSERT_TRUE(start.last_pose && start.last_configuration);
  EXPECT_EQ(start.last_cell, "abb-dual");
  EXPECT_EQ(*start.last_configuration, plan.configurations.back());  // bit for bit
  EXPECT_LT((start.last_pose->position - plan.candidates[0].position).norm(), 1e-15);
  EXPECT_EQ(start.measured, r.measured);
}

TEST(ScanCheck, AScanFarFromThePartDoesNotConverge) {
  const Part part = block_part();
  const auto views = corner_views();
  ScanOptions so;
  so.spec = part.spec();
  so.subsample = 3;
  so.noise = false;
  const ScanResult scan = scan_views(part.mesh(), part.scene().caster(), part.scanner(), views, so);
  auto clouds = clouds_of(scan);
  clouds[1].initial.position += Vec3(0.3, 0, 0);  // 300 mm off
  const CheckResult r = check_scans(part, clouds, CheckOptions{});
  EXPECT_TRUE(r.views[0].converged);
  EXPECT_FALSE(r.views[1].converged);
  EXPECT_THAT(r.views[1].problem, HasSubstr("did not converge"));
  EXPECT_FALSE(r.aligned);
  EXPECT_EQ(r.view_measured[1], 0u);  // left out of the metrics
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(ScanCheck, BadScanFilesGiveOneLineErrors) {
  const fs::path dir = fs::temp_directory_path() / ("sightline_check_" + std::to_string(getpid()));
  fs::create_directories(dir);
  io::ScanCloud empty;
  empty.frame = "part";
  io::write_scan_ply(dir / "empty.ply", empty);
  io::ScanCloud one;
  one.frame = "scanner";
  one.points = {Vec3(0, 0, 0.3)};
  one.views = {7};
  io::write_scan_ply(dir / "view7.ply", one);
  const std::vector<Pose> planned(3);
  auto read = [&](const std::string& f, bool with_plan) {
    return error_of([&] {
      const std::vector<std::string> files{(dir / f).string()};
      (void)read_view_clouds(files, with_plan ? std::optional(planned) : std::nullopt);
    });
  };
  EXPECT_THAT(read("empty.ply", false), HasSubstr("the scan has no points"));
  EXPECT_THAT(read("view7.ply", true), HasSubstr("view 7 is not in the plan, which has 3"));
  EXPECT_THAT(read("view7.ply", false), HasSubstr("scanner frame: give --plan"));
  EXPECT_THAT(read("missing.ply", false), HasSubstr("no such scan file"));
  for (const std::string& e : {read("empty.ply", false), read("view7.ply", true)})
    EXPECT_EQ(e.find('\n'), std::string::npos);
  const Part part = block_part();
  EXPECT_THAT(error_of([&] { (void)check_scans(part, {}, CheckOptions{}); }),
              HasSubstr("no scans"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sightline
