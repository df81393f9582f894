// Surface point sampling (SPEC 3): the minimum spacing by brute force, uniform density against
// region areas, normals against the source triangles, determinism, stop rule and option checks.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <string>

#include "sightline/core/error.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/sampling/surface_points.hpp"

using namespace sightline;

namespace {

SamplingResult sample(const TriangleMesh& m, double delta, std::uint64_t seed = 1, int threads = 1,
                      double oversampling = 10, std::size_t batch_samples = 0) {
  SamplingOptions o;
  o.delta_max = delta;
  o.seed = seed;
  o.threads = threads;
  o.oversampling = oversampling;
  o.batch_samples = batch_samples;
  return sample_surface(m, o);
}

// The definition of the Poisson pass, by brute force: the Monte Carlo stream in its order, each
// sample kept iff no kept sample is closer than delta (O(samples x kept) distance tests), up to
// `stop_at` points; *visited = the samples read.
SurfacePoints greedy_by_brute_force(const TriangleMesh& m, double delta, std::uint64_t seed,
                                    double oversampling, std::size_t stop_at = SIZE_MAX,
                                    std::size_t* visited = nullptr) {
  const auto n = static_cast<std::size_t>(std::ceil(oversampling * m.area() / (delta * delta)));
  const SurfacePoints stream = sample_monte_carlo(m, n, seed, 1);
  SurfacePoints kept;
  if (visited != nullptr) *visited = stream.size();
  for (std::size_t i = 0; i < stream.size() && kept.size() < stop_at; ++i) {
    if (visited != nullptr) *visited = i + 1;
    bool free = true;
    for (const Vec3& q : kept.positions) {
      if ((q - stream.positions[i]).squaredNorm() < delta * delta) {
        free = false;
        break;
      }
    }
    if (!free) continue;
    kept.positions.push_back(stream.positions[i]);
    kept.normals.push_back(stream.normals[i]);
    kept.triangles.push_back(stream.triangles[i]);
  }
  return kept;
}

// O(n^2) check of the Poisson-disk property with the same predicate (d^2 < delta^2 rejects).
void expect_min_spacing(const SurfacePoints& p, double delta) {
  const double d2 = delta * delta;
  std::size_t violations = 0;
  double closest = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      const double s = (p.positions[i] - p.positions[j]).squaredNorm();
      closest = std::min(closest, s);
      if (s < d2) ++violations;
    }
  }
  EXPECT_EQ(violations, 0u) << "closest pair at " << std::sqrt(closest);
}

// Each point lies in its source triangle and carries that triangle's unit normal.
void expect_on_source_triangles(const TriangleMesh& m, const SurfacePoints& p) {
  ASSERT_EQ(p.normals.size(), p.size());
  ASSERT_EQ(p.triangles.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::size_t t = p.triangles[i];
    ASSERT_LT(t, m.num_triangles());
    ASSERT_NEAR(p.normals[i].norm(), 1.0, 1e-12);
    ASSERT_EQ(p.normals[i], m.triangle_normal(t));
    // Barycentric coordinates of the point: all in [0, 1] and the plane offset ~0.
    const Vec3 a = m.corner(t, 0), e1 = m.corner(t, 1) - a, e2 = m.corner(t, 2) - a;
    const Vec3 q = p.positions[i] - a;
    const Vec3 n = e1.cross(e2);
    const double b1 = q.cross(e2).dot(n) / n.squaredNorm();
    const double b2 = e1.cross(q).dot(n) / n.squaredNorm();
    const double tol = 1e-9;
    ASSERT_GE(b1, -tol);
    ASSERT_GE(b2, -tol);
    ASSERT_LE(b1 + b2, 1.0 + tol);
    ASSERT_LT(std::abs(q.dot(n.normalized())), 1e-12);
  }
}

// Counts per region (region of a point = region of its source triangle) against the area share.
template <typename RegionOf>
void expect_density(const TriangleMesh& m, const SurfacePoints& p, int regions, RegionOf region_of,
                    double tolerance) {
  std::vector<double> area(regions, 0.0);
  std::vector<std::size_t> count(regions, 0);
  for (std::size_t t = 0; t < m.num_triangles(); ++t) area[region_of(t)] += m.triangle_area(t);
  for (std::size_t i = 0; i < p.size(); ++i) ++count[region_of(p.triangles[i])];
  const double total_area = m.area();
  for (int r = 0; r < regions; ++r) {
    const double expected = static_cast<double>(p.size()) * area[r] / total_area;
    ASSERT_GT(expected, 500.0);  // keeps the statistical tolerance meaningful
    EXPECT_NEAR(static_cast<double>(count[r]), expected, tolerance * expected)
        << "region " << r << " area " << area[r];
  }
}

