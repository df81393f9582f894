// Line of sight (SPEC 5). Oracles: analytic geometry (convex solids, plates, a cup), and between
// the two casters: the double-precision brute force against Embree (float) on random scenes,
// excluding only the segments a test-local double-precision classifier finds ambiguous.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <thread>
#include <vector>

#include "raycast/embree_baseline.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/random.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/raycast/ray_caster.hpp"

namespace sightline {
namespace {

using raycast_detail::EmbreeStrategy;

constexpr double kDeg = std::numbers::pi / 180.0;

Vec3 random_unit(Rng& rng) {
  for (;;) {
    const Vec3 v(2 * uniform01(rng) - 1, 2 * uniform01(rng) - 1, 2 * uniform01(rng) - 1);
    const double n = v.norm();
    if (n > 1e-3 && n <= 1.0) return v / n;
  }
}

Pose random_pose(Rng& rng, double max_offset) {
  const Quat q(Eigen::AngleAxisd(2 * std::numbers::pi * uniform01(rng), random_unit(rng)));
  return Pose(max_offset * Vec3(uniform01(rng), uniform01(rng), uniform01(rng)), q);
}

// Every Embree strategy (the product and the bench baselines) and the brute force.
std::vector<std::unique_ptr<RayCaster>> all_casters(const TriangleMesh& mesh,
                                                    const RayCasterOptions& options = {}) {
  std::vector<std::unique_ptr<RayCaster>> casters;
  casters.push_back(make_embree_caster(mesh, options));
  for (EmbreeStrategy s :
       {EmbreeStrategy::kPacket16, EmbreeStrategy::kStream1M, EmbreeStrategy::kSingle}) {
    casters.push_back(raycast_detail::make_embree_caster(mesh, options, s));
  }
  casters.push_back(make_brute_force_caster(mesh, options));
  return casters;
}

const char* strategy_label(std::size_t k) {
  static const char* labels[] = {"embree",        "embree-packet16",         "embree-stream",
                                 "embree-single", "embree-direction-sorted", "brute-force"};
  return labels[k];
}

std::vector<std::uint8_t> run(const RayCaster& caster, const Vec3& origin,
                              const std::vector<Vec3>& targets) {
  std::vector<std::uint8_t> hidden(targets.size(), 7);
  caster.occluded(origin, targets, hidden);
  return hidden;
}

// Closed box of full size `size` centred at the origin, each face an n x n grid of quads with
// shared vertices, mapped by `pose`; outward winding.
TriangleMesh grid_box(const Vec3& size, int n, const Pose& pose) {
  TriangleMesh mesh;
  const Vec3 h = 0.5 * size;
  auto index_of = [&](const Vec3& p) {
    for (std::size_t i = 0; i < mesh.vertices.size(); ++i)
      if ((mesh.vertices[i] - p).norm() < 1e-12) return static_cast<std::uint32_t>(i);
    mesh.vertices.push_back(p);
    return static_cast<std::uint32_t>(mesh.vertices.size() - 1);
  };
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    for (int side = -1; side <= 1; side += 2) {
      auto at = [&](int i, int j) {
        Vec3 p;
        p[a] = side * h[a];
        p[u] = -h[u] + size[u] * i / n;
        p[v] = -h[v] + size[v] * j / n;
        return index_of(p);
      };
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const std::uint32_t p00 = at(i, j), p10 = at(i + 1, j), p11 = at(i + 1, j + 1),
                              p01 = at(i, j + 1);
          if (side > 0) {
            mesh.triangles.push_back({p00, p10, p11});
            mesh.triangles.push_back({p00, p11, p01});
          } else {
            mesh.triangles.push_back({p00, p11, p10});
            mesh.triangles.push_back({p00, p01, p11});
          }
        }
    }
  }
  for (Vec3& p : mesh.vertices) p = pose.apply(p);
  return mesh;
}

