// Internals of the surface sampler (src/sampling/surface_points.cpp), shared with
// bench/bench_sampling.cpp, which times the plain sequential pass against the batched one.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "sightline/core/error.hpp"
#include "sightline/core/random.hpp"
#include "sightline/mesh/mesh.hpp"

namespace sightline::sampling_detail {

/// Monte Carlo samples are drawn in chunks of this size, chunk c from derive_seed(seed, c).
constexpr std::size_t kChunk = 4096;

struct Sample {
  Vec3 p;
  std::uint32_t triangle;
};

/// The grid of the points accepted in earlier batches: bricks of 4 x 4 x 4 cells of edge
/// delta_max in an open-addressing table, each brick holding its points in pages of 16. A test
/// scans the points of the 1 to 8 bricks its delta-ball overlaps (about 2 to 4 on average, 10-15
/// points each, read in sequence) instead of chasing up to 27 cell lists through the whole point
/// array; tests in Morton order find their bricks in cache. Reads are thread-safe (const);
/// inserts are not.
class BrickGrid {
 public:
  BrickGrid(const Vec3& origin, double cell) : origin_(origin), inv_brick_(0.25 / cell) {
    slots_.assign(1024, Slot{});
    mask_ = slots_.size() - 1;
  }

  [[nodiscard]] bool empty() const { return bricks_.empty(); }

  /// Forgets every point; keeps the table's size (the next batch needs about as many slots).
  void clear() {
    std::fill(slots_.begin(), slots_.end(), Slot{});
    bricks_.clear();
    pool_.clear();
    next_page_.clear();
  }

  /// True if no point q has |p - q|^2 < r2, where r = the cell edge (a quarter brick).
  [[nodiscard]] bool is_free(const Vec3& p, double r2) const {
    const Vec3 s = (p - origin_) * inv_brick_;  // in bricks; the ball's radius is 1/4
    std::array<std::int64_t, 3> lo{}, hi{};
    for (int a = 0; a < 3; ++a) {
      // Margin covers rounding of the scaled coordinates: a brick too many costs nothing.
      lo[a] = static_cast<std::int64_t>(std::floor(s[a] - 0.25 - 1e-9));
      hi[a] = static_cast<std::int64_t>(std::floor(s[a] + 0.25 + 1e-9));
    }
    for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
        for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {
          const std::int32_t b = find(pack(x, y, z));
          if (b < 0) continue;
          const Brick& brick = bricks_[static_cast<std::size_t>(b)];
          std::size_t left = brick.count;
          for (std::int32_t page = brick.first; page >= 0;
               page = next_page_[static_cast<std::size_t>(page)]) {
            const Vec3* q = pool_.data() + static_cast<std::size_t>(page) * kPage;
            const std::size_t m = std::min(left, kPage);
            for (std::size_t i = 0; i < m; ++i) {
              if ((q[i] - p).squaredNorm() < r2) return false;
            }
            left -= m;
          }
        }
      }
    }
    return true;
  }

  void insert(const Vec3& p) {
    const Vec3 s = (p - origin_) * inv_brick_;
    const std::uint64_t key = pack(static_cast<std::int64_t>(std::floor(s.x())),
                                   static_cast<std::int64_t>(std::floor(s.y())),
                                   static_cast<std::int64_t>(std::floor(s.z())));
    Slot* slot = &probe(key);
    if (slot->brick < 0) {
      if (2 * (bricks_.size() + 1) > slots_.size()) {
        grow();
        slot = &probe(key);
      }
      slot->key = key;
      slot->brick = static_cast<std::int32_t>(bricks_.size());
      bricks_.emplace_back();
    }
    Brick& brick = bricks_[static_cast<std::size_t>(slot->brick)];
    if (brick.count % kPage == 0) {  // a new page, chained after the brick's last one
      const auto page = static_cast<std::int32_t>(next_page_.size());
      next_page_.push_back(-1);
      pool_.resize(pool_.size() + kPage);
      if (brick.first < 0) {
        brick.first = page;
      } else {
        next_page_[static_cast<std::size_t>(brick.last)] = page;
      }
      brick.last = page;
    }
    pool_[static_cast<std::size_t>(brick.last) * kPage + brick.count % kPage] = p;
    ++brick.count;
  }

 private:
  struct Slot {
    std::uint64_t key = 0;
    std::int32_t brick = -1;
  };
  // A brick's points fill pages of kPage points in one pool (one allocation for all bricks, so
  // the grid leaves no scattered small blocks in the heap when it is freed).
  static constexpr std::size_t kPage = 16;
  struct Brick {
    std::int32_t first = -1, last = -1;  // pages
    std::size_t count = 0;
  };

  // Brick coordinates modulo 2^21: bricks that wrap onto one key share a record, which costs time
  // but not correctness (distances are checked).
  static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    constexpr std::uint64_t m = (1ULL << 21) - 1;
    return (static_cast<std::uint64_t>(x) & m) << 42 | (static_cast<std::uint64_t>(y) & m) << 21 |
           (static_cast<std::uint64_t>(z) & m);
  }
  [[nodiscard]] std::int32_t find(std::uint64_t key) const {
    for (std::size_t h = static_cast<std::size_t>(mix64(key)) & mask_;; h = (h + 1) & mask_) {
      const Slot& s = slots_[h];
      if (s.brick < 0) return -1;
      if (s.key == key) return s.brick;
    }
  }
  Slot& probe(std::uint64_t key) {
    for (std::size_t h = static_cast<std::size_t>(mix64(key)) & mask_;; h = (h + 1) & mask_) {
      Slot& s = slots_[h];
      if (s.brick < 0 || s.key == key) return s;
    }
  }
  void grow() {
    std::vector<Slot> old;
    old.swap(slots_);
    slots_.assign(old.size() * 2, Slot{});
    mask_ = slots_.size() - 1;
    for (const Slot& s : old) {
      if (s.brick >= 0) probe(s.key) = s;
    }
  }

  Vec3 origin_;
  double inv_brick_;
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::vector<Brick> bricks_;
  std::vector<Vec3> pool_;
  std::vector<std::int32_t> next_page_;
};