Vec3 centroid(const TriangleMesh& m, std::size_t t) {
  return (m.corner(t, 0) + m.corner(t, 1) + m.corner(t, 2)) / 3.0;
}

}  // namespace

TEST(Sampling, NoTwoPointsCloserThanDeltaOnSphereAndBox) {
  const double delta = 1e-3;
  const TriangleMesh s = shapes::sphere(0.02, 4);
  const SamplingResult rs = sample(s, delta);
  EXPECT_GT(rs.points.size(), 2000u);
  expect_min_spacing(rs.points, delta);
  expect_on_source_triangles(s, rs.points);
  for (std::size_t i = 0; i < rs.points.size(); ++i) {
    EXPECT_GT(rs.points.normals[i].dot(rs.points.positions[i]), 0.0);  // outward
  }
  // Box edges: neighbours across faces must be excluded too.
  const TriangleMesh b = shapes::box(Vec3(0.03, 0.03, 0.02), 2);
  const SamplingResult rb = sample(b, delta, 7);
  EXPECT_GT(rb.points.size(), 2000u);
  expect_min_spacing(rb.points, delta);
  expect_on_source_triangles(b, rb.points);
}

// Stage 1 alone, where counts are binomial: a region of area share p among N i.i.d. points has
// mean N p and sd sqrt(N p (1 - p)); 5 sd is a false-alarm rate below 1e-6 per region, while a
// sampler without the sqrt warp or with per-triangle (not per-area) choice is off by > 20 sd.
TEST(MonteCarlo, AreaWeightedAndUniformWithinTriangles) {
  const double L = 0.06;
  TriangleMesh m;
  m.vertices = {Vec3(0, 0, 0), Vec3(L, 0, 0), Vec3(L, L, 0), Vec3(0, L, 0),
                Vec3(0.3 * L, 0.7 * L, 0)};
  m.triangles = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};  // shares 0.35 0.35 0.15 0.15
  const std::size_t n = 400'000;
  const SurfacePoints p = sample_monte_carlo(m, n, 9, 2);
  ASSERT_EQ(p.size(), n);
  expect_on_source_triangles(m, p);
  auto expect_binomial = [&](std::size_t count, double share, const std::string& what) {
    const double mean = n * share;
    const double sd = std::sqrt(n * share * (1.0 - share));
    EXPECT_NEAR(static_cast<double>(count), mean, 5.0 * sd) << what;
  };
  std::array<std::size_t, 4> per_triangle{};
  std::array<Vec3, 4> mean_position{};
  mean_position.fill(Vec3::Zero());
  std::array<std::size_t, 36> per_cell{};  // 6 x 6 cells of equal area
  for (std::size_t i = 0; i < n; ++i) {
    ++per_triangle[p.triangles[i]];
    mean_position[p.triangles[i]] += p.positions[i];
    const int cx = std::min(5, static_cast<int>(p.positions[i].x() / (L / 6)));
    const int cy = std::min(5, static_cast<int>(p.positions[i].y() / (L / 6)));
    ++per_cell[6 * cy + cx];
  }
  for (int t = 0; t < 4; ++t) {
    expect_binomial(per_triangle[t], m.triangle_area(t) / (L * L), "triangle " + std::to_string(t));
    // Mean of uniform points in a triangle = its centroid; the sd of each coordinate's mean is
    // below L / sqrt(12 k) for k points (coordinates span at most L).
    const double k = static_cast<double>(per_triangle[t]);
    EXPECT_LT((mean_position[t] / k - centroid(m, t)).norm(), 5.0 * L / std::sqrt(12.0 * k)) << t;
  }
  for (int c = 0; c < 36; ++c) expect_binomial(per_cell[c], 1.0 / 36, "cell " + std::to_string(c));

  // Deterministic for any thread count, and seed-dependent.
  const SurfacePoints q = sample_monte_carlo(m, n, 9, 1);
  EXPECT_EQ(p.positions, q.positions);
  EXPECT_EQ(p.triangles, q.triangles);
  EXPECT_NE(sample_monte_carlo(m, 100, 10, 1).positions,
            sample_monte_carlo(m, 100, 9, 1).positions);
  EXPECT_THROW((void)sample_monte_carlo(TriangleMesh{}, 10, 1), Error);
}

