// Dense simulation (SPEC 5, 6): which surface points each scanner pose measures.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sightline/core/cancel.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "sightline/sampling/surface_points.hpp"
#include "sightline/sensor/scanner.hpp"
#include "sightline/visibility/visibility_matrix.hpp"

namespace sightline {

class PointSubset;

struct SimulationOptions {
  MeasurementSpec spec;
  int threads = 0;  ///< 0 = all; results do not depend on it
  /// Optional: only points i with point_mask[i] != 0 are simulated (the others are never in a
  /// column and cast no ray); empty = all points. Size must equal the number of points.
  std::span<const std::uint8_t> point_mask;
  /// Optional: the same as point_mask, prepared once for many calls (not with point_mask; it
  /// must belong to the scene simulated).
  const PointSubset* subset = nullptr;
  const CancelToken* cancel = nullptr;  ///< polled between views (throws Cancelled)
  [[nodiscard]] std::string validate() const { return spec.validate(); }
};

struct SimulationResult {
  VisibilityMatrix visibility;              ///< points x views
  std::vector<std::size_t> visible_counts;  ///< per view
  std::size_t candidates = 0;  ///< point-device pairs that passed frustum/incidence/resolution
  std::size_t rays_cast = 0;   ///< occlusion queries issued
  double seconds = 0.0;
};

/// Points and their spatial index, built once per part; reused across simulate_views calls.
/// Keeps a copy of the points and a reference to the caster, which must outlive the scene.
class SimulationScene {
 public:
  struct Impl;  ///< opaque; defined in simulation.cpp

  SimulationScene(const SurfacePoints& points, const RayCaster& caster);
  ~SimulationScene();
  SimulationScene(SimulationScene&&) noexcept;
  SimulationScene& operator=(SimulationScene&&) noexcept;
  [[nodiscard]] const SurfacePoints& points() const;
  [[nodiscard]] const RayCaster& caster() const;
  /// Indices of points within `radius` of `center`, ascending.
  void points_in_sphere(const Vec3& center, double radius, std::vector<std::uint32_t>& out) const;
  [[nodiscard]] const Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// A point mask prepared for a scene (its points' cell table), for the calls that share it: the
/// refinement scores every perturbation of a step on the same points. Keeps a reference to the
/// scene, which must outlive it.
class PointSubset {
 public:
  struct Impl;  ///< opaque; defined in simulation.cpp

  /// mask: one entry per point of the scene (throws Error otherwise); nonzero = simulated.
  /// threads: worker threads preparing it (0 = all); the subset does not depend on it.
  PointSubset(const SimulationScene& scene, std::span<const std::uint8_t> mask, int threads = 0);
  ~PointSubset();
  PointSubset(PointSubset&&) noexcept;
  PointSubset& operator=(PointSubset&&) noexcept;
  [[nodiscard]] const SimulationScene& scene() const { return *scene_; }
  [[nodiscard]] const Impl& impl() const { return *impl_; }

 private:
  const SimulationScene* scene_;
  std::unique_ptr<Impl> impl_;
};

/// Simulates each view (T_part_scanner) against all points of the scene: a point is measured iff
/// the scanner's fusion of its devices' tests, each with line of sight, holds. Column j of the
/// result is view j whatever options.threads is. Throws Error when the options or the scanner are
/// invalid, or options.spec.delta_max < scanner.delta_min. Statistics: `candidates` counts the
/// point-device pairs that passed the cheap tests among those evaluated (a camera is not evaluated
/// for a point the projector already rejects); `rays_cast` the line-of-sight segments, cast only
/// where they can change the outcome (projector for points some camera may see; a camera under
/// fusion any only for points no earlier camera saw).
SimulationResult simulate_views(const SimulationScene& scene, const ScannerModel& scanner,
                                std::span<const Pose> views, const SimulationOptions& options);

struct BestView {
  std::optional<std::size_t> index;   ///< the winning view; empty when none exceeds must_exceed
  std::size_t visible = 0;            ///< its measured points (0 when none)
  std::vector<std::uint32_t> column;  ///< the winner's measured points (ascending; empty if none)
  std::size_t views_cast = 0;         ///< views simulated with rays (the others were bounded away)
  std::size_t rays_cast = 0;
};

/// The projector's line of sight from one origin, kept across best_view calls of one scene: the
/// refinement's rolls about the optical axis leave a projector on that axis where it was, so its
/// rays to the same points need not be cast again.
struct SightCache {
  Vec3 origin = Vec3::Constant(std::numeric_limits<double>::quiet_NaN());
  std::vector<std::uint8_t> state;  ///< per point (original index): 0 unknown, 1 clear, 2 hidden
};

/// Optional knowledge of a pose near the candidates (e.g. the one they perturb): its measured
/// points among the simulated ones. A point that passes that pose's cheap tests but is not
/// measured by it was hidden from it, and is likely hidden from a nearby pose too.
struct BestViewHint {
  Pose reference;
  /// Original indices, any order. With `projector`, exactly what simulate_views measures from
  /// `reference` among the simulated points (they are then known clear from its projector).
  std::span<const std::uint32_t> measured;
  /// Optional: reset to the reference's projector origin when it differs, read by every view
  /// whose projector is at that origin, and filled with the rays they cast.
  SightCache* projector = nullptr;
};

/// The view that measures the most points, exactly as simulate_views would count them (the lowest
/// index among ties), among those that measure more than `must_exceed`. Casts rays only for views
/// whose cheap-test bound (frustum, incidence, resolution) can still win. With a hint, a view that
/// may lose casts the rays to the points hidden from the reference first, so that it gives up
/// sooner: only the rays cast change, never the answer. Same errors as simulate_views.
BestView best_view(const SimulationScene& scene, const ScannerModel& scanner,
                   std::span<const Pose> views, const SimulationOptions& options,
                   std::size_t must_exceed = 0, const BestViewHint* hint = nullptr);

}  // namespace sightline
