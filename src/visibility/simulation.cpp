// Dense simulation (SPEC 5, 6). Per view: candidates from a uniform grid (the sphere around the
// frusta that a visible point must lie in), the cheap per-device tests of every candidate, then
// batched line-of-sight queries, one per device, only for points whose fate they can still change.
#include "sightline/visibility/simulation.hpp"

#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"

namespace sightline {

// Results written by different threads are kept this far apart (no false sharing).
constexpr std::size_t kCacheLine = 64;

// ---------------------------------------------------------------------------------------------
// Scene: the points reordered by grid cell (so a cell is a contiguous range and nearby points are
// nearby in memory, which also makes the rays of one batch coherent), and the cell table.

struct SimulationScene::Impl {
  SurfacePoints points;  // as given (original order)
  const RayCaster* caster = nullptr;
  std::vector<Vec3> positions;          // internal (cell) order
  std::vector<Vec3> normals;            // internal order
  std::vector<std::uint32_t> original;  // internal index -> original index
  Vec3 origin = Vec3::Zero();           // grid corner
  double cell = 1.0;                    // m
  std::array<int, 3> dims = {1, 1, 1};
  // The non-empty cells, in block-major order (by block of kBlock^3 cells, by grid key within a
  // block): cell t holds internal indices [occ_start[t], occ_start[t+1]) and its points lie in
  // the tight box [box_lo[t], box_hi[t]].
  std::vector<std::uint32_t> occ_start;
  std::vector<std::uint32_t> occ_all;  // 0, 1, ... (every non-empty cell)
  std::vector<std::size_t> occ_key;    // grid key of each non-empty cell
  // The non-empty cells in ascending key order (by_key) and their keys (sorted_key).
  std::vector<std::uint32_t> by_key;
  std::vector<std::size_t> sorted_key;
  std::vector<Vec3> box_lo, box_hi;
  std::size_t max_cell = 0;  // the most points in one cell
  // Blocks of kBlock^3 grid cells, for culling a view's cells a block at a time (block key
  // ascending): block k holds the non-empty cells [blk_start[k], blk_start[k+1]), inside the box
  // [blk_lo[k], blk_hi[k]] (the union of their tight boxes).
  static constexpr int kBlock = 4;
  static constexpr double kPi = std::numbers::pi;
  // A cone holding the normals of some points (a cell's, a block's) and their box: unit axis,
  // half-angle in radians (pi = no cone: normals that cancel out or are longer than unit), its
  // cos and sin, the shortest normal's length; the box's centre and half diagonal.
  struct Cone {
    Vec3 axis = Vec3::UnitZ();
    Vec3 centre = Vec3::Zero();
    double half = kPi, cos = -1.0, sin = 0.0, normal_min = 0.0, radius = 0.0;
  };
  std::vector<Cone> cell_cone;  // per non-empty cell
  std::vector<std::uint32_t> blk_start;
  std::vector<Vec3> blk_lo, blk_hi;
  std::vector<Cone> blk_cone;  // per block

  [[nodiscard]] int coord(double v, int axis) const {
    const double c = std::floor((v - origin[axis]) / cell);
    return static_cast<int>(std::clamp(c, 0.0, static_cast<double>(dims[axis] - 1)));
  }
  [[nodiscard]] std::size_t key(int x, int y, int z) const {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(dims[0]) *
               (static_cast<std::size_t>(y) + static_cast<std::size_t>(dims[1]) * z);
  }

  /// The key of the block of kBlock^3 grid cells holding the cell of key k.
  [[nodiscard]] std::size_t block_of(std::size_t k) const {
    const std::size_t dx = std::size_t(dims[0]), dy = std::size_t(dims[1]);
    const std::size_t x = k % dx, y = (k / dx) % dy, z = k / (dx * dy);
    const std::size_t bx = (dx + kBlock - 1) / kBlock, by = (dy + kBlock - 1) / kBlock;
    return x / kBlock + bx * (y / kBlock + by * (z / kBlock));
  }

  void build() {
    const std::size_t m = points.size();
    BoundingBox box;
    for (const Vec3& p : points.positions) box.extend(p);
    occ_start = {0};
    if (m == 0) return;
    const Vec3 size = box.size();
    // About 16 points per occupied cell on a surface: the area of a box-shaped part is roughly
    // 2 (xy + yz + zx), hence cell^2 = 16 area / m.
    const double area =
        std::max(2.0 * (size.x() * size.y() + size.y() * size.z() + size.z() * size.x()), 1e-30);
    cell = std::sqrt(16.0 * area / static_cast<double>(m));
    const double diag = size.norm();
    cell = std::max({cell, diag / 1024.0, 1e-9});
    origin = box.min;
    for (int a = 0; a < 3; ++a) {
      dims[a] = std::clamp(static_cast<int>(std::floor(size[a] / cell)) + 1, 1, 1024);
    }
    const std::size_t cells = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
    std::vector<std::uint32_t> keys(m);
    std::vector<std::uint32_t> count(cells, 0);
    for (std::size_t i = 0; i < m; ++i) {
      const Vec3& p = points.positions[i];
      keys[i] = static_cast<std::uint32_t>(key(coord(p.x(), 0), coord(p.y(), 1), coord(p.z(), 2)));
      ++count[keys[i]];
    }
    // The non-empty cells in block-major order: by block of kBlock^3 cells, then by key within a
    // block. A view visits the cells a block at a time (visit_blocks), so the cells of a block,
    // their boxes and cones and their points lie next to each other in memory.
    std::vector<std::pair<std::size_t, std::uint32_t>> order;  // (block key, cell key)
    for (std::size_t k = 0; k < cells; ++k) {
      if (count[k] != 0) order.emplace_back(block_of(k), static_cast<std::uint32_t>(k));
    }
    std::sort(order.begin(), order.end());
    // fill[k]: where cell k's next point goes (its points keep their original order).
    std::vector<std::uint32_t>& fill = count;
    std::uint32_t next = 0;
    for (const auto& [block, k] : order) {
      const std::uint32_t n = fill[k];
      fill[k] = next;
      next += n;
      occ_start.push_back(next);
      occ_key.push_back(k);
      occ_all.push_back(static_cast<std::uint32_t>(occ_all.size()));
    }
    original.resize(m);
    for (std::size_t i = 0; i < m; ++i) original[fill[keys[i]]++] = static_cast<std::uint32_t>(i);
    positions.resize(m);
    normals.resize(m);
    for (std::size_t k = 0; k < m; ++k) {
      positions[k] = points.positions[original[k]];
      normals[k] = points.normals[original[k]];
    }
    for (std::size_t t = 0; t < occ_key.size(); ++t) {
      max_cell = std::max<std::size_t>(max_cell, occ_start[t + 1] - occ_start[t]);
      Vec3 lo = positions[occ_start[t]], hi = lo;
      for (std::uint32_t i = occ_start[t] + 1; i < occ_start[t + 1]; ++i) {
        lo = lo.cwiseMin(positions[i]);
        hi = hi.cwiseMax(positions[i]);
      }
      box_lo.push_back(lo);
      box_hi.push_back(hi);
    }
    // The cells by key, for the row-by-row search of a small sphere.
    by_key.resize(occ_key.size());
    std::iota(by_key.begin(), by_key.end(), 0u);
    std::sort(by_key.begin(), by_key.end(),
              [&](std::uint32_t a, std::uint32_t b) { return occ_key[a] < occ_key[b]; });
    sorted_key.resize(by_key.size());
    for (std::size_t u = 0; u < by_key.size(); ++u) sorted_key[u] = occ_key[by_key[u]];
    build_blocks();
    build_cones();
  }

