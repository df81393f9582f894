// Sparse visibility (Algorithm 4) against hand-computed cases and brute-force references.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "sightline/mesh/shapes.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "sightline/sampling/surface_points.hpp"
#include "sightline/viewpoints/sparse_visibility.hpp"

using namespace sightline;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A tiny triangle far away: nothing occludes anything near the origin.
TriangleMesh far_triangle() {
  TriangleMesh m;
  m.vertices = {Vec3(10, 10, 10), Vec3(10.001, 10, 10), Vec3(10, 10.001, 10)};
  m.triangles = {{0, 1, 2}};
  return m;
}

SurfacePoints two_points() {
  SurfacePoints p;
  p.positions = {Vec3(0.1, 0.1, 0.0), Vec3(0.101, 0.1, 0.0)};
  p.normals = {Vec3::UnitZ(), Vec3::UnitZ()};
  p.triangles = {0, 0};
  return p;
}

}  // namespace

TEST(SparseVisibility, DefaultSpacingsMatchEquationThree) {
  const ScannerModel scanner = ScannerModel::gocator3520();  // kept: the frustum is its member
  const Frustum& f = scanner.reference_frustum();
  // (1/3)((0.43 + 0.28)/2 (tan 30 + tan 40) + 0.15) = 0.2178 m (SPEC 7.2: about 218 mm).
  const double expected =
      ((0.43 + 0.28) / 2 * (std::tan(30 * kPi / 180) + std::tan(40 * kPi / 180)) + 0.15) / 3;
  EXPECT_NEAR(default_delta_d(f), expected, 1e-12);
  EXPECT_NEAR(default_delta_d(f), 0.2178, 1e-3);
  EXPECT_NEAR(default_delta_beta(f), 7.5 * kPi / 180, 1e-12);
}

TEST(SparseVisibility, AxisKeyHandComputed) {
  const double dd = 0.2, db = kPi / 4;
  const AxisKey k = axis_key(Vec3(0.25, -0.01, 0.5), Vec3::UnitZ(), dd, db);
  EXPECT_EQ(k.px, 1);
  EXPECT_EQ(k.py, -1);
  EXPECT_EQ(k.pz, 2);
  EXPECT_EQ(k.lat, 4);  // (pi/2 + pi/2) / (pi/4)
  EXPECT_EQ(k.lon, 4);  // (0 + pi) / (pi/4)
  const AxisKey k2 = axis_key(Vec3(0, 0, 0), Vec3(-1, -1e-9, 0).normalized(), dd, db);
  EXPECT_EQ(k2.lat, 2);  // latitude 0
  EXPECT_EQ(k2.lon, 0);  // longitude just above -pi
}

TEST(SparseVisibility, SinglePointAxesAreTheSphericalGrid) {
  const auto caster = make_brute_force_caster(far_triangle());
  const ScannerModel scanner = ScannerModel::gocator3520();
  SurfacePoints pts;
  pts.positions = {Vec3(0.05, -0.02, 0.01)};
  pts.normals = {Vec3(0, 0, 1)};
  pts.triangles = {0};
  SparseVisibilityOptions o;
  o.kappa = 1.0;
  const SparseVisibility sv = build_sparse_visibility(pts, *caster, scanner, MeasurementSpec{}, o);
  // Rings: polar 0 and Delta_d / r_mid = 0.2178/0.355 = 35.1 deg (the next, 70.3 deg, exceeds 70);
  // ring 1 holds round(2 pi r_mid sin(35.1 deg) / Delta_d) = 6 origins.
  EXPECT_EQ(sv.stats.axes_sampled, 7u);
  EXPECT_EQ(sv.stats.axes_kept, 7u);
  EXPECT_EQ(sv.stats.centroids, 7u);  // each axis alone in its orientation bin
  const double r_mid = 0.355;
  const double polar1 = default_delta_d(scanner.reference_frustum()) / r_mid;
  int on_axis = 0, on_ring = 0;
  for (const Pose& v : sv.viewpoints) {
    const Vec3 to_point = pts.positions[0] - v.position;
    EXPECT_NEAR(to_point.norm(), r_mid, 1e-9);
    EXPECT_LT((v.z_axis() - to_point.normalized()).norm(), 1e-9);  // looks at the point
    const double polar = std::acos(std::clamp(-v.z_axis().dot(pts.normals[0]), -1.0, 1.0));
    if (polar < 1e-6) ++on_axis;
    if (std::abs(polar - polar1) < 1e-6) ++on_ring;
  }
  EXPECT_EQ(on_axis, 1);
  EXPECT_EQ(on_ring, 6);
  for (std::size_t j = 0; j < sv.binned.num_views(); ++j) {
    ASSERT_EQ(sv.binned.column(j).size(), 1u);
    EXPECT_EQ(sv.binned.column(j)[0], 0u);
  }
}

TEST(SparseVisibility, CentroidOfASharedBinIsTheMean) {
  const auto caster = make_brute_force_caster(far_triangle());
  SparseVisibilityOptions o;
  o.kappa = 1.0;
  o.extrapolate = false;
  const SparseVisibility sv = build_sparse_visibility(
      two_points(), *caster, ScannerModel::gocator3520(), MeasurementSpec{}, o);
  // The two normal-direction axes (origins 1 mm apart, same direction) share one bin.
  int shared = 0;
  for (std::size_t j = 0; j < sv.binned.num_views(); ++j) {
    if ((sv.viewpoints[j].z_axis() - Vec3(0, 0, -1)).norm() < 1e-9) {
      ++shared;
      EXPECT_EQ(sv.binned.column(j).size(), 2u);
      EXPECT_LT((sv.viewpoints[j].position - Vec3(0.1005, 0.1, 0.355)).norm(), 1e-12);
    }
  }
  EXPECT_EQ(shared, 1);
  EXPECT_EQ(sv.extrapolated, sv.binned);
}

