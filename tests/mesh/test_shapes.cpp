// Generated shapes against analytic areas and volumes; closedness by an edge map.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mesh/mesh_oracles.hpp"
#include "sightline/core/error.hpp"
#include "sightline/mesh/shapes.hpp"

using namespace sightline;
using sightline::testing::edge_report;
using sightline::testing::signed_volume;

namespace {
constexpr double kPi = std::numbers::pi;

void expect_closed_outward(const TriangleMesh& m) {
  EXPECT_EQ(m.validate(), "");
  const auto e = edge_report(m);
  EXPECT_EQ(e.boundary_edges, 0u);
  EXPECT_EQ(e.duplicated_edges, 0u);
  EXPECT_GT(signed_volume(m), 0.0);
  for (std::size_t t = 0; t < m.num_triangles(); ++t) ASSERT_GT(m.triangle_area(t), 0.0) << t;
}

// Regular s-gon of circumradius r: area s/2 r^2 sin(2 pi / s); side 2 r sin(pi / s).
double polygon_area(double r, int s) {
  return 0.5 * s * r * r * std::sin(2.0 * kPi / s);
}
double polygon_perimeter(double r, int s) {
  return 2.0 * s * r * std::sin(kPi / s);
}
}  // namespace

TEST(Shapes, SphereIsClosedOutwardAndConvergesWithinTheInscribedBound) {
  const double r = 0.05;
  const Vec3 c(0.1, -0.2, 0.3);
  double previous_error = 1.0;
  for (int s = 0; s <= 5; ++s) {
    TriangleMesh m = shapes::sphere(r, s, c);
    ASSERT_EQ(m.num_triangles(), 20u * (1u << (2 * s)));
    expect_closed_outward(m);
    double min_d = r;  // smallest distance from the centre to a face plane
    for (std::size_t t = 0; t < m.num_triangles(); ++t) {
      min_d = std::min(min_d, m.triangle_normal(t).dot(m.corner(t, 0) - c));
    }
    for (const Vec3& v : m.vertices) ASSERT_NEAR((v - c).norm(), r, 1e-15);
    // Inscribed convex polyhedron: area < 4 pi r^2. Central projection of a face at distance d
    // onto the sphere magnifies area by at most (r / d)^2, so area >= 4 pi r^2 (d_min / r)^2.
    const double sphere_area = 4.0 * kPi * r * r;
    const double a = m.area();
    EXPECT_LT(a, sphere_area);
    EXPECT_GE(a, sphere_area * (min_d / r) * (min_d / r));
    const double error = 1.0 - a / sphere_area;
    EXPECT_LT(error, previous_error);
    previous_error = error;
    // Volume (translation-invariant for a closed surface) below the ball's.
    EXPECT_LT(signed_volume(m), 4.0 / 3.0 * kPi * r * r * r);
  }
  EXPECT_LT(previous_error, 2e-3);  // 5 subdivisions: ~0.1 % short of 4 pi r^2
}

TEST(Shapes, BoxAreaAndVolumeExact) {
  const Vec3 size(0.2, 0.1, 0.05);
  for (int n : {1, 3}) {
    TriangleMesh m = shapes::box(size, n, Vec3(1, 2, 3));
    EXPECT_EQ(m.num_triangles(), 12u * n * n);
    EXPECT_EQ(m.num_vertices(), static_cast<std::size_t>(6 * n * n + 2));  // Euler, genus 0
    expect_closed_outward(m);
    EXPECT_NEAR(m.area(), 2 * (0.2 * 0.1 + 0.1 * 0.05 + 0.2 * 0.05), 1e-15);
    EXPECT_NEAR(signed_volume(m), 0.2 * 0.1 * 0.05, 1e-15);
    const BoundingBox b = m.bounds();
    EXPECT_LT((b.center() - Vec3(1, 2, 3)).norm(), 1e-14);
    EXPECT_LT((b.size() - size).norm(), 1e-14);
    // Each triangle's normal is an axis and points away from the centre.
    for (std::size_t t = 0; t < m.num_triangles(); ++t) {
      const Vec3 nrm = m.triangle_normal(t);
      EXPECT_NEAR(nrm.cwiseAbs().maxCoeff(), 1.0, 1e-12);
      EXPECT_GT(nrm.dot(m.corner(t, 0) - Vec3(1, 2, 3)), 0.0);
    }
  }
}

TEST(Shapes, PlaneIsOneSidedWithOpenBoundary) {
  TriangleMesh m = shapes::plane(0.3, 4, 0.01);
  EXPECT_EQ(m.validate(), "");
  EXPECT_EQ(m.num_triangles(), 32u);
  EXPECT_NEAR(m.area(), 0.09, 1e-15);
  EXPECT_EQ(edge_report(m).boundary_edges, 16u);  // 4 sides x 4 segments
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    EXPECT_LT((m.triangle_normal(t) - Vec3::UnitZ()).norm(), 1e-12);
    EXPECT_DOUBLE_EQ(m.corner(t, 0).z(), 0.01);
  }
}

