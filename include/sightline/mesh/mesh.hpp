// Triangle meshes: the part (and obstacles) as indexed triangles, in metres.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sightline/core/geometry.hpp"

namespace sightline {

/// `face_ids` value of a triangle that belongs to no face (appended from a mesh without faces).
inline constexpr std::uint32_t kNoFace = 0xffffffffU;

/// An indexed triangle mesh. Invariant (checked by validate()): every index < vertices.size(),
/// every coordinate finite, face_ids empty or one per triangle. Winding gives the outward normal
/// by the right-hand rule.
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  /// Optional: the face (e.g. the CAD face, 0-based) of each triangle; empty = no faces known.
  /// Cleaning (clean_mesh) carries it along with the triangles it keeps.
  std::vector<std::uint32_t> face_ids{};

  [[nodiscard]] std::size_t num_vertices() const { return vertices.size(); }
  [[nodiscard]] std::size_t num_triangles() const { return triangles.size(); }
  [[nodiscard]] Vec3 corner(std::size_t t, int k) const { return vertices[triangles[t][k]]; }
  /// Unnormalised normal (twice the area, along the right-hand-rule normal).
  [[nodiscard]] Vec3 area_vector(std::size_t t) const {
    return (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0));
  }
  [[nodiscard]] double triangle_area(std::size_t t) const { return 0.5 * area_vector(t).norm(); }
  [[nodiscard]] Vec3 triangle_normal(std::size_t t) const { return area_vector(t).normalized(); }
  [[nodiscard]] bool has_faces() const { return !face_ids.empty(); }
  /// The face of triangle t, kNoFace when the mesh has no faces.
  [[nodiscard]] std::uint32_t face_of(std::size_t t) const {
    return face_ids.empty() ? kNoFace : face_ids[t];
  }
  [[nodiscard]] double area() const;
  [[nodiscard]] BoundingBox bounds() const;
  /// Empty string when the invariant holds, otherwise the first problem in words.
  [[nodiscard]] std::string validate() const;

  /// Appends other's triangles (re-indexed) and their faces; when only one of the two has faces,
  /// the other's triangles get kNoFace.
  void append(const TriangleMesh& other);
  /// Applies p -> scale * p + offset to all vertices. A negative scale (a point reflection) also
  /// reverses the winding, so outward normals stay outward.
  void transform(double scale, const Vec3& offset);
  /// Applies p -> pose.apply(p) (rigid: winding and areas unchanged).
  void transform(const Pose& pose);
};

}  // namespace sightline
