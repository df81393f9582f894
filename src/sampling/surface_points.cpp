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
using sampling_detail::radix_sort_high;
using sampling_detail::Sample;

// Monte Carlo samples are drawn in fixed-size chunks, chunk c from derive_seed(seed, c), so the
// sample sequence does not depend on the thread count. The points are the greedy sequential
// (random sequential adsorption) pass over that sequence: sample i is accepted iff it is >=
// delta_max from every sample accepted before it. A plain pass tests the samples in their random
// order against one grid of all accepted points, which outgrows the caches as the part grows (at
// 650 k points nearly every test misses). Here the pass runs a batch of chunks at a time:
//  1. the batch is generated in parallel and sorted (parallel radix sort) by region (Morton code
//     of cells of 8 x 8 x 8 delta_max, coarser on boxes past 1024 delta_max), then sample index;
//     the samples are gathered in that order (parallel);
//  2. every sample of the batch is tested against the points accepted in earlier batches (fixed
//     during the batch, so the tests are independent: parallel, and region by region so that
//     consecutive tests find the grid's bricks in cache; docs/performance.md);
//  3. the survivors decide among themselves, which gives exactly the sequential result (a sample
//     is kept iff it clears both sets): (a) they are gathered in sort order (parallel
//     compaction), (b) indexed by region, (c) for each one the earlier survivors (smaller sample
//     index) closer than delta_max are listed, in parallel, from the 1-2 regions per axis its
//     ball meets, (d) in sample order, a survivor is accepted iff none of those was (the only
//     sequential part: a few list reads per survivor; it stops at the target);
//  4. the batch's points are added to the big grid in sort order (sequential).
// Memory is bounded by the batch, the pass can stop at the target, and the points equal the plain
// sequential pass for any thread count and batch size.
constexpr std::size_t kSurvivors = 65536;
constexpr std::size_t kMaxBatchChunks = 256;   // 1 M samples, 85 MB of batch buffers
constexpr std::size_t kParallelTests = 16384;  // fewer tests than this run on one thread
constexpr std::uint64_t kIndex = 0xffffffffU;  // a key's sample index
constexpr std::size_t kCompactBlock = 16384;   // fixed blocks of the parallel compactions
constexpr std::size_t kSearchBlock = 2048;     // survivors per neighbour-list block
constexpr std::size_t kAhead = 16;  // prefetch distance (samples) of the gather, steps 2, 4
constexpr int kRegionLevels = 3;    // sort regions: 8 x 8 x 8 cells

/// Stable parallel compaction of [0, n): emit(i, r) for each i with keep(i), r = its rank among
/// them; reserve(total) first. Fixed blocks are counted, then filled, so the result does not
/// depend on the threads. Returns the total.
template <class Keep, class Reserve, class Emit>
std::size_t compact(std::size_t n, int threads, std::vector<std::size_t>& counts, Keep keep,
                    Reserve reserve, Emit emit) {
  const std::size_t blocks = (n + kCompactBlock - 1) / kCompactBlock;
  counts.resize(blocks);
  parallel_for(blocks, threads, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      std::size_t c = 0;
      for (std::size_t i = b * kCompactBlock, e = std::min(n, i + kCompactBlock); i < e; ++i) {
        c += keep(i) ? 1 : 0;
      }
      counts[b] = c;
    }
  });
  std::size_t total = 0;
  for (std::size_t& c : counts) total += std::exchange(c, total);
  reserve(total);
  parallel_for(blocks, threads, [&](std::size_t b0, std::size_t b1) {
    for (std::size_t b = b0; b < b1; ++b) {
      std::size_t r = counts[b];
      for (std::size_t i = b * kCompactBlock, e = std::min(n, i + kCompactBlock); i < e; ++i) {
        if (keep(i)) emit(i, r++);
      }
    }
  });
  return total;
}

/// A batch's survivors (keys in sort order) by region (key >> shift): an open-addressing
/// table from the cell to its run [begin, end) of the survivors.
class CellRuns {
 public:
  void build(const std::uint64_t* keys, std::size_t m, int shift) {
    std::size_t size = 64;
    while (size < 2 * m) size *= 2;
    slots_.assign(size, Slot{});
    mask_ = size - 1;
    for (std::size_t b = 0; b < m;) {
      const std::uint64_t cell = keys[b] >> shift;
      std::size_t e = b + 1;
      while (e < m && keys[e] >> shift == cell) ++e;
      std::size_t h = static_cast<std::size_t>(mix64(cell)) & mask_;
      while (slots_[h].cell != 0) h = (h + 1) & mask_;
      slots_[h] = {static_cast<std::uint32_t>(cell + 1), static_cast<std::uint32_t>(b),
                   static_cast<std::uint32_t>(e)};
      b = e;
    }
  }
  /// The run of cell `cell` (empty if it has no survivor).
  [[nodiscard]] std::pair<std::uint32_t, std::uint32_t> find(std::uint64_t cell) const {
    for (std::size_t h = static_cast<std::size_t>(mix64(cell)) & mask_;; h = (h + 1) & mask_) {
      const Slot& s = slots_[h];
      if (s.cell == 0) return {0, 0};
      if (s.cell == cell + 1) return {s.begin, s.end};
    }
  }