// Poisson-disk result. Tolerances: a region expecting N points would have a binomial standard
// deviation of about sqrt(N) if points were independent; Poisson-disk counts fluctuate less than
// that. Regions here expect >= 900 points (sphere, plate) or ~900 (cube faces), i.e. sd <= 3.3 %;
// the tolerances are
// >= 3 sd while a non-uniform sampler (no sqrt in the barycentric warp, or triangles chosen
// uniformly instead of by area) shifts counts by far more (>= 30 % on the plate's fan triangles).
TEST(Sampling, DensityIsUniformOverSphereRegions) {
  const double r = 0.04;
  const TriangleMesh m = shapes::sphere(r, 4);
  const SamplingResult res = sample(m, 1e-3, 3);
  expect_on_source_triangles(m, res.points);
  // Octants by the sign of the triangle centroid's coordinates.
  expect_density(
      m, res.points, 8,
      [&](std::size_t t) {
        const Vec3 c = centroid(m, t);
        return (c.x() > 0 ? 1 : 0) + (c.y() > 0 ? 2 : 0) + (c.z() > 0 ? 4 : 0);
      },
      0.10);
  // Polar caps |z| > r / 2 (each 1/4 of the sphere) and the band between them (1/2).
  expect_density(
      m, res.points, 3,
      [&](std::size_t t) {
        const double z = centroid(m, t).z();
        return z > 0.5 * r ? 0 : (z < -0.5 * r ? 1 : 2);
      },
      0.10);
}

TEST(Sampling, DensityIsUniformOverEachCubeFace) {
  const TriangleMesh m = shapes::box(Vec3(0.04, 0.04, 0.04), 1);
  const SamplingResult res = sample(m, 1e-3, 5);
  expect_on_source_triangles(m, res.points);
  expect_density(
      m, res.points, 6,
      [&](std::size_t t) {
        const Vec3 n = m.triangle_normal(t);
        int axis = 0;
        n.cwiseAbs().maxCoeff(&axis);
        return 2 * axis + (n[axis] > 0 ? 1 : 0);
      },
      0.15);
}

TEST(Sampling, DensityIsUniformOverUnequalLargeTriangles) {
  // A 60 mm square plate as a fan of 4 unequal triangles around an off-centre point: tests the
  // area weighting (triangle shares 0.15 .. 0.35) and the in-triangle uniformity (3 x 3 cells).
  const double L = 0.06;
  TriangleMesh m;
  m.vertices = {Vec3(0, 0, 0), Vec3(L, 0, 0), Vec3(L, L, 0), Vec3(0, L, 0),
                Vec3(0.3 * L, 0.7 * L, 0)};
  m.triangles = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}};
  const SamplingResult res = sample(m, 0.5e-3, 11);
  expect_on_source_triangles(m, res.points);
  expect_density(
      m, res.points, 4, [](std::size_t t) { return static_cast<int>(t); }, 0.10);
  // 3 x 3 cells of the square: count by position (cells have equal area L^2 / 9).
  std::array<std::size_t, 9> count{};
  for (const Vec3& p : res.points.positions) {
    const int i = std::min(2, static_cast<int>(p.x() / (L / 3)));
    const int j = std::min(2, static_cast<int>(p.y() / (L / 3)));
    ++count[3 * j + i];
  }
  const double expected = static_cast<double>(res.points.size()) / 9.0;
  ASSERT_GT(expected, 800.0);
  for (int c = 0; c < 9; ++c) EXPECT_NEAR(count[c], expected, 0.12 * expected) << "cell " << c;
}

TEST(Sampling, AcceptedFractionIsWithinTheRandomSequentialAdsorptionLimit) {
  // Sequential acceptance of disks of diameter delta jams at coverage 0.5472 (Hinrichsen, Feder &
  // Jossang 1986), i.e. 0.5472 * 4 / pi = 0.697 points per delta^2: the target area / delta^2 is
  // out of reach on an extended surface and the pass ends with the samples exhausted. At 10x
  // oversampling (7.9 attempts per disk area) the fraction is already well above half.
  const TriangleMesh m = shapes::sphere(0.04, 4);
  const SamplingResult res = sample(m, 1e-3);
  const double fraction = static_cast<double>(res.points.size()) / res.target_count;
  EXPECT_GT(fraction, 0.5);
  EXPECT_LT(fraction, 0.697);
  EXPECT_EQ(res.stop, SamplingStop::kSamplesExhausted);
  EXPECT_NEAR(static_cast<double>(res.target_count), m.area() / 1e-6, 1.0);
  EXPECT_NEAR(static_cast<double>(res.monte_carlo_samples), 10 * m.area() / 1e-6, 1.0);
  EXPECT_GE(res.seconds, 0.0);
}

