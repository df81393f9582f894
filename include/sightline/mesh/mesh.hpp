// Triangle meshes: the part (and obstacles) as indexed triangles, in metres.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "sightline/core/geometry.hpp"

namespace sightline {

/// An indexed triangle mesh. Invariant (checked by validate()): every index < vertices.size(),
/// every coordinate finite. Winding gives the outward normal by the right-hand rule.
struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  [[nodiscard]] std::size_t num_vertices() const { return vertices.size(); }
  [[nodiscard]] std::size_t num_triangles() const { return triangles.size(); }
  [[nodiscard]] Vec3 corner(std::size_t t, int k) const { return vertices[triangles[t][k]]; }
  /// Unnormalised normal (twice the area, along the right-hand-rule normal).
  [[nodiscard]] Vec3 area_vector(std::size_t t) const {
    return (corner(t, 1) - corner(t, 0)).cross(corner(t, 2) - corner(t, 0));
  }
  [[nodiscard]] double triangle_area(std::size_t t) const { return 0.5 * area_vector(t).norm(); }
  [[nodiscard]] Vec3 triangle_normal(std::size_t t) const { return area_vector(t).normalized(); }
  [[nodiscard]] double area() const;
  [[nodiscard]] BoundingBox bounds() const;
  /// Empty string when the invariant holds, otherwise the first problem in words.
  [[nodiscard]] std::string validate() const;

  /// Appends other's triangles (re-indexed).
  void append(const TriangleMesh& other);
  /// Applies p -> scale * p + offset to all vertices. A negative scale (a point reflection) also
  /// reverses the winding, so outward normals stay outward.
  void transform(double scale, const Vec3& offset);
  /// Applies p -> pose.apply(p) (rigid: winding and areas unchanged).
  void transform(const Pose& pose);
};

}  // namespace sightline
