#include "sightline/sampling/surface_points.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"

namespace sightline {
namespace {

// Monte Carlo samples are drawn in fixed-size chunks, chunk c from derive_seed(seed, c), so the
// sample sequence does not depend on the thread count. Chunks are generated a batch at a time
// (in parallel) and fed to the sequential Poisson pass, which bounds memory and lets the pass stop
// early without drawing the rest.
constexpr std::size_t kChunk = 4096;
constexpr std::size_t kChunksPerBatch = 64;

struct Sample {
  Vec3 p;
  std::uint32_t triangle;
};

/// Open-addressing hash grid of cells (edge delta_max), each holding a linked list of accepted
/// points (indices into `points`, chained through `next`).
class PoissonGrid {
 public:
  PoissonGrid(const Vec3& origin, double cell) : origin_(origin), inv_cell_(1.0 / cell) {
    slots_.assign(1024, Slot{});
    mask_ = slots_.size() - 1;
    // Neighbour offsets sorted by how likely they hold a conflicting point: centre, faces,
    // edges, corners (early exit on the first conflict).
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) offsets_.push_back({dx, dy, dz});
      }
    }
    std::stable_sort(offsets_.begin(), offsets_.end(), [](const auto& a, const auto& b) {
      return std::abs(a[0]) + std::abs(a[1]) + std::abs(a[2]) <
             std::abs(b[0]) + std::abs(b[1]) + std::abs(b[2]);
    });
  }

  /// True if no accepted point q has |p - q| < r (r = the cell edge, squared r2).
  [[nodiscard]] bool is_free(const Vec3& p, double r2) const {
    const Vec3 s = (p - origin_) * inv_cell_;
    const std::array<std::int64_t, 3> c = {static_cast<std::int64_t>(std::floor(s.x())),
                                           static_cast<std::int64_t>(std::floor(s.y())),
                                           static_cast<std::int64_t>(std::floor(s.z()))};
    // Distance (in cells) from p to the low and high faces of its cell, per axis.
    std::array<double, 3> lo{}, hi{};
    for (int a = 0; a < 3; ++a) {
      lo[a] = s[a] - static_cast<double>(c[a]);
      hi[a] = 1.0 - lo[a];
    }
    for (const auto& o : offsets_) {
      double d2 = 0.0;  // squared distance from p to the neighbour cell's box, in cells
      for (int a = 0; a < 3; ++a) {
        const double d = o[a] < 0 ? lo[a] : (o[a] > 0 ? hi[a] : 0.0);
        d2 += d * d;
      }
      if (d2 > 1.0 + 1e-9) continue;  // margin covers rounding of the scaled coordinates
      const std::uint64_t key = pack(c[0] + o[0], c[1] + o[1], c[2] + o[2]);
      for (std::int32_t i = find(key); i >= 0; i = next_[static_cast<std::size_t>(i)]) {
        if ((points_[static_cast<std::size_t>(i)] - p).squaredNorm() < r2) return false;
      }
    }
    return true;
  }

  void insert(const Vec3& p) {
    if (2 * (used_ + 1) > slots_.size()) grow();
    const Vec3 s = (p - origin_) * inv_cell_;
    const auto x = static_cast<std::int64_t>(std::floor(s.x()));
    const auto y = static_cast<std::int64_t>(std::floor(s.y()));
    const auto z = static_cast<std::int64_t>(std::floor(s.z()));
    const auto index = static_cast<std::int32_t>(points_.size());
    points_.push_back(p);
    Slot& slot = probe(pack(x, y, z));
    if (slot.head < 0) {
      slot.key = pack(x, y, z);
      ++used_;
    }
    next_.push_back(slot.head);
    slot.head = index;
  }

 private:
  // A cell key packs the three cell coordinates modulo 2^21. Distinct cells that wrap onto the
  // same key share a list, which costs time but not correctness (distances are checked).
  struct Slot {
    std::uint64_t key = 0;
    std::int32_t head = -1;
  };

  static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    constexpr std::uint64_t m = (1ULL << 21) - 1;
    return (static_cast<std::uint64_t>(x) & m) << 42 | (static_cast<std::uint64_t>(y) & m) << 21 |
           (static_cast<std::uint64_t>(z) & m);
  }
  [[nodiscard]] std::int32_t find(std::uint64_t key) const {
    for (std::size_t h = static_cast<std::size_t>(mix64(key)) & mask_;; h = (h + 1) & mask_) {
      const Slot& s = slots_[h];
      if (s.head < 0) return -1;
      if (s.key == key) return s.head;
    }
  }
  Slot& probe(std::uint64_t key) {
    for (std::size_t h = static_cast<std::size_t>(mix64(key)) & mask_;; h = (h + 1) & mask_) {
      Slot& s = slots_[h];
      if (s.head < 0 || s.key == key) return s;
    }
  }
  void grow() {
    std::vector<Slot> old;
    old.swap(slots_);
    slots_.assign(old.size() * 2, Slot{});
    mask_ = slots_.size() - 1;
    for (const Slot& s : old) {
      if (s.head >= 0) probe(s.key) = s;
    }
  }

  Vec3 origin_;
  double inv_cell_;
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t used_ = 0;
  std::vector<Vec3> points_;
  std::vector<std::int32_t> next_;
  std::vector<std::array<int, 3>> offsets_;
};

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

