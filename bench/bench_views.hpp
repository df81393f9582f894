// Shared by the simulation benchmarks: a median, and the random valid views they simulate.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "sightline/core/random.hpp"
#include "sightline/visibility/simulation.hpp"

namespace sightline::bench {

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

/// `count` views (seeded): a random surface point p, the scanner at p + n (z_near + z_far) / 2
/// looking along -n with a random roll, kept if it measures at least one point.
inline std::vector<Pose> random_views(const SimulationScene& scene, const ScannerModel& scanner,
                                      std::size_t count, std::uint64_t seed = 42) {
  const SurfacePoints& pts = scene.points();
  const double r_mid =
      0.5 * (scanner.reference_frustum().z_near + scanner.reference_frustum().z_far);
  SimulationOptions sim;
  sim.threads = 1;
  Rng rng(seed);
  std::vector<Pose> views;
  while (views.size() < count) {
    const std::size_t i = uniform_index(rng, pts.size());
    const Pose v = pose_looking_along(pts.positions[i] + r_mid * pts.normals[i], -pts.normals[i],
                                      6.283185307 * uniform01(rng));
    if (simulate_views(scene, scanner, std::vector<Pose>{v}, sim).visible_counts[0] > 0)
      views.push_back(v);
  }
  return views;
}

}  // namespace sightline::bench
