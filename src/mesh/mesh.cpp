#include "sightline/mesh/mesh.hpp"

#include <cmath>
#include <sstream>
#include <string>
#include <utility>

namespace sightline {

double TriangleMesh::area() const {
  double sum = 0.0;
  for (std::size_t t = 0; t < triangles.size(); ++t) sum += triangle_area(t);
  return sum;
}

BoundingBox TriangleMesh::bounds() const {
  BoundingBox box;
  for (const Vec3& v : vertices) box.extend(v);
  return box;
}

std::string TriangleMesh::validate() const {
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Vec3& v = vertices[i];
    if (!v.allFinite()) {
      std::ostringstream os;
      os << "vertex " << i << " has a non-finite coordinate (" << v.x() << ", " << v.y() << ", "
         << v.z() << ")";
      return os.str();
    }
  }
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      if (triangles[t][k] >= vertices.size()) {
        std::ostringstream os;
        os << "triangle " << t << " has index " << triangles[t][k] << " but the mesh has "
           << vertices.size() << " vertices";
        return os.str();
      }
    }
  }
  if (!face_ids.empty() && face_ids.size() != triangles.size()) {
    std::ostringstream os;
    os << "the mesh has " << face_ids.size() << " face ids for " << triangles.size()
       << " triangles";
    return os.str();
  }
  return {};
}

void TriangleMesh::append(const TriangleMesh& other) {
  const auto base = static_cast<std::uint32_t>(vertices.size());
  if (has_faces() || other.has_faces()) {
    face_ids.resize(triangles.size(), kNoFace);
    if (other.has_faces()) {
      face_ids.insert(face_ids.end(), other.face_ids.begin(), other.face_ids.end());
    } else {
      face_ids.resize(triangles.size() + other.triangles.size(), kNoFace);
    }
  }
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& tri : other.triangles) {
    triangles.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
  }
}

void TriangleMesh::transform(double scale, const Vec3& offset) {
  for (Vec3& v : vertices) v = scale * v + offset;
  // p -> s p with s < 0 is a point reflection (determinant s^3 < 0): keep the normals outward.
  if (scale < 0.0) {
    for (auto& tri : triangles) std::swap(tri[1], tri[2]);
  }
}

void TriangleMesh::transform(const Pose& pose) {
  const Mat3 r = pose.rotation();
  for (Vec3& v : vertices) v = r * v + pose.position;
}

}  // namespace sightline
