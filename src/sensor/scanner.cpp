#include "sightline/sensor/scanner.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"

namespace sightline {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string fmt_mm(double metres) {
  std::ostringstream s;
  s << metres * 1e3 << " mm";
  return s.str();
}

std::string fmt_deg(double radians) {
  std::ostringstream s;
  s << rad2deg(radians) << " deg";
  return s.str();
}

bool finite_pose(const Pose& pose) {
  return pose.position.allFinite() && pose.orientation.coeffs().allFinite() &&
         std::abs(pose.orientation.norm() - 1.0) < 1e-6;
}

}  // namespace

double Frustum::angular_resolution() const {
  return std::min(fov_x / static_cast<double>(res_x), fov_y / static_cast<double>(res_y));
}

std::string Frustum::validate() const {
  if (!std::isfinite(z_near) || !(z_near > 0.0)) {
    return "z_near (" + fmt_mm(z_near) + ") must be positive";
  }
  if (!std::isfinite(z_far) || !(z_near < z_far)) {
    return "z_near (" + fmt_mm(z_near) + ") must be less than z_far (" + fmt_mm(z_far) + ")";
  }
  if (!(fov_x > 0.0 && fov_x < kPi)) {
    return "fov_x (" + fmt_deg(fov_x) + ") must be between 0 and 180 deg (exclusive)";
  }
  if (!(fov_y > 0.0 && fov_y < kPi)) {
    return "fov_y (" + fmt_deg(fov_y) + ") must be between 0 and 180 deg (exclusive)";
  }
  if (res_x <= 0) return "res_x (" + std::to_string(res_x) + " pixels) must be positive";
  if (res_y <= 0) return "res_y (" + std::to_string(res_y) + " pixels) must be positive";
  return {};
}

std::string MeasurementSpec::validate() const {
  if (!std::isfinite(delta_max) || !(delta_max > 0.0)) {
    return "delta_max (" + fmt_mm(delta_max) + ") must be positive";
  }
  if (!(theta_max > 0.0 && theta_max < 0.5 * kPi)) {
    return "theta_max (" + fmt_deg(theta_max) + ") must be between 0 and 90 deg (exclusive)";
  }
  return {};
}

std::string ScanNoise::validate() const {
  if (!std::isfinite(depth_sigma) || depth_sigma < 0.0)
    return "noise.depth_sigma (" + fmt_mm(depth_sigma) + ") must be >= 0";
  if (!std::isfinite(reference_range) || !(reference_range > 0.0))
    return "noise.reference_range (" + fmt_mm(reference_range) + ") must be positive";
  if (!std::isfinite(depth_exponent) || depth_exponent < 0.0 || depth_exponent > 4.0)
    return "noise.depth_exponent (" + std::to_string(depth_exponent) + ") must be in [0, 4]";
  if (!(dropout_start >= 0.0 && dropout_start <= 0.5 * kPi))
    return "noise.dropout_start_deg (" + fmt_deg(dropout_start) + ") must be in [0, 90] deg";
  if (!(dropout_at_max >= 0.0 && dropout_at_max <= 1.0))
    return "noise.dropout_at_max (" + std::to_string(dropout_at_max) + ") must be in [0, 1]";
  if (!(outlier_fraction >= 0.0 && outlier_fraction <= 1.0))
    return "noise.outlier_fraction (" + std::to_string(outlier_fraction) + ") must be in [0, 1]";
  if (!std::isfinite(outlier_range) || outlier_range < 0.0)
    return "noise.outlier_range (" + fmt_mm(outlier_range) + ") must be >= 0";
  return {};
}

std::string ScannerModel::validate() const {
  if (const std::string why = noise.validate(); !why.empty()) return why;
  if (cameras.empty()) return "scanner '" + name + "' has no camera (at least one is required)";
  if (!std::isfinite(delta_min) || delta_min < 0.0) {
    return "delta_min (" + fmt_mm(delta_min) + ") must not be negative";
  }
  for (const Device* d : devices()) {
    if (const std::string why = d->frustum.validate(); !why.empty()) {
      return "device '" + d->name + "': " + why;
    }
    if (!finite_pose(d->pose)) {
      return "device '" + d->name + "': pose is not finite or its quaternion is not unit";
    }
  }
  return {};
}

std::vector<const Device*> ScannerModel::devices() const {
  std::vector<const Device*> out;
  out.reserve(cameras.size() + 1);
  if (projector) out.push_back(&*projector);
  for (const Device& c : cameras) out.push_back(&c);
  return out;
}

