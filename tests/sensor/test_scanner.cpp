// Scanner model (SPEC 4): every expected value below is computed by hand (tan 15 deg = 2 - sqrt 3,
// tan 20 deg = 0.36397..., 0.09 / tan 14 deg = 0.36097...), never taken from the code's output.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <vector>

#include <unistd.h>

#include "sightline/core/error.hpp"
#include "sightline/sensor/scanner.hpp"

namespace sightline {
namespace {

using ::testing::HasSubstr;

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kTan15 = 0.2679491924311227;  // 2 - sqrt(3)
constexpr double kTan20 = 0.36397023426620234;

Frustum gocator_frustum() {
  Frustum f;
  f.fov_x = 30 * kDeg;
  f.fov_y = 40 * kDeg;
  f.z_near = 0.280;
  f.z_far = 0.430;
  f.res_x = 1944;
  f.res_y = 2592;
  return f;
}

MeasurementSpec loose_spec() {  // resolution never limiting: only frustum / incidence matter
  MeasurementSpec s;
  s.delta_max = 1.0;
  s.theta_max = 70 * kDeg;
  return s;
}

const Vec3 kFacing(0, 0, -1);  // a surface facing a device at the origin looking along +z

PointCheck at_origin(const Vec3& p, const Vec3& n = kFacing,
                     const MeasurementSpec& s = loose_spec()) {
  return check_point(gocator_frustum(), Pose(), p, n, s);
}

TEST(Frustum, AngularResolutionIsTheFinerOfBothAxes) {
  Frustum f = gocator_frustum();
  // 30 deg / 1944 = 40 deg / 2592 = (pi / 6) / 1944 rad.
  EXPECT_NEAR(f.angular_resolution(), (kPi / 6) / 1944, 1e-18);
  f.res_y = 5000;  // now y is finer: 40 deg / 5000
  EXPECT_NEAR(f.angular_resolution(), 40 * kDeg / 5000, 1e-18);
}

TEST(CheckPoint, DepthOfFieldFaces) {
  EXPECT_EQ(at_origin({0, 0, 0.280 + 1e-7}), PointCheck::kVisible);
  EXPECT_EQ(at_origin({0, 0, 0.280 - 1e-7}), PointCheck::kTooNear);
  EXPECT_EQ(at_origin({0, 0, 0.430 - 1e-7}), PointCheck::kVisible);
  EXPECT_EQ(at_origin({0, 0, 0.430 + 1e-7}), PointCheck::kTooFar);
  EXPECT_EQ(at_origin({0, 0, -0.35}), PointCheck::kTooNear);  // behind the device
}

TEST(CheckPoint, FieldOfViewFacesX) {
  const double z = 0.35;
  const double edge = z * kTan15;  // atan(x / z) = 15 deg = fov_x / 2
  for (double sign : {1.0, -1.0}) {
    EXPECT_EQ(at_origin({sign * edge * (1 - 1e-6), 0, z}), PointCheck::kVisible);
    EXPECT_EQ(at_origin({sign * edge * (1 + 1e-6), 0, z}), PointCheck::kOutsideFovX);
  }
}

TEST(CheckPoint, FieldOfViewFacesY) {
  const double z = 0.30;
  const double edge = z * kTan20;  // atan(y / z) = 20 deg = fov_y / 2
  for (double sign : {1.0, -1.0}) {
    EXPECT_EQ(at_origin({0, sign * edge * (1 - 1e-6), z}), PointCheck::kVisible);
    EXPECT_EQ(at_origin({0, sign * edge * (1 + 1e-6), z}), PointCheck::kOutsideFovY);
  }
  // 17 deg vertical is inside fov_y / 2 = 20 but would be outside fov_x / 2 = 15.
  EXPECT_EQ(at_origin({0, z * std::tan(17 * kDeg), z}), PointCheck::kVisible);
  EXPECT_EQ(at_origin({z * std::tan(17 * kDeg), 0, z}), PointCheck::kOutsideFovX);
}

TEST(CheckPoint, FrustumInTheDeviceFrame) {
  // Device at o = (1, 2, 3) rotated -90 deg about y: its z axis is world -x, its x axis world +z.
  const Vec3 o(1, 2, 3);
  const Pose pose(o, Quat(Eigen::AngleAxisd(-kPi / 2, Vec3::UnitY())));
  const double z = 0.35;
  const Vec3 n(1, 0, 0);  // faces the device
  const auto check = [&](const Vec3& p) {
    return check_point(gocator_frustum(), pose, p, n, loose_spec());
  };
  EXPECT_EQ(check(o + Vec3(-z, 0, 0)), PointCheck::kVisible);
  EXPECT_EQ(check(o + Vec3(z, 0, 0)), PointCheck::kTooNear);  // behind it
  EXPECT_EQ(check(o + Vec3(-z, 0, z * kTan15 * (1 - 1e-6))), PointCheck::kVisible);
  EXPECT_EQ(check(o + Vec3(-z, 0, z * kTan15 * (1 + 1e-6))), PointCheck::kOutsideFovX);
  EXPECT_EQ(check(o + Vec3(-z, z * kTan20 * (1 - 1e-6), 0)), PointCheck::kVisible);
  EXPECT_EQ(check(o + Vec3(-z, -z * kTan20 * (1 + 1e-6), 0)), PointCheck::kOutsideFovY);
  EXPECT_EQ(check(o + Vec3(-0.281, 0, 0)), PointCheck::kVisible);
  EXPECT_EQ(check(o + Vec3(-0.279, 0, 0)), PointCheck::kTooNear);
  EXPECT_EQ(check(o + Vec3(-0.431, 0, 0)), PointCheck::kTooFar);
}

TEST(CheckPoint, Incidence) {
  const Vec3 p(0, 0, 0.35);  // o - p = (0, 0, -0.35): the angle to n is the tilt of n from -z
  const auto tilted = [](double deg) {
    return Vec3(std::sin(deg * kDeg), 0, -std::cos(deg * kDeg));
  };
  EXPECT_EQ(at_origin(p, tilted(69.9)), PointCheck::kVisible);
  EXPECT_EQ(at_origin(p, tilted(70.1)), PointCheck::kIncidence);
  EXPECT_EQ(at_origin(p, tilted(-69.9)), PointCheck::kVisible);
  EXPECT_EQ(at_origin(p, tilted(-70.1)), PointCheck::kIncidence);
  // Off-axis point: the angle is to the direction o - p, not to the optical axis. At 10 deg off
  // axis, a normal tilted 65 deg away from the device (75 deg incidence) fails, 65 deg towards it
  // (55 deg incidence) passes.
  const Vec3 q(0.35 * std::tan(10 * kDeg), 0, 0.35);
  EXPECT_EQ(at_origin(q, tilted(65)), PointCheck::kIncidence);
  EXPECT_EQ(at_origin(q, tilted(-65)), PointCheck::kVisible);
}

TEST(CheckPoint, BackFaceRejected) {
  EXPECT_EQ(at_origin({0, 0, 0.35}, Vec3(0, 0, 1)), PointCheck::kIncidence);
  EXPECT_EQ(at_origin({0, 0, 0.35}, Vec3(1, 0, 0)), PointCheck::kIncidence);  // grazing, 90 deg
  MeasurementSpec wide = loose_spec();
  wide.theta_max = 89.999 * kDeg;
  EXPECT_EQ(at_origin({0, 0, 0.35}, Vec3(0, 0, 1), wide), PointCheck::kIncidence);
}

TEST(CheckPoint, ResolutionAtTheLimit) {
  // delta_p = |p - o| dphi / cos(theta) with dphi = (pi / 6) / 1944, |p - o| = 0.35 / cos 10deg
  // (10 deg off axis, o - p tilted 10 deg from -z towards -x) and theta = 60 deg (normal tilted
  // 50 deg from -z towards +x).
  const double dphi = (kPi / 6) / 1944;
  const Vec3 p(0.35 * std::tan(10 * kDeg), 0, 0.35);
  const double dist = 0.35 / std::cos(10 * kDeg);
  const Vec3 n(std::sin(50 * kDeg), 0, -std::cos(50 * kDeg));  // 60 deg from o - p
  const double delta_p = dist * dphi / std::cos(60 * kDeg);
  MeasurementSpec s;
  s.theta_max = 70 * kDeg;
  s.delta_max = delta_p * (1 + 1e-9);
  EXPECT_EQ(at_origin(p, n, s), PointCheck::kVisible);
  s.delta_max = delta_p * (1 - 1e-9);
  EXPECT_EQ(at_origin(p, n, s), PointCheck::kResolution);
  // Sanity of the hand numbers: about 0.19 mm.
  EXPECT_NEAR(delta_p, 0.35 / 0.98480775 * 2.693409e-4 * 2, 1e-9);
}

TEST(CheckPoint, FirstFailingTestIsReported) {
  // Too near and outside the FOV and back-facing: depth comes first.
  EXPECT_EQ(at_origin({1, 0, 0.1}, Vec3(0, 0, 1)), PointCheck::kTooNear);
  // Outside fov_x and fov_y: x comes first.
  EXPECT_EQ(at_origin({0.2, 0.2, 0.35}), PointCheck::kOutsideFovX);
  // Back face and beyond resolution: incidence first.
  MeasurementSpec tight;
  tight.delta_max = 1e-6;
  EXPECT_EQ(at_origin({0, 0, 0.35}, Vec3(0, 0, 1), tight), PointCheck::kIncidence);
  EXPECT_EQ(at_origin({0, 0, 0.35}, kFacing, tight), PointCheck::kResolution);
  EXPECT_STREQ(to_string(PointCheck::kOutsideFovY), "outside fov_y");
}

TEST(PreparedDevice, BoxClassificationAgreesWithThePointTests) {
  // Oracle: check() on the box's 8 corners and on random points inside it. A box the
  // classification calls inside must have every point pass the frustum tests (and the
  // frustum-free test must give check()'s answer); one it calls outside must have every point fail
  // one of them. And it must not be needlessly coarse: a box whose corners all pass by 1 um is
  // inside (the frustum is convex), one whose corners all fail the same face by 1 um is outside.
  const Pose pose(Vec3(0.01, -0.02, 0.03),
                  Quat(Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized())));
  const PreparedDevice dev(gocator_frustum(), pose, loose_spec());
  const auto frustum_fail = [](PointCheck c) {
    return c == PointCheck::kTooNear || c == PointCheck::kTooFar || c == PointCheck::kOutsideFovX ||
           c == PointCheck::kOutsideFovY;
  };
  // The six faces as signed forms of the device-frame point q (<= 0 passes), for the oracle.
  const auto faces = [&](const Vec3& p) {
    const Vec3 q = pose.inverse().apply(p);
    return std::array<double, 6>{0.280 - q.z(),          q.z() - 0.430,
                                 q.x() - q.z() * kTan15, -q.x() - q.z() * kTan15,
                                 q.y() - q.z() * kTan20, -q.y() - q.z() * kTan20};
  };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int counts[3] = {0, 0, 0}, must_inside = 0, must_outside = 0;
  for (int k = 0; k < 3000; ++k) {
    const double size = 1e-4 * std::pow(1e3, u(rng));  // 0.1 mm to 100 mm
    const Vec3 q(0.25 * (2 * u(rng) - 1), 0.3 * (2 * u(rng) - 1), 0.2 + 0.3 * u(rng));
    const Vec3 c = pose.apply(q);
    const Vec3 lo = c - size * Vec3(u(rng), u(rng), u(rng)),
               hi = c + size * Vec3(u(rng), u(rng), u(rng));
    const auto side = dev.classify_box(lo, hi);
    ++counts[static_cast<int>(side)];
    std::vector<Vec3> pts;
    for (int corner = 0; corner < 8; ++corner) {
      pts.emplace_back(corner & 1 ? hi.x() : lo.x(), corner & 2 ? hi.y() : lo.y(),
                       corner & 4 ? hi.z() : lo.z());
    }
    bool corners_in = true;
    std::array<bool, 6> face_out{true, true, true, true, true, true};
    for (const Vec3& p : pts) {
      const auto f = faces(p);
      for (int i = 0; i < 6; ++i) {
        corners_in = corners_in && f[i] < -1e-6;
        face_out[i] = face_out[i] && f[i] > 1e-6;
      }
    }
    if (corners_in) {
      ++must_inside;
      EXPECT_EQ(side, PreparedDevice::BoxSide::kInside) << "box " << k;
    }
    if (std::find(face_out.begin(), face_out.end(), true) != face_out.end()) {
      ++must_outside;
      EXPECT_EQ(side, PreparedDevice::BoxSide::kOutside) << "box " << k;
    }
    for (int i = 0; i < 50; ++i) {
      pts.emplace_back(lo + (hi - lo).cwiseProduct(Vec3(u(rng), u(rng), u(rng))));
    }
    for (const Vec3& p : pts) {
      const Vec3 n = (pose.position - p).normalized();
      const PointCheck full = dev.check(p, n);
      if (side == PreparedDevice::BoxSide::kInside) {
        EXPECT_FALSE(frustum_fail(full)) << "box " << k;
        EXPECT_EQ(dev.check_inside_frustum(p, n), full) << "box " << k;
      } else if (side == PreparedDevice::BoxSide::kOutside) {
        EXPECT_TRUE(frustum_fail(full)) << "box " << k;
      }
    }
  }
  EXPECT_GT(must_inside, 100);
  EXPECT_GT(must_outside, 100);
  EXPECT_GT(counts[static_cast<int>(PreparedDevice::BoxSide::kPartial)], 100);
}

TEST(PreparedDevice, ShortcutsAgreeWithThePlainFormulas) {
  // Oracle: the SPEC 4 tests written out plainly (atan of the device coordinates, the incidence
  // angle by acos, delta_p = dist dphi / cos theta), on random points and normals, many of them
  // within 1e-7 rad of theta_max, where the shortcuts of check() must not change any answer.
  const Pose pose(Vec3(-0.02, 0.01, 0.05),
                  Quat(Eigen::AngleAxisd(-0.3, Vec3(2, -1, 1).normalized())));
  MeasurementSpec spec;
  spec.delta_max = 0.25e-3;
  spec.theta_max = 70 * kDeg;
  const Frustum f = gocator_frustum();
  const PreparedDevice dev(f, pose, spec);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int near_limit = 0, visible = 0, agreed = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 q(0.1 * (2 * u(rng) - 1), 0.12 * (2 * u(rng) - 1), 0.3 + 0.1 * u(rng));
    const Vec3 p = pose.apply(q);
    const Vec3 to_o = (pose.position - p).normalized();
    const Vec3 side = to_o.unitOrthogonal();
    const double theta = k % 2 ? spec.theta_max + 1e-7 * (2 * u(rng) - 1) : 3.0 * u(rng);
    const Vec3 n = std::cos(theta) * to_o + std::sin(theta) * side;
    const double incidence = std::acos(std::clamp(n.dot(to_o), -1.0, 1.0));
    const double dist = (p - pose.position).norm();
    const bool in_frustum = std::abs(std::atan(q.x() / q.z())) <= f.fov_x / 2 &&
                            std::abs(std::atan(q.y() / q.z())) <= f.fov_y / 2;
    const double delta = dist * f.angular_resolution() / std::cos(incidence);
    if (std::abs(incidence - spec.theta_max) < 1e-9) continue;  // the oracle's own rounding
    near_limit += std::abs(incidence - spec.theta_max) < 2e-7 ? 1 : 0;
    const bool expect = in_frustum && incidence < spec.theta_max && delta <= spec.delta_max;
    const PointCheck got = dev.check(p, n);
    visible += got == PointCheck::kVisible ? 1 : 0;
    EXPECT_EQ(got == PointCheck::kVisible, expect) << "point " << k;
    if (in_frustum) {
      EXPECT_EQ(dev.check_inside_frustum(p, n), got) << "point " << k;
    }
    ++agreed;
  }
  EXPECT_GT(near_limit, 5000);
  EXPECT_GT(visible, 1000);
  EXPECT_GT(agreed, 19000);
}