  /// The cone of the normals of internal points [b, e), inside the box [lo, hi].
  [[nodiscard]] Cone make_cone(std::uint32_t b, std::uint32_t e, const Vec3& lo,
                               const Vec3& hi) const {
    Cone c;
    c.centre = 0.5 * (lo + hi);
    c.radius = 0.5 * (hi - lo).norm();
    Vec3 sum = Vec3::Zero();
    bool unit = true;
    for (std::uint32_t i = b; i < e; ++i) {
      sum += normals[i];
      unit = unit && normals[i].squaredNorm() <= 1.0 + 1e-12;
    }
    if (!unit || !(sum.norm() > 1e-6)) return c;
    const Vec3 axis = sum.normalized();
    double half = 0.0, shortest = 1.0;
    for (std::uint32_t i = b; i < e; ++i) {
      const double len = normals[i].norm();
      if (!(len > 0.5)) {  // a short normal fails incidence sooner, but keep the cone honest
        half = kPi;
        break;
      }
      shortest = std::min(shortest, len);
      half = std::max(half, std::acos(std::clamp(axis.dot(normals[i]) / len, -1.0, 1.0)));
    }
    c.axis = axis;
    c.half = std::min(kPi, half + 1e-7);
    c.cos = std::cos(c.half);
    c.sin = std::sin(c.half);
    c.normal_min = c.half < kPi ? shortest : 0.0;
    return c;
  }

  void build_cones() {
    const std::size_t cells = occ_key.size();
    cell_cone.resize(cells);
    for (std::size_t t = 0; t < cells; ++t)
      cell_cone[t] = make_cone(occ_start[t], occ_start[t + 1], box_lo[t], box_hi[t]);
    blk_cone.resize(blk_lo.size());
    for (std::size_t k = 0; k < blk_cone.size(); ++k) {
      blk_cone[k] =
          make_cone(occ_start[blk_start[k]], occ_start[blk_start[k + 1]], blk_lo[k], blk_hi[k]);
    }
  }

  /// What a normal cone (a cell's, a block's) tells about its points seen from `origin`, by
  /// angles bounded through the triangle inequality (the angle between a point's normal and the
  /// direction to the origin is within half + spread of the angle between the cone's axis and the
  /// direction from the box's centre, spread = asin(box radius / distance)), computed with sines
  /// and cosines only (no inverse trigonometry per cell and view).
  struct CellSight {
    /// No point can face `origin` within theta_max: every angle between a normal of the cell and
    /// the direction to the origin exceeds theta_max by a margin far above rounding, so every
    /// point fails check()'s incidence test.
    bool faces_away = false;
    /// min_cos > 0: every point's incidence cosine as check() computes it (-n.(p - o) / |p - o|,
    /// with the normal's own length) is at least min_cos, and its distance to the origin at most
    /// max_distance (margins far above rounding). min_cos <= 0: no such bound.
    double min_cos = 0.0, max_distance = 0.0;
  };
  [[nodiscard]] static CellSight sight(const Cone& cone, const Vec3& origin, double cos_theta_max) {
    CellSight out;
    if (cone.half >= kPi) return out;
    const Vec3 v = origin - cone.centre;
    const double dist = v.norm();
    if (!(dist > 2.0 * cone.radius)) return out;                       // spread below 30 deg
    const double ct = std::clamp(cone.axis.dot(v) / dist, -1.0, 1.0);  // cos(toward)
    const double st = std::sqrt(std::max(0.0, 1.0 - ct * ct));
    const double ss = cone.radius / dist, cs = std::sqrt(1.0 - ss * ss);  // spread
    const double ch = cone.cos, sh = cone.sin;
    // The sines near 0 lose up to 1e-8 rad to rounding (sqrt of 1 - c^2): margins of 1e-6 in
    // the cosines are far above it.
    constexpr double kMargin = 1e-6;
    if (ct < cos_theta_max) {
      // Fails: toward - half - spread > theta_max. D1 = toward - half lies in (-pi, pi], its sine
      // is positive iff D1 is in (0, pi); D = D1 - spread lies in (-pi/6, pi) likewise.
      const double s1 = st * ch - ct * sh, c1 = ct * ch + st * sh;
      if (s1 > 0.0) {
        const double sd = s1 * cs - c1 * ss, cd = c1 * cs + s1 * ss;
        out.faces_away = sd > 0.0 && cd < cos_theta_max - kMargin;
      }
      return out;
    }
    // Passes: toward + half + spread < 90 deg (toward and half below 90 deg, so toward + half
    // lies in [0, pi) and B = toward + half + spread in [0, 7 pi / 6): cos B > 0 puts B below 90).
    if (!(ct > 0.0 && ch > 0.0)) return out;
    const double c1 = ct * ch - st * sh, s1 = st * ch + ct * sh;
    const double cb = c1 * cs - s1 * ss;
    out.min_cos = cone.normal_min * cb - kMargin;
    out.max_distance = (dist + cone.radius) * (1.0 + 1e-12);
    return out;
  }
  [[nodiscard]] CellSight cell_sight(std::size_t t, const Vec3& origin,
                                     double cos_theta_max) const {
    return sight(cell_cone[t], origin, cos_theta_max);
  }

  void build_blocks() {  // the cells are in block-major order: a block is a range of them
    blk_start.assign(1, 0);
    blk_lo.clear();
    blk_hi.clear();
    for (std::size_t t = 0; t < occ_key.size(); ++t) {
      if (t == 0 || block_of(occ_key[t]) != block_of(occ_key[t - 1])) {
        if (t > 0) blk_start.push_back(static_cast<std::uint32_t>(t));
        blk_lo.push_back(box_lo[t]);
        blk_hi.push_back(box_hi[t]);
      }
      blk_lo.back() = blk_lo.back().cwiseMin(box_lo[t]);
      blk_hi.back() = blk_hi.back().cwiseMax(box_hi[t]);
    }
    if (!occ_key.empty()) blk_start.push_back(static_cast<std::uint32_t>(occ_key.size()));
  }

  /// Some of the non-empty cells (`cells`, ascending indices t) and their points: listed cell u
  /// holds entries [start[u], start[u+1]) of `items` (internal indices, ascending); items empty =
  /// the identity (the scene's own table of every point).
  /// `slot` (masked tables only): slot[t] = the listed index u of non-empty cell t, or kNoSlot.
  static constexpr std::uint32_t kNoSlot = std::numeric_limits<std::uint32_t>::max();
  /// `pos` and `nrm`: entry j's position and normal (the scene's arrays for its own table; for a
  /// masked table, packed copies in entry order, so that its scattered points load contiguously).
  struct CellTable {
    std::span<const std::uint32_t> cells;
    std::span<const std::uint32_t> start;
    std::span<const std::uint32_t> items;
    std::span<const std::uint32_t> slot;
    std::span<const Vec3> pos, nrm;
  };
  [[nodiscard]] CellTable all_points() const {
    return {occ_all, occ_start, {}, {}, positions, normals};
  }