TEST(Shapes, CupIsWatertightWithFacetedAreaAndVolume) {
  const double R = 0.04, H = 0.1, w = 0.005;
  for (int s : {3, 7, 48}) {
    TriangleMesh m = shapes::cup(R, H, w, s);
    expect_closed_outward(m);
    const double r = R - w;
    // Outer bottom + outer wall + rim annulus + inner wall + inner floor.
    const double area = polygon_area(R, s) + polygon_perimeter(R, s) * H +
                        (polygon_area(R, s) - polygon_area(r, s)) +
                        polygon_perimeter(r, s) * (H - w) + polygon_area(r, s);
    EXPECT_NEAR(m.area(), area, 1e-14);
    EXPECT_NEAR(signed_volume(m), polygon_area(R, s) * H - polygon_area(r, s) * (H - w), 1e-15);
    const BoundingBox b = m.bounds();
    EXPECT_DOUBLE_EQ(b.min.z(), 0.0);
    EXPECT_DOUBLE_EQ(b.max.z(), H);
  }
  // The inner floor faces up (into the cup) and sits at z = wall.
  TriangleMesh m = shapes::cup(R, H, w, 16);
  std::size_t floor_up = 0;
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    const bool at_floor = std::abs(m.corner(t, 0).z() - w) < 1e-12 &&
                          std::abs(m.corner(t, 1).z() - w) < 1e-12 &&
                          std::abs(m.corner(t, 2).z() - w) < 1e-12;
    if (at_floor) {
      EXPECT_GT(m.triangle_normal(t).z(), 0.999);
      ++floor_up;
    }
  }
  EXPECT_EQ(floor_up, 16u);
}

TEST(Shapes, BoxWithCavityIsWatertightWithAnalyticAreaAndVolume) {
  const Vec3 size(0.1, 0.08, 0.06);
  const double c = 0.03, d = 0.05;
  TriangleMesh m = shapes::box_with_cavity(size, c, d);
  expect_closed_outward(m);
  const double box_area = 2 * (size.x() * size.y() + size.y() * size.z() + size.x() * size.z());
  EXPECT_NEAR(m.area(), box_area + 4 * c * d, 1e-15);  // hole c^2 removed, floor c^2 added
  EXPECT_NEAR(signed_volume(m), size.prod() - c * c * d, 1e-16);
  // The cavity floor faces +z at z = size.z / 2 - d.
  bool found_floor = false;
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    if (std::abs(m.corner(t, 0).z() - (0.03 - d)) < 1e-12 &&
        std::abs(m.triangle_normal(t).z()) > 0.999) {
      EXPECT_GT(m.triangle_normal(t).z(), 0.0);
      found_floor = true;
    }
  }
  EXPECT_TRUE(found_floor);
}

TEST(Shapes, InvalidParametersThrow) {
  EXPECT_THROW(shapes::sphere(-1.0), Error);
  EXPECT_THROW(shapes::sphere(1.0, -1), Error);
  EXPECT_THROW(shapes::box(Vec3(1, 0, 1)), Error);
  EXPECT_THROW(shapes::box(Vec3(1, 1, 1), 0), Error);
  EXPECT_THROW(shapes::plane(std::nan("")), Error);
  EXPECT_THROW(shapes::cup(0.01, 0.1, 0.02), Error);  // wall thicker than the radius
  EXPECT_THROW(shapes::cup(0.05, 0.1, 0.01, 2), Error);
  EXPECT_THROW(shapes::box_with_cavity(Vec3(0.1, 0.1, 0.1), 0.1, 0.05), Error);
  EXPECT_THROW(shapes::box_with_cavity(Vec3(0.1, 0.1, 0.1), 0.05, 0.1), Error);
}

TEST(Shapes, NamedExamplesAreTheDocumentedPartsAndUnknownNamesAreNone) {
  // Every name listed in kExampleNames gives a closed outward part; the two cavity boxes have
  // their documented cavities (volume = box - cavity, exactly).
  for (const char* name : {"cup", "sphere", "cavity-box", "deep-hole"}) {
    SCOPED_TRACE(name);
    EXPECT_NE(sightline::shapes::kExampleNames.find(name), std::string_view::npos);
    const auto m = sightline::shapes::example(name);
    ASSERT_TRUE(m.has_value());
    expect_closed_outward(*m);
  }
  EXPECT_NEAR(signed_volume(*sightline::shapes::example("cavity-box")),
              0.16 * 0.12 * 0.1 - 0.05 * 0.05 * 0.07, 1e-15);
  EXPECT_NEAR(signed_volume(*sightline::shapes::example("deep-hole")),
              0.16 * 0.12 * 0.1 - 0.02 * 0.02 * 0.09, 1e-15);
  EXPECT_FALSE(sightline::shapes::example("Cup").has_value());
  EXPECT_FALSE(sightline::shapes::example("").has_value());
}