TEST(PreparedDevice, ResolutionShortcutAgreesWithTheDivision) {
  // Oracle: the resolution test as a division, dist dphi / cos(theta) > delta_max with cos(theta)
  // = nd / dist, the spec's expression in double arithmetic. delta_max is set per point at that
  // point's own delta_p times 1 + eps, eps from 1e-6 down to 0 either side, so that any shortcut
  // of check() (its early incidence rejection, or a future division-free test with a margin)
  // must leave the borderline answers as the division gives them.
  const Pose pose(Vec3(0.03, 0.02, -0.01),
                  Quat(Eigen::AngleAxisd(0.7, Vec3(-1, 2, 2).normalized())));
  const Frustum f = gocator_frustum();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double eps[] = {1e-6, 1e-8, 3e-9, 1e-9, 1e-10, 1e-12, 1e-15, 0.0};
  int visible = 0, resolution = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 q(0.1 * (2 * u(rng) - 1), 0.12 * (2 * u(rng) - 1), 0.3 + 0.1 * u(rng));
    const Vec3 p = pose.apply(q);
    const Vec3 to_o = (pose.position - p).normalized();
    const double theta = 65 * kDeg * u(rng);  // well inside theta_max: resolution decides
    const Vec3 n = std::cos(theta) * to_o + std::sin(theta) * to_o.unitOrthogonal();
    const Vec3 d = p - pose.position;
    const double nd = -n.dot(d), dist = std::sqrt(d.squaredNorm());
    const double cos_theta = nd / dist;
    const double delta_p = dist * f.angular_resolution() / cos_theta;
    MeasurementSpec spec;
    spec.theta_max = 70 * kDeg;
    const double e = eps[k % 8] * (k % 16 < 8 ? 1.0 : -1.0);
    spec.delta_max = delta_p * (1.0 + e);
    const PreparedDevice dev(f, pose, spec);
    const bool expect = !(dist * f.angular_resolution() / cos_theta > spec.delta_max);
    const PointCheck got = dev.check_inside_frustum(p, n);
    EXPECT_EQ(got, expect ? PointCheck::kVisible : PointCheck::kResolution) << "point " << k;
    visible += got == PointCheck::kVisible ? 1 : 0;
    resolution += got == PointCheck::kResolution ? 1 : 0;
  }
  EXPECT_GT(visible, 9000);
  EXPECT_GT(resolution, 7000);
}

