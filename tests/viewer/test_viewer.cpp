// The viewer stage: the renderer on analytic scenes, primary rays against the brute-force oracle,
// plan files read back (good and bad), and the command line's view/render on bad input.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include "testing/cli_run.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "sightline/mesh/mesh_io.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/pipeline/plan.hpp"
#include "sightline/viewer/plan_file.hpp"
#include "sightline/viewer/render.hpp"
#include "sightline/viewer/viewer.hpp"

namespace fs = std::filesystem;
using namespace sightline;
using namespace sightline::viewer;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("sightline_viewer_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void save_mm(const fs::path& path, TriangleMesh mesh) {
  mesh.transform(1000.0, Vec3::Zero());
  save_mesh_ply(path, mesh);
}

// Looking down -z from (0, 0, 1) at the origin, up = +y, fov_y 90 deg: f = height / 2.
PinholeCamera down_camera(int w, int h) {
  return PinholeCamera::look_at(Vec3(0, 0, 1), Vec3::Zero(), Vec3::UnitY(), std::numbers::pi / 2, w,
                                h);
}

int colour_distance(const Rgb& a, const Rgb& b) {
  int d = 0;
  for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int(a[k]) - int(b[k])));
  return d;
}

}  // namespace

TEST(RayCasterIntersect, EmbreeAgreesWithBruteForce) {
  const TriangleMesh mesh = shapes::cup(0.05, 0.1, 0.004, 24);
  const auto embree = make_embree_caster(mesh);
  const auto brute = make_brute_force_caster(mesh);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> origins, dirs;
  for (int i = 0; i < 2000; ++i) {
    origins.emplace_back(0.3 * u(rng), 0.3 * u(rng), 0.3 * u(rng));
    const Vec3 target(0.04 * u(rng), 0.04 * u(rng), 0.05 + 0.05 * u(rng));
    dirs.push_back((target - origins.back()).normalized());
  }
  std::vector<RayHit> a(origins.size()), b(origins.size());
  embree->intersect(origins, dirs, a);
  brute->intersect(origins, dirs, b);
  int hits = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].hit(), b[i].hit()) << "ray " << i;
    if (!a[i].hit()) continue;
    ++hits;
    EXPECT_NEAR(a[i].t, b[i].t, 1e-5) << "ray " << i;
  }
  EXPECT_GT(hits, 1000);
  // t_max cuts hits beyond it.
  std::vector<RayHit> c(origins.size());
  embree->intersect(origins, dirs, c, 0.05);
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c[i].hit()) {
      EXPECT_LE(c[i].t, 0.05 + 1e-6);
    }
  }
  std::vector<RayHit> wrong(3);
  EXPECT_THROW(embree->intersect(origins, dirs, wrong), Error);
}

TEST(Render, SphereSilhouetteRadiusInPixels) {
  const double r = 0.1, dist = 1.0;
  const TriangleMesh sphere = shapes::sphere(r, 5);
  const auto caster = make_embree_caster(sphere);
  RenderScene scene;
  scene.mesh = &sphere;
  scene.caster = caster.get();
  const int w = 400, h = 400;
  const PinholeCamera cam = down_camera(w, h);
  const Image img = render(scene, cam);
  // Exact: the silhouette cone's half angle is asin(r / d), its image radius f tan(asin(r / d)).
  const double expected = cam.focal_px * std::tan(std::asin(r / dist));
  std::size_t covered = 0;
  int left = w, right = -1;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (img.at(x, y) != scene.background) {
        ++covered;
        if (y == h / 2) left = std::min(left, x), right = std::max(right, x);
      }
  const double from_area = std::sqrt(double(covered) / std::numbers::pi);
  EXPECT_NEAR(from_area, expected, 1.0) << "expected " << expected << " px";
  EXPECT_NEAR(0.5 * (right - left + 1), expected, 1.0);
  // The centre faces the head light: full brightness of the base colour.
  EXPECT_LE(colour_distance(img.at(w / 2, h / 2), scene.base_colour), 2);
}