 private:
  struct Slot {
    std::uint32_t cell = 0;  // the cell's code + 1; 0 = empty
    std::uint32_t begin = 0, end = 0;
  };
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
};

/// Survivors [first, last)'s earlier neighbours: near[start[p - first], start[p - first + 1]) are
/// the survivors (places in the sort order) of smaller sample index closer than delta_max to
/// survivor p, by the grid's test.
struct NeighbourLists {
  std::vector<std::uint32_t> start, near;
};

void list_earlier_neighbours(std::size_t first, std::size_t last,
                             const std::vector<std::uint64_t>& cand,
                             const std::vector<Vec3>& cand_p, const CellRuns& runs,
                             const MortonKey& morton, int level, double reach, double r2,
                             NeighbourLists& out) {
  out.start.clear();
  out.near.clear();
  for (std::size_t p = first; p < last; ++p) {
    out.start.push_back(static_cast<std::uint32_t>(out.near.size()));
    const Vec3& x = cand_p[p];
    const auto index = static_cast<std::uint32_t>(cand[p] & kIndex);
    const Vec3 s = morton.scaled(x);
    std::array<std::uint64_t, 3> lo{}, hi{};
    for (int a = 0; a < 3; ++a) {
      lo[a] = MortonKey::cell(s[a] - reach) >> level;
      hi[a] = MortonKey::cell(s[a] + reach) >> level;
    }
    for (std::uint64_t cz = lo[2]; cz <= hi[2]; ++cz) {
      for (std::uint64_t cy = lo[1]; cy <= hi[1]; ++cy) {
        for (std::uint64_t cx = lo[0]; cx <= hi[0]; ++cx) {
          const auto [b, e] = runs.find(MortonKey::code(cx, cy, cz));
          for (std::uint32_t j = b; j < e; ++j) {
            if ((cand[j] & kIndex) < index && (cand_p[j] - x).squaredNorm() < r2) {
              out.near.push_back(j);
            }
          }
        }
      }
    }
  }
  out.start.push_back(static_cast<std::uint32_t>(out.near.size()));
}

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
  // step 3 costs in proportion to the survivors (and their neighbour lists). So each batch is
  // sized to leave about kSurvivors survivors at the previous batch's survival rate: small while
  // the surface is empty, up to kMaxBatchChunks chunks once most samples fall near kept points.
  const bool fixed = options.batch_samples != 0;
  const std::size_t max_chunks =
      std::min(num_chunks,
               fixed ? std::max<std::size_t>(1, options.batch_samples / kChunk) : kMaxBatchChunks);
  std::size_t per_batch = fixed ? max_chunks : std::min(max_chunks, kSurvivors / kChunk);

  BrickGrid grid(box.min, options.delta_max);  // points of earlier batches
  const MortonKey morton(box, options.delta_max);
  // The batch is sorted by region (Morton cells `level` levels up, edge >= 8 delta_max), then
  // sample index: steps 2 and 4 find the grid's bricks of a region in cache, and step 3 finds a
  // survivor's earlier neighbours in the survivors' runs of the 1-2 regions per axis its ball
  // meets.
  const int level = std::max(0, kRegionLevels - morton.coarsening());
  const int cell_shift = 32 + 3 * level;
  const double reach = options.delta_max * morton.scale() + 1e-9;  // margin: rounding
  const int threads = options.threads;
  std::vector<Sample> buffer, sorted;        // the batch in sample order, in sort order
  std::vector<std::uint64_t> keys, scratch;  // (cell's Morton code, sample index)
  std::vector<std::uint8_t> state;           // by sample: 1 = free of earlier batches
  std::vector<std::uint32_t> where;          // by sample: its place among the survivors
  std::vector<std::size_t> counts;           // scratch of the sort and the compactions
  std::vector<std::uint64_t> cand;           // the survivors' keys, in sort order
  std::vector<Vec3> cand_p;                  // and their points
  std::vector<std::uint32_t> seq, accepted;  // survivors, accepted ones: sample order
  std::vector<std::uint8_t> taken;           // by survivor: accepted
  std::vector<NeighbourLists> lists;         // by block of kSearchBlock survivors
  CellRuns runs;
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
      for (auto* v : {&keys, &scratch}) v->resize(n);
      state.resize(n);
      where.resize(n);
    }
    // 1. Generate; sort keys (cell's Morton code, sample index) by region and index (parallel),
    // gather the samples in that order (parallel) for the locality of step 2.
    parallel_for(batch, threads, [&](std::size_t begin, std::size_t end) {
      for (std::size_t k = begin; k < end; ++k) {
        const std::size_t c = first + k;
        const std::size_t m = std::min(kChunk, n - k * kChunk);
        Sample* dst = buffer.data() + k * kChunk;
        mc.chunk(options.seed, c, m, dst);
        for (std::size_t i = k * kChunk; i < k * kChunk + m; ++i) {
          keys[i] = morton(buffer[i].p) << 32 | i;
        }
      }
    });
    const std::uint64_t* order =
        radix_sort_high(keys.data(), scratch.data(), n, cell_shift, threads, counts);
    parallel_for(
        n, threads,
        [&](std::size_t begin, std::size_t end) {
          for (std::size_t k = begin; k < end; ++k) {
            if (k + kAhead < end) __builtin_prefetch(&buffer[order[k + kAhead] & kIndex]);
            sorted[k] = buffer[order[k] & kIndex];
          }
        },
        kParallelTests);
    // 2. Against the earlier batches, in parallel (the grid is read only).
    if (grid.empty()) {
      std::fill_n(state.begin(), n, std::uint8_t{1});
    } else {
      parallel_for(
          n, n < kParallelTests ? 1 : threads,
          [&](std::size_t begin, std::size_t end) {
            for (std::size_t k = begin; k < end; ++k) {
              if (k + 2 * kAhead < end) grid.prefetch(sorted[k + 2 * kAhead].p, 0);
              if (k + kAhead < end) grid.prefetch(sorted[k + kAhead].p, 1);
              state[order[k] & kIndex] = grid.is_free(sorted[k].p, delta2) ? 1 : 0;
            }
          },
          4096);
    }
    // 3. The survivors in sample order against this batch's points: (a) gathered in sort
    // order, (b) indexed by region, (c) each one's earlier survivors closer than delta_max
    // listed (parallel), (d) in sample order, accepted iff none of those was (sequential).
    const std::size_t m = compact(
        n, threads, counts, [&](std::size_t k) { return state[order[k] & kIndex] != 0; },
        [&](std::size_t total) {
          if (cand.size() < total) {
            cand.resize(total);
            cand_p.resize(total);
          }
        },
        [&](std::size_t k, std::size_t r) {
          cand[r] = order[k];
          cand_p[r] = sorted[k].p;
          where[order[k] & kIndex] = static_cast<std::uint32_t>(r);
        });
    survivors = m;
    runs.build(cand.data(), m, cell_shift);
    const std::size_t search_blocks = (m + kSearchBlock - 1) / kSearchBlock;
    if (lists.size() < search_blocks) lists.resize(search_blocks);
    parallel_for(
        search_blocks, m < kParallelTests ? 1 : threads, [&](std::size_t b0, std::size_t b1) {
          for (std::size_t b = b0; b < b1; ++b) {
            list_earlier_neighbours(b * kSearchBlock, std::min(m, (b + 1) * kSearchBlock), cand,
                                    cand_p, runs, morton, level, reach, delta2, lists[b]);
          }
        });
    const std::size_t m_seq = compact(
        n, threads, counts, [&](std::size_t i) { return state[i] != 0; },
        [&](std::size_t total) {
          if (seq.size() < total) seq.resize(total);
        },
        [&](std::size_t i, std::size_t r) { seq[r] = static_cast<std::uint32_t>(i); });
    taken.assign(m, 0);
    accepted.clear();
    const std::size_t room = result.target_count - out.size();  // > 0
    std::size_t visited = n;
    for (std::size_t r = 0; r < m_seq; ++r) {
      const std::uint32_t i = seq[r];
      const std::uint32_t p = where[i];
      const NeighbourLists& l = lists[p / kSearchBlock];
      const std::size_t at = p % kSearchBlock;
      bool free = true;
      for (std::uint32_t t = l.start[at]; t < l.start[at + 1]; ++t) {
        if (taken[l.near[t]] != 0) {
          free = false;
          break;
        }
      }
      if (!free) continue;
      taken[p] = 1;
      accepted.push_back(i);
      if (accepted.size() >= room) {
        result.stop = SamplingStop::kTargetReached;
        visited = static_cast<std::size_t>(i) + 1;
        break;
      }
    }
    const std::size_t base = out.size();
    out.positions.resize(base + accepted.size());
    out.normals.resize(base + accepted.size());
    out.triangles.resize(base + accepted.size());
    parallel_for(
        accepted.size(), threads,
        [&](std::size_t begin, std::size_t end) {
          for (std::size_t r = begin; r < end; ++r) {
            const Sample& s = buffer[accepted[r]];
            out.positions[base + r] = s.p;
            out.normals[base + r] = mesh.triangle_normal(s.triangle);
            out.triangles[base + r] = s.triangle;
          }
        },
        kParallelTests);
    result.monte_carlo_samples += visited;
    if (result.stop == SamplingStop::kTargetReached) break;
    // 4. This batch's points into the big grid, in sort order.
    for (std::size_t p = 0; p < m; ++p) {
      if (p + kAhead < m) grid.prefetch(cand_p[p + kAhead], 0);
      if (taken[p] != 0) grid.insert(cand_p[p]);
    }
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace sightline
