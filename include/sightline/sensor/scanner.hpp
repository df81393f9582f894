// The scanner model (SPEC 4, paper II-B1): pinhole devices (a projector and cameras) rigidly
// mounted in the scanner frame, and the per-point visibility tests short of line of sight.
// Scanner frame: origin at the projector's focal point, +z its optical axis towards the scene,
// +x along the stereo baseline, +y = z x x.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sightline/core/geometry.hpp"

namespace sightline {

/// A pinhole device's view frustum. Angles are full angles in radians, depths along the device's
/// own optical axis in metres.
struct Frustum {
  double fov_x = 0.0;   ///< horizontal full field of view (rad), about the device x axis spread
  double fov_y = 0.0;   ///< vertical full field of view (rad)
  double z_near = 0.0;  ///< m, start of the depth of field
  double z_far = 0.0;   ///< m, end of the depth of field
  int res_x = 0;        ///< pixels along x
  int res_y = 0;        ///< pixels along y
  /// min(fov_x / res_x, fov_y / res_y): the finest angle one pixel subtends (rad).
  [[nodiscard]] double angular_resolution() const;
  [[nodiscard]] std::string validate() const;  ///< empty when valid
};

struct Device {
  std::string name;  ///< "projector", "camera_left", ...
  Pose pose;         ///< T_scanner_device
  Frustum frustum;
};

enum class CameraFusion {
  kAny,  ///< a point needs at least one camera (structured light with a projector)
  kAll,  ///< a point needs every camera (a passive stereo pair)
};

/// The measurement specification a view must meet.
struct MeasurementSpec {
  double delta_max = 1e-3;                           ///< m, largest allowed point spacing
  double theta_max = 70.0 * 3.14159265358979 / 180;  ///< rad, largest incidence angle
  [[nodiscard]] std::string validate() const;
};

/// Why a point fails (or passes) a device's geometric tests.
enum class PointCheck : std::uint8_t {
  kVisible = 0,  ///< passes frustum, incidence and resolution (line of sight not yet tested)
  kTooNear,      ///< q_z < z_near (also points behind the device)
  kTooFar,       ///< q_z > z_far
  kOutsideFovX,  ///< |atan(q_x / q_z)| > fov_x / 2
  kOutsideFovY,  ///< |atan(q_y / q_z)| > fov_y / 2
  kIncidence,    ///< angle(n, o - p) >= theta_max (also back faces)
  kResolution,   ///< |p - o| * dphi / cos(theta) > delta_max
};

/// The measurement noise of the virtual scanner (scan stage, docs/scan.md); not used by the
/// planner. Defaults are Gocator-like orders of magnitude (not datasheet values): 20 um of depth
/// noise in the middle of the depth of field growing with the square of the range (triangulation),
/// dropouts rising linearly from 60 deg of incidence to half the points at theta_max, and one point
/// in 10 000 an outlier up to 5 mm off along its ray.
struct ScanNoise {
  double depth_sigma = 20e-6;      ///< m, standard deviation of the range error at reference_range
  double reference_range = 0.355;  ///< m, range at which the depth noise is depth_sigma
  double depth_exponent = 2.0;     ///< sigma(r) = depth_sigma * (r / reference_range)^exponent
  double dropout_start = 1.0471975511965976;  ///< rad (60 deg): incidence where dropouts begin
  double dropout_at_max = 0.5;  ///< probability of a dropout at theta_max (linear from the start)
  double outlier_fraction = 1e-4;  ///< fraction of points that are outliers
  double outlier_range = 5e-3;     ///< m, an outlier is displaced along its ray by U(-r, r)
  /// sigma(r) in m for a range r in m.
  [[nodiscard]] double sigma(double range) const {
    const double x = range / reference_range;
    return depth_sigma * (depth_exponent == 2.0 ? x * x : std::pow(x, depth_exponent));
  }
  /// Probability that a point seen at incidence theta (rad) drops out, for the spec's theta_max.
  [[nodiscard]] double dropout(double theta, double theta_max) const {
    if (!(theta > dropout_start) || !(theta_max > dropout_start)) return 0.0;
    const double f = (theta - dropout_start) / (theta_max - dropout_start);
    return dropout_at_max * (f < 1.0 ? f : 1.0);
  }
  [[nodiscard]] std::string validate() const;  ///< empty when valid
};

/// A scanner: visibility v = v_projector AND fuse(v_camera...), every term including its own line
/// of sight. Without a projector, v = fuse(v_camera...).
struct ScannerModel {
  std::string name;
  std::optional<Device> projector;
  std::vector<Device> cameras;
  CameraFusion fusion = CameraFusion::kAny;
  double delta_min = 0.0;  ///< m, finest spacing the sensor resolves (specs below it are refused)
  ScanNoise noise;         ///< the virtual scanner's noise model (YAML key `noise`)

  [[nodiscard]] std::string validate() const;  ///< empty when valid
  /// All devices, projector first.
  [[nodiscard]] std::vector<const Device*> devices() const;
  /// The working range of the scanner origin as seen from a point: the depth of field of the
  /// projector (or first camera) frustum.
  [[nodiscard]] const Frustum& reference_frustum() const;

