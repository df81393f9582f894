// Face ids per triangle (TriangleMesh::face_ids): validated, appended, and carried by clean_mesh
// through merged vertices and dropped degenerate and duplicate triangles. Oracle: a hand-built
// mesh whose surviving triangles are known.
#include <gtest/gtest.h>

#include "sightline/core/error.hpp"
#include "sightline/mesh/mesh_io.hpp"

namespace sightline {
namespace {

TEST(FaceIds, CleaningKeepsTheFaceOfEveryTriangleItKeeps) {
  TriangleMesh m;
  m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0),
                Vec3(1, 0, 0)};  // vertex 4 coincides with 1
  m.triangles = {{0, 1, 2},      // face 10, kept
                 {0, 0, 2},      // face 11, degenerate (repeated index)
                 {1, 3, 2},      // face 12, kept
                 {2, 4, 0},      // face 13, duplicate of the first after merging 4 -> 1
                 {4, 3, 2}};     // face 14, duplicate of the third
  m.face_ids = {10, 11, 12, 13, 14};
  MeshStatistics st;
  const TriangleMesh c = clean_mesh(m, true, st);
  EXPECT_EQ(st.degenerate_dropped, 1U);
  EXPECT_EQ(st.duplicates_dropped, 2U);
  ASSERT_EQ(c.num_triangles(), 2U);
  EXPECT_EQ(c.face_ids, (std::vector<std::uint32_t>{10, 12}));
  EXPECT_EQ(c.face_of(1), 12U);
  EXPECT_TRUE(c.validate().empty());

  TriangleMesh plain = clean_mesh(m, false, st);
  plain.face_ids.clear();
  EXPECT_EQ(plain.face_of(0), kNoFace);
}

TEST(FaceIds, ValidateAndAppend) {
  TriangleMesh m;
  m.vertices = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  m.triangles = {{0, 1, 2}};
  m.face_ids = {3, 4};
  EXPECT_NE(m.validate().find("2 face ids for 1 triangles"), std::string::npos) << m.validate();
  MeshStatistics st;
  EXPECT_THROW((void)clean_mesh(m, false, st), Error);
  m.face_ids = {3};
  TriangleMesh other;
  other.vertices = m.vertices;
  other.triangles = {{0, 2, 1}};
  TriangleMesh a = m;
  a.append(other);  // the other has no faces
  EXPECT_EQ(a.face_ids, (std::vector<std::uint32_t>{3, kNoFace}));
  TriangleMesh b = other;
  b.append(m);
  EXPECT_EQ(b.face_ids, (std::vector<std::uint32_t>{kNoFace, 3}));
  TriangleMesh c = other;
  c.append(other);
  EXPECT_TRUE(c.face_ids.empty());
}

}  // namespace
}  // namespace sightline