// Points on the box surface (local frame): grid vertices, edge midpoints and triangle centres of
// the n x n face grids, with the outward normals of the faces each lies on (1 to 3 of them).
struct SurfacePoint {
  Vec3 p;
  std::vector<Vec3> normals;
};
std::vector<SurfacePoint> box_points(const Vec3& size, int n) {
  std::vector<SurfacePoint> out;
  const Vec3 h = 0.5 * size;
  const int m = 6 * n;  // lattice of sixths of a cell: vertices, midpoints, centres
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3, v = (a + 2) % 3;
    for (int side = -1; side <= 1; side += 2) {
      for (int i = 0; i <= m; ++i)
        for (int j = 0; j <= m; ++j) {
          // Per cell (in sixths): vertex (0,0), edge midpoints (3,0), (0,3), diagonal (3,3),
          // triangle centres (4,2), (2,4).
          const int fi = i % 6, fj = j % 6;
          const bool keep = (fi == 0 && fj == 0) || (fi == 3 && fj == 0) || (fi == 0 && fj == 3) ||
                            (fi == 3 && fj == 3) || (fi == 4 && fj == 2) || (fi == 2 && fj == 4);
          if (!keep) continue;
          Vec3 p;
          p[a] = side * h[a];
          p[u] = -h[u] + size[u] * i / m;
          p[v] = -h[v] + size[v] * j / m;
          SurfacePoint sp{p, {}};
          for (int b = 0; b < 3; ++b)
            for (int s2 = -1; s2 <= 1; s2 += 2)
              if (std::abs(p[b] - s2 * h[b]) < 1e-12) sp.normals.push_back(s2 * Vec3::Unit(b));
          out.push_back(sp);
        }
    }
  }
  return out;
}

// A point on a convex closed surface is visible from an outside viewer iff one of its faces is
// turned towards the viewer. 1 = hidden, 0 = visible, -1 = within 5 degrees of grazing: skipped.
int convex_expectation(const Vec3& viewer, const Vec3& p, const std::vector<Vec3>& normals) {
  bool any_front = false, all_back = true;
  const Vec3 to_viewer = (viewer - p).normalized();
  for (const Vec3& n : normals) {
    const double c = n.dot(to_viewer);
    if (c > std::cos(85 * kDeg)) any_front = true;
    if (c > std::cos(95 * kDeg)) all_back = false;
  }
  if (any_front) return 0;
  if (all_back) return 1;
  return -1;
}

TEST(RayCaster, OptionsValidateAndAutoTolerance) {
  EXPECT_EQ(RayCasterOptions{}.validate(), "");
  EXPECT_NE(RayCasterOptions{-1.0}.validate(), "");
  EXPECT_NE(RayCasterOptions{std::nan("")}.validate(), "");
  const TriangleMesh box = grid_box(Vec3(0.2, 0.1, 0.05), 1, Pose());
  const double diag = Vec3(0.2, 0.1, 0.05).norm();
  for (const auto& caster : all_casters(box)) {
    EXPECT_NEAR(caster->end_tolerance(), 1e-5 * diag, 1e-15) << caster->name();
  }
  for (const auto& caster : all_casters(box, RayCasterOptions{3e-4})) {
    EXPECT_EQ(caster->end_tolerance(), 3e-4);
  }
  EXPECT_THROW(make_embree_caster(box, RayCasterOptions{-1.0}), Error);
  EXPECT_THROW(make_brute_force_caster(box, RayCasterOptions{-1.0}), Error);
  TriangleMesh bad = box;
  bad.triangles.push_back({0, 1, 999});
  EXPECT_THROW(make_embree_caster(bad), Error);
  EXPECT_THROW(make_brute_force_caster(bad), Error);
}

TEST(RayCaster, PlateBetweenOriginAndTargetOccludes) {
  TriangleMesh plate;
  plate.vertices = {{-0.1, -0.1, 0}, {0.1, -0.1, 0}, {0.1, 0.1, 0}, {-0.1, 0.1, 0}};
  plate.triangles = {{0, 1, 2}, {0, 2, 3}};
  const Vec3 origin(0.01, 0.02, 0.3);
  const std::vector<Vec3> targets = {
      {0.0, 0.0, -0.05},    // behind the plate
      {0.05, -0.07, -0.2},  // behind, off centre
      {0.0, 0.0, 0.05},     // in front of the plate
      {0.5, 0.0, -0.05},    // beside the plate: the segment passes it
      {0.0, 0.0, 0.0},      // on the plate (its own triangle does not hide it)
      {0.03, 0.03, 0.0},    // on the shared diagonal edge
  };
  const std::vector<std::uint8_t> expected = {1, 1, 0, 0, 0, 0};
  const auto casters = all_casters(plate);
  for (std::size_t k = 0; k < casters.size(); ++k) {
    EXPECT_EQ(run(*casters[k], origin, targets), expected) << strategy_label(k);
  }
}