  /// The storage of a masked cell table.
  struct MaskedStorage {
    std::vector<std::uint32_t> cells, start, items, slot;
    std::vector<Vec3> pos, nrm;
  };
  /// The cell table of the points with mask[original index] != 0, into the given storage; pieces
  /// of cells are counted, then filled, in parallel (the table does not depend on `threads`).
  CellTable masked(std::span<const std::uint8_t> mask, MaskedStorage& out, int threads) const {
    const std::size_t cells = occ_key.size();
    constexpr std::size_t kPiece = 1024;  // cells
    const std::size_t pieces = (cells + kPiece - 1) / kPiece;
    std::vector<std::uint32_t> piece_items(pieces + 1, 0), piece_cells(pieces + 1, 0);
    parallel_for(pieces, threads, [&](std::size_t p0, std::size_t p1) {
      for (std::size_t p = p0; p < p1; ++p) {
        std::uint32_t items = 0, used = 0;
        for (std::size_t t = p * kPiece; t < std::min(cells, (p + 1) * kPiece); ++t) {
          const std::uint32_t before = items;
          for (std::uint32_t i = occ_start[t]; i < occ_start[t + 1]; ++i)
            items += mask[original[i]] ? 1 : 0;
          used += items > before ? 1 : 0;
        }
        piece_items[p + 1] = items;
        piece_cells[p + 1] = used;
      }
    });
    std::partial_sum(piece_items.begin(), piece_items.end(), piece_items.begin());
    std::partial_sum(piece_cells.begin(), piece_cells.end(), piece_cells.begin());
    out.items.resize(piece_items.back());
    out.pos.resize(piece_items.back());
    out.nrm.resize(piece_items.back());
    out.cells.resize(piece_cells.back());
    out.start.resize(piece_cells.back() + 1);
    out.start[0] = 0;
    out.slot.resize(cells);
    parallel_for(pieces, threads, [&](std::size_t p0, std::size_t p1) {
      for (std::size_t p = p0; p < p1; ++p) {
        std::uint32_t item = piece_items[p], cell = piece_cells[p];
        for (std::size_t t = p * kPiece; t < std::min(cells, (p + 1) * kPiece); ++t) {
          const std::uint32_t before = item;
          for (std::uint32_t i = occ_start[t]; i < occ_start[t + 1]; ++i) {
            if (!mask[original[i]]) continue;
            out.items[item] = i;
            out.pos[item] = positions[i];
            out.nrm[item] = normals[i];
            ++item;
          }
          if (item == before) {
            out.slot[t] = kNoSlot;
            continue;
          }
          out.slot[t] = cell;
          out.cells[cell] = static_cast<std::uint32_t>(t);
          out.start[++cell] = item;
        }
      }
    });
    return {out.cells, out.start, out.items, out.slot, out.pos, out.nrm};
  }

  /// Internal indices of the points of `table` within radius of c, in no promised order.
  void query(const Vec3& c, double radius, std::vector<std::uint32_t>& out) const {
    query(all_points(), c, radius, out);
  }
  void query(const CellTable& table, const Vec3& c, double radius,
             std::vector<std::uint32_t>& out) const {
    out.clear();
    const bool identity = table.items.empty();
    visit_sphere(table, c, radius, [&](std::size_t, std::uint32_t b, std::uint32_t e, bool whole) {
      for (std::uint32_t j = b; j < e; ++j) {
        const std::uint32_t i = identity ? j : table.items[j];
        if (whole || (positions[i] - c).squaredNorm() <= radius * radius) out.push_back(i);
      }
    });
  }

  /// Nearest and farthest squared distance from c to the box [lo, hi].
  struct BoxReach {
    double near2, far2;
  };
  static BoxReach box_reach(const Vec3& lo, const Vec3& hi, const Vec3& c) {
    const Vec3 below = lo - c, above = c - hi;
    return {below.cwiseMax(above).cwiseMax(0.0).squaredNorm(),
            below.cwiseAbs().cwiseMax(above.cwiseAbs()).squaredNorm()};
  }

  /// Calls visit(cell t, b, e, whole) for each cell of `table` that may hold points within
  /// radius of c, once each (in no promised order): its entries are [b, e) of the table; whole =
  /// every one of them is within the radius (else the visitor tests each point's squared distance
  /// against radius^2; the box tests keep a relative margin so that only such per-point tests
  /// decide borderline points).
  template <class Visit>
  void visit_sphere(const CellTable& table, const Vec3& c, double radius, Visit&& visit) const {
    if (positions.empty() || !(radius >= 0.0)) return;
    const double r2 = radius * radius;
    const double r2_out = r2 * (1 + 1e-12), r2_in = r2 * (1 - 1e-12);
    const auto consider = [&](std::size_t u) {
      const std::uint32_t t = table.cells[u];
      const BoxReach reach = box_reach(box_lo[t], box_hi[t], c);
      if (reach.near2 > r2_out) return;
      visit(t, table.start[u], table.start[u + 1], reach.far2 < r2_in);
    };
    // A small sphere on the scene's own table: only the grid rows its box spans (one cell wider
    // on every side, so that rounding cannot leave out a cell), each found by binary search in
    // the keys (rows in key order); the same cells as the whole list, which a larger sphere
    // walks instead (a view's sphere goes by blocks: visit_blocks).
    if (table.items.empty() && c.allFinite()) {
      std::array<int, 3> lo{}, hi{};
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::max(coord(c[a] - radius, a) - 1, 0);
        hi[a] = std::min(coord(c[a] + radius, a) + 1, dims[a] - 1);
      }
      const std::size_t rows = std::size_t(hi[1] - lo[1] + 1) * std::size_t(hi[2] - lo[2] + 1);
      if (rows * 24 < occ_key.size()) {
        for (int z = lo[2]; z <= hi[2]; ++z) {
          for (int y = lo[1]; y <= hi[1]; ++y) {
            const std::size_t last = key(hi[0], y, z);
            auto it = std::lower_bound(sorted_key.begin(), sorted_key.end(), key(lo[0], y, z));
            for (; it != sorted_key.end() && *it <= last; ++it)
              consider(by_key[std::size_t(it - sorted_key.begin())]);
          }
        }
        return;
      }
    }
    for (std::size_t u = 0; u < table.cells.size(); ++u) consider(u);
  }

  /// visit_sphere for a large sphere (a view's), a block of cells at a time: a block farther than
  /// the radius, or that classify(k) puts outside (k: the block's index), is skipped whole;
  /// visit(t, b, e, whole, side) gets the classification of the cell's block (never kOutside).
  /// Cells in block order.
  template <class Classify, class Visit>
  void visit_blocks(const CellTable& table, const Vec3& c, double radius, Classify&& classify,
                    Visit&& visit) const {
    if (positions.empty() || !(radius >= 0.0)) return;
    const double r2 = radius * radius;
    const double r2_out = r2 * (1 + 1e-12), r2_in = r2 * (1 - 1e-12);
    const bool identity = table.slot.empty();
    for (std::size_t k = 0; k + 1 < blk_start.size(); ++k) {
      if (box_reach(blk_lo[k], blk_hi[k], c).near2 > r2_out) continue;
      const auto side = classify(k);
      if (side == decltype(side)::kOutside) continue;
      for (std::uint32_t t = blk_start[k]; t < blk_start[k + 1]; ++t) {
        const std::uint32_t u = identity ? t : table.slot[t];
        if (u == kNoSlot) continue;
        const BoxReach reach = box_reach(box_lo[t], box_hi[t], c);
        if (reach.near2 > r2_out) continue;
        visit(t, table.start[u], table.start[u + 1], reach.far2 < r2_in, side);
      }
    }
  }
};

