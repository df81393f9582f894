// Dense simulation speed (issue "Foundation", Performance): one Gocator view of a 200 mm part at
// 1 mm (SPEC 5, 6). Usage: bench_simulation [MESH] (default ../shared/models/dragon_100k.obj).
// 100 random valid poses: a random surface point p, the scanner at p + n (z_n + z_f)/2 looking
// along -n with a random roll, kept if it measures at least one point. Prints JSON: per-view
// milliseconds (median, 1 thread), the batch of 100 on 1 and 2 threads, rays/s.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "bench_views.hpp"
#include "sightline/pipeline/part.hpp"

using namespace sightline;
using bench::median;

int main(int argc, char** argv) {
  const std::string path =
      argc > 1 ? argv[1] : std::string(SIGHTLINE_SOURCE_DIR) + "/../shared/models/dragon_100k.obj";
  if (!std::filesystem::exists(path)) {
    std::fprintf(stderr, "bench_simulation: %s not found\n", path.c_str());
    return 2;
  }
  PartSettings ps;  // the library's pipeline: 200 mm, 1 mm, the Gocator preset
  ps.fit_length = 0.2;
  const Part part = Part::load(path, ps);
  const SurfacePoints& pts = part.points();
  const SimulationScene& scene = part.scene();
  const ScannerModel& scanner = part.scanner();
  const std::vector<Pose> views = bench::random_views(scene, scanner, 100);
  std::size_t rays = 0;
  auto per_view = [&](int threads) {
    SimulationOptions o;
    o.threads = threads;
    std::vector<double> ms;
    rays = 0;
    for (int rep = 0; rep < 3; ++rep) {
      for (const Pose& v : views) {
        const auto t0 = std::chrono::steady_clock::now();
        const SimulationResult r = simulate_views(scene, scanner, std::vector<Pose>{v}, o);
        ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                .count());
        if (rep == 0) rays += r.rays_cast;
      }
    }
    return median(ms);
  };
  const double one_view_1 = per_view(1), one_view_2 = per_view(2);
  auto batch = [&](int threads) {
    SimulationOptions o;
    o.threads = threads;
    std::vector<double> secs;
    for (int rep = 0; rep < 5; ++rep)
      secs.push_back(simulate_views(scene, scanner, views, o).seconds);
    return median(secs);
  };
  const double b1 = batch(1), b2 = batch(2);
  std::printf(
      "{\"mesh\": \"%s\", \"points\": %zu, \"triangles\": %zu, \"views\": %zu,\n"
      " \"per_view_ms_median_1thread\": %.4f, \"per_view_ms_median_2threads\": %.4f,\n"
      " \"rays_per_view_mean\": %.1f,\n"
      " \"batch100_seconds_1thread\": %.4f, \"batch100_seconds_2threads\": %.4f,\n"
      " \"rays_per_second_1thread\": %.4g, \"rays_per_second_2threads\": %.4g}\n",
      path.c_str(), pts.size(), part.mesh().num_triangles(), views.size(), one_view_1, one_view_2,
      double(rays) / views.size(), b1, b2, double(rays) / b1, double(rays) / b2);
  return 0;
}
