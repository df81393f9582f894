#include "sightline/baselines/baselines.hpp"
#include "sightline/core/timer.hpp"

#include <nanoflann.hpp>

#include <chrono>
#include <cmath>

#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"

namespace sightline {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct PointCloudAdaptor {
  const std::vector<Vec3>& pts;
  [[nodiscard]] std::size_t kdtree_get_point_count() const { return pts.size(); }
  [[nodiscard]] double kdtree_get_pt(std::size_t i, std::size_t d) const { return pts[i][int(d)]; }
  template <class B>
  bool kdtree_get_bbox(B&) const {
    return false;
  }
};
using KdTree =
    nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, PointCloudAdaptor>,
                                        PointCloudAdaptor, 3, std::uint32_t>;

std::size_t requested_views(const TriangleMesh& mesh, const MeasurementSpec& spec,
                            const BaselineOptions& options) {
  const double n = options.views_per_area * mesh.area() / (spec.delta_max * spec.delta_max);
  return std::clamp<std::size_t>(std::size_t(std::llround(n)), 1, options.max_views);
}

double random_roll(std::uint64_t seed, std::size_t i) {
  Rng rng(derive_seed(seed, 0x300000000ULL + i));
  return 2 * kPi * uniform01(rng);
}

}  // namespace

BaselineViews offset_dof_views(const TriangleMesh& mesh, const ScannerModel& scanner,
                               const MeasurementSpec& spec, const BaselineOptions& options) {
  if (auto why = options.validate(); !why.empty()) throw Error("offset DOF: " + why);
  BaselineViews out;
  out.requested = requested_views(mesh, spec, options);
  auto t0 = std::chrono::steady_clock::now();
  const TriangleMesh dec = decimate_pro(mesh, out.requested);
  out.decimation_seconds = seconds_since(t0);
  out.decimated_faces = dec.num_triangles();
  t0 = std::chrono::steady_clock::now();
  const Frustum& f = scanner.reference_frustum();
  const double r_mid = 0.5 * (f.z_near + f.z_far);
  for (std::size_t t = 0; t < dec.num_triangles(); ++t) {
    const Vec3 b = (dec.corner(t, 0) + dec.corner(t, 1) + dec.corner(t, 2)) / 3.0;
    const Vec3 n = dec.triangle_normal(t);
    out.views.push_back(pose_looking_along(b + r_mid * n, -n, random_roll(options.seed, t)));
  }
  out.sampling_seconds = seconds_since(t0);
  return out;
}

BaselineViews potential_field_views(const TriangleMesh& mesh, const SurfacePoints& points,
                                    const ScannerModel& scanner, const MeasurementSpec& spec,
                                    const BaselineOptions& options) {
  if (auto why = options.validate(); !why.empty()) throw Error("potential field: " + why);
  if (points.size() == 0) throw Error("potential field: no surface points");
  BaselineViews out;
  out.requested = requested_views(mesh, spec, options);
  auto t0 = std::chrono::steady_clock::now();
  const TriangleMesh dec = decimate_pro(mesh, out.requested);
  out.decimation_seconds = seconds_since(t0);
  out.decimated_faces = dec.num_triangles();
  t0 = std::chrono::steady_clock::now();

  // Field sources: the decimated faces (barycentre, unit normal, area).
  std::vector<Vec3> src_p, src_n;
  std::vector<double> src_a;
  for (std::size_t t = 0; t < dec.num_triangles(); ++t) {
    src_p.push_back((dec.corner(t, 0) + dec.corner(t, 1) + dec.corner(t, 2)) / 3.0);
    src_n.push_back(dec.triangle_normal(t));
    src_a.push_back(dec.triangle_area(t));
  }
  const Frustum& f = scanner.reference_frustum();
  PointCloudAdaptor cloud{points.positions};
  KdTree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();

  // Origins: rejection sampling in the bounding box grown by z_far; a sample is in the sampling
  // volume when its nearest surface point is between z_n and z_f away and it lies on the outer
  // side of that point's tangent plane. Seeded per attempt index, so thread-independent.
  BoundingBox box = mesh.bounds();
  const Vec3 lo = box.min - Vec3::Constant(f.z_far),
             span = box.size() + Vec3::Constant(2 * f.z_far);
  std::vector<Vec3> origins;
  std::size_t attempt = 0;
  const std::size_t max_attempts = out.requested * 2000;
  while (origins.size() < out.requested && attempt < max_attempts) {
    const std::size_t batch = 4096;
    std::vector<Vec3> cand(batch);
    std::vector<std::uint8_t> ok(batch, 0);
    parallel_for(batch, options.threads, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) {
        Rng rng(derive_seed(options.seed, 0x400000000ULL + attempt + i));
        const Vec3 r = lo + Vec3(uniform01(rng) * span.x(), uniform01(rng) * span.y(),
                                 uniform01(rng) * span.z());
        std::uint32_t idx;
        double d2;
        nanoflann::KNNResultSet<double, std::uint32_t> res(1);
        res.init(&idx, &d2);
        tree.findNeighbors(res, r.data(), nanoflann::SearchParams());
        const double d = std::sqrt(d2);
        cand[i] = r;
        ok[i] = d >= f.z_near && d <= f.z_far &&
                (r - points.positions[idx]).dot(points.normals[idx]) > 0.0;
      }
    });
    for (std::size_t i = 0; i < batch && origins.size() < out.requested; ++i) {
      if (ok[i]) origins.push_back(cand[i]);
    }
    attempt += batch;
  }

  // Axis: normalised sum over sources s within z_f that face the origin of the unit vector
  // towards s, weighted by area * cos(incidence) / d^2.
  out.views.resize(origins.size());
  parallel_for(origins.size(), options.threads, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      const Vec3& r = origins[i];
      Vec3 field = Vec3::Zero();
      for (std::size_t s = 0; s < src_p.size(); ++s) {
        const Vec3 d = src_p[s] - r;
        const double len2 = d.squaredNorm();
        if (len2 > f.z_far * f.z_far || len2 <= 0) continue;
        const double len = std::sqrt(len2);
        const double cos_inc = -d.dot(src_n[s]) / len;
        if (cos_inc <= std::cos(spec.theta_max)) continue;
        field += (src_a[s] * cos_inc / len2) * (d / len);
      }
      if (field.squaredNorm() == 0) {  // no facing source in range: look at the nearest point
        std::uint32_t idx;
        double d2;
        nanoflann::KNNResultSet<double, std::uint32_t> res(1);
        res.init(&idx, &d2);
        tree.findNeighbors(res, r.data(), nanoflann::SearchParams());
        field = points.positions[idx] - r;
      }
      out.views[i] = pose_looking_along(r, field.normalized(), random_roll(options.seed, i));
    }
  });
  out.sampling_seconds = seconds_since(t0);
  return out;
}

}  // namespace sightline