  /// The Gocator 3520 (paper Table I): projector + two cameras, baseline 180 mm, vergence 14 deg.
  static ScannerModel gocator3520();
  /// Builds the structured-light layout: projector at the origin, cameras at (+-b/2, 0, 0), each
  /// turned about its own y axis by `vergence` towards the projector axis.
  static ScannerModel structured_light(std::string name, const Frustum& frustum, double baseline,
                                       double vergence, double delta_min);
};

/// Tests frustum, incidence and resolution of surface point p (unit normal n) for one device at
/// world pose T_world_device. Returns the first failing test in the order of PointCheck.
PointCheck check_point(const Frustum& frustum, const Pose& world_T_device, const Vec3& p,
                       const Vec3& n, const MeasurementSpec& spec);

/// check_point with everything that depends only on the device and the spec computed once: the
/// form the simulation uses in its inner loop (same tests, same order, same results).
class PreparedDevice {
 public:
  PreparedDevice(const Frustum& frustum, const Pose& world_T_device, const MeasurementSpec& spec);
  [[nodiscard]] const Vec3& origin() const { return origin_; }
  [[nodiscard]] PointCheck check(const Vec3& p, const Vec3& n) const {
    const Vec3 d = p - origin_;  // o -> p
    const double qz = rt_.row(2).dot(d);
    if (qz < z_near_) return PointCheck::kTooNear;
    if (qz > z_far_) return PointCheck::kTooFar;
    // |atan(q_x / q_z)| <= fov_x / 2  <=>  |q_x| <= q_z tan(fov_x / 2), as q_z > 0 here.
    if (std::abs(rt_.row(0).dot(d)) > qz * tan_half_x_) return PointCheck::kOutsideFovX;
    if (std::abs(rt_.row(1).dot(d)) > qz * tan_half_y_) return PointCheck::kOutsideFovY;
    return check_beyond_frustum(d, n);
  }
  /// check() for a point known to be inside the frustum (e.g. its box is kInside): only the
  /// incidence and resolution tests, computed exactly as check() computes them.
  [[nodiscard]] PointCheck check_inside_frustum(const Vec3& p, const Vec3& n) const {
    return check_beyond_frustum(p - origin_, n);
  }

  /// Where an axis-aligned box lies against the frustum: every point of it passes the four
  /// frustum tests of check() (kInside), fails one of them (kOutside), or either (kPartial). The
  /// classification keeps a margin of `margin` metres, far above rounding, so that it agrees with
  /// check() point by point.
  enum class BoxSide { kOutside, kInside, kPartial };
  [[nodiscard]] BoxSide classify_box(const Vec3& lo, const Vec3& hi, double margin = 1e-9) const;

  /// True when check_inside_frustum() passes every point p with normal n for which
  /// |p - origin| <= max_distance and -n.(p - origin) / |p - origin| >= min_cos (a cell's bounds):
  /// its incidence and resolution tests then hold by a margin far above rounding.
  [[nodiscard]] bool passes_beyond_frustum(double max_distance, double min_cos) const {
    return min_cos > cos_theta_max_ * (1.0 + 1e-9) + 1e-12 &&
           max_distance * dphi_ < delta_max_ * min_cos * (1.0 - 1e-9);
  }

 private:
  [[nodiscard]] PointCheck check_beyond_frustum(const Vec3& d, const Vec3& n) const {
    // Back faces, and faces far past theta_max, fail before the square root and the division:
    // cos(theta) = nd / |d| has the sign of nd, and nd^2 < cos^2(theta_max) |d|^2 (1 - 1e-9) puts
    // cos(theta) below cos(theta_max) by far more than rounding, so the answers are the same.
    const double nd = -n.dot(d);
    if (!(nd > 0.0)) return PointCheck::kIncidence;
    if (nd * nd < cos2_theta_max_margin_ * d.squaredNorm()) return PointCheck::kIncidence;
    const double dist = d.norm();
    const double cos_theta = nd / dist;  // cos angle(n, o - p)
    // theta < theta_max <=> cos(theta) > cos(theta_max); back faces have cos(theta) <= 0.
    if (!(cos_theta > cos_theta_max_) || cos_theta <= 0.0) return PointCheck::kIncidence;
    // delta_p = dist * dphi / cos(theta) <= delta_max.
    if (dist * dphi_ / cos_theta > delta_max_) return PointCheck::kResolution;
    return PointCheck::kVisible;
  }

  Mat3 rt_;  // R^T: world -> device axes
  Vec3 origin_;
  double z_near_, z_far_, tan_half_x_, tan_half_y_, cos_theta_max_, dphi_, delta_max_;
  double cos2_theta_max_margin_;  // cos^2(theta_max) (1 - 1e-9)
  struct Form {                   // a frustum test of classify_box(): a.d + offset <= 0
    Vec3 a, abs_a;
    double offset;
  };
  std::array<Form, 6> forms_;
};

/// A short word for a PointCheck value ("visible", "too near", ...), for messages and reports.
const char* to_string(PointCheck check);

/// A scanner from a YAML file (format in docs/sensors.md); throws Error "FILE: problem" when the
/// file does not parse or the sensor is invalid.
ScannerModel load_scanner_yaml(const std::filesystem::path& path);
/// "gocator3520" or a YAML path; an unknown name that is not a file throws Error listing the
/// presets.
ScannerModel scanner_by_name_or_file(const std::string& name_or_path);
/// Names of the built-in presets ("gocator3520").
std::vector<std::string> scanner_presets();

}  // namespace sightline