TEST(Render, FrustumEdgeWhereProjectionPutsIt) {
  // Nothing to hit in view (a small sphere behind the camera): background plus the lines.
  const TriangleMesh sphere = shapes::sphere(0.01, 1, Vec3(0, 0, 3));
  const auto caster = make_embree_caster(sphere);
  Frustum f;
  f.fov_x = std::numbers::pi / 3;  // 60 deg
  f.fov_y = 2 * std::atan(0.5);    // tan(fov_y / 2) = 0.5
  f.z_near = 0.2;
  f.z_far = 0.5;
  RenderScene scene;
  scene.mesh = &sphere;
  scene.caster = caster.get();
  scene.segments = frustum_segments(f, Pose{}, {255, 0, 0});
  ASSERT_EQ(scene.segments.size(), 12u);
  const int w = 400, h = 400;
  const Image img = render(scene, down_camera(w, h));
  // The far plane's top edge, y = 0.5 tan(fov_y / 2) = 0.25 at z = 0.5, is 0.5 m from the camera:
  // its pixel row is h/2 - f * 0.25 / 0.5 with f = h / 2 (90 deg), i.e. 100; the edge spans
  // x = +-0.5 tan(30 deg) -> columns 200 -+ 200 * 0.2887 / 0.5.
  const double f_px = h / 2.0;
  const int row = int(std::floor(h / 2.0 - f_px * 0.25 / 0.5));
  const int half = int(f_px * 0.5 * std::tan(std::numbers::pi / 6) / 0.5);
  const Rgb red{255, 0, 0};
  for (int x : {w / 2 - half / 2, w / 2, w / 2 + half / 2}) {
    EXPECT_EQ(img.at(x, row), red) << "x " << x;
    EXPECT_EQ(img.at(x, row - 3), scene.background) << "x " << x;
    EXPECT_EQ(img.at(x, row + 3), scene.background) << "x " << x;
  }
  // The near plane's top edge: y = 0.2 * 0.5 = 0.1 at 0.8 m from the camera -> row 200 - 25.
  const int near_row = int(std::floor(h / 2.0 - f_px * 0.1 / 0.8));
  EXPECT_EQ(img.at(w / 2, near_row), red);
  EXPECT_EQ(img.at(w / 2, h / 2), scene.background);  // the optical axis: no edge there
}

namespace {

// A plan over a box (delta 4 mm) with a single candidate above its top face looking down:
// the top is measured by 1 view, the bottom by no candidate.
struct BoxPlan {
  fs::path dir, mesh, plan;
};

BoxPlan write_box_plan(const std::string& name) {
  BoxPlan b;
  b.dir = temp_dir(name);
  b.mesh = b.dir / "box.ply";
  save_mm(b.mesh, shapes::box(Vec3(0.1, 0.08, 0.06), 4));
  PartSettings ps;
  ps.delta_max = 4e-3;
  const Part part = Part::load(b.mesh, ps);
  PlanSettings settings;
  settings.refine_steps = 0;
  const PartPlan plan = plan_part(part, settings);
  b.plan = b.dir / "plan.json";
  write_plan(b.plan, part, plan);
  return b;
}

}  // namespace

TEST(PlanFile, ReadsBackWhatPlanWrote) {
  const BoxPlan b = write_box_plan("read");
  const PlanFile pf = read_plan(b.plan);
  EXPECT_EQ(pf.mesh, b.mesh);
  EXPECT_DOUBLE_EQ(pf.settings.delta_max, 4e-3);
  EXPECT_FALSE(pf.selected.empty());
  EXPECT_TRUE(pf.home.has_value());
  const PlanCoverage cov = compute_coverage(pf);
  EXPECT_EQ(cov.counts.size(), pf.points);
  // The recomputed coverage equals the plan's own figure.
  const auto doc = nlohmann::json::parse(std::ifstream(b.plan));
  EXPECT_NEAR(cov.coverage, doc["selected"]["coverage"].get<double>(), 1e-12);
  std::size_t adds = 0;
  for (std::size_t a : cov.view_adds) adds += a;
  EXPECT_NEAR(double(adds) / double(pf.points), cov.coverage, 1e-12);
  // The viewer page holds the data and no placeholder.
  const std::string html = viewer_html(cov);
  EXPECT_EQ(html.find("@@"), std::string::npos);
  EXPECT_NE(html.find("window.SIGHTLINE_DATA"), std::string::npos);
  EXPECT_NE(html.find("OrbitControls"), std::string::npos);
  fs::remove_all(b.dir);
}

