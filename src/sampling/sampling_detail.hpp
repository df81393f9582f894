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
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"
#include "sightline/mesh/mesh.hpp"

namespace sightline::sampling_detail {

/// Monte Carlo samples are drawn in chunks of this size, chunk c from derive_seed(seed, c).
constexpr std::size_t kChunk = 4096;

// Aligned so that no sample straddles two cache lines (the gather reads them at random).
struct alignas(32) Sample {
  Vec3 p;
  std::uint32_t triangle;
};

/// The grid of the points accepted in earlier batches: bricks of 4 x 4 x 4 cells of edge
/// delta_max in an open-addressing table, each slot holding its brick's point count and first
/// page of 16 points (so a brick costs one table read before its points). A test scans the points
/// of the 1 to 8 bricks its delta-ball overlaps (about 2 to 4 on average, 10-15 points each, read
/// in sequence), its own brick first, instead of chasing up to 27 cell lists through the whole
/// point array; tests in Morton order find their bricks in cache. Reads are thread-safe (const);
/// inserts are not.
class BrickGrid {
 public:
  BrickGrid(const Vec3& origin, double cell) : origin_(origin), inv_brick_(0.25 / cell) {
    slots_.assign(1024, Slot{});
    mask_ = slots_.size() - 1;
  }

  [[nodiscard]] bool empty() const { return bricks_ == 0; }

  /// True if no point q has |p - q|^2 < r2, where r = the cell edge (a quarter brick). The
  /// point's own brick first: a near point is likeliest there, and it ends the test.
  [[nodiscard]] bool is_free(const Vec3& p, double r2) const {
    const Vec3 s = (p - origin_) * inv_brick_;  // in bricks; the ball's radius is 1/4
    std::array<std::int64_t, 3> lo{}, hi{}, own{};
    for (int a = 0; a < 3; ++a) {
      // Margin covers rounding of the scaled coordinates: a brick too many costs nothing.
      lo[a] = floor_int(s[a] - 0.25 - 1e-9);
      hi[a] = floor_int(s[a] + 0.25 + 1e-9);
      own[a] = floor_int(s[a]);
    }
    if (!brick_is_free(pack(own[0], own[1], own[2]), p, r2)) return false;
    for (std::int64_t z = lo[2]; z <= hi[2]; ++z) {
      for (std::int64_t y = lo[1]; y <= hi[1]; ++y) {
        for (std::int64_t x = lo[0]; x <= hi[0]; ++x) {
          if (x == own[0] && y == own[1] && z == own[2]) continue;
          if (!brick_is_free(pack(x, y, z), p, r2)) return false;
        }
      }
    }
    return true;
  }

  /// Hints for a test of p soon: 0 fetches the table slot of its own brick, 1 (later) the
  /// brick's first page. Changes nothing.
  void prefetch(const Vec3& p, int stage) const {
    const Vec3 s = (p - origin_) * inv_brick_;
    const std::uint64_t key = pack(floor_int(s.x()), floor_int(s.y()), floor_int(s.z()));
    const std::size_t h = static_cast<std::size_t>(mix64(key)) & mask_;
    if (stage == 0) {
      __builtin_prefetch(&slots_[h]);
      return;
    }
    const Slot& slot = slots_[h];
    if (slot.first >= 0 && slot.key == key) {
      const Vec3* q = pool_.data() + static_cast<std::size_t>(slot.first) * kPage;
      __builtin_prefetch(q);
      __builtin_prefetch(reinterpret_cast<const char*>(q) + 64);
      __builtin_prefetch(reinterpret_cast<const char*>(q) + 128);
    }
  }

  void insert(const Vec3& p) {
    const Vec3 s = (p - origin_) * inv_brick_;
    const std::uint64_t key = pack(floor_int(s.x()), floor_int(s.y()), floor_int(s.z()));
    Slot* slot = &probe(key);
    if (slot->first < 0) {
      if (2 * (bricks_ + 1) > slots_.size()) {
        grow();
        slot = &probe(key);
      }
      slot->key = key;
      slot->first = new_page();
      ++bricks_;
    }
    std::int32_t page = slot->first;  // the brick's last page (pages are chained in order)
    while (next_page_[static_cast<std::size_t>(page)] >= 0) {
      page = next_page_[static_cast<std::size_t>(page)];
    }
    if (slot->count > 0 && slot->count % kPage == 0) {  // full: a new page after it
      const std::int32_t fresh = new_page();
      next_page_[static_cast<std::size_t>(page)] = fresh;
      page = fresh;
    }
    pool_[static_cast<std::size_t>(page) * kPage + slot->count % kPage] = p;
    ++slot->count;
  }

 private:
  // A brick's points fill pages of kPage points in one pool (one allocation for all bricks, so
  // the grid leaves no scattered small blocks in the heap when it is freed).
  static constexpr std::size_t kPage = 16;
  struct Slot {
    std::uint64_t key = 0;
    std::int32_t first = -1;  // the brick's first page; -1 = empty slot
    std::uint32_t count = 0;  // its points
  };

