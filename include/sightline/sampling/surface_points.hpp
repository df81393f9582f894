// Uniform surface points (SPEC 3, paper II-A): Monte Carlo sampling followed by Poisson-disk
// subsampling at delta_max. The points P are what coverage is measured on.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sightline/core/cancel.hpp"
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
  int threads = 0;  ///< 0 = all hardware threads; the result does not depend on it
  std::size_t max_points = 50'000'000;  ///< guard against absurd requests (area / delta^2)
  /// Monte Carlo samples per batch of the Poisson pass, rounded down to whole 4096-sample chunks
  /// (at least one); 0 = automatic (sized so that about 65536 samples survive the test against
  /// earlier batches, at most 1 M). Memory and speed only: the points do not depend on it.
  std::size_t batch_samples = 0;
  const CancelToken* cancel = nullptr;  ///< polled between sample batches (throws Cancelled)
  [[nodiscard]] std::string validate() const;
};

enum class SamplingStop { kTargetReached, kSamplesExhausted };

/// Note: sequential acceptance at spacing delta_max jams near 0.70 / delta_max^2 points per area
/// (random sequential adsorption), so on extended surfaces the target is rarely reached and the
/// pass usually ends with kSamplesExhausted at about 0.55-0.65 x target_count (10x oversampling).
struct SamplingResult {
  SurfacePoints points;
  std::size_t monte_carlo_samples = 0;  ///< samples visited (all drawn unless the target stopped)
  std::size_t target_count = 0;         ///< ceil(area / delta_max^2)
  SamplingStop stop = SamplingStop::kSamplesExhausted;
  double seconds = 0.0;
};

/// Monte Carlo sampling (oversampling * area / delta_max^2 i.i.d. area-uniform points) followed
/// by Poisson-disk subsampling: the greedy sequential pass over the samples in their order (a
/// sample is kept iff it is >= delta_max from every sample kept before it; the samples are the
/// stream sample_monte_carlo(mesh, n, seed) draws), so kept points are pairwise >= delta_max
/// apart; stops at target_count or when the samples run out. The pass runs batch by batch, in
/// parallel where the result allows it; same seed -> same points for any thread count and
/// batch size.
/// Throws sightline::Error on invalid options, an invalid or zero-area mesh, or a target count
/// above max_points.
SamplingResult sample_surface(const TriangleMesh& mesh, const SamplingOptions& options);

/// Stage 1 alone: `count` i.i.d. points, triangles chosen by area (zero-area ones never),
/// uniform within each triangle, with the triangle's unit normal. Deterministic in `seed` for
/// any thread count (0 = all). Throws sightline::Error on an invalid or zero-area mesh.
SurfacePoints sample_monte_carlo(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed,
                                 int threads = 0);

}  // namespace sightline
