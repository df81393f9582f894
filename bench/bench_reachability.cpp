// Reachable-viewpoint search in the bundled abb-dual cell (SPEC 11 target: 500 viewpoints of a
// 200 mm part, up to 8 configurations each, in under 5 s on 2 cores). A plain executable that
// prints JSON: the median wall time over the runs and the search's counters.
//   bench_reachability [viewpoints=500] [runs=5] [threads=0] [cell=abb-dual]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "sightline/core/parallel.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/robot/reachability.hpp"

using namespace sightline;

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::stoi(argv[1]) : 500;
  const int runs = argc > 2 ? std::stoi(argv[2]) : 5;
  const int threads = argc > 3 ? std::stoi(argv[3]) : 0;
  const std::string name = argc > 4 ? argv[4] : "abb-dual";
  const auto t0 = std::chrono::steady_clock::now();
  const Cell cell = cell_by_name_or_file(name, std::string(SIGHTLINE_SOURCE_DIR) + "/data",
                                         shapes::box(Vec3(0.2, 0.2, 0.2)));
  const CollisionWorld world(cell);
  const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Viewpoints all around the part (Fibonacci sphere), 455 mm from its centre (the Gocator's
  // 355 mm mid stand-off from a face), looking at the centre, with a varying roll.
  std::vector<Pose> vps;
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n, r = std::sqrt(1.0 - z * z), phi = 2.399963 * i;
    const Vec3 d(r * std::cos(phi), r * std::sin(phi), z);
    vps.push_back(pose_looking_along(0.455 * d, -d, 0.9 * i));
  }
  ReachabilityOptions options;
  options.threads = threads;
  std::vector<double> seconds;
  ReachabilityResult last;
  for (int k = 0; k < runs; ++k) {
    last = reachable_configurations(world, vps, options);
    seconds.push_back(last.seconds);
  }
  std::sort(seconds.begin(), seconds.end());
  const auto& t = last.totals;
  std::printf(
      "{\"cell\": \"%s\", \"viewpoints\": %d, \"threads\": %d, \"setup_s\": %.3f, \"median_s\": "
      "%.3f, "
      "\"min_s\": %.3f, \"max_s\": %.3f, \"reachable\": %d, \"configurations\": %d, \"samples\": "
      "%d, "
      "\"part_ik_solutions\": %d, \"scanner_ik_solutions\": %d, \"rejected_limits\": %d, "
      "\"rejected_collision\": %d}\n",
      name.c_str(), n, resolve_threads(threads), setup, seconds[seconds.size() / 2],
      seconds.front(), seconds.back(), last.reachable, t.configurations, t.samples,
      t.part_ik_solutions, t.scanner_ik_solutions, t.rejected_limits, t.rejected_collision);
  return 0;
}