  /// floor(x) as an integer, exact (|x| < 2^62), inline (std::floor is a libm call here).
  static std::int64_t floor_int(double x) {
    const auto i = static_cast<std::int64_t>(x);
    return static_cast<double>(i) > x ? i - 1 : i;
  }
  // Brick coordinates modulo 2^21: bricks that wrap onto one key share a record, which costs time
  // but not correctness (distances are checked).
  static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    constexpr std::uint64_t m = (1ULL << 21) - 1;
    return (static_cast<std::uint64_t>(x) & m) << 42 | (static_cast<std::uint64_t>(y) & m) << 21 |
           (static_cast<std::uint64_t>(z) & m);
  }
  [[nodiscard]] bool brick_is_free(std::uint64_t key, const Vec3& p, double r2) const {
    for (std::size_t h = static_cast<std::size_t>(mix64(key)) & mask_;; h = (h + 1) & mask_) {
      const Slot& slot = slots_[h];
      if (slot.first < 0) return true;
      if (slot.key != key) continue;
      std::size_t left = slot.count;
      for (std::int32_t page = slot.first; page >= 0;
           page = next_page_[static_cast<std::size_t>(page)]) {
        const Vec3* q = pool_.data() + static_cast<std::size_t>(page) * kPage;
        const std::size_t m = std::min(left, kPage);
        for (std::size_t i = 0; i < m; ++i) {
          if ((q[i] - p).squaredNorm() < r2) return false;
        }
        left -= m;
      }
      return true;
    }
  }
  Slot& probe(std::uint64_t key) {
    for (std::size_t h = static_cast<std::size_t>(mix64(key)) & mask_;; h = (h + 1) & mask_) {
      Slot& s = slots_[h];
      if (s.first < 0 || s.key == key) return s;
    }
  }
  std::int32_t new_page() {
    const auto page = static_cast<std::int32_t>(next_page_.size());
    next_page_.push_back(-1);
    pool_.resize(pool_.size() + kPage);
    return page;
  }
  void grow() {
    std::vector<Slot> old;
    old.swap(slots_);
    slots_.assign(old.size() * 2, Slot{});
    mask_ = slots_.size() - 1;
    for (const Slot& s : old) {
      if (s.first >= 0) probe(s.key) = s;
    }
  }

  Vec3 origin_;
  double inv_brick_;
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t bricks_ = 0;
  std::vector<Vec3> pool_;
  std::vector<std::int32_t> next_page_;
};

/// 30-bit Morton code of a point's grid cell (cells of edge delta_max, or coarser by powers of 2
/// when the box spans more than 1024 cells): a sort key that keeps neighbouring cells together.
class MortonKey {
 public:
  MortonKey(const BoundingBox& box, double cell) : origin_(box.min) {
    double scale = 1.0 / cell;
    while ((box.size() * scale).maxCoeff() >= 1023.0) {
      scale *= 0.5;
      ++coarsening_;
    }
    scale_ = scale;
  }

  [[nodiscard]] std::uint64_t operator()(const Vec3& p) const {
    const Vec3 s = scaled(p);
    return code(cell(s[0]), cell(s[1]), cell(s[2]));
  }

  /// The point in units of the key's cells, from the box's corner.
  [[nodiscard]] Vec3 scaled(const Vec3& p) const { return (p - origin_) * scale_; }
  /// Key cells per unit length (1 / delta_max, or a power of 1/2 of it).
  [[nodiscard]] double scale() const { return scale_; }
  /// Times the cells were doubled to fit 1024 to the box's longest side.
  [[nodiscard]] int coarsening() const { return coarsening_; }
  /// Cell index of a scaled coordinate (clamped, so monotone in s).
  static std::uint64_t cell(double s) {
    return static_cast<std::uint64_t>(std::clamp(s, 0.0, 1023.0));
  }
  /// Morton code of cell (x, y, z); code(x >> l, y >> l, z >> l) == code(x, y, z) >> 3 l.
  static std::uint64_t code(std::uint64_t x, std::uint64_t y, std::uint64_t z) {
    return spread(x) | spread(y) << 1 | spread(z) << 2;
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
  int coarsening_ = 0;
};

/// LSD radix sort of v[0, n) by bits [lo, 62) (lo >= 32; passes of at most 11 bits), stable.
/// The array is cut into fixed blocks whose digit counts and scatters run in parallel (each block
/// scatters to its own ranges, so the result does not depend on the threads). tmp holds n
/// values; `counts` is scratch. Returns the array that holds the result (v or tmp).
inline std::uint64_t* radix_sort_high(std::uint64_t* v, std::uint64_t* tmp, std::size_t n, int lo,
                                      int threads, std::vector<std::size_t>& counts) {
  constexpr std::size_t kBlock = std::size_t{1} << 16;
  const int bits = 62 - lo;
  const int passes = (bits + 10) / 11;
  const int width = (bits + passes - 1) / passes;
  const std::size_t digits = std::size_t{1} << width;
  const std::size_t blocks = std::max<std::size_t>(1, (n + kBlock - 1) / kBlock);
  counts.resize(blocks * digits);
  std::uint64_t* src = v;
  std::uint64_t* dst = tmp;
  for (int shift = lo; shift < 62; shift += width) {
    parallel_for(blocks, threads, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t b = b0; b < b1; ++b) {
        std::size_t* c = counts.data() + b * digits;
        std::fill_n(c, digits, std::size_t{0});
        for (std::size_t i = b * kBlock, e = std::min(n, i + kBlock); i < e; ++i) {
          ++c[(src[i] >> shift) & (digits - 1)];
        }
      }
    });
    std::size_t sum = 0;  // digit-major, then block: block b's digit d goes after block b-1's
    for (std::size_t d = 0; d < digits; ++d) {
      for (std::size_t b = 0; b < blocks; ++b) sum += std::exchange(counts[b * digits + d], sum);
    }
    parallel_for(blocks, threads, [&](std::size_t b0, std::size_t b1) {
      for (std::size_t b = b0; b < b1; ++b) {
        std::size_t* c = counts.data() + b * digits;
        for (std::size_t i = b * kBlock, e = std::min(n, i + kBlock); i < e; ++i) {
          dst[c[(src[i] >> shift) & (digits - 1)]++] = src[i];
        }
      }
    });
    std::swap(src, dst);
  }
  return src;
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
