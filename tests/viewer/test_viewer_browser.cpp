// The viewer in a real browser: Debian's chromium, headless with software GL (SwiftShader), loads
// the generated page from a file URL. The page reports its state in the DOM (#status); a
// screenshot must show the part, and the deep hole's floor in the never-measured colour.
// chromium is a project package (scripts/packages.txt): when it is missing the test FAILS.
#include <gtest/gtest.h>
#include <stb_image.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>

#include "sightline/check/check_run.hpp"
#include "sightline/mesh/mesh_io.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/pipeline/plan.hpp"
#include "sightline/scan/virtual_scan.hpp"
#include "sightline/viewer/plan_file.hpp"
#include "sightline/viewer/viewer.hpp"

namespace fs = std::filesystem;
using namespace sightline;
using namespace sightline::viewer;

namespace {

const char* kChromium = "/usr/bin/chromium";

fs::path temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("sightline_browser_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Plans the part (delta 2 mm) and writes its viewer; returns the page and its coverage figures.
struct Page {
  fs::path html;
  std::size_t views = 0, triangles = 0, points = 0, never = 0;
};

Page make_page(const fs::path& dir, TriangleMesh mesh, const std::string& cell = "") {
  mesh.transform(1000.0, Vec3::Zero());
  const fs::path mesh_file = dir / "part.ply";
  save_mesh_ply(mesh_file, mesh);
  PartSettings ps;
  ps.delta_max = 2e-3;
  const Part part = Part::load(mesh_file, ps);
  PlanSettings settings;
  settings.cell = cell;
  const PartPlan plan = plan_part(part, settings);
  write_plan(dir / "plan.json", part, plan);
  const PlanCoverage cov = compute_coverage(read_plan(dir / "plan.json"));
  Page p;
  p.html = dir / "plan.html";
  write_viewer(p.html, cov);
  p.views = cov.plan.selected.size();
  p.triangles = cov.part.mesh().num_triangles();
  p.points = cov.part.points().size();
  for (const auto c : cov.classes) p.never += c == PointClass::kNever;
  return p;
}

// Runs chromium headless on the page; returns its stdout (the DOM with --dump-dom).
std::string chromium(const fs::path& dir, const std::string& mode, const std::string& url) {
  if (!fs::exists(kChromium)) {
    ADD_FAILURE() << kChromium
                  << " is missing: install the Debian package chromium (scripts/setup.sh "
                     "installs scripts/packages.txt); the browser test does not skip";
    return {};
  }
  static int run = 0;
  const fs::path profile = dir / ("profile" + std::to_string(run++));
  fs::create_directories(profile);
  const std::string cmd =
      std::string(kChromium) +
      " --headless=new --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader"
      " --no-first-run --disable-background-networking --disable-component-update"
      " --disable-sync --window-size=800,600 --user-data-dir=" +
      profile.string() + " " + mode + " '" + url + "' 2>" + (dir / "chromium.log").string();
  std::string out;
  FILE* pipe = popen(cmd.c_str(), "r");
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  const int status = pclose(pipe);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  return out;
}

nlohmann::json page_status(const fs::path& dir, const Page& page) {
  const std::string dom = chromium(dir, "--dump-dom", "file://" + page.html.string());
  std::smatch m;
  if (!std::regex_search(dom, m, std::regex("<pre id=\"status\">([^<]*)</pre>"))) {
    ADD_FAILURE() << "no #status element in the DOM chromium dumped (" << dom.size() << " bytes)";
    return {};
  }
  return nlohmann::json::parse(m[1].str());
}

struct Picture {
  int w = 0, h = 0;
  std::vector<unsigned char> rgb;
  [[nodiscard]] const unsigned char* at(int x, int y) const { return &rgb[3 * (y * w + x)]; }
};

Picture screenshot(const fs::path& dir, const Page& page, const std::string& hash) {
  const fs::path png = dir / "shot.png";
  fs::remove(png);
  chromium(dir, "--screenshot=" + png.string(), "file://" + page.html.string() + hash);
  Picture p;
  int channels = 0;
  unsigned char* data = stbi_load(png.string().c_str(), &p.w, &p.h, &channels, 3);
  if (data == nullptr) {
    ADD_FAILURE() << "no screenshot at " << png;
    return p;
  }
  p.rgb.assign(data, data + 3 * p.w * p.h);
  stbi_image_free(data);
  return p;
}

bool near_colour(const unsigned char* px, const std::array<std::uint8_t, 3>& c, int tol) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(int(px[k]) - int(c[k])) > tol) return false;
  return true;
}