SimulationScene::SimulationScene(const SurfacePoints& points, const RayCaster& caster)
    : impl_(std::make_unique<Impl>()) {
  if (points.normals.size() != points.positions.size()) {
    throw Error("simulation scene: " + std::to_string(points.positions.size()) + " points but " +
                std::to_string(points.normals.size()) + " normals");
  }
  if (points.size() >= std::numeric_limits<std::uint32_t>::max()) {
    throw Error("simulation scene: too many points (" + std::to_string(points.size()) +
                "), the limit is 2^32 - 1");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points.positions[i].allFinite() || !points.normals[i].allFinite()) {
      throw Error("simulation scene: point " + std::to_string(i) +
                  " has a non-finite position or normal");
    }
  }
  impl_->points = points;
  impl_->caster = &caster;
  impl_->build();
}

SimulationScene::~SimulationScene() = default;
SimulationScene::SimulationScene(SimulationScene&&) noexcept = default;
SimulationScene& SimulationScene::operator=(SimulationScene&&) noexcept = default;

const SurfacePoints& SimulationScene::points() const {
  return impl_->points;
}
const RayCaster& SimulationScene::caster() const {
  return *impl_->caster;
}

void SimulationScene::points_in_sphere(const Vec3& center, double radius,
                                       std::vector<std::uint32_t>& out) const {
  impl_->query(center, radius, out);
  for (std::uint32_t& i : out) i = impl_->original[i];
  std::sort(out.begin(), out.end());
}

// ---------------------------------------------------------------------------------------------
// Views

namespace {

struct Sphere {
  Vec3 center = Vec3::Zero();  // scanner frame
  double radius = 0.0;
};

/// A sphere around the frustum of a device (scanner frame): around its 8 corners.
Sphere frustum_sphere(const std::vector<const Device*>& devices) {
  std::vector<Vec3> corners;
  for (const Device* d : devices) {
    const Frustum& f = d->frustum;
    const double tx = std::tan(0.5 * f.fov_x), ty = std::tan(0.5 * f.fov_y);
    for (double z : {f.z_near, f.z_far}) {
      for (double sx : {-1.0, 1.0}) {
        for (double sy : {-1.0, 1.0})
          corners.push_back(d->pose.apply(Vec3(sx * z * tx, sy * z * ty, z)));
      }
    }
  }
  BoundingBox box;
  for (const Vec3& c : corners) box.extend(c);
  Sphere s;
  s.center = box.center();
  for (const Vec3& c : corners) s.radius = std::max(s.radius, (c - s.center).norm());
  s.radius *= 1.0 + 1e-9;  // the corners themselves must stay inside
  return s;
}

/// The sphere a measured point must lie in: the projector's frustum (it must see every measured
/// point), else for fusion all the smallest camera frustum, else the union of the cameras'.
Sphere required_sphere(const ScannerModel& s) {
  if (s.projector) return frustum_sphere({&*s.projector});
  if (s.fusion == CameraFusion::kAll) {
    Sphere best;
    best.radius = std::numeric_limits<double>::infinity();
    for (const Device& c : s.cameras) {
      const Sphere one = frustum_sphere({&c});
      if (one.radius < best.radius) best = one;
    }
    return best;
  }
  std::vector<const Device*> cams;
  for (const Device& c : s.cameras) cams.push_back(&c);
  return frustum_sphere(cams);
}

/// Per-thread work buffers, reused across the views a thread simulates.
struct Buffers {
  std::vector<std::uint32_t> alive;    // internal indices still possibly visible
  std::vector<std::uint8_t> pass;      // alive.size() x cameras: cheap tests passed
  std::vector<std::uint32_t> batch;    // positions in `alive` of one device's batch
  std::vector<std::uint32_t> pending;  // positions in `alive` not yet decided
  std::vector<Vec3> targets;
  std::vector<std::uint8_t> hidden;
  std::vector<std::uint8_t> seen;         // per alive: measured so far (then: measured)
  std::vector<std::uint8_t> gone;         // per alive: ruled out by a ray (bounded casts)
  std::vector<std::uint32_t> later;       // bounded casts: the points not likely hidden
  std::vector<std::uint64_t> bits;        // one bit per point (original order), all zero at rest
  std::vector<std::uint32_t> cell_alive;  // cheap tests: one cell's survivors (max_cell)
  std::vector<std::uint8_t> cell_pass;    // and their per-camera results (max_cell x cameras)
};

struct ViewStats {
  std::size_t candidates = 0;
  std::size_t rays = 0;
};

/// What a bounded simulation (need > 0) may use to cast fewer rays; it never changes a result.
struct SightHints {
  /// Per original point: its rays go first (likely hidden, so a loser gives up sooner).
  const std::vector<std::uint8_t>* likely_hidden = nullptr;
  /// Per original point, the projector's line of sight from this view's projector origin when
  /// already known: 0 unknown, 1 clear, 2 hidden (SightCache::state).
  const std::vector<std::uint8_t>* projector_known = nullptr;
  /// Receives the projector rays cast: (original index, hidden).
  std::vector<std::pair<std::uint32_t, std::uint8_t>>* learned = nullptr;
};

class ViewSimulator {
 public:
  ViewSimulator(const SimulationScene::Impl& scene, const ScannerModel& scanner,
                const MeasurementSpec& spec, SimulationScene::Impl::CellTable table)
      : scene_(scene),
        scanner_(scanner),
        spec_(spec),
        table_(table),
        sphere_(required_sphere(scanner)),
        scattered_(!table.items.empty() && table.items.size() * 2 < scene.positions.size()) {}

  /// The devices of the scanner at `view`.
  struct Prepared {
    std::optional<PreparedDevice> proj;
    std::vector<PreparedDevice> cams;
  };
  Prepared prepare(const Pose& view) const {
    Prepared d;
    if (scanner_.projector) {
      d.proj.emplace(scanner_.projector->frustum, view * scanner_.projector->pose, spec_);
    }
    d.cams.reserve(scanner_.cameras.size());
    for (const Device& c : scanner_.cameras) d.cams.emplace_back(c.frustum, view * c.pose, spec_);
    return d;
  }

  /// The cheap tests only: how many points could be measured from `view` (an upper bound of its
  /// visible count; no ray is cast).
  /// The survivors of the cheap tests are left in buf.alive and buf.pass (for run_survivors).
  std::size_t bound(const Pose& view, Buffers& buf) const {
    const Prepared d = prepare(view);
    ViewStats unused;
    cheap_tests(view, d, buf, unused, false);
    return buf.alive.size();
  }

  /// run() for a view whose cheap tests bound() already left in buf.alive and buf.pass; the
  /// hints apply when need > 0.
  bool run_survivors(const Pose& view, Buffers& buf, std::vector<std::uint32_t>& column,
                     ViewStats& stats, std::size_t need, const SightHints& hints = {}) const {
    return line_of_sight(prepare(view), buf, stats, column, need, hints);
  }

  /// Simulates `view` into `column`. need > 0: gives up (returns false, column unspecified) as
  /// soon as fewer than `need` points can still be measured; the rays cast so far are counted.
  bool run(const Pose& view, Buffers& buf, std::vector<std::uint32_t>& column, ViewStats& stats,
           std::size_t need = 0) const {
    const Prepared d = prepare(view);
    cheap_tests(view, d, buf, stats);
    return line_of_sight(d, buf, stats, column, need);
  }