const Frustum& ScannerModel::reference_frustum() const {
  if (projector) return projector->frustum;
  if (cameras.empty()) throw Error("scanner '" + name + "' has no devices");
  return cameras.front().frustum;
}

ScannerModel ScannerModel::structured_light(std::string name, const Frustum& frustum,
                                            double baseline, double vergence, double delta_min) {
  ScannerModel s;
  s.name = std::move(name);
  s.fusion = CameraFusion::kAny;
  s.delta_min = delta_min;
  s.projector = Device{"projector", Pose(), frustum};
  // Rotation about y by a maps +z to (sin a, 0, cos a): the camera at +x turns by -vergence so
  // that its axis heads towards x = 0, the one at -x by +vergence.
  const Vec3 y = Vec3::UnitY();
  s.cameras.push_back(
      Device{"camera_left", Pose(Vec3(-0.5 * baseline, 0, 0), Quat(Eigen::AngleAxisd(vergence, y))),
             frustum});
  s.cameras.push_back(
      Device{"camera_right",
             Pose(Vec3(0.5 * baseline, 0, 0), Quat(Eigen::AngleAxisd(-vergence, y))), frustum});
  return s;
}

ScannerModel ScannerModel::gocator3520() {
  Frustum f;
  f.fov_x = deg2rad(30.0);
  f.fov_y = deg2rad(40.0);
  f.z_near = 0.280;
  f.z_far = 0.430;
  f.res_x = 1944;
  f.res_y = 2592;
  return structured_light("gocator3520", f, 0.180, deg2rad(14.0), 0.08e-3);
}

PreparedDevice::PreparedDevice(const Frustum& frustum, const Pose& world_T_device,
                               const MeasurementSpec& spec)
    : rt_(world_T_device.rotation().transpose()),
      origin_(world_T_device.position),
      z_near_(frustum.z_near),
      z_far_(frustum.z_far),
      tan_half_x_(std::tan(0.5 * frustum.fov_x)),
      tan_half_y_(std::tan(0.5 * frustum.fov_y)),
      cos_theta_max_(std::cos(spec.theta_max)),
      dphi_(frustum.angular_resolution()),
      delta_max_(spec.delta_max),
      cos2_theta_max_margin_(cos_theta_max_ * cos_theta_max_ * (1.0 - 1e-9)) {
  // The six frustum tests of classify_box() as linear forms a.d + offset <= 0 of d = p - origin.
  const Vec3 rz = rt_.row(2).transpose();
  const Vec3 rx = rt_.row(0).transpose(), ry = rt_.row(1).transpose();
  const std::array<Vec3, 6> a = {Vec3(-rz),
                                 Vec3(rz),
                                 Vec3(rx - tan_half_x_ * rz),
                                 Vec3(-rx - tan_half_x_ * rz),
                                 Vec3(ry - tan_half_y_ * rz),
                                 Vec3(-ry - tan_half_y_ * rz)};
  const std::array<double, 6> offset = {z_near_, -z_far_, 0.0, 0.0, 0.0, 0.0};
  for (std::size_t k = 0; k < 6; ++k) forms_[k] = {a[k], a[k].cwiseAbs(), offset[k]};
}

PreparedDevice::BoxSide PreparedDevice::classify_box(const Vec3& lo, const Vec3& hi,
                                                     double margin) const {
  // Each frustum test is a linear form f(d) <= 0 of d = p - origin: f(p) over the box is
  // f(centre) +- sum |a_k| h_k.
  const Vec3 c = 0.5 * (lo + hi) - origin_, h = 0.5 * (hi - lo);
  bool inside = true;
  for (const Form& f : forms_) {
    const double mid = f.a.dot(c) + f.offset, spread = f.abs_a.dot(h);
    if (mid - spread > margin) return BoxSide::kOutside;  // every point fails this test
    if (mid + spread > -margin) inside = false;
  }
  return inside ? BoxSide::kInside : BoxSide::kPartial;
}

PointCheck check_point(const Frustum& frustum, const Pose& world_T_device, const Vec3& p,
                       const Vec3& n, const MeasurementSpec& spec) {
  return PreparedDevice(frustum, world_T_device, spec).check(p, n);
}

const char* to_string(PointCheck check) {
  switch (check) {
    case PointCheck::kVisible:
      return "visible";
    case PointCheck::kTooNear:
      return "too near";
    case PointCheck::kTooFar:
      return "too far";
    case PointCheck::kOutsideFovX:
      return "outside fov_x";
    case PointCheck::kOutsideFovY:
      return "outside fov_y";
    case PointCheck::kIncidence:
      return "incidence";
    case PointCheck::kResolution:
      return "resolution";
  }
  return "unknown";
}

}  // namespace sightline
