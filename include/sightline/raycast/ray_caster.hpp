// Line of sight (SPEC 5). Occlusion queries against one triangle mesh, built once. Two
// implementations behind one interface: Embree 3 (the product) and brute force (the test oracle).
// Triangles are two-sided (the incidence test is the sensor's job, not line of sight). Design
// notes, tolerance and throughput: docs/raycast.md.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>

#include "sightline/mesh/mesh.hpp"

namespace sightline {

struct RayCasterOptions {
  /// m; a segment ending at a surface point is shortened by this at its target end, so the
  /// point's own triangle does not occlude it. 0 = automatic: 1e-5 x the mesh bounding-box
  /// diagonal (2 um on a 200 mm part; thin walls of 0.1 mm stay opaque).
  double end_tolerance = 0.0;
  [[nodiscard]] std::string validate() const;
};

/// The first triangle a ray meets (RayCaster::intersect). `t` is the distance along the unit
/// direction in metres; a miss has triangle == kNoHit and t = +inf.
struct RayHit {
  static constexpr std::uint32_t kNoHit = std::numeric_limits<std::uint32_t>::max();
  double t = std::numeric_limits<double>::infinity();
  std::uint32_t triangle = kNoHit;  ///< index into the mesh the caster was built from
  [[nodiscard]] bool hit() const { return triangle != kNoHit; }
};

/// Thread-safe for concurrent calls; each call is processed on the calling thread.
class RayCaster {
 public:
  virtual ~RayCaster() = default;
  /// hidden[i] = 1 iff the segment from `origin` to targets[i] (shortened by end_tolerance at the
  /// target) intersects a triangle, else 0 (also 0 when the segment is not longer than the
  /// tolerance). Sizes of targets and hidden must match (else Error). Large batches are traced
  /// in an internal coherent order; the order of the targets does not matter.
  virtual void occluded(const Vec3& origin, std::span<const Vec3> targets,
                        std::span<std::uint8_t> hidden) const = 0;
  /// occluded() for scattered targets (a sparse random sample of a surface, e.g. the points a
  /// refinement scores): the same answers, traced the way that suits such batches (Embree: ray
  /// by ray, where packets of far-apart targets share little of their BVH paths;
  /// docs/raycast.md). The default forwards to occluded().
  virtual void occluded_scattered(const Vec3& origin, std::span<const Vec3> targets,
                                  std::span<std::uint8_t> hidden) const {
    occluded(origin, targets, hidden);
  }
  /// Same with one origin per segment.
  virtual void occluded(std::span<const Vec3> origins, std::span<const Vec3> targets,
                        std::span<std::uint8_t> hidden) const = 0;
  /// Primary rays: hits[i] = the nearest triangle along origins[i] + t directions[i], t in
  /// (0, t_max]; directions must be unit vectors. Sizes must match (else Error). Used by the
  /// renderer (docs/viewer.md); degenerate triangles are never hit.
  virtual void intersect(std::span<const Vec3> origins, std::span<const Vec3> directions,
                         std::span<RayHit> hits,
                         double t_max = std::numeric_limits<double>::infinity()) const = 0;
  [[nodiscard]] virtual double end_tolerance() const = 0;
  [[nodiscard]] virtual std::string name() const = 0;
};

/// Embree 3 scene (one BVH, robust build), packets of 16 rays. Throws Error when Embree fails.
std::unique_ptr<RayCaster> make_embree_caster(const TriangleMesh& mesh,
                                              const RayCasterOptions& options = {});
/// Every segment against every triangle (Moller-Trumbore in double precision). Slow; for tests.
std::unique_ptr<RayCaster> make_brute_force_caster(const TriangleMesh& mesh,
                                                   const RayCasterOptions& options = {});

}  // namespace sightline