TEST(PlanFile, OlderDocumentsWithoutSettingsStillRead) {
  const BoxPlan b = write_box_plan("old");
  auto doc = nlohmann::json::parse(std::ifstream(b.plan));
  doc["input"].erase("settings");
  std::ofstream(b.plan) << doc.dump();
  const PlanFile pf = read_plan(b.plan);
  EXPECT_DOUBLE_EQ(pf.settings.delta_max, 4e-3);
  EXPECT_EQ(pf.settings.units, InputUnits::kMillimetre);
  EXPECT_NO_THROW((void)compute_coverage(pf));
  fs::remove_all(b.dir);
}

// Found by fuzzing (plan_json): the figures read keys the reader does not need with nlohmann's
// const operator[], undefined behaviour for a missing key (ASan: heap-use-after-free). Such
// documents read, their missing figures null or defaulted.
TEST(PlanFile, FiguresOfADocumentMissingThemReadAsNull) {
  const BoxPlan b = write_box_plan("figures");
  auto doc = nlohmann::json::parse(std::ifstream(b.plan));
  doc.erase("parameters");
  doc.erase("statistics");
  doc["sensor"] = 7;
  doc["selected"].erase("count");
  doc["selected"].erase("stop");
  doc["tour"] = "not an object";
  std::ofstream(b.plan) << doc.dump();
  const PlanFile pf = read_plan(b.plan);
  const auto figures = nlohmann::json::parse(pf.figures_json);
  EXPECT_TRUE(figures.at("parameters").is_null());
  EXPECT_TRUE(figures.at("sensor").is_null());
  EXPECT_EQ(figures.at("selected").at("count").get<int>(), 0);
  EXPECT_EQ(figures.at("selected").at("stop").get<std::string>(), "");
  EXPECT_FALSE(pf.home.has_value());
  EXPECT_FALSE(pf.selected.empty());
  fs::remove_all(b.dir);
}