TEST(RayCaster, EmptySpansEmptyMeshAndSizeChecks) {
  const TriangleMesh box = grid_box(Vec3(0.1, 0.1, 0.1), 1, Pose());
  const TriangleMesh empty;
  for (const TriangleMesh* mesh : {&box, &empty}) {
    for (const auto& caster : all_casters(*mesh)) {
      std::vector<Vec3> none;
      std::vector<std::uint8_t> no_flags;
      EXPECT_NO_THROW(caster->occluded(Vec3(1, 0, 0), none, no_flags));
      EXPECT_NO_THROW(caster->occluded(std::span<const Vec3>(none), none, no_flags));
      std::vector<Vec3> two = {Vec3(-1, 0, 0), Vec3(0, 0, -1)};
      std::vector<std::uint8_t> one(1);
      EXPECT_THROW(caster->occluded(Vec3(1, 0, 0), two, one), Error);
      std::vector<Vec3> one_origin = {Vec3(1, 0, 0)};
      std::vector<std::uint8_t> flags(2);
      EXPECT_THROW(caster->occluded(std::span<const Vec3>(one_origin), two, flags), Error);
      caster->occluded(Vec3(1, 0, 0), two, flags);
      // Through the box centre: hidden by the box, nothing with an empty mesh.
      EXPECT_EQ(flags[0], mesh == &box ? 1 : 0) << caster->name();
      EXPECT_EQ(flags[1], 0) << caster->name();
      // A segment shorter than the tolerance has nothing left to hit.
      std::vector<Vec3> near = {Vec3(1, 0, 0)};
      std::vector<std::uint8_t> flag(1, 7);
      caster->occluded(Vec3(1, 0, 0), near, flag);
      EXPECT_EQ(flag[0], 0);
    }
  }
}

// Near faces of a (tilted, off-centre) box are visible from outside, far faces hidden; this covers
// points at triangle vertices and edges shared by neighbours, and incidence up to 85 degrees.
TEST(RayCaster, ConvexBoxNearFacesVisibleFarFacesHidden) {
  Rng rng(11);
  const Vec3 size(0.2, 0.15, 0.1);
  const int n = 3;
  const Pose pose = random_pose(rng, 0.05);
  const TriangleMesh mesh = grid_box(size, n, pose);
  const std::vector<SurfacePoint> local = box_points(size, n);
  std::vector<Vec3> targets;
  for (const auto& sp : local) targets.push_back(pose.apply(sp.p));
  // Random viewers at 361 mm plus viewers at 80-85 degrees from a face normal (grazing).
  std::vector<Vec3> viewers_local;
  for (int k = 0; k < 40; ++k) viewers_local.push_back(0.361 * random_unit(rng));
  for (double angle : {80.0, 83.0, 85.0}) {
    for (int az = 0; az < 6; ++az) {
      const double phi = 2 * std::numbers::pi * (az + 0.3) / 6;
      const Vec3 dir(std::sin(angle * kDeg) * std::cos(phi), std::sin(angle * kDeg) * std::sin(phi),
                     std::cos(angle * kDeg));
      viewers_local.push_back(0.361 * dir + Vec3(0.03, -0.02, 0.05));  // +z face at 0.05
    }
  }
  const auto casters = all_casters(mesh);
  std::size_t checked = 0, hidden_count = 0;
  for (const Vec3& vl : viewers_local) {
    const Vec3 viewer = pose.apply(vl);
    std::vector<std::uint8_t> results[6];
    for (std::size_t k = 0; k < casters.size(); ++k) results[k] = run(*casters[k], viewer, targets);
    for (std::size_t i = 0; i < local.size(); ++i) {
      const int expected = convex_expectation(vl, local[i].p, local[i].normals);
      if (expected < 0) continue;
      ++checked;
      hidden_count += expected;
      for (std::size_t k = 0; k < casters.size(); ++k) {
        ASSERT_EQ(results[k][i], expected)
            << strategy_label(k) << " point " << local[i].p.transpose() << " viewer "
            << vl.transpose();
      }
    }
  }
  EXPECT_GT(checked, 2000u);
  EXPECT_GT(hidden_count, checked / 4);
  EXPECT_LT(hidden_count, 3 * checked / 4);
}