TEST(Gocator, MatchesTableI) {
  const ScannerModel g = ScannerModel::gocator3520();
  EXPECT_EQ(g.validate(), "");
  EXPECT_EQ(g.name, "gocator3520");
  EXPECT_EQ(g.fusion, CameraFusion::kAny);
  EXPECT_DOUBLE_EQ(g.delta_min, 0.08e-3);
  ASSERT_TRUE(g.projector.has_value());
  ASSERT_EQ(g.cameras.size(), 2u);
  ASSERT_EQ(g.devices().size(), 3u);
  EXPECT_EQ(g.devices()[0], &*g.projector);
  for (const Device* d : g.devices()) {
    EXPECT_NEAR(d->frustum.fov_x, 30 * kDeg, 1e-15);
    EXPECT_NEAR(d->frustum.fov_y, 40 * kDeg, 1e-15);
    EXPECT_DOUBLE_EQ(d->frustum.z_near, 0.280);
    EXPECT_DOUBLE_EQ(d->frustum.z_far, 0.430);
    EXPECT_EQ(d->frustum.res_x, 1944);
    EXPECT_EQ(d->frustum.res_y, 2592);
  }
  EXPECT_EQ(&g.reference_frustum(), &g.projector->frustum);
  EXPECT_TRUE(g.projector->pose.position.isZero());
  EXPECT_TRUE(g.projector->pose.z_axis().isApprox(Vec3::UnitZ()));
  // Baseline 180 mm along x.
  EXPECT_NEAR((g.cameras[1].pose.position - g.cameras[0].pose.position).norm(), 0.180, 1e-15);
}

