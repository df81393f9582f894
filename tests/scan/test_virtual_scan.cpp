// The virtual scanner against analytic oracles: a plane and a sphere at known distance, rays
// intersected in closed form (not through Embree), the SPEC 4 tests of the sensor stage, and the
// noise model's statistics (seeded, so the bounds are fixed and can fail).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "sightline/core/error.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/scan/virtual_scan.hpp"

namespace sightline {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// A scanner h metres above the z = 0 plane, looking straight down (-z).
Pose looking_down(double h) {
  return pose_looking_along(Vec3(0, 0, h), -Vec3::UnitZ());
}

// Scanner with a coarser grid (the Gocator's frustum, 1/8 of its pixels) to keep tests fast.
ScannerModel small_gocator() {
  ScannerModel s = ScannerModel::gocator3520();
  for (Device* d : {&*s.projector, &s.cameras[0], &s.cameras[1]}) {
    d->frustum.res_x = 243;
    d->frustum.res_y = 324;
  }
  return s;
}

ScanOptions exact_options() {
  ScanOptions o;
  o.noise = false;
  o.spec.delta_max = 1e-3;
  o.spec.theta_max = 70 * kDeg;
  return o;
}

// The oracle: per camera pixel, the ray's first intersection with `surface` in closed form
// (returns t, the point and the normal), then the sensor's per-point tests; the projector's line
// of sight is free on a plane and on a convex sphere facing it (its incidence test passes).
template <typename Surface>
std::size_t oracle_count(const ScannerModel& s, const Pose& view, const MeasurementSpec& spec,
                         int step, Surface&& surface) {
  std::size_t count = 0;
  for (const Device& cam : s.cameras) {
    const Frustum& f = cam.frustum;
    const Pose wc = view * cam.pose;
    const Pose wp = view * s.projector->pose;
    const double tx = std::tan(0.5 * f.fov_x), ty = std::tan(0.5 * f.fov_y);
    for (int j = 0; j < f.res_y; j += step)
      for (int i = 0; i < f.res_x; i += step) {
        const Vec3 d = wc.rotation() * Vec3(tx * ((i + 0.5) / f.res_x * 2 - 1),
                                            ty * ((j + 0.5) / f.res_y * 2 - 1), 1)
                                           .normalized();
        Vec3 p, n;
        if (!surface(wc.position, d, p, n)) continue;
        if (check_point(f, wc, p, n, spec) != PointCheck::kVisible) continue;
        if (check_point(s.projector->frustum, wp, p, n, spec) != PointCheck::kVisible) continue;
        ++count;
      }
  }
  return count;
}

TEST(VirtualScan, PlaneCountEqualsThePixelGridOracle) {
  const TriangleMesh plane = shapes::plane(1.0, 1);  // 1 m square at z = 0, normal +z
  const auto caster = make_embree_caster(plane);
  const ScannerModel s = small_gocator();
  for (double h : {0.30, 0.355, 0.42}) {
    for (int step : {1, 3}) {
      ScanOptions o = exact_options();
      o.subsample = step;
      const Pose view = looking_down(h);
      const ScanResult r = scan_views(plane, *caster, s, std::span(&view, 1), o);
      const std::size_t expected =
          oracle_count(s, view, o.spec, step, [](const Vec3& org, const Vec3& d, Vec3& p, Vec3& n) {
            if (!(d.z() < 0)) return false;
            p = org + (-org.z() / d.z()) * d;
            n = Vec3::UnitZ();
            return true;
          });
      ASSERT_GT(expected, 1000u);
      EXPECT_EQ(r.totals.points, expected) << "h " << h << " step " << step;
      EXPECT_EQ(r.views[0].points.size(), expected);
      // Every point lies on the plane (in the part frame) and carries its normal.
      for (std::size_t k = 0; k < r.views[0].points.size(); k += 97) {
        EXPECT_NEAR(view.apply(r.views[0].points[k]).z(), 0.0, 1e-6);
        EXPECT_NEAR((view.rotation() * r.views[0].normals[k]).z(), 1.0, 1e-9);
      }
    }
  }
}

TEST(VirtualScan, SphereCountMatchesTheAnalyticSphere) {
  const double R = 0.05;
  const Vec3 c(0, 0, 0);
  const TriangleMesh sphere = shapes::sphere(R, 6, c);  // 81920 triangles
  const auto caster = make_embree_caster(sphere);
  const ScannerModel s = small_gocator();
  const Pose view = looking_down(0.355 + R);  // the sphere's top at the DOF middle
  const ScanOptions o = exact_options();
  const ScanResult r = scan_views(sphere, *caster, s, std::span(&view, 1), o);
  const std::size_t expected =
      oracle_count(s, view, o.spec, 1, [&](const Vec3& org, const Vec3& d, Vec3& p, Vec3& n) {
        const Vec3 oc = org - c;
        const double b = oc.dot(d), disc = b * b - (oc.squaredNorm() - R * R);
        if (disc < 0) return false;
        p = org + (-b - std::sqrt(disc)) * d;
        n = (p - c).normalized();
        return true;
      });
  ASSERT_GT(expected, 5000u);
  // The icosphere differs from the sphere by under 0.02 % of R: counts agree within 0.5 %.
  EXPECT_NEAR(double(r.totals.points), double(expected), 0.005 * expected);
  // The sphere's far side is never measured: every point faces the scanner.
  for (std::size_t k = 0; k < r.views[0].points.size(); ++k) {
    const Vec3 p = view.apply(r.views[0].points[k]);
    ASSERT_NEAR((p - c).norm(), R, 2e-5);
    ASSERT_GT(p.z(), 0.0);
  }
}

// Range residuals of a noisy scan of a plane at known distance, in units of the model's sigma.
struct Residuals {
  double mean = 0, variance = 0;
  std::size_t n = 0, beyond6 = 0;
};

Residuals plane_residuals(const ScannerModel& s, const ScanResult& r, const Pose& view) {
  Residuals out;
  double sum = 0, sum2 = 0;
  const ViewScan& vs = r.views[0];
  for (std::size_t k = 0; k < vs.points.size(); ++k) {
    const Pose wc = vs.actual * s.cameras[vs.cameras[k]].pose;
    const Vec3 p = vs.actual.apply(vs.points[k]);
    const Vec3 d = (p - wc.position).normalized();  // the noise moves a point along its ray
    const double t_true = -wc.position.z() / d.z();
    const double z = ((p - wc.position).norm() - t_true) / s.noise.sigma(t_true);
    if (std::abs(z) > 6) {
      ++out.beyond6;
      continue;
    }
    sum += z;
    sum2 += z * z;
    ++out.n;
  }
  out.mean = sum / double(out.n);
  out.variance = sum2 / double(out.n) - out.mean * out.mean;
  (void)view;
  return out;
}

TEST(VirtualScan, DepthNoiseHasTheModelsStatistics) {
  const TriangleMesh plane = shapes::plane(1.0, 1);
  const auto caster = make_embree_caster(plane);
  ScannerModel s = small_gocator();
  s.noise.outlier_fraction = 0;
  s.noise.dropout_at_max = 0;
  s.noise.depth_sigma = 50e-6;
  for (double h : {0.30, 0.40}) {
    ScanOptions o = exact_options();
    o.noise = true;
    o.seed = 7;
    const Pose view = looking_down(h);
    const ScanResult r = scan_views(plane, *caster, s, std::span(&view, 1), o);
    const Residuals z = plane_residuals(s, r, view);
    ASSERT_GT(z.n, 50000u);
    // N(0, 1) after scaling by sigma(range): mean within 5 standard errors, variance within 5 of
    // its standard errors (sqrt(2 / n)); beyond 6 sigma: essentially none (2e-9 expected).
    EXPECT_NEAR(z.mean, 0.0, 5.0 / std::sqrt(double(z.n)));
    EXPECT_NEAR(z.variance, 1.0, 5.0 * std::sqrt(2.0 / double(z.n)));
    EXPECT_EQ(z.beyond6, 0u);
    EXPECT_EQ(r.totals.outliers, 0u);
    EXPECT_EQ(r.totals.dropouts, 0u);
  }
}

TEST(VirtualScan, OutliersAndDropoutsFollowTheModel) {
  // A plane tilted by 62 deg: incidence from about 50 to 70 deg, across the dropout ramp.
  TriangleMesh plane = shapes::plane(1.5, 1);
  plane.transform(Pose(Vec3::Zero(), Quat(Eigen::AngleAxisd(62 * kDeg, Vec3::UnitY()))));
  const auto caster = make_embree_caster(plane);
  ScannerModel s = small_gocator();
  s.noise.outlier_fraction = 0.01;
  s.noise.dropout_start = 55 * kDeg;
  s.noise.dropout_at_max = 0.8;
  const Pose view = looking_down(0.355);
  ScanOptions exact = exact_options();
  exact.spec.delta_max = 5e-3;  // the coarse test grid resolves 1.6 mm at 62 deg
  const ScanResult clean = scan_views(plane, *caster, s, std::span(&view, 1), exact);
  ScanOptions noisy = exact;
  noisy.noise = true;
  noisy.seed = 3;
  const ScanResult r = scan_views(plane, *caster, s, std::span(&view, 1), noisy);
  // Expected dropouts: the model's probability summed over the exact scan's points, at the
  // larger of the camera's and the projector's incidence angles.
  double expected = 0, var = 0;
  const ViewScan& vc = clean.views[0];
  for (std::size_t k = 0; k < vc.points.size(); ++k) {
    const Vec3 p = view.apply(vc.points[k]);
    const Vec3 n = view.rotation() * vc.normals[k];
    const Vec3 cam = (view * s.cameras[vc.cameras[k]].pose).position;
    const Vec3 proj = view.position;
    const double theta = std::max(std::acos(n.dot((cam - p).normalized())),
                                  std::acos(n.dot((proj - p).normalized())));
    const double q = s.noise.dropout(theta, exact.spec.theta_max);
    expected += q;
    var += q * (1 - q);
  }
  ASSERT_GT(vc.points.size(), 10000u)
      << clean.totals.camera_rejects << " " << clean.totals.projector_rejects << " "
      << clean.totals.misses;
  ASSERT_GT(expected, 1000.0);
  ASSERT_LT(expected, 0.9 * double(vc.points.size()));
  EXPECT_EQ(r.totals.dropouts + r.totals.points, clean.totals.points);
  EXPECT_NEAR(double(r.totals.dropouts), expected, 5 * std::sqrt(var));
  // Outliers: 1 % of the kept points (binomial, 5 sigma).
  const double n = double(r.totals.points);
  EXPECT_NEAR(double(r.totals.outliers), 0.01 * n, 5 * std::sqrt(n * 0.01 * 0.99));
}

TEST(VirtualScan, SameSeedSameCloudForAnyThreadCount) {
  const TriangleMesh sphere = shapes::sphere(0.05, 4);
  const auto caster = make_embree_caster(sphere);
  const ScannerModel s = small_gocator();
  const Pose views[2] = {looking_down(0.405),
                         pose_looking_along(Vec3(0.3, 0, 0.25), Vec3(-0.3, 0, -0.25).normalized())};
  ScanOptions o;
  o.seed = 11;
  o.pose_error_position = 6e-3;
  o.pose_error_angle = 0.4 * kDeg;
  o.threads = 1;
  const ScanResult a = scan_views(sphere, *caster, s, views, o);
  for (int threads : {2, 3, 8}) {  // more threads than cores: other chunkings of the rows
    o.threads = threads;
    const ScanResult b = scan_views(sphere, *caster, s, views, o);
    for (int v = 0; v < 2; ++v) {
      ASSERT_EQ(a.views[v].points.size(), b.views[v].points.size());
      ASSERT_GT(a.views[v].points.size(), 1000u);
      for (std::size_t k = 0; k < a.views[v].points.size(); ++k) {
        ASSERT_EQ(a.views[v].points[k], b.views[v].points[k]) << threads;
        ASSERT_EQ(a.views[v].normals[k], b.views[v].normals[k]) << threads;
      }
      EXPECT_EQ(a.views[v].cameras, b.views[v].cameras);
      EXPECT_EQ(a.views[v].counts.shadowed, b.views[v].counts.shadowed);
      EXPECT_EQ(a.views[v].counts.dropouts, b.views[v].counts.dropouts);
    }
  }
  o.seed = 12;
  const ScanResult c = scan_views(sphere, *caster, s, views, o);
  for (int v = 0; v < 2; ++v) EXPECT_NE(a.views[v].actual.position, c.views[v].actual.position);
}

TEST(VirtualScan, PoseErrorHasTheGivenSize) {
  for (std::size_t v = 0; v < 20; ++v) {
    const Pose e = pose_error(5, v, 6e-3, 0.4 * kDeg);
    EXPECT_NEAR(e.position.norm(), 6e-3, 1e-12);
    EXPECT_NEAR(Eigen::AngleAxisd(e.orientation).angle(), 0.4 * kDeg, 1e-12);
  }
  EXPECT_NE(pose_error(5, 0, 6e-3, 0).position, pose_error(5, 1, 6e-3, 0).position);
}

TEST(VirtualScan, BadOptionsAndPosesAreRefused) {
  const TriangleMesh plane = shapes::plane(1.0, 1);
  const auto caster = make_embree_caster(plane);
  const ScannerModel s = small_gocator();
  const Pose view = looking_down(0.355);
  ScanOptions o;
  o.subsample = 0;
  EXPECT_THROW((void)scan_views(plane, *caster, s, std::span(&view, 1), o), Error);
  o = ScanOptions{};
  o.pose_error_position = -1;
  EXPECT_THROW((void)scan_views(plane, *caster, s, std::span(&view, 1), o), Error);
  Pose bad = view;
  bad.position.x() = std::nan("");
  EXPECT_THROW((void)scan_views(plane, *caster, s, std::span(&bad, 1), ScanOptions{}), Error);
  ScannerModel noisy = s;
  noisy.noise.depth_sigma = -1;
  EXPECT_THROW((void)scan_views(plane, *caster, noisy, std::span(&view, 1), ScanOptions{}), Error);
}

TEST(VirtualScan, NoiseKeysOfTheSensorYaml) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("sightline_noise_" + std::to_string(::getpid()) + ".yaml");
  const std::string head =
      "frustum: {fov_x_deg: 30, fov_y_deg: 40, z_near: 0.28, z_far: 0.43, res_x: 1944, res_y: "
      "2592}\nstructured_light: {baseline: 0.18, vergence_deg: 14}\n";
  std::ofstream(path) << head
                      << "noise: {depth_sigma: 0.00005, dropout_start_deg: 50, outlier_fraction: "
                         "0.001}\n";
  const ScannerModel s = load_scanner_yaml(path);
  EXPECT_DOUBLE_EQ(s.noise.depth_sigma, 5e-5);
  EXPECT_NEAR(s.noise.dropout_start, 50 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(s.noise.outlier_fraction, 1e-3);
  EXPECT_DOUBLE_EQ(s.noise.depth_exponent, ScanNoise{}.depth_exponent);  // defaults kept
  // sigma(r) = depth_sigma (r / reference_range)^2: twice the range, four times the noise.
  EXPECT_NEAR(s.noise.sigma(2 * s.noise.reference_range), 4 * 5e-5, 1e-15);
  std::ofstream(path) << head << "noise: {depth_sigm: 0.1}\n";
  EXPECT_THROW((void)load_scanner_yaml(path), Error);
  std::ofstream(path) << head << "noise: {depth_sigma: -0.1}\n";
  try {
    (void)load_scanner_yaml(path);
    ADD_FAILURE() << "negative sigma accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("noise.depth_sigma"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace sightline