// Thin slabs on the 200 mm scale (0.5 mm and 0.1 mm thick): the far face is hidden, also at
// grazing incidence; two parallel open plates 0.5 mm apart: the lower plate is hidden from above.
TEST(RayCaster, ThinWallsDoNotLeak) {
  Rng rng(12);
  for (double thickness : {0.5e-3, 0.1e-3}) {
    const Vec3 size(0.2, 0.2, thickness);
    const Pose pose = random_pose(rng, 0.05);
    const TriangleMesh mesh = grid_box(size, 4, pose);
    std::vector<Vec3> top, bottom;
    for (int k = 0; k < 200; ++k) {
      const double x = 0.18 * (uniform01(rng) - 0.5), y = 0.18 * (uniform01(rng) - 0.5);
      top.push_back(pose.apply(Vec3(x, y, thickness / 2)));
      bottom.push_back(pose.apply(Vec3(x, y, -thickness / 2)));
    }
    // Grid vertices of the bottom face, where six triangles meet.
    for (int i = 1; i < 4; ++i)
      for (int j = 1; j < 4; ++j)
        bottom.push_back(pose.apply(Vec3(-0.1 + 0.05 * i, -0.1 + 0.05 * j, -thickness / 2)));
    for (const auto& caster : all_casters(mesh)) {
      for (double angle : {0.0, 30.0, 60.0, 75.0, 80.0, 85.0}) {
        const Vec3 viewer =
            pose.apply(0.361 * Vec3(std::sin(angle * kDeg), 0.0, std::cos(angle * kDeg)));
        const auto hb = run(*caster, viewer, bottom);
        const auto ht = run(*caster, viewer, top);
        for (std::size_t i = 0; i < hb.size(); ++i)
          ASSERT_EQ(hb[i], 1) << caster->name() << " thickness " << thickness << " angle " << angle
                              << " bottom point " << i;
        for (std::size_t i = 0; i < ht.size(); ++i)
          ASSERT_EQ(ht[i], 0) << caster->name() << " thickness " << thickness << " angle " << angle
                              << " top point " << i;
      }
    }
  }
  // Two open plates (one triangle pair each) 0.5 mm apart.
  TriangleMesh plates;
  plates.vertices = {{-0.1, -0.1, 0},    {0.1, -0.1, 0},    {0.1, 0.1, 0},    {-0.1, 0.1, 0},
                     {-0.1, -0.1, 5e-4}, {0.1, -0.1, 5e-4}, {0.1, 0.1, 5e-4}, {-0.1, 0.1, 5e-4}};
  plates.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
  const Pose pose = random_pose(rng, 0.05);
  plates.transform(pose);
  std::vector<Vec3> lower, upper;
  for (int k = 0; k < 100; ++k) {
    const double x = 0.05 * (uniform01(rng) - 0.5), y = 0.05 * (uniform01(rng) - 0.5);
    lower.push_back(pose.apply(Vec3(x, y, 0)));
    upper.push_back(pose.apply(Vec3(x, y, 5e-4)));
  }
  for (const auto& caster : all_casters(plates)) {
    for (double angle : {0.0, 45.0, 70.0, 80.0}) {
      const Vec3 viewer =
          pose.apply(0.361 * Vec3(0, std::sin(angle * kDeg), std::cos(angle * kDeg)));
      for (std::uint8_t h : run(*caster, viewer, lower)) ASSERT_EQ(h, 1) << caster->name();
      for (std::uint8_t h : run(*caster, viewer, upper)) ASSERT_EQ(h, 0) << caster->name();
    }
  }
}