TEST(Sampling, StopsAtTheTargetOnAThinRod) {
  // A 100 delta x 0.05 delta x 0.05 delta rod: area ~20 delta^2, so the target is ~21 points while
  // points along its length can reach ~75 (the 1-D parking constant 0.7476 per delta).
  const double delta = 1e-3;
  const TriangleMesh m = shapes::box(Vec3(100 * delta, 0.05 * delta, 0.05 * delta), 1);
  const SamplingResult res = sample(m, delta, 1, 2, 50);
  EXPECT_EQ(res.stop, SamplingStop::kTargetReached);
  EXPECT_EQ(res.points.size(), res.target_count);
  EXPECT_NEAR(static_cast<double>(res.target_count), m.area() / (delta * delta), 1.0);
  EXPECT_LT(res.monte_carlo_samples, static_cast<std::size_t>(std::ceil(50 * m.area() / 1e-6)));
  expect_min_spacing(res.points, delta);
}

TEST(Sampling, SameSeedSameResultForAnyThreadCount) {
  // Large enough for several Monte Carlo chunks and batches.
  const TriangleMesh m = shapes::sphere(0.05, 3);
  const SamplingResult a = sample(m, 1e-3, 42, 1);
  const SamplingResult b = sample(m, 1e-3, 42, 2);
  const SamplingResult c = sample(m, 1e-3, 42, 0);
  ASSERT_GT(a.monte_carlo_samples, 64u * 4096u);
  ASSERT_EQ(a.points.size(), b.points.size());
  ASSERT_EQ(a.points.size(), c.points.size());
  EXPECT_EQ(a.points.positions, b.points.positions);
  EXPECT_EQ(a.points.normals, b.points.normals);
  EXPECT_EQ(a.points.triangles, b.points.triangles);
  EXPECT_EQ(a.points.positions, c.points.positions);

  const SamplingResult d = sample(m, 1e-3, 43, 2);
  std::size_t same = 0;
  for (std::size_t i = 0; i < std::min(a.points.size(), d.points.size()); ++i) {
    if (a.points.positions[i] == d.points.positions[i]) ++same;
  }
  EXPECT_EQ(same, 0u);
}

TEST(Sampling, DegenerateTrianglesAreNeverChosen) {
  TriangleMesh m = shapes::plane(0.03, 2);
  const auto nv = static_cast<std::uint32_t>(m.num_vertices());
  m.vertices.push_back(Vec3(0, 0, 0));
  m.vertices.push_back(Vec3(0.01, 0, 0));
  m.vertices.push_back(Vec3(0.02, 0, 0));  // collinear
  // Zero-area triangles first, in the middle and last.
  m.triangles.insert(m.triangles.begin(), {nv, nv + 1, nv + 2});
  m.triangles.insert(m.triangles.begin() + 4, {nv, nv, nv + 1});
  m.triangles.push_back({nv + 2, nv + 1, nv});
  const SamplingResult res = sample(m, 1e-3);
  EXPECT_GT(res.points.size(), 300u);
  for (std::uint32_t t : res.points.triangles) {
    ASSERT_GT(m.triangle_area(t), 0.0) << t;
  }
  for (std::uint32_t t : sample_monte_carlo(m, 100'000, 3).triangles) {
    ASSERT_GT(m.triangle_area(t), 0.0) << t;
  }
}

TEST(Sampling, InvalidOptionsAndMeshesAreRejected) {
  SamplingOptions o;
  EXPECT_EQ(o.validate(), "");
  for (double d : {0.0, -1e-3, std::nan(""), std::numeric_limits<double>::infinity()}) {
    o = SamplingOptions{};
    o.delta_max = d;
    EXPECT_NE(o.validate().find("delta_max"), std::string::npos);
  }
  for (double s : {0.5, std::nan("")}) {
    o = SamplingOptions{};
    o.oversampling = s;
    EXPECT_NE(o.validate().find("oversampling"), std::string::npos);
  }
  o = SamplingOptions{};
  o.threads = -1;
  EXPECT_NE(o.validate(), "");

  const TriangleMesh m = shapes::box(Vec3(0.1, 0.1, 0.1));  // area 0.06 m^2
  o = SamplingOptions{};
  o.delta_max = 0.0;
  EXPECT_THROW(sample_surface(m, o), Error);

  o = SamplingOptions{};
  o.delta_max = 1e-4;  // 6e6 points
  o.max_points = 1'000'000;
  try {
    (void)sample_surface(m, o);
    ADD_FAILURE() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("6000000 points"), std::string::npos) << e.what();
  }

  TriangleMesh bad = m;
  bad.vertices[0].x() = std::nan("");
  EXPECT_THROW(sample_surface(bad, SamplingOptions{}), Error);
  EXPECT_THROW(sample_surface(TriangleMesh{}, SamplingOptions{}), Error);
}