 private:
  /// buf.alive = the candidates passing the projector's and enough cameras' cheap tests, with
  /// buf.pass their per-camera results.
  /// count_candidates = false: stats.candidates may be left short (no point is tested only to
  /// count it).
  void cheap_tests(const Pose& view, const Prepared& d, Buffers& buf, ViewStats& stats,
                   bool count_candidates = true) const {
    const std::size_t nc = scanner_.cameras.size();
    const std::optional<PreparedDevice>& proj = d.proj;
    const std::vector<PreparedDevice>& cams = d.cams;
    // The candidates are the points within the sphere (as before the cell classification, so the
    // statistics count the same pairs); each cell's tight box is classified against every
    // device's frustum first: a cell outside a device fails it without a test per point, a cell
    // inside it skips the frustum part of the test (same answers as check(): the box test keeps
    // a margin far above rounding).
    // Then each cell's normal cone, seen from each device: a cell turned away from a device fails
    // it whole, and a cell inside a device's frustum whose every point is seen within theta_max
    // at a fine enough resolution passes it whole (again with margins far above rounding).
    using Side = PreparedDevice::BoxSide;
    enum class Fate : std::uint8_t {
      kFail,    // every point fails the device
      kPass,    // every point passes it
      kBeyond,  // inside its frustum: the incidence and resolution tests decide
      kCheck,   // check() decides
    };
    constexpr std::uint32_t kClassifyFrom = 4;
    constexpr std::uint32_t kSightFrom = 3;
    const bool any = scanner_.fusion == CameraFusion::kAny;
    const bool identity = table_.items.empty();
    const Vec3 centre = view.apply(sphere_.center);
    const double r2 = sphere_.radius * sphere_.radius;
    const double cos_theta_max = std::cos(spec_.theta_max);
    buf.alive.clear();
    buf.pass.clear();
    if (buf.cell_alive.size() < scene_.max_cell) buf.cell_alive.resize(scene_.max_cell);
    if (buf.cell_pass.size() < scene_.max_cell * nc) buf.cell_pass.resize(scene_.max_cell * nc);
    std::array<Fate, 8> fate_small{};
    std::vector<Fate> fate_big;
    Fate* fate = fate_small.data();
    if (nc > fate_small.size()) {
      fate_big.resize(nc);
      fate = fate_big.data();
    }
    const auto test = [](const PreparedDevice& dev, Fate f, const Vec3& p, const Vec3& n) {
      switch (f) {
        case Fate::kFail:
          return false;
        case Fate::kPass:
          return true;
        case Fate::kBeyond:
          return dev.check_inside_frustum(p, n) == PointCheck::kVisible;
        case Fate::kCheck:
          break;
      }
      return dev.check(p, n) == PointCheck::kVisible;
    };
    // The fate of cell t for `dev` given its frustum side, from the cone seen from its origin.
    const auto fate_of = [&](const PreparedDevice& dev, std::size_t t, Side side, bool use_cone) {
      if (side == Side::kOutside) return Fate::kFail;
      if (!use_cone) return Fate::kCheck;
      const auto sight = scene_.cell_sight(t, dev.origin(), cos_theta_max);
      if (sight.faces_away) return Fate::kFail;
      if (side == Side::kPartial) return Fate::kCheck;
      return sight.min_cos > 0.0 && dev.passes_beyond_frustum(sight.max_distance, sight.min_cos)
                 ? Fate::kPass
                 : Fate::kBeyond;
    };
    // Blocks of cells outside the projector's frustum, or whose normal cone faces away from it,
    // are skipped whole: the projector fails every point, so nothing is alive or counted
    // (without a projector, blocks are not classified).
    const auto classify_block = [&](std::size_t k) {
      if (!proj) return Side::kPartial;
      const Side side = proj->classify_box(scene_.blk_lo[k], scene_.blk_hi[k]);
      if (side == Side::kOutside) return side;
      return scene_.sight(scene_.blk_cone[k], proj->origin(), cos_theta_max).faces_away
                 ? Side::kOutside
                 : side;
    };
    scene_.visit_blocks(
        table_, centre, sphere_.radius, classify_block,
        [&](std::size_t t, std::uint32_t b, std::uint32_t e, bool whole, Side block_side) {
          // A cell of a few points is cheaper to test point by point (same answers either way):
          // from kClassifyFrom points its box is classified, from kSightFrom its normal cone.
          const bool classify = e - b >= kClassifyFrom;
          const bool sight = e - b >= kSightFrom;
          const Vec3& lo = scene_.box_lo[t];
          const Vec3& hi = scene_.box_hi[t];
          const Fate pf = !proj ? Fate::kPass
                                : fate_of(*proj, t,
                                          block_side == Side::kInside ? Side::kInside
                                          : classify                  ? proj->classify_box(lo, hi)
                                                                      : Side::kPartial,
                                          sight);
          if (pf == Fate::kFail) return;  // the projector fails every point (nothing counted)
          std::size_t out = 0, passed = 0;
          for (std::size_t c = 0; c < nc; ++c) {
            fate[c] = fate_of(cams[c], t, classify ? cams[c].classify_box(lo, hi) : Side::kPartial,
                              sight);
            out += fate[c] == Fate::kFail ? 1 : 0;
            passed += fate[c] == Fate::kPass ? 1 : 0;
          }
          if (out == nc) {
            // Every camera fails every point: none is alive, only the projector's
            // passes count.
            if (!proj || !count_candidates) return;
            for (std::uint32_t j = b; j < e; ++j) {
              const Vec3& p = table_.pos[j];
              if (!whole && (p - centre).squaredNorm() > r2) continue;
              stats.candidates += test(*proj, pf, p, table_.nrm[j]) ? 1 : 0;
            }
            return;
          }
          if (pf == Fate::kPass && passed == nc) {  // every point passes every device
            const std::size_t before = buf.alive.size();
            for (std::uint32_t j = b; j < e; ++j) {
              if (!whole && (table_.pos[j] - centre).squaredNorm() > r2) continue;
              buf.alive.push_back(identity ? j : table_.items[j]);
            }
            const std::size_t added = buf.alive.size() - before;
            stats.candidates += added * (nc + (proj ? 1 : 0));
            buf.pass.resize(buf.pass.size() + added * nc, 1);
            return;
          }
          // Point by point into the thread's scratch room for a cell (plain stores), appended
          // when some point survives.
          std::uint32_t* alive_out = buf.cell_alive.data();
          std::uint8_t* pass_out = buf.cell_pass.data();
          std::size_t kept = 0, candidates = 0;
          for (std::uint32_t j = b; j < e; ++j) {
            const Vec3& p = table_.pos[j];
            if (!whole && (p - centre).squaredNorm() > r2) continue;
            const Vec3& n = table_.nrm[j];
            if (proj) {
              if (!test(*proj, pf, p, n)) continue;
              ++candidates;
            }
            std::uint8_t* row = pass_out + kept * nc;
            std::size_t ok = 0;
            for (std::size_t c = 0; c < nc; ++c) {
              const bool v = test(cams[c], fate[c], p, n);
              row[c] = v ? 1 : 0;
              ok += v ? 1 : 0;
            }
            candidates += ok;
            if (any ? ok == 0 : ok != nc) continue;  // its row is overwritten by the next
            alive_out[kept++] = identity ? j : table_.items[j];
          }
          stats.candidates += candidates;
          if (kept > 0) {
            buf.alive.insert(buf.alive.end(), alive_out, alive_out + kept);
            buf.pass.insert(buf.pass.end(), pass_out, pass_out + kept * nc);
          }
        });
  }