TEST(Render, FaceNoViewSeesHasTheNeverColour) {
  const fs::path dir = temp_dir("never");
  const fs::path mesh = dir / "box.ply";
  save_mm(mesh, shapes::box(Vec3(0.1, 0.08, 0.06), 4));
  PartSettings ps;
  ps.delta_max = 3e-3;
  Part part = Part::load(mesh, ps);
  PlanFile pf;
  pf.path = dir / "plan.json";
  pf.mesh = mesh;
  pf.settings = ps;
  pf.expected = {part.mesh_stats().triangles, part.mesh_stats().area, part.mesh_stats().bounds};
  pf.points = part.points().size();
  Pose above;  // 0.35 m above the top face, looking down (180 deg about x)
  above.position = Vec3(0, 0, 0.03 + 0.35);
  above.orientation = Quat(Eigen::AngleAxisd(std::numbers::pi, Vec3::UnitX()));
  pf.candidates = {above};
  pf.selected = {0};
  pf.figures_json = "{}";
  const PlanCoverage cov = compute_coverage(pf, std::move(part));
  ASSERT_GT(cov.coverage, 0.1);
  EXPECT_GT(cov.never_fraction, 0.5);  // bottom and sides: grazing or facing away
  RenderOptions ro;
  ro.width = 200;
  ro.height = 150;
  ro.camera = "bottom";
  const Image bottom = render_plan(cov, ro);
  // Off the centre, where the view's number and its cameras' axes are drawn.
  EXPECT_LE(colour_distance(bottom.at(75, 100), class_colour(PointClass::kNever)), 3);
  ro.camera = "top";
  const Image top = render_plan(cov, ro);
  EXPECT_LE(colour_distance(top.at(75, 100), class_colour(PointClass::kOne)), 3);
  ro.camera = "view:2";
  EXPECT_THROW((void)render_plan(cov, ro), Error);
  // With a check, the check's colours instead of the classes: every point measured, then none.
  CheckFile check;
  check.measured.assign(cov.part.points().size(), 1);
  ro.check = &check;
  ro.camera = "bottom";
  EXPECT_LE(colour_distance(render_plan(cov, ro).at(75, 100), check_colour(true)), 3);
  std::fill(check.measured.begin(), check.measured.end(), std::uint8_t{0});
  ro.camera = "top";
  EXPECT_LE(colour_distance(render_plan(cov, ro).at(75, 100), check_colour(false)), 3);
  check.measured.pop_back();  // flags of another part
  EXPECT_THROW((void)render_plan(cov, ro), Error);
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------------------
// Bad input: one-line errors naming the file, nothing written.

namespace {

using sightline::testing::CliRun;

CliRun run(const std::string& args) {
  return sightline::testing::run_cli(SIGHTLINE_CLI, args);
}

// Runs view and render on `plan`; both must fail with one line containing `expect`, nothing
// written.
void expect_refused(const fs::path& plan, const std::string& expect) {
  const fs::path dir = plan.parent_path();
  for (const std::string cmd : {"view", "render"}) {
    const fs::path out = dir / (cmd == "view" ? "out.html" : "out.png");
    const CliRun r = run(cmd + " " + plan.string() + " -o " + out.string() + " -q");
    EXPECT_EQ(r.code, 1) << cmd << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << cmd << ": " << r.err;
    EXPECT_NE(r.err.find(expect), std::string::npos) << cmd << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << cmd;
    for (const auto& e : fs::directory_iterator(dir))
      EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  }
}

}  // namespace

TEST(ViewerBadInput, CorruptPlan) {
  const fs::path dir = temp_dir("corrupt");
  std::ofstream(dir / "plan.json") << "{\"format\": \"sightline-plan\", \"input\": [1, 2";
  expect_refused(dir / "plan.json", (dir / "plan.json").string() + ": not valid JSON");
  fs::remove_all(dir);
}

TEST(ViewerBadInput, ForeignJson) {
  const fs::path dir = temp_dir("foreign");
  std::ofstream(dir / "plan.json") << R"({"type": "FeatureCollection", "features": []})";
  expect_refused(dir / "plan.json", (dir / "plan.json").string() + ": not a sightline plan");
  // A sightline views file is not a plan either.
  std::ofstream(dir / "plan.json")
      << R"({"views": [{"position": [0, 0, 1], "orientation": [0, 0, 0, 1]}]})";
  expect_refused(dir / "plan.json", "not a sightline plan");
  // A plan with a key of the wrong type.
  std::ofstream(dir / "plan.json")
      << R"({"format": "sightline-plan", "format_version": 1, "input": 3})";
  expect_refused(dir / "plan.json", "not a readable sightline plan");
  fs::remove_all(dir);
}

TEST(ViewerBadInput, MissingMesh) {
  const BoxPlan b = write_box_plan("missing");
  fs::remove(b.mesh);
  expect_refused(b.plan,
                 b.plan.string() + ": the mesh it names, " + b.mesh.string() + ", does not exist");
  fs::remove_all(b.dir);
}

TEST(ViewerBadInput, ChangedMesh) {
  const BoxPlan b = write_box_plan("changed");
  save_mm(b.mesh, shapes::box(Vec3(0.1, 0.08, 0.061), 4));  // same triangles, 1 mm taller
  expect_refused(b.plan, b.mesh.string() + ": does not match the plan");
  save_mm(b.mesh, shapes::box(Vec3(0.1, 0.08, 0.06), 3));  // fewer triangles
  expect_refused(b.plan, "triangles, the plan was made on");
  fs::remove_all(b.dir);
}

TEST(ViewerBadInput, BadOptions) {
  const BoxPlan b = write_box_plan("options");
  const fs::path out = b.dir / "out.png";
  CliRun r = run("render " + b.plan.string() + " -o " + out.string() + " --size 12x");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--size"), std::string::npos) << r.err;
  r = run("render " + b.plan.string() + " -o " + out.string() + " --camera side");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("--camera"), std::string::npos) << r.err;
  r = run("render " + b.plan.string() + " -o " + out.string() + " --camera view:99 -q");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("view:99"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  r = run("render " + b.plan.string() + " -o " + out.string() + " --size 64x48 --camera view:1 -q");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
  fs::remove_all(b.dir);
}

TEST(ViewerBadInput, CheckOfAnotherPartOrNotACheck) {
  const BoxPlan b = write_box_plan("check");
  const fs::path check = b.dir / "check.json";
  const auto refused = [&](const std::string& expect) {
    for (const std::string cmd : {"view", "render"}) {
      const fs::path out = b.dir / (cmd == "view" ? "out.html" : "out.png");
      const CliRun r = run(cmd + " " + b.plan.string() + " --check " + check.string() + " -o " +
                           out.string() + " -q");
      EXPECT_EQ(r.code, 1) << cmd << ": " << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << cmd << ": " << r.err;
      EXPECT_NE(r.err.find(check.string() + ": " + expect), std::string::npos) << cmd << r.err;
      EXPECT_FALSE(fs::exists(out)) << cmd;
    }
  };
  std::ofstream(check) << R"({"format": "sightline-check", "measured_points": {"of": 5,
      "count": 0, "first_point": [0, 0, 0], "last_point": [0, 0, 0], "runs": []}})";
  refused("made on 5 surface points of another preparation");
  std::ofstream(check) << R"({"format": "sightline-plan"})";
  refused("not a sightline check");
  fs::remove(check);
  refused("cannot open the check file");
  fs::remove_all(b.dir);
}

