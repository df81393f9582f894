// The test oracle: every segment against every triangle, Moller-Trumbore in double precision.
#include <cmath>
#include <vector>

#include "raycast/caster_common.hpp"
#include "sightline/raycast/ray_caster.hpp"

namespace sightline {
namespace {

// Moller-Trumbore computes the barycentrics of a shared edge differently in its two triangles, so
// a segment through the edge can slip between them by rounding. Inflating every triangle by this
// relative barycentric slack (1e-10 x its size, far below any tolerance) closes such cracks.
constexpr double kEdgeSlack = 1e-10;

struct Tri {
  Vec3 v0, e1, e2;
  double scale2;  // |e1| |e2|, for the parallel-ray test
};

class BruteForceCaster final : public RayCaster {
 public:
  BruteForceCaster(const TriangleMesh& mesh, const RayCasterOptions& options)
      : tolerance_(raycast_detail::resolve_end_tolerance(mesh, options, "brute-force")) {
    tris_.reserve(mesh.num_triangles());
    for (std::size_t t = 0; t < mesh.num_triangles(); ++t) {
      Tri tri;
      tri.v0 = mesh.corner(t, 0);
      tri.e1 = mesh.corner(t, 1) - tri.v0;
      tri.e2 = mesh.corner(t, 2) - tri.v0;
      tri.scale2 = tri.e1.norm() * tri.e2.norm();
      if (tri.scale2 > 0.0) {  // degenerate triangles hide nothing
        tris_.push_back(tri);
        ids_.push_back(static_cast<std::uint32_t>(t));
      }
    }
  }

  void occluded(const Vec3& origin, std::span<const Vec3> targets,
                std::span<std::uint8_t> hidden) const override {
    raycast_detail::check_sizes("brute-force", targets.size(), hidden.size(), "targets",
                                "hidden flags");
    for (std::size_t i = 0; i < targets.size(); ++i) hidden[i] = segment(origin, targets[i]);
  }

  void occluded(std::span<const Vec3> origins, std::span<const Vec3> targets,
                std::span<std::uint8_t> hidden) const override {
    raycast_detail::check_sizes("brute-force", origins.size(), targets.size(), "origins",
                                "targets");
    raycast_detail::check_sizes("brute-force", targets.size(), hidden.size(), "targets",
                                "hidden flags");
    for (std::size_t i = 0; i < targets.size(); ++i) hidden[i] = segment(origins[i], targets[i]);
  }

  void intersect(std::span<const Vec3> origins, std::span<const Vec3> directions,
                 std::span<RayHit> hits, double t_max) const override {
    raycast_detail::check_sizes("brute-force", origins.size(), directions.size(), "origins",
                                "directions");
    raycast_detail::check_sizes("brute-force", directions.size(), hits.size(), "directions",
                                "hits");
    for (std::size_t i = 0; i < hits.size(); ++i) {
      RayHit best;
      for (std::size_t k = 0; k < tris_.size(); ++k) {
        const double t = hit_distance(tris_[k], origins[i], directions[i]);
        if (t > 0.0 && t <= t_max && t < best.t) {
          best.t = t;
          best.triangle = ids_[k];
        }
      }
      hits[i] = best;
    }
  }

  [[nodiscard]] double end_tolerance() const override { return tolerance_; }
  [[nodiscard]] std::string name() const override { return "brute-force"; }

 private:
  // 1 iff a triangle is hit at t in (0, |target - origin| - tolerance) along the unit direction.
  [[nodiscard]] std::uint8_t segment(const Vec3& origin, const Vec3& target) const {
    const Vec3 d = target - origin;
    const double length = d.norm();
    const double tfar = length - tolerance_;
    if (!(tfar > 0.0)) return 0;
    const Vec3 dir = d / length;
    for (const Tri& tri : tris_) {
      const double t = hit_distance(tri, origin, dir);
      if (t > 0.0 && t < tfar) return 1;
    }
    return 0;
  }

  // Distance along the unit direction to the triangle's plane inside it, or -1.
  static double hit_distance(const Tri& tri, const Vec3& origin, const Vec3& dir) {
    const Vec3 p = dir.cross(tri.e2);
    const double det = tri.e1.dot(p);
    if (std::abs(det) <= 1e-12 * tri.scale2) return -1.0;  // ray parallel to the plane
    const double inv = 1.0 / det;
    const Vec3 s = origin - tri.v0;
    const double u = s.dot(p) * inv;
    if (u < -kEdgeSlack || u > 1.0 + kEdgeSlack) return -1.0;
    const Vec3 q = s.cross(tri.e1);
    const double v = dir.dot(q) * inv;
    if (v < -kEdgeSlack || u + v > 1.0 + kEdgeSlack) return -1.0;
    return tri.e2.dot(q) * inv;
  }

  double tolerance_;
  std::vector<Tri> tris_;
  std::vector<std::uint32_t> ids_;  // mesh triangle of tris_[k]
};

}  // namespace

std::unique_ptr<RayCaster> make_brute_force_caster(const TriangleMesh& mesh,
                                                   const RayCasterOptions& options) {
  return std::make_unique<BruteForceCaster>(mesh, options);
}

}  // namespace sightline