TEST(Gocator, CameraAxesCrossTheProjectorAxisAt361mm) {
  const ScannerModel g = ScannerModel::gocator3520();
  for (const Device& c : g.cameras) {
    const Vec3 o = c.pose.position;
    const Vec3 z = c.pose.z_axis();
    EXPECT_NEAR(std::abs(o.x()), 0.09, 1e-15);
    EXPECT_NEAR(o.y(), 0.0, 1e-15);
    EXPECT_NEAR(o.z(), 0.0, 1e-15);
    EXPECT_NEAR(z.y(), 0.0, 1e-15);
    // The axis turns towards the projector axis by 14 deg: angle(z, +z) = 14 deg.
    EXPECT_NEAR(std::acos(z.z()), 14 * kDeg, 1e-12);
    // Where it meets x = 0: o + t z with t = -o_x / z_x.
    const double t = -o.x() / z.x();
    EXPECT_GT(t, 0.0);
    EXPECT_NEAR(t * z.z(), 0.360970284018226, 1e-9);  // 0.09 / tan(14 deg)
    // The camera's y axis stays the scanner's y axis (turned about its own y).
    EXPECT_TRUE((c.pose.orientation * Vec3::UnitY()).isApprox(Vec3::UnitY(), 1e-15));
  }
  // The crossing point is at the middle of each camera's DOF: 0.09 / sin 14 deg = 372 mm.
  const Vec3 cross(0, 0, 0.360970284018226);
  MeasurementSpec s;
  for (const Device& c : g.cameras) {
    EXPECT_EQ(check_point(c.frustum, c.pose, cross, kFacing, s), PointCheck::kVisible);
  }
}

