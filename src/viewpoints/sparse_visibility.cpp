#include "sightline/viewpoints/sparse_visibility.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include <tbb/enumerable_thread_specific.h>

#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"

namespace sightline {
namespace {

constexpr double kPi = 3.14159265358979323846;

// An orthonormal basis (t1, t2) of the plane orthogonal to unit n, deterministic in n.
void tangent_basis(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 helper = std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  t1 = n.cross(helper).normalized();
  t2 = n.cross(t1);
}

struct Axis {
  AxisKey key;
  std::uint32_t point;  // local index in P_sp
  Vec3 origin;
  Vec3 direction;  // unit, from the point towards the origin
};

}  // namespace

std::string SparseVisibilityOptions::validate() const {
  if (!(kappa > 0.0 && kappa <= 1.0)) return "kappa must be in (0, 1]";
  if (!(delta_d >= 0.0) || !std::isfinite(delta_d)) return "delta_d must be >= 0 (0 = automatic)";
  if (!(delta_beta >= 0.0) || !(delta_beta < kPi))
    return "delta_beta must be in [0, pi) (0 = automatic)";
  return {};
}

double default_delta_d(const Frustum& f) {
  return ((f.z_far + f.z_near) / 2.0 * (std::tan(f.fov_x) + std::tan(f.fov_y)) + f.z_far -
          f.z_near) /
         3.0;
}

double default_delta_beta(const Frustum& f) {
  return std::min(f.fov_x, f.fov_y) / 4.0;
}

AxisKey axis_key(const Vec3& origin, const Vec3& axis, double delta_d, double delta_beta) {
  const double lat = std::asin(std::clamp(axis.z(), -1.0, 1.0));  // [-pi/2, pi/2]
  const double lon = std::atan2(axis.y(), axis.x());              // (-pi, pi]
  return AxisKey{static_cast<std::int32_t>(std::floor(origin.x() / delta_d)),
                 static_cast<std::int32_t>(std::floor(origin.y() / delta_d)),
                 static_cast<std::int32_t>(std::floor(origin.z() / delta_d)),
                 static_cast<std::int32_t>(std::floor((lat + kPi / 2) / delta_beta)),
                 static_cast<std::int32_t>(std::floor((lon + kPi) / delta_beta))};
}

SparseVisibility build_sparse_visibility(const SurfacePoints& points, const RayCaster& caster,
                                         const ScannerModel& scanner, const MeasurementSpec& spec,
                                         const SparseVisibilityOptions& options) {
  if (auto why = options.validate(); !why.empty()) throw Error("sparse visibility: " + why);
  if (auto why = spec.validate(); !why.empty()) throw Error("measurement spec: " + why);
  const auto t0 = std::chrono::steady_clock::now();
  const Frustum& frustum = scanner.reference_frustum();
  SparseVisibility out;
  SparseVisibilityStats& st = out.stats;
  st.delta_d = options.delta_d > 0 ? options.delta_d : default_delta_d(frustum);
  st.delta_beta = options.delta_beta > 0 ? options.delta_beta : default_delta_beta(frustum);

  // 1. P_sp: a seeded random subset, kept in ascending order of P's indices.
  const std::size_t m = points.size();
  std::vector<std::uint32_t> order(m);
  std::iota(order.begin(), order.end(), 0u);
  Rng rng(derive_seed(options.seed, 0x5350));
  portable_shuffle(order.begin(), order.end(), rng);
  const std::size_t m_sp =
      m == 0 ? 0 : std::clamp<std::size_t>(std::llround(options.kappa * double(m)), 1, m);
  out.sparse_points.assign(order.begin(), order.begin() + m_sp);
  std::sort(out.sparse_points.begin(), out.sparse_points.end());
  st.sparse_points = m_sp;

  // 2. Candidate origins on the spherical grid of each point's normal frame.
  const double r_mid = 0.5 * (frustum.z_near + frustum.z_far);
  const double dpolar = st.delta_d / r_mid;
  const double dphi = frustum.angular_resolution();
  std::vector<double> ring_polar;
  std::vector<int> ring_count;
  for (int i = 0;; ++i) {
    const double polar = i * dpolar;
    if (polar >= spec.theta_max) break;
    if (r_mid * dphi / std::cos(polar) > spec.delta_max) break;  // resolution test (eq. 2)
    ring_polar.push_back(polar);
    ring_count.push_back(
        i == 0 ? 1 : std::max(1, int(std::lround(2 * kPi * r_mid * std::sin(polar) / st.delta_d))));
  }
  const std::size_t per_point =
      std::accumulate(ring_count.begin(), ring_count.end(), std::size_t{0});
  st.axes_sampled = m_sp * per_point;
  // Steps 2 and 3 run chunk by chunk of P_sp in parallel: a chunk's axes are generated and cast
  // from thread-local buffers, and the clear ones keyed in place (axis k at index k, so the
  // order is that of k; one allocation, which the heap returns whole when it is freed).
  const std::size_t points_per_chunk =
      std::max<std::size_t>(1, 4096 / std::max<std::size_t>(1, per_point));
  const std::size_t num_chunks = (m_sp + points_per_chunk - 1) / points_per_chunk;
  struct ChunkBuffers {
    std::vector<Vec3> origins, targets;
  };
  tbb::enumerable_thread_specific<ChunkBuffers> chunk_buffers;
  std::vector<Axis> axes(st.axes_sampled);
  std::vector<std::uint8_t> hidden(st.axes_sampled, 0);
  parallel_for(num_chunks, options.threads, [&](std::size_t b, std::size_t e) {
    ChunkBuffers& buf = chunk_buffers.local();
    for (std::size_t c = b; c < e; ++c) {
      if (is_cancelled(options.cancel)) return;
      const std::size_t lo = c * points_per_chunk, hi = std::min(m_sp, lo + points_per_chunk);
      const std::size_t first = lo * per_point, n = (hi - lo) * per_point;
      buf.origins.resize(n);
      buf.targets.resize(n);
      for (std::size_t i = lo; i < hi; ++i) {
        const std::uint32_t pi = out.sparse_points[i];
        const Vec3& p = points.positions[pi];
        const Vec3& n_p = points.normals[pi];
        Vec3 t1, t2;
        tangent_basis(n_p, t1, t2);
        Rng prng(derive_seed(options.seed, 0x100000000ULL + pi));
        const double twist = 2 * kPi * uniform01(prng);
        std::size_t k = (i - lo) * per_point;
        for (std::size_t ring = 0; ring < ring_polar.size(); ++ring) {
          const double sp = std::sin(ring_polar[ring]), cp = std::cos(ring_polar[ring]);
          for (int j = 0; j < ring_count[ring]; ++j, ++k) {
            const double az = twist + 2 * kPi * j / ring_count[ring];
            const Vec3 d = cp * n_p + sp * (std::cos(az) * t1 + std::sin(az) * t2);
            axes[first + k].direction = d;
            axes[first + k].point = static_cast<std::uint32_t>(i);
            buf.origins[k] = p + r_mid * d;
            buf.targets[k] = p;
          }
        }
      }
      caster.occluded(std::span<const Vec3>(buf.origins.data(), n),
                      std::span<const Vec3>(buf.targets.data(), n),
                      std::span<std::uint8_t>(hidden.data() + first, n));
      // 3. The clear axes, keyed for the hierarchical binning.
      for (std::size_t k = 0; k < n; ++k) {
        if (hidden[first + k]) continue;
        Axis& a = axes[first + k];
        a.origin = buf.origins[k];
        a.key = axis_key(a.origin, a.direction, st.delta_d, st.delta_beta);
      }
    }
  });
  throw_if_cancelled(options.cancel);
  std::size_t kept = 0;
  for (std::size_t k = 0; k < axes.size(); ++k) {
    if (!hidden[k]) axes[kept++] = axes[k];
  }
  axes.resize(kept);
  st.axes_kept = kept;
  std::vector<std::uint8_t>().swap(hidden);
  // Sort by (position, orientation, point). The sort moves small records (key, point, axis):
  // std::sort's permutation depends only on the comparisons, so it is the one sorting the axes
  // themselves gives.
  struct SortKey {
    AxisKey key;
    std::uint32_t point, axis;
  };
  std::vector<SortKey> sorted(axes.size());
  parallel_for(
      axes.size(), options.threads,
      [&](std::size_t b, std::size_t e) {
        for (std::size_t a = b; a < e; ++a)
          sorted[a] = SortKey{axes[a].key, axes[a].point, static_cast<std::uint32_t>(a)};
      },
      65536);
  std::sort(sorted.begin(), sorted.end(), [](const SortKey& a, const SortKey& b) {
    return a.key != b.key ? a.key < b.key : a.point < b.point;
  });
  {
    std::vector<Axis> in_order(axes.size());
    parallel_for(
        axes.size(), options.threads,
        [&](std::size_t b, std::size_t e) {
          for (std::size_t a = b; a < e; ++a) in_order[a] = axes[sorted[a].axis];
        },
        65536);
    axes.swap(in_order);
  }
  std::vector<SortKey>().swap(sorted);

  // 4. Centroids: one per run of equal keys; A'_sp columns in sorted order.
  std::vector<std::uint64_t> col_ptr{0};
  std::vector<std::uint32_t> rows;
  std::vector<Vec3> centroid_origin, centroid_axis;
  out.block_ptr.push_back(0);
  for (std::size_t a = 0; a < axes.size();) {
    std::size_t e = a;
    Vec3 sum_r = Vec3::Zero(), sum_k = Vec3::Zero();
    while (e < axes.size() && axes[e].key == axes[a].key) {
      sum_r += axes[e].origin;
      sum_k += axes[e].direction;
      if (rows.size() == col_ptr.back() || rows.back() != axes[e].point)
        rows.push_back(axes[e].point);
      ++e;
    }
    col_ptr.push_back(rows.size());
    centroid_origin.push_back(sum_r / double(e - a));
    centroid_axis.push_back(sum_k.norm() > 0 ? Vec3(sum_k.normalized()) : axes[a].direction);
    const bool new_block = e == axes.size() || axes[e].key.px != axes[a].key.px ||
                           axes[e].key.py != axes[a].key.py || axes[e].key.pz != axes[a].key.pz;
    if (new_block) out.block_ptr.push_back(centroid_origin.size());
    a = e;
  }
  const std::size_t nc = centroid_origin.size();
  st.centroids = nc;
  st.position_bins = out.block_ptr.size() - 1;
  out.binned = VisibilityMatrix::from_csc(m_sp, std::move(col_ptr), std::move(rows));
  st.binned_nnz = out.binned.nnz();

  // 5. Orientation adjacency inside each position bin, then A_sp = A'_sp x A_cams.
  if (options.extrapolate) {
    const double cos_beta = std::cos(st.delta_beta);
    // Column j (a centroid of bin b) lists the centroids of bin b within delta_beta of its axis;
    // the bins in parallel, each into its own rows, joined in order.
    const std::size_t bins = out.block_ptr.size() - 1;
    std::vector<std::vector<std::uint32_t>> bin_rows(bins);
    std::vector<std::uint64_t> adj_ptr(nc + 1, 0);
    parallel_for(
        bins, options.threads,
        [&](std::size_t b0, std::size_t b1) {
          for (std::size_t b = b0; b < b1; ++b) {
            for (std::size_t j = out.block_ptr[b]; j < out.block_ptr[b + 1]; ++j) {
              const std::size_t before = bin_rows[b].size();
              for (std::size_t i = out.block_ptr[b]; i < out.block_ptr[b + 1]; ++i) {
                if (i == j || centroid_axis[i].dot(centroid_axis[j]) > cos_beta) {
                  bin_rows[b].push_back(static_cast<std::uint32_t>(i));
                }
              }
              adj_ptr[j + 1] = bin_rows[b].size() - before;
            }
          }
        },
        64);
    std::partial_sum(adj_ptr.begin(), adj_ptr.end(), adj_ptr.begin());
    std::vector<std::uint32_t> adj_rows;
    adj_rows.reserve(adj_ptr.back());
    for (std::vector<std::uint32_t>& r : bin_rows) {
      adj_rows.insert(adj_rows.end(), r.begin(), r.end());
      std::vector<std::uint32_t>().swap(r);
    }
    const auto adjacency = VisibilityMatrix::from_csc(nc, std::move(adj_ptr), std::move(adj_rows));
    out.extrapolated = boolean_product(out.binned, adjacency, options.threads);
  } else {
    out.extrapolated = out.binned;
  }
  st.extrapolated_nnz = out.extrapolated.nnz();

  // 6. Viewpoints: origin r_C, optical axis -k_C, seeded random roll.
  out.viewpoints.resize(nc);
  parallel_for(
      nc, options.threads,
      [&](std::size_t b, std::size_t e) {
        for (std::size_t c = b; c < e; ++c) {
          Rng crng(derive_seed(options.seed, 0x200000000ULL + c));
          out.viewpoints[c] =
              pose_looking_along(centroid_origin[c], -centroid_axis[c], 2 * kPi * uniform01(crng));
        }
      },
      1024);
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace sightline