// The cup: a point on the inner wall is hidden from a viewer outside the wall, and visible from
// above through the opening.
TEST(RayCaster, CupInnerWallHiddenFromOutsideVisibleFromAbove) {
  const double r_out = 0.05, height = 0.12, wall = 1e-3;
  const TriangleMesh cup = shapes::cup(r_out, height, wall, 48);
  std::vector<Vec3> inner;
  for (std::size_t t = 0; t < cup.num_triangles(); ++t) {
    const Vec3 c = (cup.corner(t, 0) + cup.corner(t, 1) + cup.corner(t, 2)) / 3.0;
    const Vec3 n = cup.triangle_normal(t);
    const Vec3 radial(c.x(), c.y(), 0.0);
    if (std::abs(n.z()) < 1e-6 && n.dot(radial) < 0.0) inner.push_back(c);
  }
  ASSERT_EQ(inner.size(), 96u);  // 48 quads of the inner wall
  for (const auto& caster : all_casters(cup)) {
    for (const Vec3& p : inner) {
      const Vec3 u = Vec3(p.x(), p.y(), 0).normalized();
      std::vector<std::uint8_t> h(1);
      // Outside, level with the point and 361 mm away along the radial direction.
      const Vec3 outside = p + 0.361 * u;
      caster->occluded(outside, std::span<const Vec3>(&p, 1), h);
      ASSERT_EQ(h[0], 1) << caster->name() << " point " << p.transpose();
      // Above the opening, on the opposite side of the axis: the chord stays inside the cup.
      const Vec3 above = -0.5 * (r_out - wall) * u + Vec3(0, 0, height + 0.3);
      caster->occluded(above, std::span<const Vec3>(&p, 1), h);
      ASSERT_EQ(h[0], 0) << caster->name() << " point " << p.transpose();
    }
  }
}

TEST(RayCaster, OriginPerSegmentMatchesSingleOrigin) {
  Rng rng(13);
  const TriangleMesh mesh = grid_box(Vec3(0.2, 0.2, 0.2), 2, random_pose(rng, 0.02));
  for (const auto& caster : all_casters(mesh)) {
    std::vector<Vec3> origins, targets;
    std::vector<std::uint8_t> expected;
    for (int v = 0; v < 10; ++v) {
      const Vec3 origin = 0.361 * random_unit(rng);
      std::vector<Vec3> batch;
      for (int k = 0; k < 100; ++k) batch.push_back(0.15 * random_unit(rng));
      const auto h = run(*caster, origin, batch);
      for (int k = 0; k < 100; ++k) {
        origins.push_back(origin);
        targets.push_back(batch[k]);
        expected.push_back(h[k]);
      }
    }
    // Interleave the origins so that consecutive segments differ.
    Rng shuffle_rng(5);
    std::vector<std::size_t> perm(origins.size());
    for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
    portable_shuffle(perm.begin(), perm.end(), shuffle_rng);
    std::vector<Vec3> o2, t2;
    for (std::size_t i : perm) {
      o2.push_back(origins[i]);
      t2.push_back(targets[i]);
    }
    std::vector<std::uint8_t> hidden(o2.size());
    caster->occluded(std::span<const Vec3>(o2), t2, hidden);
    std::size_t count = 0;
    for (std::size_t i = 0; i < perm.size(); ++i) {
      ASSERT_EQ(hidden[i], expected[perm[i]]) << caster->name();
      count += hidden[i];
    }
    EXPECT_GT(count, 50u);
    EXPECT_LT(count, perm.size() - 50);
  }
}