TEST(Validate, FrustumReasonsInWords) {
  Frustum f = gocator_frustum();
  EXPECT_EQ(f.validate(), "");
  f.z_near = 0.430;
  f.z_far = 0.280;
  EXPECT_EQ(f.validate(), "z_near (430 mm) must be less than z_far (280 mm)");
  f.z_far = 0.430;
  EXPECT_THAT(f.validate(), HasSubstr("must be less than z_far"));  // equal is rejected too
  f = gocator_frustum();
  f.z_near = 0.0;
  EXPECT_THAT(f.validate(), HasSubstr("z_near (0 mm) must be positive"));
  f = gocator_frustum();
  f.fov_x = 0.0;
  EXPECT_THAT(f.validate(), HasSubstr("fov_x (0 deg)"));
  f.fov_x = -0.1;
  EXPECT_THAT(f.validate(), HasSubstr("fov_x"));
  f.fov_x = kPi;
  EXPECT_THAT(f.validate(), HasSubstr("fov_x (180 deg) must be between 0 and 180 deg"));
  f = gocator_frustum();
  f.fov_y = 180 * kDeg;
  EXPECT_THAT(f.validate(), HasSubstr("fov_y"));
  f.fov_y = 179.9 * kDeg;
  EXPECT_EQ(f.validate(), "");
  f = gocator_frustum();
  f.res_x = 0;
  EXPECT_THAT(f.validate(), HasSubstr("res_x (0 pixels) must be positive"));
  f = gocator_frustum();
  f.res_y = -3;
  EXPECT_THAT(f.validate(), HasSubstr("res_y (-3 pixels)"));
}

