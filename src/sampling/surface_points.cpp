#include "sightline/sampling/surface_points.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "sampling_detail.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"

namespace sightline {
namespace {

using sampling_detail::BrickGrid;
using sampling_detail::kChunk;
using sampling_detail::MonteCarlo;
using sampling_detail::MortonKey;
using sampling_detail::radix_sort_high32;
using sampling_detail::Sample;

// Monte Carlo samples are drawn in fixed-size chunks, chunk c from derive_seed(seed, c), so the
// sample sequence does not depend on the thread count. The points are the greedy sequential
// (random sequential adsorption) pass over that sequence: sample i is accepted iff it is >=
// delta_max from every sample accepted before it. A plain pass tests the samples in their random
// order against one grid of all accepted points, which outgrows the caches as the part grows (at
// 650 k points nearly every test misses). Here the pass runs a batch of chunks at a time:
//  1. the batch is generated in parallel;
//  2. every sample of the batch is tested against the points accepted in earlier batches (fixed
//     during the batch, so the tests are independent: parallel, and in Morton order of their
//     cells so that consecutive tests find the grid's bricks in cache; docs/performance.md);
//  3. the survivors are taken in sample order against the points accepted so far in this batch,
//     which gives exactly the sequential result (a sample is kept iff it clears both sets);
//  4. the batch's points are added to the big grid in Morton order.
// Memory is bounded by the batch, the pass can stop at the target, and the points equal the plain
// sequential pass for any thread count and batch size.
constexpr std::size_t kSurvivors = 65536;
constexpr std::size_t kMaxBatchChunks = 256;   // 1 M samples, 81 MB of batch buffers
constexpr std::size_t kParallelTests = 16384;  // fewer tests than this run on one thread

/// A count (whole number) in words: exact digits when it fits, else scientific.
std::string count_text(double x) {
  if (x >= 0.0 && x < 1e18 && x == std::floor(x)) {
    return std::to_string(static_cast<unsigned long long>(x));
  }
  std::ostringstream os;
  os.precision(4);
  os << x;
  return os.str();
}

}  // namespace

std::string SamplingOptions::validate() const {
  if (!std::isfinite(delta_max) || delta_max <= 0.0) {
    return "delta_max must be positive and finite (got " + count_text(delta_max) + ")";
  }
  if (!std::isfinite(oversampling) || oversampling < 1.0) {
    return "oversampling must be finite and at least 1 (got " + count_text(oversampling) + ")";
  }
  if (threads < 0) return "threads must be >= 0 (0 = all hardware threads)";
  if (max_points == 0) return "max_points must be positive";
  return {};
}

namespace {

/// ceil(x), forgiving a relative rounding excess of 1e-12 (0.06 / 1e-8 is not 6000001 points).
double count_ceil(double x) {
  return std::max(1.0, std::ceil(x * (1.0 - 1e-12)));
}

}  // namespace

SurfacePoints sample_monte_carlo(const TriangleMesh& mesh, std::size_t count, std::uint64_t seed,
                                 int threads) {
  const MonteCarlo mc(mesh);
  std::vector<Sample> samples(count);
  const std::size_t num_chunks = (count + kChunk - 1) / kChunk;
  parallel_for(num_chunks, threads, [&](std::size_t begin, std::size_t end) {
    for (std::size_t c = begin; c < end; ++c) {
      mc.chunk(seed, c, std::min(kChunk, count - c * kChunk), samples.data() + c * kChunk);
    }
  });
  SurfacePoints out;
  out.positions.reserve(count);
  out.normals.reserve(count);
  out.triangles.reserve(count);
  for (const Sample& s : samples) {
    out.positions.push_back(s.p);
    out.normals.push_back(mesh.triangle_normal(s.triangle));
    out.triangles.push_back(s.triangle);
  }
  return out;
}

SamplingResult sample_surface(const TriangleMesh& mesh, const SamplingOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  if (const std::string problem = options.validate(); !problem.empty()) {
    throw Error("surface sampling: " + problem);
  }
  const MonteCarlo mc(mesh);
  const double total = mc.area();
  const double delta2 = options.delta_max * options.delta_max;
  const double target = count_ceil(total / delta2);
  if (!(target <= static_cast<double>(options.max_points))) {
    throw Error("surface sampling: area / delta_max^2 = " + count_text(target) +
                " points exceeds max_points = " + std::to_string(options.max_points));
  }
  const double samples = count_ceil(options.oversampling * total / delta2);
  if (!(samples <= 2e9)) {  // bounded bookkeeping and run time
    throw Error("surface sampling: " + count_text(samples) +
                " Monte Carlo samples requested (oversampling * area / delta_max^2); lower "
                "oversampling or raise delta_max");
  }
  const BoundingBox box = mesh.bounds();
  if ((box.size() / options.delta_max).maxCoeff() > 1e12) {
    throw Error("surface sampling: mesh extent / delta_max is too large");
  }

  SamplingResult result;
  result.target_count = static_cast<std::size_t>(target);
  const auto mc_total = static_cast<std::size_t>(samples);
  const std::size_t num_chunks = (mc_total + kChunk - 1) / kChunk;
  // Batch sizes: step 2's tests find more of the grid in cache the more of them there are, and
  // step 3 (sequential, random order) costs in proportion to the survivors. So each batch is
  // sized to leave about kSurvivors survivors at the previous batch's survival rate: small while
  // the surface is empty, up to kMaxBatchChunks chunks once most samples fall near kept points.
  const bool fixed = options.batch_samples != 0;
  const std::size_t max_chunks =
      std::min(num_chunks,
               fixed ? std::max<std::size_t>(1, options.batch_samples / kChunk) : kMaxBatchChunks);
  std::size_t per_batch = fixed ? max_chunks : std::min(max_chunks, kSurvivors / kChunk);

  BrickGrid grid(box.min, options.delta_max);    // points of earlier batches
  BrickGrid recent(box.min, options.delta_max);  // points of the current batch
  const MortonKey morton(box, options.delta_max);
  std::vector<Sample> buffer, sorted;  // the batch in sample order, in Morton order
  std::vector<std::uint64_t> order, scratch;
  std::vector<std::uint8_t> state;  // 1 = free of earlier batches, 2 = accepted
  SurfacePoints& out = result.points;
  const std::size_t expected = std::min<std::size_t>(result.target_count, 1u << 20);
  out.positions.reserve(expected);
  out.normals.reserve(expected);
  out.triangles.reserve(expected);
  std::size_t survivors = 0;  // of the last batch

  for (std::size_t first = 0; first < num_chunks; first += per_batch) {
    throw_if_cancelled(options.cancel);
    if (!fixed && first > 0) {
      const double wanted =
          static_cast<double>(kSurvivors) /
          std::max(1e-6, static_cast<double>(survivors) / static_cast<double>(per_batch * kChunk));
      per_batch = std::clamp<std::size_t>(static_cast<std::size_t>(wanted) / kChunk, 1, max_chunks);
    }
    const std::size_t batch = std::min(per_batch, num_chunks - first);
    const std::size_t n = std::min(batch * kChunk, mc_total - first * kChunk);
    if (buffer.size() < n) {  // grows with the batches (up to max_chunks)
      for (auto* v : {&buffer, &sorted}) v->resize(n);
      for (auto* v : {&order, &scratch}) v->resize(n);
      state.resize(n);
    }
    // 1. Generate; sort keys (cell's Morton code, sample index) for the locality of step 2.
    parallel_for(batch, options.threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        const std::size_t c = first + k;
        const std::size_t m = std::min(kChunk, n - k * kChunk);
        Sample* dst = buffer.data() + k * kChunk;
        mc.chunk(options.seed, c, m, dst);
        for (std::size_t i = k * kChunk; i < k * kChunk + m; ++i) {
          order[i] = morton(buffer[i].p) << 32 | i;
        }
      }
    });
    radix_sort_high32(order.data(), scratch.data(), n);
    for (std::size_t k = 0; k < n; ++k) sorted[k] = buffer[order[k] & 0xffffffffU];
    // 2. Against the earlier batches, in parallel (the grid is read only).
    if (grid.empty()) {
      std::fill_n(state.begin(), n, std::uint8_t{1});
    } else {
      parallel_for(
          n, n < kParallelTests ? 1 : options.threads,
          [&](std::size_t begin, std::size_t end) {
            for (std::size_t k = begin; k < end; ++k) {
              state[order[k] & 0xffffffffU] = grid.is_free(sorted[k].p, delta2) ? 1 : 0;
            }
          },
          4096);
    }
    // 3. The survivors in sample order against this batch's points.
    recent.clear();
    survivors = 0;
    std::size_t visited = n;
    for (std::size_t i = 0; i < n; ++i) {
      if (state[i] == 0) continue;
      ++survivors;
      const Sample& s = buffer[i];
      if (!recent.is_free(s.p, delta2)) {
        state[i] = 0;
        continue;
      }
      state[i] = 2;
      recent.insert(s.p);
      out.positions.push_back(s.p);
      out.normals.push_back(mesh.triangle_normal(s.triangle));
      out.triangles.push_back(s.triangle);
      if (out.size() >= result.target_count) {
        result.stop = SamplingStop::kTargetReached;
        visited = i + 1;
        break;
      }
    }
    result.monte_carlo_samples += visited;
    if (result.stop == SamplingStop::kTargetReached) break;
    // 4. This batch's points into the big grid, in Morton order.
    for (std::size_t k = 0; k < n; ++k) {
      if (state[order[k] & 0xffffffffU] == 2) grid.insert(sorted[k].p);
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace sightline