// The 3-D view is the page left of the 300 px panel.
constexpr int kPanel = 300;

}  // namespace

TEST(ViewerBrowser, CupPlanLoadsAndShowsThePart) {
  const fs::path dir = temp_dir("cup");
  const Page page = make_page(dir, shapes::cup(0.06, 0.12, 0.004, 64));
  const nlohmann::json s = page_status(dir, page);
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s.value("ok", false), true) << s.dump();
  EXPECT_TRUE(s["errors"].empty()) << s.dump();
  EXPECT_EQ(s["views"], page.views);
  EXPECT_EQ(s["views_drawn"], page.views);
  EXPECT_EQ(s["triangles"], page.triangles);
  EXPECT_EQ(s["points"], page.points);
  EXPECT_EQ(s["mesh_loaded"], true);

  const Picture shot = screenshot(dir, page, "#camera=iso");
  ASSERT_GT(shot.w, kPanel);
  std::size_t not_white = 0, covered = 0;
  const auto one = class_colour(PointClass::kOne);
  for (int y = 0; y < shot.h; ++y)
    for (int x = 0; x < shot.w - kPanel; ++x) {
      const unsigned char* px = shot.at(x, y);
      not_white += px[0] < 240 || px[1] < 240 || px[2] < 240;
      covered += near_colour(px, one, 12);
    }
  const double area = double(shot.h) * (shot.w - kPanel);
  EXPECT_GT(not_white / area, 0.2) << "the part does not fill the view: blank page?";
  EXPECT_GT(covered / area, 0.05) << "too few pixels in the 1-view colour";
  fs::remove_all(dir);
}

TEST(ViewerBrowser, DeepHoleFloorInTheNeverMeasuredColour) {
  // 20 mm square, 90 mm deep: seen from the floor, the opening subtends 6 deg; the Gocator's
  // cameras are 90 mm off its projector, > 13 deg at any working distance: no candidate measures
  // the floor with the projector and a camera at once.
  const fs::path dir = temp_dir("hole");
  const Page page = make_page(dir, shapes::box_with_cavity(Vec3(0.16, 0.12, 0.1), 0.02, 0.09));
  ASSERT_GT(page.never, 0u);
  const nlohmann::json s = page_status(dir, page);
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s.value("ok", false), true) << s.dump();
  EXPECT_EQ(s["views"], page.views);
  EXPECT_EQ(s["classes"][0], page.never);

  // From the top, the hole is at the centre of the view: its floor and walls are purple there,
  // and nowhere else on the top face.
  const Picture shot = screenshot(dir, page, "#camera=top");
  ASSERT_GT(shot.w, kPanel);
  const auto never = class_colour(PointClass::kNever);
  const int cx = (shot.w - kPanel) / 2, cy = shot.h / 2;
  std::size_t inside = 0, outside = 0;
  for (int y = 0; y < shot.h; ++y)
    for (int x = 0; x < shot.w - kPanel; ++x) {
      if (!near_colour(shot.at(x, y), never, 12)) continue;
      (std::abs(x - cx) < 40 && std::abs(y - cy) < 40 ? inside : outside) += 1;
    }
  EXPECT_GT(inside, 400u) << "the hole's floor is not in the never-measured colour";
  EXPECT_LT(outside, inside / 10 + 50) << "never-measured colour away from the hole";
  fs::remove_all(dir);
}

TEST(ViewerBrowser, CellPlanPosesTheRobotsAtEachCapture) {
  const fs::path dir = temp_dir("cell");
  const Page page = make_page(dir, shapes::cup(0.06, 0.12, 0.004, 64), "abb-dual");
  const nlohmann::json s = page_status(dir, page);
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s.value("ok", false), true) << s.dump();
  EXPECT_EQ(s["views"], page.views);
  ASSERT_TRUE(s["cell"].is_object()) << s.dump();
  EXPECT_GE(s["cell"]["links"].get<int>(), 12);  // two 6-axis arms and their bases
  EXPECT_EQ(s["cell"]["captures"], page.views);
  EXPECT_GT(s["cell"]["frames"].get<int>(), 2 * int(page.views));  // the paths between captures
  // At view 1 from the scanner's own pose, the part fills the middle of the picture.
  const Picture shot = screenshot(dir, page, "#camera=view:1");
  ASSERT_GT(shot.w, kPanel);
  const int cx = (shot.w - kPanel) / 2, cy = shot.h / 2;
  std::size_t part = 0;
  for (int y = cy - 30; y < cy + 30; ++y)
    for (int x = cx - 30; x < cx + 30; ++x) {
      const unsigned char* px = shot.at(x, y);
      part += px[0] < 240 || px[1] < 240 || px[2] < 240;
    }
  EXPECT_GT(part, 3000u) << "the scanner of view 1 does not look at the part";
  fs::remove_all(dir);
}