TEST(Validate, SpecAndScanner) {
  MeasurementSpec s;
  EXPECT_EQ(s.validate(), "");
  s.delta_max = 0.0;
  EXPECT_THAT(s.validate(), HasSubstr("delta_max"));
  s = MeasurementSpec();
  s.theta_max = 90 * kDeg;
  EXPECT_THAT(s.validate(), HasSubstr("theta_max (90 deg)"));

  ScannerModel g = ScannerModel::gocator3520();
  g.cameras[1].frustum.z_far = 0.1;
  EXPECT_EQ(g.validate(),
            "device 'camera_right': z_near (280 mm) must be less than z_far (100 mm)");
  g = ScannerModel::gocator3520();
  g.projector->frustum.res_x = 0;
  EXPECT_THAT(g.validate(), HasSubstr("device 'projector': res_x"));
  g = ScannerModel::gocator3520();
  g.delta_min = -1e-3;
  EXPECT_THAT(g.validate(), HasSubstr("delta_min"));
  g = ScannerModel::gocator3520();
  g.cameras.clear();
  EXPECT_THAT(g.validate(), HasSubstr("no camera"));
  // A projector alone is not a scanner; a camera alone is.
  g.projector.reset();
  EXPECT_THROW((void)g.reference_frustum(), Error);
  g.cameras.push_back(Device{"cam", Pose(), gocator_frustum()});
  EXPECT_EQ(g.validate(), "");
  EXPECT_EQ(&g.reference_frustum(), &g.cameras[0].frustum);
}

// ---------------------------------------------------------------------------------------------
// YAML

std::filesystem::path data_dir() {
  return std::filesystem::path(SIGHTLINE_SOURCE_DIR) / "data/sensors";
}

class TempYaml {
 public:
  explicit TempYaml(const std::string& text) {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("sightline_test_sensor_" + std::to_string(::getpid()) + "_" +
             std::to_string(counter++) + ".yaml");
    std::ofstream(path_) << text;
  }
  ~TempYaml() { std::filesystem::remove(path_); }
  [[nodiscard]] const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

void expect_same(const ScannerModel& a, const ScannerModel& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.fusion, b.fusion);
  EXPECT_NEAR(a.delta_min, b.delta_min, 1e-15);
  ASSERT_EQ(a.projector.has_value(), b.projector.has_value());
  ASSERT_EQ(a.cameras.size(), b.cameras.size());
  const auto da = a.devices();
  const auto db = b.devices();
  for (std::size_t i = 0; i < da.size(); ++i) {
    SCOPED_TRACE(da[i]->name);
    EXPECT_EQ(da[i]->name, db[i]->name);
    EXPECT_TRUE(da[i]->pose.position.isApprox(db[i]->pose.position, 1e-12) ||
                (da[i]->pose.position - db[i]->pose.position).norm() < 1e-12);
    EXPECT_LT(da[i]->pose.orientation.angularDistance(db[i]->pose.orientation), 1e-12);
    const Frustum& fa = da[i]->frustum;
    const Frustum& fb = db[i]->frustum;
    EXPECT_NEAR(fa.fov_x, fb.fov_x, 1e-14);
    EXPECT_NEAR(fa.fov_y, fb.fov_y, 1e-14);
    EXPECT_NEAR(fa.z_near, fb.z_near, 1e-15);
    EXPECT_NEAR(fa.z_far, fb.z_far, 1e-15);
    EXPECT_EQ(fa.res_x, fb.res_x);
    EXPECT_EQ(fa.res_y, fb.res_y);
  }
}

TEST(Yaml, GocatorFileEqualsThePreset) {
  expect_same(load_scanner_yaml(data_dir() / "gocator3520.yaml"), ScannerModel::gocator3520());
}