  /// Casts the rays the fusion needs for buf.alive and writes the measured points to `column`.
  /// need > 0: bounded_line_of_sight (returns false as soon as fewer than `need` of the points
  /// can still be measured; the hints apply).
  bool line_of_sight(const Prepared& d, Buffers& buf, ViewStats& stats,
                     std::vector<std::uint32_t>& column, std::size_t need,
                     const SightHints& hints = {}) const {
    if (need > 0) return bounded_line_of_sight(d, buf, stats, column, need, hints);
    const std::size_t nc = scanner_.cameras.size();
    const bool any = scanner_.fusion == CameraFusion::kAny;
    // Line of sight of the projector for every survivor; drop the hidden ones.
    if (d.proj && !buf.alive.empty()) {
      buf.batch.resize(buf.alive.size());
      std::iota(buf.batch.begin(), buf.batch.end(), 0u);
      cast(d.proj->origin(), buf, stats, inner_threads_, 1024);
      std::size_t w = 0;
      for (std::size_t k = 0; k < buf.alive.size(); ++k) {
        if (buf.hidden[k]) continue;
        buf.alive[w] = buf.alive[k];
        std::copy_n(buf.pass.begin() + k * nc, nc, buf.pass.begin() + w * nc);
        ++w;
      }
      buf.alive.resize(w);
      buf.pass.resize(w * nc);
    }
    // Cameras in order. Fusion any: a camera casts only for points no earlier camera saw and that
    // pass its cheap tests. Fusion all: every camera casts for the points still standing.
    buf.pending.resize(buf.alive.size());
    std::iota(buf.pending.begin(), buf.pending.end(), 0u);
    buf.seen.assign(buf.alive.size(), any ? 0 : 1);
    for (std::size_t c = 0; c < nc && !buf.pending.empty(); ++c) {
      buf.batch.clear();
      for (const std::uint32_t k : buf.pending) {
        if (buf.pass[k * nc + c]) buf.batch.push_back(k);
      }
      cast(d.cams[c].origin(), buf, stats, inner_threads_, 1024);
      std::size_t w = 0;
      if (any) {
        for (std::size_t b = 0; b < buf.batch.size(); ++b) {
          if (!buf.hidden[b]) buf.seen[buf.batch[b]] = 1;
        }
        for (const std::uint32_t k : buf.pending) {
          if (!buf.seen[k]) buf.pending[w++] = k;
        }
      } else {  // batch == pending here: every standing point passed every camera's cheap tests
        for (std::size_t b = 0; b < buf.batch.size(); ++b) {
          if (buf.hidden[b]) {
            buf.seen[buf.batch[b]] = 0;
          } else {
            buf.pending[w++] = buf.batch[b];
          }
        }
      }
      buf.pending.resize(w);
    }
    write_column(buf, column);
    return true;
  }

  /// line_of_sight with need > 0: the projector's rays first, then the cameras' a chunk of points
  /// at a time, each point of a chunk by every camera ray the fusion needs for it, so that a point
  /// hidden from the cameras counts against the view as soon as its chunk is cast. Returns false
  /// as soon as fewer than `need` points can still be measured (`possible` counts the alive points
  /// not yet ruled out). A view that completes casts exactly the rays of the full path (a point's
  /// rays do not depend on the order the points go in).
  bool bounded_line_of_sight(const Prepared& d, Buffers& buf, ViewStats& stats,
                             std::vector<std::uint32_t>& column, std::size_t need,
                             const SightHints& hints) const {
    const std::size_t n = buf.alive.size(), nc = scanner_.cameras.size();
    const bool any = scanner_.fusion == CameraFusion::kAny;
    std::size_t possible = n;
    if (possible < need) return false;
    // gone: ruled out; seen (fusion any): a camera saw it.
    buf.gone.assign(n, 0);
    buf.seen.assign(n, 0);
    const auto out = [&](std::uint32_t k) {
      buf.gone[k] = 1;
      --possible;
    };
    // The projector's line of sight already known from its origin decides at once.
    const std::vector<std::uint8_t>* known = d.proj ? hints.projector_known : nullptr;
    if (known != nullptr) {
      for (std::uint32_t k = 0; k < n; ++k) {
        if ((*known)[scene_.original[buf.alive[k]]] == 2) out(k);
      }
      if (possible < need) return false;
    }
    // The order of the points: the likely hidden first (a stable partition: the order stays a
    // function of the data).
    buf.pending.clear();
    buf.later.clear();
    for (std::uint32_t k = 0; k < n; ++k) {
      const bool first =
          hints.likely_hidden != nullptr && (*hints.likely_hidden)[scene_.original[buf.alive[k]]];
      (first ? buf.pending : buf.later).push_back(k);
    }
    buf.pending.insert(buf.pending.end(), buf.later.begin(), buf.later.end());
    // No check can fail before `possible - need + 1` more points are ruled out: a chunk holds that
    // many points, and at least 256 (full packets, few calls), or 32 when the rays are scattered
    // (they go one by one anyway: a view that cannot win stops sooner).
    const std::size_t min_chunk = scattered_ ? 32 : 256;
    const auto chunked = [&](auto&& cast_chunk) {
      for (std::size_t lo = 0; lo < buf.pending.size();) {
        const std::size_t hi =
            std::min(buf.pending.size(), lo + std::max(min_chunk, possible - need + 1));
        cast_chunk(lo, hi);
        if (possible < need) return false;
        lo = hi;
      }
      return true;
    };
    if (d.proj) {
      const bool complete = chunked([&](std::size_t lo, std::size_t hi) {
        buf.batch.clear();
        for (std::size_t i = lo; i < hi; ++i) {
          const std::uint32_t k = buf.pending[i];
          if (known == nullptr || (*known)[scene_.original[buf.alive[k]]] == 0)
            buf.batch.push_back(k);
        }
        cast(d.proj->origin(), buf, stats, split_threads_, 128);
        for (std::size_t b = 0; b < buf.batch.size(); ++b) {
          if (hints.learned != nullptr)
            hints.learned->emplace_back(scene_.original[buf.alive[buf.batch[b]]], buf.hidden[b]);
          if (buf.hidden[b]) out(buf.batch[b]);
        }
      });
      if (!complete) return false;
      std::erase_if(buf.pending, [&](std::uint32_t k) { return buf.gone[k] != 0; });
    }
    // A point hidden from camera c is out under fusion all; under any, unless a later camera
    // passed its cheap tests.
    const bool complete = chunked([&](std::size_t lo, std::size_t hi) {
      for (std::size_t c = 0; c < nc; ++c) {
        buf.batch.clear();
        for (std::size_t i = lo; i < hi; ++i) {
          const std::uint32_t k = buf.pending[i];
          if (!buf.gone[k] && !buf.seen[k] && buf.pass[k * nc + c]) buf.batch.push_back(k);
        }
        cast(d.cams[c].origin(), buf, stats, split_threads_, 128);
        for (std::size_t b = 0; b < buf.batch.size(); ++b) {
          const std::uint32_t k = buf.batch[b];
          if (!buf.hidden[b]) {
            buf.seen[k] = any ? 1 : 0;
            continue;
          }
          bool later = false;
          for (std::size_t l = c + 1; any && l < nc && !later; ++l)
            later = buf.pass[k * nc + l] != 0;
          if (!later) out(k);
        }
      }
    });
    if (!complete) return false;
    for (std::size_t k = 0; k < n; ++k) buf.seen[k] = buf.gone[k] ? 0 : 1;
    write_column(buf, column);
    return true;
  }