/// 30-bit Morton code of a point's grid cell (cells of edge delta_max, or coarser by powers of 2
/// when the box spans more than 1024 cells): a sort key that keeps neighbouring cells together.
class MortonKey {
 public:
  MortonKey(const BoundingBox& box, double cell) : origin_(box.min) {
    double scale = 1.0 / cell;
    while ((box.size() * scale).maxCoeff() >= 1023.0) scale *= 0.5;
    scale_ = scale;
  }

  [[nodiscard]] std::uint64_t operator()(const Vec3& p) const {
    const Vec3 s = (p - origin_) * scale_;
    std::uint64_t code = 0;
    for (int a = 0; a < 3; ++a) {
      const auto c = static_cast<std::uint64_t>(std::clamp(s[a], 0.0, 1023.0));
      code |= spread(c) << a;
    }
    return code;
  }

 private:
  // Bits b of x (10 of them) to bit 3b.
  static std::uint64_t spread(std::uint64_t x) {
    x = (x | (x << 16)) & 0x030000FFULL;
    x = (x | (x << 8)) & 0x0300F00FULL;
    x = (x | (x << 4)) & 0x030C30C3ULL;
    x = (x | (x << 2)) & 0x09249249ULL;
    return x;
  }

  Vec3 origin_;
  double scale_ = 1.0;
};

/// Stable LSD radix sort of v[0, n) by bits 32..61 (three 10-bit digits); tmp holds n values.
inline void radix_sort_high32(std::uint64_t* v, std::uint64_t* tmp, std::size_t n) {
  std::array<std::size_t, 1024> count{};
  std::uint64_t* src = v;
  std::uint64_t* dst = tmp;
  for (int shift = 32; shift < 62; shift += 10) {
    count.fill(0);
    for (std::size_t i = 0; i < n; ++i) ++count[(src[i] >> shift) & 1023];
    std::size_t sum = 0;
    for (std::size_t& c : count) sum += std::exchange(c, sum);
    for (std::size_t i = 0; i < n; ++i) dst[count[(src[i] >> shift) & 1023]++] = src[i];
    std::swap(src, dst);
  }
  if (src != v) std::copy(src, src + n, v);
}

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

}  // namespace sightline::sampling_detail