TEST(SparseVisibility, OccludedAxesAreDropped) {
  // A large plate 10 cm above the point hides every origin above it.
  TriangleMesh plate = shapes::plane(2.0, 1, 0.1);
  const auto caster = make_brute_force_caster(plate);
  SurfacePoints pts;
  pts.positions = {Vec3(0, 0, 0)};
  pts.normals = {Vec3::UnitZ()};
  pts.triangles = {0};
  SparseVisibilityOptions o;
  o.kappa = 1.0;
  const SparseVisibility sv =
      build_sparse_visibility(pts, *caster, ScannerModel::gocator3520(), MeasurementSpec{}, o);
  EXPECT_EQ(sv.stats.axes_sampled, 7u);
  EXPECT_EQ(sv.stats.axes_kept, 0u);
  EXPECT_EQ(sv.viewpoints.size(), 0u);
}

TEST(SparseVisibility, ExtrapolationEqualsBruteForceBlockProduct) {
  const TriangleMesh sphere = shapes::sphere(0.05, 3);
  SamplingOptions so;
  so.delta_max = 0.004;
  const SurfacePoints pts = sample_surface(sphere, so).points;
  const auto caster = make_embree_caster(sphere);
  SparseVisibilityOptions o;
  o.kappa = 0.5;
  o.seed = 3;
  const SparseVisibility sv =
      build_sparse_visibility(pts, *caster, ScannerModel::gocator3520(), MeasurementSpec{}, o);
  ASSERT_GT(sv.viewpoints.size(), 10u);
  EXPECT_EQ(sv.extrapolated.validate(), "");
  EXPECT_EQ(sv.binned.validate(), "");
  const double cos_beta = std::cos(sv.stats.delta_beta);
  std::vector<int> block_of(sv.viewpoints.size());
  for (std::size_t b = 0; b + 1 < sv.block_ptr.size(); ++b)
    for (std::size_t j = sv.block_ptr[b]; j < sv.block_ptr[b + 1]; ++j) block_of[j] = int(b);
  for (std::size_t j = 0; j < sv.viewpoints.size(); ++j) {
    std::set<std::uint32_t> expected;
    const Vec3 kj = -sv.viewpoints[j].z_axis();
    for (std::size_t i = 0; i < sv.viewpoints.size(); ++i) {
      if (block_of[i] != block_of[j]) continue;
      const Vec3 ki = -sv.viewpoints[i].z_axis();
      if (i == j || ki.dot(kj) > cos_beta) {
        for (auto r : sv.binned.column(i)) expected.insert(r);
      }
    }
    const auto col = sv.extrapolated.column(j);
    ASSERT_EQ(std::vector<std::uint32_t>(col.begin(), col.end()),
              std::vector<std::uint32_t>(expected.begin(), expected.end()))
        << "column " << j;
  }
  // Every centroid's bin: axes share the 5-integer key of their centroid's first axis, so the
  // centroid lies in (or, by averaging, next to) its position cell; blocks are contiguous keys.
  for (std::size_t b = 0; b + 1 < sv.block_ptr.size(); ++b) {
    EXPECT_LT(sv.block_ptr[b], sv.block_ptr[b + 1]);
  }
}

TEST(SparseVisibility, SameSeedSamePlanAnyThreads) {
  const TriangleMesh sphere = shapes::sphere(0.05, 3);
  SamplingOptions so;
  so.delta_max = 0.0015;
  const SurfacePoints pts = sample_surface(sphere, so).points;
  const auto caster = make_embree_caster(sphere);
  SparseVisibilityOptions o;
  o.seed = 11;
  o.threads = 1;
  const auto a = build_sparse_visibility(pts, *caster, ScannerModel::gocator3520(), {}, o);
  // The axes are generated, cast and keyed in chunks of P_sp on several threads: more than one
  // chunk here, and every thread count gives the same matrices and poses bit for bit.
  ASSERT_GT(a.stats.axes_sampled, 2 * 4096u);
  for (int threads : {2, 4}) {
    o.threads = threads;
    const auto b = build_sparse_visibility(pts, *caster, ScannerModel::gocator3520(), {}, o);
    EXPECT_EQ(a.sparse_points, b.sparse_points);
    EXPECT_EQ(a.binned, b.binned);
    EXPECT_EQ(a.extrapolated, b.extrapolated);
    EXPECT_EQ(a.block_ptr, b.block_ptr);
    ASSERT_EQ(a.viewpoints.size(), b.viewpoints.size());
    for (std::size_t j = 0; j < a.viewpoints.size(); ++j) {
      EXPECT_EQ(a.viewpoints[j].position, b.viewpoints[j].position);
      EXPECT_EQ(a.viewpoints[j].rotation(), b.viewpoints[j].rotation());
    }
  }
  o.threads = 1;
  o.seed = 12;
  const auto c = build_sparse_visibility(pts, *caster, ScannerModel::gocator3520(), {}, o);
  EXPECT_NE(a.sparse_points, c.sparse_points);
}
