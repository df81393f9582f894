// Uniform surface points (SPEC 3, paper II-A): Monte Carlo sampling followed by Poisson-disk
// subsampling at delta_max. The points P are what coverage is measured on.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sightline/mesh/mesh.hpp"

namespace sightline {

/// Points with unit normals (following the mesh winding) and their source triangle.
struct SurfacePoints {
  std::vector<Vec3> positions;
  std::vector<Vec3> normals;
  std::vector<std::uint32_t> triangles;
  [[nodiscard]] std::size_t size() const { return positions.size(); }
};

struct SamplingOptions {
  double delta_max = 1e-3;   ///< m; no two points closer than this (the density spec)
  double oversampling = 10;  ///< Monte Carlo samples = oversampling * area / delta_max^2
  std::uint64_t seed = 1;
  int threads = 0;           ///< 0 = all hardware threads; the result does not depend on it
  std::size_t max_points = 50'000'000;  ///< guard against absurd requests (area / delta^2)
  [[nodiscard]] std::string validate() const;
};

enum class SamplingStop { kTargetReached, kSamplesExhausted };

struct SamplingResult {
  SurfacePoints points;
  std::size_t monte_carlo_samples = 0;
  std::size_t target_count = 0;  ///< area / delta_max^2
  SamplingStop stop = SamplingStop::kSamplesExhausted;
  double seconds = 0.0;
};

SamplingResult sample_surface(const TriangleMesh& mesh, const SamplingOptions& options);

}  // namespace sightline