// The batched, partly parallel pass gives exactly the sequential greedy pass over the Monte Carlo
// stream, whatever the batch size (one chunk .. all samples in one batch) and thread count. A
// sampler that tested a batch only against earlier batches, or the survivors in Morton instead of
// sample order, keeps other points (and violates the spacing within a batch).
TEST(Sampling, EqualsTheSequentialGreedyPassForAnyBatchAndThreadCount) {
  const double delta = 1e-3;
  struct Case {
    const char* name;
    TriangleMesh mesh;
  };
  const std::array<Case, 2> cases = {Case{"sphere", shapes::sphere(0.012, 3)},
                                     Case{"box", shapes::box(Vec3(0.02, 0.015, 0.004), 1)}};
  for (const Case& c : cases) {
    const SurfacePoints expected = greedy_by_brute_force(c.mesh, delta, 5, 10);
    ASSERT_GT(expected.size(), 500u) << c.name;  // >= 8800 samples: 3 batches at the smallest
    for (const std::size_t batch : {std::size_t{4096}, std::size_t{12288}, std::size_t{0}}) {
      for (const int threads : {1, 2, 4}) {
        const SamplingResult r = sample(c.mesh, delta, 5, threads, 10, batch);
        ASSERT_EQ(r.points.size(), expected.size()) << c.name << " batch " << batch;
        EXPECT_EQ(r.points.positions, expected.positions) << c.name << " batch " << batch;
        EXPECT_EQ(r.points.normals, expected.normals) << c.name;
        EXPECT_EQ(r.points.triangles, expected.triangles) << c.name;
        EXPECT_EQ(r.stop, SamplingStop::kSamplesExhausted);
      }
    }
  }
}

// Every sample in one batch (the grid of earlier batches empty, so all survive step 2) at 40x
// oversampling: each survivor has about 60 earlier ones within delta, so the batch's own pass
// decides everything, across the sort regions' boundaries.
TEST(Sampling, EqualsTheSequentialGreedyPassWithManyNeighboursInOneBatch) {
  const double delta = 1e-3;
  const TriangleMesh m = shapes::box(Vec3(0.012, 0.01, 0.003), 1);
  const SurfacePoints expected = greedy_by_brute_force(m, delta, 7, 40);
  ASSERT_GT(expected.size(), 200u);
  for (const int threads : {1, 2, 4}) {
    const SamplingResult r = sample(m, delta, 7, threads, 40, std::size_t{1} << 30);
    ASSERT_EQ(r.points.size(), expected.size()) << threads;
    EXPECT_EQ(r.points.positions, expected.positions) << threads;
    EXPECT_EQ(r.points.triangles, expected.triangles) << threads;
    EXPECT_EQ(r.stop, SamplingStop::kSamplesExhausted);
  }
}

