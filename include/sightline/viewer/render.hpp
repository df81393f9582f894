// Pictures without a browser: primary rays against the part through the RayCaster seam, Lambert
// shading with the colour of the nearest surface point's class, and 3-D line segments (frusta,
// the tour) projected and drawn over it. Written as PNG with stb. Design: docs/viewer.md.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "sightline/core/geometry.hpp"
#include "sightline/mesh/mesh.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "sightline/viewer/check_file.hpp"
#include "sightline/viewer/plan_file.hpp"
#include "sightline/visibility/simulation.hpp"

namespace sightline::viewer {

using Rgb = std::array<std::uint8_t, 3>;

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< row-major from the top-left pixel, 3 bytes a pixel
  [[nodiscard]] Rgb at(int x, int y) const {
    const std::size_t i = 3 * (std::size_t(y) * std::size_t(width) + std::size_t(x));
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

/// A pinhole camera: pixel (u, v) (centre of the top-left pixel = (0.5, 0.5)) looks along
/// R * normalize(((u - cx) / f, (v - cy) / f, 1)) from `eye`; R's columns are the camera's right,
/// down and forward axes in the world.
struct PinholeCamera {
  Vec3 eye = Vec3::Zero();
  Mat3 rotation = Mat3::Identity();
  double focal_px = 1000;
  int width = 800, height = 600;
  /// Looking from `eye` at `target`, `up` roughly upwards in the image, vertical full field of
  /// view `fov_y` (rad).
  static PinholeCamera look_at(const Vec3& eye, const Vec3& target, const Vec3& up, double fov_y,
                               int width, int height);
  /// Pixel coordinates (x right, y down) of world point p and its depth along the camera axis.
  [[nodiscard]] Vec3 project(const Vec3& p) const;
};

struct Segment {
  Vec3 a, b;
  Rgb colour{0, 0, 0};
};

/// What to draw: the mesh through its caster, per-point colours found through the scene's spatial
/// lookup (a hit takes the colour of the nearest point within `lookup_radius`, else
/// `base_colour`), and segments drawn over it (dimmed where the surface hides them).
struct RenderScene {
  const TriangleMesh* mesh = nullptr;
  const RayCaster* caster = nullptr;
  const SimulationScene* points = nullptr;  ///< may be null: every hit gets base_colour
  std::span<const Rgb> point_colours;       ///< per point of `points`
  double lookup_radius = 2e-3;              ///< m
  Rgb base_colour{160, 160, 160};
  Rgb background{255, 255, 255};
  std::vector<Segment> segments;
  int line_width = 1;  ///< pixels (odd widths are centred)
  int threads = 0;
};

/// Traces one primary ray per pixel. Shading: colour x (0.25 + 0.75 |n . l|) with a head light.
[[nodiscard]] Image render(const RenderScene& scene, const PinholeCamera& camera);

struct RenderOptions {
  int width = 1600, height = 1200;
  std::string camera = "iso";  ///< iso | front | top | bottom | view:N (N = 1.. in tour order)
  int threads = 0;
  /// A scan check of the plan's part: the points are coloured measured / unmeasured
  /// (check_colour) instead of by class, and each listed unmeasured region gets a marker (a
  /// segment from its centroid along its normal). nullptr = none.
  const CheckFile* check = nullptr;
  [[nodiscard]] std::string validate() const;  ///< empty when usable, else naming the option
};

/// The plan's picture: the part coloured by class (or by a check), each selected view's
/// measurement volume (projector frustum between the near and far depth-of-field planes), and
/// the tour.
[[nodiscard]] Image render_plan(const PlanCoverage& coverage, const RenderOptions& options);

/// The frustum edges (12 segments) of `frustum` for a device at world pose T_world_device.
[[nodiscard]] std::vector<Segment> frustum_segments(const Frustum& frustum, const Pose& pose,
                                                    const Rgb& colour);

/// Writes the image as PNG atomically; throws Error naming the file.
void write_png(const std::filesystem::path& path, const Image& image);

}  // namespace sightline::viewer