  /// column = the original indices of the alive points with buf.seen set, ascending (a bitmap
  /// over the points, then a scan).
  void write_column(Buffers& buf, std::vector<std::uint32_t>& column) const {
    std::size_t lo = std::numeric_limits<std::size_t>::max(), hi = 0;
    for (std::size_t k = 0; k < buf.alive.size(); ++k) {
      if (!buf.seen[k]) continue;
      const std::uint32_t i = scene_.original[buf.alive[k]];
      buf.bits[i >> 6] |= std::uint64_t{1} << (i & 63);
      lo = std::min<std::size_t>(lo, i >> 6);
      hi = std::max<std::size_t>(hi, i >> 6);
    }
    column.clear();
    for (std::size_t w = lo; w <= hi && lo <= hi; ++w) {
      std::uint64_t word = buf.bits[w];
      buf.bits[w] = 0;
      while (word) {
        column.push_back(static_cast<std::uint32_t>(w * 64 + std::countr_zero(word)));
        word &= word - 1;
      }
    }
  }

  /// buf.targets and buf.hidden sized for buf.batch, the targets filled.
  void prepare_targets(Buffers& buf) const {
    const std::size_t n = buf.batch.size();
    buf.targets.resize(n);
    buf.hidden.resize(n);
    for (std::size_t b = 0; b < n; ++b) buf.targets[b] = scene_.positions[buf.alive[buf.batch[b]]];
  }

  /// Casts from `origin` to the alive points listed in buf.batch; buf.hidden[b] for batch[b].
  /// threads > 1 and at least two pieces of `piece` rays: the pieces run in a nested parallel loop
  /// (idle threads steal them, busy ones run them in turn); each ray's answer is independent of
  /// the piece it is traced in. The full path passes inner_threads_ (a single view's rays split
  /// over the threads), the bounded one split_threads_ (views side by side, a thread done with its
  /// own taking pieces of the other's).
  void cast(const Vec3& origin, Buffers& buf, ViewStats& stats, int threads,
            std::size_t piece) const {
    prepare_targets(buf);
    const std::size_t n = buf.batch.size();
    stats.rays += n;
    if (n == 0) return;
    const auto range = [&](std::size_t from, std::size_t to) {
      const std::span<const Vec3> targets(buf.targets.data() + from, to - from);
      const std::span<std::uint8_t> hidden(buf.hidden.data() + from, to - from);
      if (scattered_) {  // a sparse masked table: ray by ray (docs/raycast.md)
        scene_.caster->occluded_scattered(origin, targets, hidden);
      } else {
        scene_.caster->occluded(origin, targets, hidden);
      }
    };
    if (threads > 1 && n >= 2 * piece) {
      parallel_for((n + piece - 1) / piece, threads,
                   [&](std::size_t b, std::size_t e) { range(b * piece, std::min(n, e * piece)); },
                   1);
    } else {
      range(0, n);
    }
  }

  const SimulationScene::Impl& scene_;
  const ScannerModel& scanner_;
  const MeasurementSpec& spec_;
  SimulationScene::Impl::CellTable table_;  // the points simulated (all, or the masked ones)
  Sphere sphere_;
  /// A masked table of fewer than half the points (the refinement's scored sample): its rays are
  /// traced one by one, which measured faster there than sorted packets (docs/raycast.md).
  bool scattered_;

 public:
  int inner_threads_ = 1;  ///< > 1: parallelise the rays of one view (used for a single view)
  int split_threads_ = 1;  ///< > 1: bounded casts in stealable pieces (views run side by side)
};

std::string fmt_mm(double m) {
  return std::to_string(m * 1e3) + " mm";
}

}  // namespace

namespace {

/// Throws Error for invalid options, scanner, spec, poses or mask.
void check_inputs(const SimulationScene& scene, const ScannerModel& scanner,
                  std::span<const Pose> views, const SimulationOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) {
    throw Error("simulation options: " + why);
  }
  if (const std::string why = scanner.validate(); !why.empty()) {
    throw Error("scanner '" + scanner.name + "': " + why);
  }
  if (options.spec.delta_max < scanner.delta_min) {
    throw Error("delta_max (" + fmt_mm(options.spec.delta_max) + ") is finer than scanner '" +
                scanner.name + "' resolves (delta_min " + fmt_mm(scanner.delta_min) + ")");
  }
  for (std::size_t j = 0; j < views.size(); ++j) {
    if (!views[j].position.allFinite() || !views[j].orientation.coeffs().allFinite()) {
      throw Error("view " + std::to_string(j) + " has a non-finite pose");
    }
  }
  if (!options.point_mask.empty() && options.point_mask.size() != scene.points().size()) {
    throw Error("simulation: point_mask has " + std::to_string(options.point_mask.size()) +
                " entries for " + std::to_string(scene.points().size()) + " points");
  }
  if (options.subset != nullptr && !options.point_mask.empty()) {
    throw Error("simulation: both a point_mask and a prepared subset given");
  }
  if (options.subset != nullptr && &options.subset->scene() != &scene) {
    throw Error("simulation: the prepared point subset belongs to another scene");
  }
}

/// The cell table of some points, with its storage.
struct MaskedTable {
  SimulationScene::Impl::MaskedStorage storage;
  SimulationScene::Impl::CellTable table;
  MaskedTable(const SimulationScene::Impl& impl, std::span<const std::uint8_t> mask, int threads)
      : table(impl.masked(mask, storage, threads)) {}
};

/// The points a call simulates: all of them, the prepared subset, or the masked ones (a cell
/// table built for the call).
struct PointTable {
  std::optional<MaskedTable> own;
  SimulationScene::Impl::CellTable table;
  PointTable(const SimulationScene::Impl& impl, const SimulationOptions& options);
};

}  // namespace

struct PointSubset::Impl {
  MaskedTable masked;
};

PointSubset::PointSubset(const SimulationScene& scene, std::span<const std::uint8_t> mask,
                         int threads)
    : scene_(&scene) {
  if (mask.size() != scene.points().size()) {
    throw Error("point subset: the mask has " + std::to_string(mask.size()) + " entries for " +
                std::to_string(scene.points().size()) + " points");
  }
  impl_ = std::make_unique<Impl>(Impl{MaskedTable(scene.impl(), mask, threads)});
}
PointSubset::~PointSubset() = default;
PointSubset::PointSubset(PointSubset&&) noexcept = default;
PointSubset& PointSubset::operator=(PointSubset&&) noexcept = default;

namespace {

PointTable::PointTable(const SimulationScene::Impl& impl, const SimulationOptions& options) {
  if (options.subset != nullptr) {
    table = options.subset->impl().masked.table;
  } else if (options.point_mask.empty()) {
    table = impl.all_points();
  } else {
    table = own.emplace(impl, options.point_mask, options.threads).table;
  }
}

tbb::enumerable_thread_specific<Buffers> make_buffers(std::size_t points) {
  return tbb::enumerable_thread_specific<Buffers>([points] {
    Buffers b;
    b.bits.assign((points + 63) / 64, 0);
    return b;
  });
}

}  // namespace