TEST(RayCaster, TargetOrderDoesNotMatter) {
  Rng rng(15);
  const TriangleMesh mesh = grid_box(Vec3(0.2, 0.1, 0.15), 3, random_pose(rng, 0.02));
  std::vector<Vec3> targets;
  for (int k = 0; k < 3000; ++k) targets.push_back(0.14 * random_unit(rng));
  std::vector<std::size_t> perm(targets.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = i;
  portable_shuffle(perm.begin(), perm.end(), rng);
  std::vector<Vec3> shuffled;
  for (std::size_t i : perm) shuffled.push_back(targets[i]);
  for (const auto& caster : all_casters(mesh)) {
    const Vec3 origin = 0.361 * random_unit(rng);
    const auto a = run(*caster, origin, targets);
    const auto b = run(*caster, origin, shuffled);
    for (std::size_t i = 0; i < perm.size(); ++i) ASSERT_EQ(b[i], a[perm[i]]) << caster->name();
  }
}

// occluded_scattered traces ray by ray (Embree) or forwards (the others): the same answers as
// occluded() and as the brute force, on batches of scattered targets of every size around the
// packet and sorting thresholds.
TEST(RayCaster, ScatteredBatchesGiveTheSameAnswers) {
  Rng rng(17);
  const TriangleMesh mesh = grid_box(Vec3(0.2, 0.1, 0.15), 3, random_pose(rng, 0.02));
  const auto casters = all_casters(mesh);
  const RayCaster& brute = *casters.back();
  std::size_t hidden_total = 0, total = 0;
  for (const std::size_t n : {1u, 15u, 16u, 17u, 63u, 64u, 65u, 300u, 2000u}) {
    const Vec3 origin = 0.361 * random_unit(rng);
    std::vector<Vec3> targets;
    for (std::size_t k = 0; k < n; ++k) targets.push_back(0.14 * random_unit(rng));
    const auto expected = run(brute, origin, targets);
    for (const auto& caster : casters) {
      std::vector<std::uint8_t> hidden(n, 7);
      caster->occluded_scattered(origin, targets, hidden);
      const auto packed = run(*caster, origin, targets);
      for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(hidden[i], packed[i]) << caster->name() << " batch " << n << " target " << i;
        ASSERT_EQ(hidden[i], expected[i]) << caster->name() << " batch " << n << " target " << i;
      }
    }
    for (const std::uint8_t h : expected) hidden_total += h;
    total += n;
  }
  EXPECT_GT(hidden_total, total / 10);  // both answers occur often
  EXPECT_LT(hidden_total, total - total / 10);
  std::vector<Vec3> two(2, Vec3::Zero());
  std::vector<std::uint8_t> one(1);
  for (const auto& caster : casters) {
    EXPECT_THROW(caster->occluded_scattered(Vec3(1, 0, 0), two, one), Error) << caster->name();
  }
}