TEST(CellFrames, ScannerOnItsRobotMeetsEveryViewAtItsCapture) {
  const fs::path dir = temp_dir("cell");
  const fs::path mesh = dir / "cup.ply";
  save_mm(mesh, shapes::cup(0.06, 0.12, 0.004, 32));
  PartSettings ps;
  ps.delta_max = 3e-3;
  const Part part = Part::load(mesh, ps);
  PlanSettings settings;
  settings.cell = "abb-dual";
  const PartPlan plan = plan_part(part, settings);
  write_plan(dir / "plan.json", part, plan);
  const PlanCoverage cov = compute_coverage(read_plan(dir / "plan.json"));
  const CellFrames cf = cell_frames(cov);
  ASSERT_EQ(cf.capture_frame.size(), cov.plan.selected.size());
  ASSERT_EQ(cf.world_T_link.size(), cf.frames.size());
  EXPECT_GT(cf.frames.size(), 2 * cf.capture_frame.size());
  EXPECT_EQ(cf.link_meshes.size(), cf.world_T_link.front().size());
  EXPECT_GT(cf.link_meshes[cf.scanner_link].num_triangles(), 0u);
  // The viewer's own forward kinematics (URDF chain link poses, world_T_base, the hand-eye
  // transform) puts the scanner where the plan's view is, relative to the part, at every capture.
  for (std::size_t k = 0; k < cf.capture_frame.size(); ++k) {
    const std::size_t f = cf.capture_frame[k];
    const Iso3 scanner = cf.world_T_link[f][cf.scanner_link] * cf.scanner_link_T_scanner;
    const Iso3 view = cf.world_T_part[f] * cov.plan.candidates[cov.plan.selected[k]].isometry();
    EXPECT_LT((scanner.translation() - view.translation()).norm(), 1e-5) << "view " << k + 1;
    EXPECT_LT((scanner.linear() - view.linear()).norm(), 1e-5) << "view " << k + 1;
  }
  // Playback steps of at most 2 deg per axis.
  for (std::size_t f = 1; f < cf.frames.size(); ++f)
    for (std::size_t a = 0; a < cf.frames[f].size(); ++a)
      EXPECT_LE(std::abs(cf.frames[f][a] - cf.frames[f - 1][a]), 2 * std::numbers::pi / 180 + 1e-9)
          << "frame " << f << " axis " << a;
  fs::remove_all(dir);
}