// A check beside the plan (view --check): the cup's plan scanned without its last view, checked;
// the page shows exactly the check's measured points, one marker and one list row per listed
// unmeasured region, one ICP row per view, and both check colours on screen.
TEST(ViewerBrowser, ShowsTheScanCheckBesideThePlan) {
  const fs::path dir = temp_dir("check");
  TriangleMesh cup = shapes::cup(0.06, 0.12, 0.004, 64);
  cup.transform(1000.0, Vec3::Zero());
  save_mesh_ply(dir / "part.ply", cup);
  PartSettings ps;
  ps.delta_max = 2e-3;
  const Part part = Part::load(dir / "part.ply", ps);
  const PartPlan plan = plan_part(part, PlanSettings{});
  write_plan(dir / "plan.json", part, plan);
  const PlanCoverage cov = compute_coverage(read_plan(dir / "plan.json"));
  ASSERT_GE(cov.plan.selected.size(), 2u);
  std::vector<Pose> scanned;
  for (std::size_t k = 0; k + 1 < cov.plan.selected.size(); ++k)
    scanned.push_back(cov.plan.candidates[cov.plan.selected[k]]);
  ScanOptions so;
  so.spec = part.spec();
  so.subsample = 2;
  so.noise = false;
  const ScanResult scan =
      scan_views(part.mesh(), part.scene().caster(), part.scanner(), scanned, so);
  std::vector<ViewCloud> clouds;
  for (std::size_t v = 0; v < scan.views.size(); ++v)
    clouds.push_back({scan.views[v].points, scan.views[v].normals, scan.views[v].planned,
                      "view_" + std::to_string(v) + ".ply", int(v)});
  CheckRun run{cov.plan,
               cov.coverage,
               Part::load(dir / "part.ply", ps),
               {},
               check_scans(part, clouds, CheckOptions{})};
  write_check(dir / "check.json", dir / "check_unmeasured.ply", run);
  const CheckFile check = read_check(dir / "check.json", cov.part);
  const nlohmann::json doc = nlohmann::json::parse(std::ifstream(dir / "check.json"));
  const std::size_t regions = doc["unmeasured"]["largest"].size();
  ASSERT_GT(regions, 0u);
  ViewerOptions vo;
  vo.check = &check;
  Page page;
  page.html = dir / "plan.html";
  write_viewer(page.html, cov, vo);
  const nlohmann::json s = page_status(dir, page);
  ASSERT_TRUE(s.is_object());
  EXPECT_EQ(s.value("ok", false), true) << s.dump();
  ASSERT_TRUE(s["check"].is_object()) << s.dump();
  EXPECT_EQ(s["check"]["measured"], doc["measured_points"]["count"]);
  EXPECT_EQ(s["check"]["measured_in_file"], doc["measured_points"]["count"]);
  EXPECT_EQ(s["check"]["unmeasured"].get<std::size_t>(),
            cov.part.points().size() - doc["measured_points"]["count"].get<std::size_t>());
  EXPECT_EQ(s["check"]["region_markers"], regions);
  EXPECT_EQ(s["check"]["regions_listed"], regions);
  EXPECT_EQ(s["check"]["regions_total"], doc["unmeasured"]["regions"]);
  EXPECT_EQ(s["check"]["views_listed"], doc["views"].size());
  // On screen: measured (teal) and unmeasured (magenta) points, no class colours.
  const Picture shot = screenshot(dir, page, "#camera=iso");
  ASSERT_GT(shot.w, kPanel);
  std::size_t measured = 0, unmeasured = 0, one_view = 0;
  for (int y = 0; y < shot.h; ++y)
    for (int x = 0; x < shot.w - kPanel; ++x) {
      measured += near_colour(shot.at(x, y), check_colour(true), 12);
      unmeasured += near_colour(shot.at(x, y), check_colour(false), 12);
      one_view += near_colour(shot.at(x, y), class_colour(PointClass::kOne), 12);
    }
  EXPECT_GT(measured, 2000u);
  EXPECT_GT(unmeasured, 200u);
  EXPECT_LT(one_view, 50u) << "the check's colours should replace the plan's classes";
  fs::remove_all(dir);
}