TEST(RayCaster, ConcurrentCallsGiveTheSerialAnswers) {
  Rng rng(16);
  const TriangleMesh mesh = grid_box(Vec3(0.2, 0.1, 0.15), 4, random_pose(rng, 0.02));
  const auto caster = make_embree_caster(mesh);
  std::vector<Vec3> targets;
  for (int k = 0; k < 2000; ++k) targets.push_back(0.14 * random_unit(rng));
  std::vector<Vec3> origins;
  for (int v = 0; v < 8; ++v) origins.push_back(0.361 * random_unit(rng));
  std::vector<std::vector<std::uint8_t>> serial, parallel(origins.size());
  for (const Vec3& o : origins) serial.push_back(run(*caster, o, targets));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (std::size_t v = static_cast<std::size_t>(t); v < origins.size(); v += 4) {
        parallel[v] = run(*caster, origins[v], targets);
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(parallel, serial);
}

// --- random scenes -------------------------------------------------------------------------

struct Soup {
  std::vector<Vec3> v0, e1, e2;
};

// Double-precision classification of a segment against the soup (skipping triangle `skip`):
// 'strict' hits need barycentric margin eps and t well inside (0, tfar); 'loose' hits accept
// margin -eps and t up to a few tolerances past tfar. A segment is clean when both agree.
struct Classified {
  bool clean;
  bool hidden;
};
Classified classify(const Soup& soup, const Vec3& origin, const Vec3& target, double tol,
                    std::size_t skip) {
  const Vec3 d = target - origin;
  const double length = d.norm();
  const Vec3 dir = d / length;
  const double tfar = length - tol;
  const double eps_b = 1e-5;
  bool strict = false, loose = false;
  for (std::size_t k = 0; k < soup.v0.size(); ++k) {
    if (k == skip) continue;
    const Vec3 p = dir.cross(soup.e2[k]);
    const double det = soup.e1[k].dot(p);
    if (std::abs(det) < 1e-9 * soup.e1[k].norm() * soup.e2[k].norm()) {
      loose = true;  // nearly parallel: treat as ambiguous unless a strict hit decides
      continue;
    }
    const Vec3 s = origin - soup.v0[k];
    const double u = s.dot(p) / det;
    const Vec3 q = s.cross(soup.e1[k]);
    const double v = dir.dot(q) / det;
    const double t = soup.e2[k].dot(q) / det;
    const double w = 1.0 - u - v;
    const double margin = std::min({u, v, w});
    if (margin > eps_b && t > 3 * tol && t < tfar - 3 * tol) strict = true;
    if (margin > -eps_b && t > -3 * tol && t < tfar + 3 * tol) loose = true;
  }
  return {strict == loose, strict};
}

TEST(RayCaster, EmbreeAgreesWithBruteForceOnRandomSoups) {
  Rng rng(14);
  std::size_t total = 0, agree = 0, clean_total = 0;
  for (int scene = 0; scene < 3; ++scene) {
    TriangleMesh mesh;
    Soup soup;
    const int num_tris = 600;
    for (int k = 0; k < num_tris; ++k) {
      const Vec3 c(0.2 * (uniform01(rng) - 0.5), 0.2 * (uniform01(rng) - 0.5),
                   0.2 * (uniform01(rng) - 0.5));
      for (int j = 0; j < 3; ++j) mesh.vertices.push_back(c + 0.02 * random_unit(rng));
      const auto b = static_cast<std::uint32_t>(3 * k);
      mesh.triangles.push_back({b, b + 1, b + 2});
      soup.v0.push_back(mesh.vertices[b]);
      soup.e1.push_back(mesh.vertices[b + 1] - mesh.vertices[b]);
      soup.e2.push_back(mesh.vertices[b + 2] - mesh.vertices[b]);
    }
    const auto casters = all_casters(mesh);
    const RayCaster& brute = *casters.back();
    const double tol = brute.end_tolerance();
    // Kind A: free segments between random points (origin batches of 200 targets).
    // Kind B: targets on random triangles (the simulation's case), incidence below 85 degrees.
    for (int kind = 0; kind < 2; ++kind) {
      for (int batch = 0; batch < 25; ++batch) {
        const Vec3 origin = kind == 0
                                ? Vec3(0.3 * (uniform01(rng) - 0.5), 0.3 * (uniform01(rng) - 0.5),
                                       0.3 * (uniform01(rng) - 0.5))
                                : Vec3(0.361 * random_unit(rng));
        std::vector<Vec3> targets;
        std::vector<Classified> truth;
        while (targets.size() < 200) {
          if (kind == 0) {
            const Vec3 t(0.3 * (uniform01(rng) - 0.5), 0.3 * (uniform01(rng) - 0.5),
                         0.3 * (uniform01(rng) - 0.5));
            targets.push_back(t);
            truth.push_back(classify(soup, origin, t, tol, soup.v0.size()));
          } else {
            const std::size_t k = uniform_index(rng, soup.v0.size());
            double a = uniform01(rng), b = uniform01(rng);
            if (a + b > 1) a = 1 - a, b = 1 - b;
            const Vec3 t = soup.v0[k] + a * soup.e1[k] + b * soup.e2[k];
            const Vec3 n = soup.e1[k].cross(soup.e2[k]).normalized();
            // Beyond 85 degrees of incidence the own triangle may legitimately occlude in float.
            if (std::abs(n.dot((origin - t).normalized())) < std::cos(85 * kDeg)) continue;
            targets.push_back(t);
            truth.push_back(classify(soup, origin, t, tol, k));
          }
        }
        std::vector<std::vector<std::uint8_t>> results;
        for (const auto& caster : casters) results.push_back(run(*caster, origin, targets));
        for (std::size_t i = 0; i < targets.size(); ++i) {
          ++total;
          agree += results[0][i] == results.back()[i];
          if (!truth[i].clean) continue;
          ++clean_total;
          for (std::size_t k = 0; k < casters.size(); ++k) {
            ASSERT_EQ(results[k][i], truth[i].hidden)
                << strategy_label(k) << " scene " << scene << " kind " << kind << " segment " << i;
          }
        }
      }
    }
  }
  RecordProperty("segments", static_cast<int>(total));
  RecordProperty("agreeing", static_cast<int>(agree));
  RecordProperty("clean", static_cast<int>(clean_total));
  EXPECT_GT(static_cast<double>(agree), 0.999 * static_cast<double>(total));
  EXPECT_GT(static_cast<double>(clean_total), 0.99 * static_cast<double>(total));
}

}  // namespace
}  // namespace sightline