// Thin rods (3 m and 20 m at delta 1 mm: boxes past 1024 cells, so the sort's cells are coarser)
// reach the target after about 1.1 x target samples: the pass stops inside a batch (the first,
// or the second at one chunk per batch), and the points and the samples visited must be the
// sequential pass's up to that sample.
TEST(Sampling, EqualsTheSequentialGreedyPassWhenTheTargetStopsItMidBatch) {
  const double delta = 1e-3;
  for (const double length : {3.0, 20.0}) {
    const TriangleMesh m = shapes::box(Vec3(length, 0.05 * delta, 0.05 * delta), 1);
    const SamplingResult first = sample(m, delta, 3, 1, 20);
    ASSERT_EQ(first.stop, SamplingStop::kTargetReached) << length;
    std::size_t visited = 0;
    const SurfacePoints expected =
        greedy_by_brute_force(m, delta, 3, 20, first.target_count, &visited);
    ASSERT_EQ(expected.size(), first.target_count) << length;
    if (length > 10.0) {
      ASSERT_GT(visited, 4096u);  // the second chunk
    }
    for (const std::size_t batch : {std::size_t{4096}, std::size_t{0}}) {
      for (const int threads : {1, 2, 4}) {
        const SamplingResult r = sample(m, delta, 3, threads, 20, batch);
        EXPECT_EQ(r.stop, SamplingStop::kTargetReached);
        ASSERT_EQ(r.points.size(), expected.size()) << length << " batch " << batch;
        EXPECT_EQ(r.points.positions, expected.positions) << length << " batch " << batch;
        EXPECT_EQ(r.points.triangles, expected.triangles) << length;
        EXPECT_EQ(r.monte_carlo_samples, visited) << length << " batch " << batch;
      }
    }
  }
}

TEST(Sampling, SameSeedSameResultAtOneTwoAndFourThreads) {
  const TriangleMesh m = shapes::sphere(0.05, 3);  // ~31000 samples: several batches
  const SamplingResult a = sample(m, 1e-3, 11, 1, 10, 8192);
  ASSERT_GT(a.monte_carlo_samples, 3u * 8192u);
  for (const int threads : {2, 4}) {
    const SamplingResult b = sample(m, 1e-3, 11, threads, 10, 8192);
    EXPECT_EQ(a.points.positions, b.points.positions) << threads;
    EXPECT_EQ(a.points.triangles, b.points.triangles) << threads;
    EXPECT_EQ(a.monte_carlo_samples, b.monte_carlo_samples);
  }
}

TEST(Sampling, SpacingHoldsAcrossBatchesOnAThinPlate) {
  // A 40 x 40 mm plate 0.4 mm thick at delta 1 mm: points on the two faces face each other at
  // 0.4 delta, so a batch that missed a neighbour of an earlier batch or of its own would put
  // pairs closer than delta. Small batches make most conflicts cross a batch boundary.
  const double delta = 1e-3;
  const TriangleMesh m = shapes::box(Vec3(0.04, 0.04, 0.4 * delta), 2);
  for (const std::size_t batch : {std::size_t{4096}, std::size_t{0}}) {
    const SamplingResult r = sample(m, delta, 3, 2, 10, batch);
    EXPECT_GT(r.points.size(), 900u);  // the two faces act as one sheet of 1600 delta^2
    expect_min_spacing(r.points, delta);
    expect_on_source_triangles(m, r.points);
  }
}

TEST(Sampling, EverySampleIsCoveredAndTheCountIsWithinTheoryOnAPlane) {
  // Maximality, the coverage oracle: every Monte Carlo sample is kept or within delta of a kept
  // point (brute force over the whole stream). Then disks of radius delta around the kept points
  // cover the plane up to regions no sample fell in, so count >= area / (pi delta^2) = 0.318 per
  // delta^2 (less that uncovered fraction), while random sequential adsorption cannot pass its
  // jamming limit 0.697 per delta^2 (Hinrichsen, Feder & Jossang 1986). A pass that dropped
  // survivors of a batch breaks the first; one that missed conflicts across batches the second.
  const double delta = 1e-3;
  const TriangleMesh m = shapes::plane(60 * delta, 4);
  const SamplingResult r = sample(m, delta, 9, 2, 10, 4096);
  const SurfacePoints stream = sample_monte_carlo(m, r.monte_carlo_samples, 9, 1);
  std::size_t uncovered = 0;
  for (const Vec3& s : stream.positions) {
    bool covered = false;
    for (const Vec3& q : r.points.positions) {
      if ((q - s).squaredNorm() < delta * delta) {
        covered = true;
        break;
      }
    }
    if (!covered) ++uncovered;
  }
  EXPECT_EQ(uncovered, 0u);
  const double per_delta2 = static_cast<double>(r.points.size()) / (m.area() / (delta * delta));
  EXPECT_GT(per_delta2, 1.0 / std::numbers::pi);
  EXPECT_LT(per_delta2, 0.697);
}
