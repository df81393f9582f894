// The viewer's targets (issue 12, docs/viewer.md), measured in one run on a planned part:
//   viewer file size; first frame in headless chromium (software GL), as the page records it
//   (performance.now() after the first render and gl.finish()) and as the wall time of the
//   chromium process; render 1600x1200 against the dense simulation of 100 views of the same part.
// Usage: bench_viewer PLAN.json OUT_DIR [--runs N]. Prints JSON on stdout.
#include <fmt/core.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <regex>
#include <string>
#include <vector>

#include "sightline/viewer/plan_file.hpp"
#include "sightline/viewer/render.hpp"
#include "sightline/viewer/viewer.hpp"

namespace fs = std::filesystem;
using namespace sightline;
using Clock = std::chrono::steady_clock;

namespace {

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::string run(const std::string& cmd) {
  std::string out;
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return out;
  char buf[4096];
  std::size_t n;
  while ((n = fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, n);
  pclose(pipe);
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_viewer PLAN.json OUT_DIR [--runs N]\n");
    return 2;
  }
  const fs::path plan_path = argv[1], out = argv[2];
  int runs = 3;
  if (argc >= 5 && std::string(argv[3]) == "--runs") runs = std::max(1, std::atoi(argv[4]));
  fs::create_directories(out);
  try {
    const std::string load_before = load_average();
    const auto t0 = Clock::now();
    const viewer::PlanFile plan = viewer::read_plan(plan_path);
    const viewer::PlanCoverage cov = viewer::compute_coverage(plan);
    const double prepare = since(t0);

    // Render 1600x1200 (about 1.9 M primary rays) vs the dense simulation of 100 views.
    std::vector<Pose> views;
    for (std::size_t k = 0; views.size() < 100; ++k)
      views.push_back(plan.candidates[k % plan.candidates.size()]);
    std::vector<double> render_s, simulate_s;
    viewer::RenderOptions ro;
    viewer::Image img;
    for (int r = 0; r < runs; ++r) {
      auto t = Clock::now();
      img = viewer::render_plan(cov, ro);
      render_s.push_back(since(t));
      t = Clock::now();
      const SimulationResult sim = cov.part.simulate(views);
      simulate_s.push_back(since(t));
    }
    viewer::write_png(out / "render_1600x1200.png", img);
    viewer::RenderOptions small;
    small.width = 800;
    small.height = 600;
    viewer::write_png(out / "render_800x600.png", viewer::render_plan(cov, small));

    // The viewer file and its first frame in chromium.
    const fs::path html = out / "viewer.html";
    viewer::write_viewer(html, cov);
    const auto bytes = fs::file_size(html);
    std::vector<double> first_frame_ms, wall_s;
    bool ok = true;
    for (int r = 0; r < runs; ++r) {
      const fs::path profile = out / ("profile" + std::to_string(r));
      fs::remove_all(profile);
      fs::create_directories(profile);
      const std::string cmd =
          "/usr/bin/chromium --headless=new --no-sandbox --use-angle=swiftshader "
          "--enable-unsafe-swiftshader --no-first-run --disable-background-networking "
          "--disable-component-update --disable-sync --window-size=1280,800 --user-data-dir=" +
          profile.string() + " --dump-dom file://" + fs::absolute(html).string() + " 2>/dev/null";
      const auto t = Clock::now();
      const std::string dom = run(cmd);
      wall_s.push_back(since(t));
      fs::remove_all(profile);
      std::smatch m;
      if (std::regex_search(dom, m,
                            std::regex("\"ok\":(true|false).*\"first_frame_ms\":([0-9.]+)"))) {
        ok = ok && m[1] == "true";
        first_frame_ms.push_back(std::stod(m[2].str()));
      } else {
        ok = false;
      }
    }
    std::cout << fmt::format(
        "{{\"plan\": \"{}\", \"points\": {}, \"triangles\": {}, \"selected_views\": {}, "
        "\"prepare_seconds\": {:.3f}, \"render_1600x1200_seconds\": {:.3f}, "
        "\"primary_rays\": {}, \"simulate_100_views_seconds\": {:.3f}, \"render_over_simulation\": "
        "{:.3f}, \"viewer_bytes\": {}, \"viewer_ok\": {}, \"first_frame_ms\": {:.0f}, "
        "\"chromium_wall_seconds\": {:.2f}, \"runs\": {}, \"threads\": {}, \"load_before\": "
        "\"{}\", "
        "\"load_after\": \"{}\"}}\n",
        plan_path.string(), cov.part.points().size(), cov.part.mesh().num_triangles(),
        plan.selected.size(), prepare, median(render_s), std::size_t(ro.width) * ro.height,
        median(simulate_s), median(render_s) / median(simulate_s), bytes, ok ? "true" : "false",
        median(first_frame_ms), median(wall_s), runs, ::sysconf(_SC_NPROCESSORS_ONLN), load_before,
        load_average());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_viewer: %s\n", e.what());
    return 1;
  }
  return 0;
}