BestView best_view(const SimulationScene& scene, const ScannerModel& scanner,
                   std::span<const Pose> views, const SimulationOptions& options,
                   std::size_t must_exceed, const BestViewHint* hint) {
  check_inputs(scene, scanner, views, options);
  const SimulationScene::Impl& impl = scene.impl();
  const PointTable points(impl, options);
  ViewSimulator sim(impl, scanner, options.spec, points.table);
  // The views of a batch give up at different times: a thread whose view is done takes pieces of
  // the other's rays (the batch, its needs and so every ray cast stay as they were).
  sim.split_threads_ = resolve_threads(options.threads);
  auto buffers = make_buffers(impl.positions.size());
  BestView best;
  best.visible = must_exceed;
  // Upper bounds from the cheap tests, then exact simulations in decreasing order of bound, two
  // at a time (a fixed batch, so the statistics do not depend on the thread count), until no
  // remaining bound can beat the best: the argmax with the lowest index among ties, exactly.
  // Each view's survivors of the cheap tests are kept for its exact simulation.
  std::vector<std::size_t> bound(views.size());
  struct Survivors {
    std::vector<std::uint32_t> alive;
    std::vector<std::uint8_t> pass;
  };
  std::vector<Survivors> survivors(views.size());
  if (hint != nullptr && (!hint->reference.position.allFinite() ||
                          !hint->reference.orientation.coeffs().allFinite())) {
    throw Error("best view: the hint's reference pose is not finite");
  }
  // The hint's reference is bounded alongside the views (its survivors: the last item).
  std::vector<std::uint32_t> reference_alive;
  const std::size_t items = views.size() + (hint != nullptr ? 1 : 0);
  parallel_for(
      items, options.threads,
      [&](std::size_t b, std::size_t e) {
        Buffers& buf = buffers.local();
        for (std::size_t j = b; j < e; ++j) {
          if (j == views.size()) {
            (void)sim.bound(hint->reference, buf);
            reference_alive.assign(buf.alive.begin(), buf.alive.end());
            continue;
          }
          bound[j] = sim.bound(views[j], buf);
          if (bound[j] > must_exceed) {
            survivors[j].alive.assign(buf.alive.begin(), buf.alive.end());
            survivors[j].pass.assign(buf.pass.begin(), buf.pass.end());
          }
        }
      },
      1);
  std::vector<std::size_t> order;
  for (std::size_t j = 0; j < views.size(); ++j) {
    if (bound[j] > must_exceed) order.push_back(j);
  }
  // The hint's likely hidden points: those passing the reference's cheap tests, not measured.
  std::vector<std::uint8_t> likely_hidden;
  if (hint != nullptr && !order.empty()) {
    likely_hidden.assign(impl.positions.size(), 0);
    for (const std::uint32_t i : reference_alive) likely_hidden[impl.original[i]] = 1;
    for (const std::uint32_t r : hint->measured) {
      if (r >= likely_hidden.size())
        throw Error("best view: a hint's measured point is out of range");
      likely_hidden[r] = 0;
    }
  }
  const std::vector<std::uint8_t>* first = hint != nullptr ? &likely_hidden : nullptr;
  // The projector's line of sight from the reference's projector origin, shared by the views
  // whose projector is there (bit for bit: the same rays give the same answers).
  SightCache* cache = hint != nullptr && scanner.projector ? hint->projector : nullptr;
  std::vector<std::uint8_t> at_cache(views.size(), 0);
  if (cache != nullptr && !order.empty()) {
    const Vec3 origin = sim.prepare(hint->reference).proj->origin();
    if (!(cache->origin == origin) || cache->state.size() != impl.positions.size()) {
      cache->origin = origin;
      cache->state.assign(impl.positions.size(), 0);
    }
    for (const std::uint32_t r : hint->measured) cache->state[r] = 1;
    for (const std::size_t j : order) at_cache[j] = sim.prepare(views[j]).proj->origin() == origin;
  }
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return bound[a] != bound[b] ? bound[a] > bound[b] : a < b;
  });
  const auto can_win = [&](std::size_t j) {
    return bound[j] > best.visible ||
           (bound[j] == best.visible && (!best.index || j < *best.index));
  };
  // Each cast view gives up as soon as it can no longer beat the best of the views before its
  // batch (its `need`, fixed before the batch runs, so the rays cast do not depend on threads).
  constexpr std::size_t kBatch = 2;
  // One cache line (at least) per view of a batch: the two threads append to their own
  // vectors point by point, and vector headers sharing a line made them wait for each other.
  struct alignas(kCacheLine) Slot {
    std::vector<std::uint32_t> column;
    ViewStats stats;
    bool complete = false;
    std::vector<std::pair<std::uint32_t, std::uint8_t>> learned;  // projector rays cast
  };
  Slot slots[kBatch];
  for (std::size_t k = 0; k < order.size() && can_win(order[k]);) {
    std::size_t batch[kBatch], need[kBatch];
    std::size_t n = 0;
    for (; n < kBatch && k < order.size() && can_win(order[k]); ++k) {
      const std::size_t j = order[k];
      batch[n] = j;
      need[n++] = best.visible + (best.index && j < *best.index ? 0 : 1);
    }
    parallel_for(
        n, options.threads,
        [&](std::size_t b, std::size_t e) {
          Buffers& buf = buffers.local();
          for (std::size_t i = b; i < e; ++i) {
            Survivors& sv = survivors[batch[i]];
            buf.alive.swap(sv.alive);
            buf.pass.swap(sv.pass);
            SightHints hints;
            hints.likely_hidden = first;
            if (at_cache[batch[i]]) {
              hints.projector_known = &cache->state;
              slots[i].learned.clear();
              hints.learned = &slots[i].learned;
            }
            slots[i].complete = sim.run_survivors(views[batch[i]], buf, slots[i].column,
                                                  slots[i].stats, need[i], hints);
          }
        },
        1);
    for (std::size_t i = 0; i < n; ++i) {
      if (at_cache[batch[i]]) {
        for (const auto& [r, hidden] : slots[i].learned) cache->state[r] = hidden ? 2 : 1;
      }
    }
    for (std::size_t i = 0; i < n; ++i) {
      ++best.views_cast;
      best.rays_cast += slots[i].stats.rays;
      slots[i].stats = {};
      if (!slots[i].complete) continue;  // it could not beat the best before its batch
      const std::size_t g = slots[i].column.size(), j = batch[i];
      if (g > best.visible || (g == best.visible && best.index && j < *best.index)) {
        best.index = j;
        best.visible = g;
        best.column.swap(slots[i].column);
      }
    }
  }
  if (!best.index) best.visible = 0;
  return best;
}

SimulationResult simulate_views(const SimulationScene& scene, const ScannerModel& scanner,
                                std::span<const Pose> views, const SimulationOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  check_inputs(scene, scanner, views, options);
  const SimulationScene::Impl& impl = scene.impl();
  const std::size_t m = impl.positions.size();
  const PointTable points(impl, options);
  const SimulationScene::Impl::CellTable& table = points.table;
  ViewSimulator sim(impl, scanner, options.spec, table);
  if (views.size() == 1) sim.inner_threads_ = resolve_threads(options.threads);
  struct alignas(kCacheLine) Slot {  // one line per view (see best_view)
    std::vector<std::uint32_t> column;
    ViewStats stats;
  };
  std::vector<Slot> slots(views.size());
  auto buffers = make_buffers(m);
  parallel_for(
      views.size(), options.threads,
      [&](std::size_t begin, std::size_t end) {
        Buffers& buf = buffers.local();
        for (std::size_t j = begin; j < end; ++j) {
          if (is_cancelled(options.cancel)) return;
          sim.run(views[j], buf, slots[j].column, slots[j].stats);
        }
      },
      1);
  throw_if_cancelled(options.cancel);

  SimulationResult result;
  result.visibility = VisibilityMatrix(m);
  result.visible_counts.reserve(views.size());
  for (std::size_t j = 0; j < views.size(); ++j) {
    result.visibility.append_column(slots[j].column);
    result.visible_counts.push_back(slots[j].column.size());
    result.candidates += slots[j].stats.candidates;
    result.rays_cast += slots[j].stats.rays;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace sightline