/// Area-weighted triangle choice and uniform points in triangles, chunk by chunk.
class MonteCarlo {
 public:
  explicit MonteCarlo(const TriangleMesh& mesh) : mesh_(mesh) {
    if (const std::string problem = mesh.validate(); !problem.empty()) {
      throw Error("surface sampling: " + problem);
    }
    if (mesh.num_triangles() > std::numeric_limits<std::uint32_t>::max()) {
      throw Error("surface sampling: too many triangles");
    }
    // Cumulative areas; a zero-area triangle adds an empty interval and is never chosen.
    nt_ = mesh.num_triangles();
    cumulative_.resize(nt_);
    for (std::size_t t = 0; t < nt_; ++t) {
      const double a = mesh.triangle_area(t);
      if (a > 0.0) last_positive_ = t;
      total_ += a;
      cumulative_[t] = total_;
    }
    if (!(total_ > 0.0) || !std::isfinite(total_)) {
      throw Error("surface sampling: the mesh has no area to sample");
    }
    // Guide table: guide[k] = first triangle whose cumulative area exceeds k * total / G, so a
    // lookup starts next to its answer (expected O(1) instead of a binary search).
    guide_.resize(nt_);
    for (std::size_t k = 0, t = 0; k < nt_; ++k) {
      const double threshold = total_ * static_cast<double>(k) / static_cast<double>(nt_);
      while (t < nt_ && cumulative_[t] <= threshold) ++t;
      guide_[k] = static_cast<std::uint32_t>(std::min(t, nt_ - 1));
    }
  }

  [[nodiscard]] double area() const { return total_; }

  /// Samples [chunk * kChunk, chunk * kChunk + n) of the stream of `seed`, written to dst.
  void chunk(std::uint64_t seed, std::size_t chunk, std::size_t n, Sample* dst) const {
    Rng rng(derive_seed(seed, chunk));
    for (std::size_t i = 0; i < n; ++i) {
      // t = first triangle with cumulative[t] > u (upper_bound), started from the guide.
      const double x = uniform01(rng);
      const double u = x * total_;
      std::size_t t =
          guide_[std::min(nt_ - 1, static_cast<std::size_t>(x * static_cast<double>(nt_)))];
      while (t > 0 && cumulative_[t - 1] > u) --t;
      while (t < nt_ && cumulative_[t] <= u) ++t;
      if (t >= nt_) t = last_positive_;  // u rounded up to the total
      // Uniform point in the triangle: sqrt(r1) warps the density to be area-uniform.
      const double r1 = std::sqrt(uniform01(rng));
      const double r2 = uniform01(rng);
      dst[i].p = (1.0 - r1) * mesh_.corner(t, 0) + r1 * (1.0 - r2) * mesh_.corner(t, 1) +
                 r1 * r2 * mesh_.corner(t, 2);
      dst[i].triangle = static_cast<std::uint32_t>(t);
    }
  }

 private:
  const TriangleMesh& mesh_;
  std::size_t nt_ = 0;
  std::vector<double> cumulative_;
  std::vector<std::uint32_t> guide_;
  double total_ = 0.0;
  std::size_t last_positive_ = 0;
};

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

  PoissonGrid grid(box.min, options.delta_max);
  std::vector<Sample> buffer(std::min(num_chunks, kChunksPerBatch) * kChunk);
  SurfacePoints& out = result.points;
  out.positions.reserve(std::min<std::size_t>(result.target_count, 1u << 20));

  for (std::size_t first = 0; first < num_chunks; first += kChunksPerBatch) {
    throw_if_cancelled(options.cancel);
    const std::size_t batch = std::min(kChunksPerBatch, num_chunks - first);
    parallel_for(batch, options.threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        const std::size_t c = first + k;
        mc.chunk(options.seed, c, std::min(kChunk, mc_total - c * kChunk),
                 buffer.data() + k * kChunk);
      }
    });
    // Poisson-disk pass. The samples are i.i.d., so their generation order already is a
    // uniformly random visiting order (a shuffle would not change the distribution).
    const std::size_t n_batch = std::min(batch * kChunk, mc_total - first * kChunk);
    for (std::size_t i = 0; i < n_batch; ++i) {
      ++result.monte_carlo_samples;
      const Sample& s = buffer[i];
      if (!grid.is_free(s.p, delta2)) continue;
      grid.insert(s.p);
      out.positions.push_back(s.p);
      out.normals.push_back(mesh.triangle_normal(s.triangle));
      out.triangles.push_back(s.triangle);
      if (out.size() >= result.target_count) {
        result.stop = SamplingStop::kTargetReached;
        break;
      }
    }
    if (result.stop == SamplingStop::kTargetReached) break;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace sightline