TEST(Yaml, StructuredLightShorthandEqualsThePreset) {
  const TempYaml f(R"(name: gocator3520
delta_min: 0.00008
frustum: {fov_x_deg: 30, fov_y_deg: 40, z_near: 0.28, z_far: 0.43, res_x: 1944, res_y: 2592}
structured_light: {baseline: 0.18, vergence_deg: 14}
)");
  expect_same(load_scanner_yaml(f.path()), ScannerModel::gocator3520());
}

TEST(Yaml, StereoPairAndSingleCamera) {
  const ScannerModel st = load_scanner_yaml(data_dir() / "stereo_pair.yaml");
  EXPECT_EQ(st.fusion, CameraFusion::kAll);
  EXPECT_FALSE(st.projector.has_value());
  ASSERT_EQ(st.cameras.size(), 2u);
  for (const Device& c : st.cameras) {
    const Vec3 z = c.pose.z_axis();
    const double t = -c.pose.position.x() / z.x();
    EXPECT_NEAR(t * z.z(), 0.34027690917706255, 1e-9);  // 0.06 / tan(10 deg)
    EXPECT_NEAR(c.frustum.fov_x, 40 * kDeg, 1e-14);
  }
  EXPECT_EQ(&st.reference_frustum(), &st.cameras[0].frustum);

  const ScannerModel one = load_scanner_yaml(data_dir() / "single_camera.yaml");
  EXPECT_EQ(one.name, "single_camera");
  EXPECT_FALSE(one.projector.has_value());
  ASSERT_EQ(one.cameras.size(), 1u);
  EXPECT_EQ(one.cameras[0].name, "camera");
  EXPECT_NEAR(one.cameras[0].frustum.z_far, 0.6, 1e-15);
  EXPECT_EQ(one.cameras[0].frustum.res_y, 1200);
}

TEST(Yaml, PoseConventionsAndOverrides) {
  // rpy about fixed axes, R = Rz(yaw) Ry(pitch) Rx(roll): yaw 90 maps x to y; a quaternion
  // (w, x, y, z) = (cos 45, 0, 0, sin 45) is the same rotation. Per-device frustum overrides.
  const TempYaml f(R"(fusion: all
frustum: {fov_x_deg: 30, fov_y_deg: 40, z_near: 0.28, z_far: 0.43, res_x: 100, res_y: 100}
projector:
  frustum: {z_far: 0.5}
cameras:
  - pose: {position: [1, 2, 3], rpy_deg: [0, 0, 90]}
  - pose: {quaternion: {w: 0.70710678, x: 0, y: 0, z: 0.70710678}}
  - pose: {rpy_deg: [90, 0, 0]}
    frustum: {res_x: 7}
)");
  const ScannerModel s = load_scanner_yaml(f.path());
  EXPECT_EQ(s.name, f.path().stem().string());  // default name: the file's stem
  EXPECT_EQ(s.fusion, CameraFusion::kAll);
  ASSERT_TRUE(s.projector.has_value());
  EXPECT_DOUBLE_EQ(s.projector->frustum.z_far, 0.5);
  EXPECT_DOUBLE_EQ(s.projector->frustum.z_near, 0.28);
  ASSERT_EQ(s.cameras.size(), 3u);
  EXPECT_EQ(s.cameras[0].name, "camera_0");
  EXPECT_TRUE(s.cameras[0].pose.position.isApprox(Vec3(1, 2, 3)));
  EXPECT_TRUE((s.cameras[0].pose.orientation * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-12));
  EXPECT_TRUE((s.cameras[1].pose.orientation * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-8));
  // Roll 90 about x maps y to z and z to -y.
  EXPECT_TRUE(s.cameras[2].pose.z_axis().isApprox(-Vec3::UnitY(), 1e-12));
  EXPECT_EQ(s.cameras[2].frustum.res_x, 7);
  EXPECT_EQ(s.cameras[1].frustum.res_x, 100);
  EXPECT_DOUBLE_EQ(s.cameras[1].frustum.z_far, 0.43);
}

