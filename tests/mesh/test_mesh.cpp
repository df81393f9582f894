// TriangleMesh basics: area, bounds, validate, append, transforms.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "mesh/mesh_oracles.hpp"
#include "sightline/mesh/mesh.hpp"
#include "sightline/mesh/shapes.hpp"

using namespace sightline;
using sightline::testing::edge_report;
using sightline::testing::signed_volume;

namespace {
// Right triangle with legs 3 and 4 in the z = 1 plane, normal +z: area 6.
TriangleMesh right_triangle() {
  TriangleMesh m;
  m.vertices = {Vec3(0, 0, 1), Vec3(3, 0, 1), Vec3(0, 4, 1)};
  m.triangles = {{0, 1, 2}};
  return m;
}
}  // namespace

TEST(Mesh, AreaNormalAndBounds) {
  TriangleMesh m = right_triangle();
  EXPECT_DOUBLE_EQ(m.area(), 6.0);
  EXPECT_LT((m.triangle_normal(0) - Vec3::UnitZ()).norm(), 1e-15);
  const BoundingBox b = m.bounds();
  EXPECT_EQ(b.min, Vec3(0, 0, 1));
  EXPECT_EQ(b.max, Vec3(3, 4, 1));
  EXPECT_TRUE(TriangleMesh{}.bounds().empty());
  EXPECT_EQ(TriangleMesh{}.area(), 0.0);
}

TEST(Mesh, ValidateNamesTheBadTriangleOrVertex) {
  TriangleMesh m = right_triangle();
  EXPECT_EQ(m.validate(), "");
  m.triangles.push_back({0, 2, 7});
  const std::string bad_index = m.validate();
  EXPECT_NE(bad_index.find("triangle 1"), std::string::npos) << bad_index;
  EXPECT_NE(bad_index.find("7"), std::string::npos) << bad_index;
  EXPECT_NE(bad_index.find("3 vertices"), std::string::npos) << bad_index;

  TriangleMesh n = right_triangle();
  n.vertices[2].y() = std::numeric_limits<double>::quiet_NaN();
  const std::string nan = n.validate();
  EXPECT_NE(nan.find("vertex 2"), std::string::npos) << nan;
  n.vertices[2].y() = std::numeric_limits<double>::infinity();
  EXPECT_NE(n.validate().find("vertex 2"), std::string::npos);
}

TEST(Mesh, AppendReindexes) {
  TriangleMesh a = shapes::box(Vec3(1, 1, 1), 1, Vec3(-2, 0, 0));
  const TriangleMesh b = shapes::box(Vec3(1, 2, 3), 2, Vec3(2, 0, 0));
  const std::size_t nv = a.num_vertices(), nt = a.num_triangles();
  a.append(b);
  EXPECT_EQ(a.num_vertices(), nv + b.num_vertices());
  EXPECT_EQ(a.num_triangles(), nt + b.num_triangles());
  EXPECT_EQ(a.validate(), "");
  EXPECT_EQ(edge_report(a).boundary_edges, 0u);
  EXPECT_NEAR(a.area(), 6.0 + 2 * (2 + 6 + 3), 1e-12);
  EXPECT_NEAR(signed_volume(a), 1.0 + 6.0, 1e-12);
  for (std::size_t k = 0; k < b.num_triangles(); ++k) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(a.corner(nt + k, c), b.corner(k, c));
  }
}

TEST(Mesh, TransformScaleOffsetAndPose) {
  TriangleMesh m = shapes::box(Vec3(1, 2, 3), 2);
  TriangleMesh s = m;
  s.transform(2.0, Vec3(1, 0, 0));
  EXPECT_NEAR(s.area(), 4.0 * m.area(), 1e-12);
  EXPECT_NEAR(signed_volume(s), 8.0 * 6.0, 1e-12);
  EXPECT_LT((s.bounds().center() - Vec3(1, 0, 0)).norm(), 1e-12);

  TriangleMesh r = m;
  r.transform(-0.5, Vec3::Zero());  // point reflection: winding flipped to stay outward
  EXPECT_NEAR(signed_volume(r), 6.0 / 8.0, 1e-12);

  const Pose pose(Vec3(0.3, -0.2, 5.0), Quat(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized())));
  TriangleMesh p = m;
  p.transform(pose);
  EXPECT_NEAR(p.area(), m.area(), 1e-12);
  EXPECT_NEAR(signed_volume(p), 6.0, 1e-12);
  for (std::size_t i = 0; i < m.num_vertices(); ++i) {
    EXPECT_LT((p.vertices[i] - (pose.rotation() * m.vertices[i] + pose.position)).norm(), 1e-12);
  }
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    EXPECT_LT((p.triangle_normal(t) - pose.rotation() * m.triangle_normal(t)).norm(), 1e-12);
  }
}
