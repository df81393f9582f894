// The packet order of the simulation's rays on its own workload (issue 18, docs/raycast.md):
// the same dense simulations with the targets of each batch sorted along a 3-D Morton curve of
// their positions, and along a 2-D Morton curve of their directions from the origin. Usage:
// bench_ray_order [MESH] [FIT_MM] [VIEWS] [REPS] (default ../shared/models/dragon_100k.obj, 200,
// 100, 15). Views as in bench_simulation (a random surface point, the scanner at the DOF middle
// along its normal, a random roll, kept if it measures a point). Each repetition simulates the
// batch once per order, in alternating order (paired: a slow phase of the machine hits both);
// prints JSON: median seconds per order, the median of the per-pair ratios, and whether every
// column was identical.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "bench_views.hpp"
#include "raycast/embree_baseline.hpp"
#include "sightline/pipeline/part.hpp"

using namespace sightline;
using bench::median;

int main(int argc, char** argv) {
  const std::string path =
      argc > 1 ? argv[1] : std::string(SIGHTLINE_SOURCE_DIR) + "/../shared/models/dragon_100k.obj";
  const double fit_mm = argc > 2 ? std::atof(argv[2]) : 200.0;
  const std::size_t num_views = argc > 3 ? std::size_t(std::atol(argv[3])) : 100;
  const int reps = argc > 4 ? std::atoi(argv[4]) : 15;
  if (!std::filesystem::exists(path) || !(fit_mm > 0) || num_views < 1 || reps < 1) {
    std::fprintf(stderr, "usage: bench_ray_order [MESH] [FIT_MM] [VIEWS] [REPS] (%s)\n",
                 path.c_str());
    return 2;
  }
  PartSettings ps;
  ps.fit_length = fit_mm * 1e-3;
  const Part part = Part::load(path, ps);
  const SurfacePoints& pts = part.points();
  const ScannerModel& scanner = part.scanner();
  using raycast_detail::EmbreeStrategy;
  const auto morton_caster =
      raycast_detail::make_embree_caster(part.mesh(), {}, EmbreeStrategy::kPacket16Sorted);
  const auto direction_caster =
      raycast_detail::make_embree_caster(part.mesh(), {}, EmbreeStrategy::kPacket16DirSorted);
  const SimulationScene by_position(pts, *morton_caster);
  const SimulationScene by_direction(pts, *direction_caster);
  SimulationOptions sim;
  sim.threads = 2;
  const std::vector<Pose> views = bench::random_views(by_position, scanner, num_views);
  std::vector<double> t_pos, t_dir, ratio;
  bool identical = true;
  std::size_t rays = 0;
  for (int rep = 0; rep < reps; ++rep) {
    double s[2] = {0, 0};
    for (int k = 0; k < 2; ++k) {
      const int which = (rep + k) % 2;  // alternate which order goes first
      const SimulationResult r =
          simulate_views(which == 0 ? by_position : by_direction, scanner, views, sim);
      s[which] = r.seconds;
      rays = r.rays_cast;
      if (rep == 0 && which == 1) {
        const SimulationResult ref = simulate_views(by_position, scanner, views, sim);
        for (std::size_t v = 0; v < views.size(); ++v) {
          const auto a = ref.visibility.column(v), b = r.visibility.column(v);
          identical = identical && std::equal(a.begin(), a.end(), b.begin(), b.end());
        }
      }
    }
    t_pos.push_back(s[0]);
    t_dir.push_back(s[1]);
    ratio.push_back(s[1] / s[0]);
  }
  std::printf(
      "{\"mesh\": \"%s\", \"fit_mm\": %.0f, \"points\": %zu, \"views\": %zu, \"rays\": %zu, "
      "\"reps\": %d, \"threads\": 2,\n \"seconds_position_order\": %.4f, "
      "\"seconds_direction_order\": %.4f, \"ratio_direction_over_position\": %.4f, "
      "\"identical_columns\": %s}\n",
      path.c_str(), fit_mm, pts.size(), views.size(), rays, reps, median(t_pos), median(t_dir),
      median(ratio), identical ? "true" : "false");
  return identical ? 0 : 1;
}