std::string load_error(const std::string& text) {
  const TempYaml f(text);
  try {
    (void)load_scanner_yaml(f.path());
  } catch (const Error& e) {
    const std::string msg = e.what();
    // Every error names the file first.
    EXPECT_EQ(msg.rfind(f.path().string() + ": ", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    return msg;
  }
  ADD_FAILURE() << "no error for:\n" << text;
  return {};
}

constexpr const char* kFrustum =
    "frustum: {fov_x_deg: 30, fov_y_deg: 40, z_near: 0.28, z_far: 0.43, res_x: 10, res_y: 10}\n";

TEST(Yaml, Errors) {
  const std::string cams = "cameras:\n  - name: c\n";
  EXPECT_THAT(load_error(std::string(kFrustum) + cams + "colour: red\n"),
              HasSubstr("unknown key 'colour'"));
  EXPECT_THAT(load_error(std::string(kFrustum) + "cameras:\n  - {name: c, lens: 3}\n"),
              HasSubstr("unknown key 'lens' in cameras[0]"));
  EXPECT_THAT(load_error("frustum: {fov_x: 30}\n" + cams),
              HasSubstr("unknown key 'fov_x' in frustum"));
  EXPECT_THAT(load_error(std::string(kFrustum) + cams + "fusion: most\n"),
              HasSubstr("fusion must be 'any' or 'all' (got 'most')"));
  EXPECT_THAT(load_error("frustum: {fov_x_deg: 30}\n" + cams),
              HasSubstr("device 'c': frustum key 'fov_y_deg' is missing"));
  EXPECT_THAT(load_error(std::string(kFrustum) + "cameras:\n  - frustum: {z_near: near}\n"),
              HasSubstr("z_near must be a number (got 'near')"));
  EXPECT_THAT(load_error(std::string(kFrustum) + "cameras:\n  - frustum: {z_near: 0.5}\n"),
              HasSubstr("device 'camera_0': z_near (500 mm) must be less than z_far (430 mm)"));
  EXPECT_THAT(load_error(std::string(kFrustum) + "cameras:\n  - frustum: {fov_x_deg: 180}\n"),
              HasSubstr("fov_x (180 deg)"));
  EXPECT_THAT(load_error(std::string(kFrustum) + "cameras:\n  - frustum: {res_y: 0}\n"),
              HasSubstr("res_y (0 pixels) must be positive"));
  EXPECT_THAT(load_error(std::string(kFrustum) + "cameras: []\n"), HasSubstr("no camera"));
  EXPECT_THAT(load_error(kFrustum), HasSubstr("no cameras"));
  EXPECT_THAT(load_error(std::string(kFrustum) + "cameras:\n  - pose: {position: [1, 2]}\n"),
              HasSubstr("position must be a list of 3 numbers"));
  EXPECT_THAT(
      load_error(
          std::string(kFrustum) +
          "cameras:\n  - pose: {rpy_deg: [0, 0, 0], quaternion: {w: 1, x: 0, y: 0, z: 0}}\n"),
      HasSubstr("both rpy_deg and quaternion"));
  EXPECT_THAT(load_error(std::string(kFrustum) +
                         "cameras:\n  - pose: {quaternion: {w: 2, x: 0, y: 0, z: 0}}\n"),
              HasSubstr("not a unit quaternion"));
  EXPECT_THAT(load_error(std::string(kFrustum) + "cameras:\n  - {name: a}\n  - {name: a}\n"),
              HasSubstr("two devices are named 'a'"));
  EXPECT_THAT(load_error(std::string(kFrustum) + cams +
                         "structured_light: {baseline: 0.1, vergence_deg: 5}\n"),
              HasSubstr("give one or the other"));
  EXPECT_THAT(load_error(std::string(kFrustum) + "structured_light: {baseline: 0.1}\n"),
              HasSubstr("structured_light is missing 'vergence_deg'"));
  EXPECT_THAT(
      load_error(std::string(kFrustum) + "structured_light: {baseline: 0.1, vergence: 5}\n"),
      HasSubstr("unknown key 'vergence' in structured_light"));
  EXPECT_THAT(load_error(std::string(kFrustum) + cams + "delta_min: -1\n"), HasSubstr("delta_min"));
  EXPECT_THAT(load_error("cameras: [unclosed\n"), HasSubstr("line "));
  EXPECT_THAT(load_error(""), HasSubstr("empty"));
  EXPECT_THAT(load_error("- a\n- b\n"), HasSubstr("must be a map"));
}

TEST(Yaml, MissingFileAndNames) {
  try {
    (void)load_scanner_yaml("/nonexistent/dir/sensor.yaml");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/dir/sensor.yaml: no such sensor file");
  }
  expect_same(scanner_by_name_or_file("gocator3520"), ScannerModel::gocator3520());
  expect_same(scanner_by_name_or_file((data_dir() / "gocator3520.yaml").string()),
              ScannerModel::gocator3520());
  try {
    (void)scanner_by_name_or_file("kinect");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("unknown sensor 'kinect'"));
    EXPECT_THAT(std::string(e.what()), HasSubstr("gocator3520"));
  }
  EXPECT_THAT(scanner_presets(), ::testing::Contains("gocator3520"));
}

}  // namespace
}  // namespace sightline
