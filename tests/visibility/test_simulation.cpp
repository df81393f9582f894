// Dense simulation against analytic geometry. The oracle is written here from SPEC 4 directly
// (frustum with atan2 in the device axes, incidence with acos, resolution as a distance), never by
// calling check_point, and line of sight by intersecting segments with the known occluders. A point
// whose oracle margin is within 1e-9 of a boundary is "unsure" and left out of the comparison;
// their number is asserted to be tiny.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <optional>

#include "sightline/core/error.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "sightline/sampling/surface_points.hpp"
#include "sightline/visibility/simulation.hpp"

namespace sightline {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kEps = 1e-9;

enum class Tri { kOut, kIn, kUnsure };

Tri from_margin(double m) {
  return m > kEps ? Tri::kIn : (m < -kEps ? Tri::kOut : Tri::kUnsure);
}
Tri tri_and(Tri a, Tri b) {
  if (a == Tri::kOut || b == Tri::kOut) return Tri::kOut;
  if (a == Tri::kIn && b == Tri::kIn) return Tri::kIn;
  return Tri::kUnsure;
}
Tri tri_or(Tri a, Tri b) {
  if (a == Tri::kIn || b == Tri::kIn) return Tri::kIn;
  if (a == Tri::kOut && b == Tri::kOut) return Tri::kOut;
  return Tri::kUnsure;
}
Tri tri_not(Tri a) {
  return a == Tri::kIn ? Tri::kOut : (a == Tri::kOut ? Tri::kIn : a);
}

MeasurementSpec default_spec() {
  MeasurementSpec s;
  s.delta_max = 1e-3;
  s.theta_max = 70 * kDeg;
  return s;
}

/// SPEC 4 items 1-3 for one device at world pose `dev`: every inequality as a signed margin.
Tri device_oracle(const Frustum& f, const Pose& dev, const Vec3& p, const Vec3& n,
                  const MeasurementSpec& spec) {
  const Mat3 r = dev.rotation();
  const Vec3 d = p - dev.position;
  const double qx = d.dot(r.col(0)), qy = d.dot(r.col(1)), qz = d.dot(r.col(2));
  Tri t = tri_and(from_margin(qz - f.z_near), from_margin(f.z_far - qz));
  t = tri_and(t, from_margin(f.fov_x / 2 - std::atan2(std::abs(qx), qz)));
  t = tri_and(t, from_margin(f.fov_y / 2 - std::atan2(std::abs(qy), qz)));
  const double cos_t = std::clamp(n.dot(-d) / d.norm(), -1.0, 1.0);
  const double theta = std::acos(cos_t);
  t = tri_and(t, from_margin(spec.theta_max - theta));
  if (t == Tri::kOut || cos_t <= 0) return Tri::kOut;
  const double dphi = std::min(f.fov_x / f.res_x, f.fov_y / f.res_y);
  return tri_and(t, from_margin(spec.delta_max - d.norm() * dphi / cos_t));
}

/// Line-of-sight oracle of one device: `los(origin, p)` = kIn when the segment is free.
using LosOracle = std::function<Tri(const Vec3& origin, const Vec3& p)>;

Tri scanner_oracle(const ScannerModel& s, const Pose& view, const Vec3& p, const Vec3& n,
                   const MeasurementSpec& spec, const LosOracle& los) {
  const auto one = [&](const Device& d) {
    const Pose w = view * d.pose;
    const Tri cheap = device_oracle(d.frustum, w, p, n, spec);
    return cheap == Tri::kOut ? Tri::kOut : tri_and(cheap, los(w.position, p));
  };
  Tri cams = s.fusion == CameraFusion::kAny ? Tri::kOut : Tri::kIn;
  for (const Device& c : s.cameras) {
    cams = s.fusion == CameraFusion::kAny ? tri_or(cams, one(c)) : tri_and(cams, one(c));
  }
  return s.projector ? tri_and(one(*s.projector), cams) : cams;
}

Tri free_los(const Vec3&, const Vec3&) {
  return Tri::kIn;
}

/// kOut when the segment o -> p crosses the horizontal rectangle |x - cx|, |y - cy| <= half at
/// height h (strictly between o and p).
Tri plate_los(const Vec3& o, const Vec3& p, const Vec3& center, double half) {
  const double t = (center.z() - o.z()) / (p.z() - o.z());
  if (!(t > 0 && t < 1)) return Tri::kIn;
  const Vec3 x = o + t * (p - o);
  const double m = std::max(std::abs(x.x() - center.x()), std::abs(x.y() - center.y())) - half;
  return tri_not(from_margin(-m));  // inside the rectangle (m < 0) -> hidden
}

/// A scanner pose at `origin` looking along `axis`, its baseline (x) along `x_hint` made
/// orthogonal.
Pose look(const Vec3& origin, const Vec3& axis, const Vec3& x_hint) {
  const Vec3 z = axis.normalized();
  const Vec3 x = (x_hint - x_hint.dot(z) * z).normalized();
  Mat3 r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return Pose(origin, Quat(r));
}
Pose looking_down(const Vec3& origin) {
  return look(origin, -Vec3::UnitZ(), Vec3::UnitX());
}

SurfacePoints sample(const TriangleMesh& mesh, double delta) {
  SamplingOptions o;
  o.delta_max = delta;
  o.seed = 7;
  o.threads = 1;
  return sample_surface(mesh, o).points;
}

struct Outcome {
  SimulationResult embree, brute;
};

/// Simulates with both casters (Embree with 1 and 2 threads) and checks they agree exactly.
Outcome simulate_both(const TriangleMesh& mesh, const SurfacePoints& points,
                      const ScannerModel& scanner, const std::vector<Pose>& views,
                      const MeasurementSpec& spec = default_spec()) {
  const auto embree = make_embree_caster(mesh);
  const auto brute = make_brute_force_caster(mesh);
  const SimulationScene se(points, *embree);
  const SimulationScene sb(points, *brute);
  SimulationOptions o;
  o.spec = spec;
  o.threads = 1;
  Outcome out{simulate_views(se, scanner, views, o), simulate_views(sb, scanner, views, o)};
  o.threads = 2;
  const SimulationResult e2 = simulate_views(se, scanner, views, o);
  EXPECT_EQ(out.embree.visibility.validate(), "");
  EXPECT_EQ(out.embree.visibility.num_views(), views.size());
  EXPECT_EQ(out.embree.visibility.num_points(), points.size());
  EXPECT_TRUE(out.embree.visibility == out.brute.visibility) << "Embree and brute force differ";
  EXPECT_TRUE(out.embree.visibility == e2.visibility) << "threads 1 and 2 differ";
  EXPECT_EQ(out.embree.rays_cast, out.brute.rays_cast);
  EXPECT_EQ(out.embree.rays_cast, e2.rays_cast);
  EXPECT_EQ(out.embree.candidates, e2.candidates);
  for (std::size_t j = 0; j < views.size(); ++j) {
    EXPECT_EQ(out.embree.visible_counts[j], out.embree.visibility.column(j).size());
  }
  return out;
}

struct Comparison {
  std::size_t visible = 0, unsure = 0, mismatches = 0;
};

/// Compares column j of `m` with the oracle over the points selected by `keep`.
Comparison compare(const VisibilityMatrix& m, std::size_t j, const SurfacePoints& pts,
                   const ScannerModel& s, const Pose& view, const LosOracle& los,
                   const std::function<bool(std::size_t)>& keep = {},
                   const MeasurementSpec& spec = default_spec()) {
  std::vector<std::uint8_t> got(pts.size(), 0);
  for (const std::uint32_t i : m.column(j)) got[i] = 1;
  Comparison c;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (keep && !keep(i)) continue;
    const Tri t = scanner_oracle(s, view, pts.positions[i], pts.normals[i], spec, los);
    if (t == Tri::kUnsure) {
      ++c.unsure;
      continue;
    }
    c.visible += got[i];
    if ((t == Tri::kIn) != (got[i] == 1)) {
      if (c.mismatches++ < 5) {
        ADD_FAILURE() << "view " << j << " point " << i << " at " << pts.positions[i].transpose()
                      << ": oracle " << (t == Tri::kIn) << ", simulation " << int(got[i]);
      }
    }
  }
  EXPECT_EQ(c.mismatches, 0u) << "view " << j;
  EXPECT_LE(c.unsure, 2u) << "view " << j;
  return c;
}

// (a) A plane facing the scanner: the visible region is the projector footprint intersected with
// the union of the camera footprints (inside the DOF), nothing outside the DOF.
TEST(Simulation, PlaneFacingTheScanner) {
  const TriangleMesh plane = shapes::plane(0.4, 4, 0.0);
  const SurfacePoints pts = sample(plane, 3e-3);
  ASSERT_GT(pts.size(), 10000u);
  const ScannerModel g = ScannerModel::gocator3520();
  const std::vector<double> heights = {0.36, 0.42, 0.29, 0.25, 0.45};
  std::vector<Pose> views;
  for (double h : heights) views.push_back(looking_down(Vec3(0.01, -0.02, h)));
  const Outcome out = simulate_both(plane, pts, g, views);
  for (std::size_t j = 0; j < views.size(); ++j) {
    const Comparison c = compare(out.embree.visibility, j, pts, g, views[j], free_los);
    if (heights[j] < 0.28 || heights[j] > 0.43) {
      EXPECT_EQ(out.embree.visible_counts[j], 0u) << "outside the DOF at " << heights[j];
    } else {
      EXPECT_GT(c.visible, 1000u);
    }
  }
  // At 360 mm the region lies within the projector footprint |x| <= h tan 15, |y| <= h tan 20
  // and covers most of it (the cameras' footprints, crossing at 361 mm, nearly coincide).
  std::size_t inside = 0, footprint = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Vec3 d = pts.positions[i] - Vec3(0.01, -0.02, 0);
    const bool in = std::abs(d.x()) < 0.36 * std::tan(15 * kDeg) &&
                    std::abs(d.y()) < 0.36 * std::tan(20 * kDeg);
    footprint += in;
  }
  for (const std::uint32_t i : out.embree.visibility.column(0)) {
    const Vec3 d = pts.positions[i] - Vec3(0.01, -0.02, 0);
    inside += std::abs(d.x()) <= 0.36 * std::tan(15 * kDeg) + 1e-9 &&
              std::abs(d.y()) <= 0.36 * std::tan(20 * kDeg) + 1e-9;
  }
  EXPECT_EQ(inside, out.embree.visible_counts[0]);
  EXPECT_GT(out.embree.visible_counts[0], footprint * 9 / 10);
  // Cheap culling before casting: no more rays than point-device candidates.
  EXPECT_LE(out.embree.rays_cast, out.embree.candidates);
}

// (b) A sphere: the cap allowed by incidence and frustum; line of sight is free exactly for the
// points facing a device on a convex solid, so the oracle is the geometric test alone.
TEST(Simulation, SphereCap) {
  const TriangleMesh ball = shapes::sphere(0.08, 3, Vec3(0.01, 0.02, -0.01));
  const SurfacePoints pts = sample(ball, 3e-3);
  const ScannerModel g = ScannerModel::gocator3520();
  const Vec3 c(0.01, 0.02, -0.01);
  std::vector<Pose> views;
  const std::vector<Vec3> dirs = {{0, 0, 1}, {1, 1, 1}, {-1, 0.3, -0.2}, {0.2, -1, 0.5}};
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    const Vec3 d = dirs[k].normalized();
    const double dist = k % 2 ? 0.46 : 0.37;  // the far face cuts the cap, or the frustum sides
    views.push_back(look(c + dist * d, -d, Vec3(0.3, 1, -0.2)));
  }
  const Outcome out = simulate_both(ball, pts, g, views);
  for (std::size_t j = 0; j < views.size(); ++j) {
    const Comparison cmp = compare(out.embree.visibility, j, pts, g, views[j], free_los);
    EXPECT_GT(cmp.visible, 300u) << "view " << j;
  }
}

// (c) A plate between the scanner and a plane casts a shadow: points whose segment to the
// projector (or to both cameras) crosses the plate rectangle are not measured.
TEST(Simulation, OccludingPlateShadow) {
  const TriangleMesh ground = shapes::plane(0.4, 4, 0.0);
  const Vec3 plate_center(0.02, 0.01, 0.12);
  const double half = 0.03;
  TriangleMesh plate = shapes::plane(2 * half, 1, plate_center.z());
  plate.transform(1.0, Vec3(plate_center.x(), plate_center.y(), 0));
  TriangleMesh scene = ground;
  scene.append(plate);
  const SurfacePoints pts = sample(ground, 3e-3);
  const ScannerModel g = ScannerModel::gocator3520();
  const std::vector<Pose> views = {looking_down(Vec3(0, 0, 0.36)),
                                   look(Vec3(0.05, 0, 0.35), Vec3(-0.1, 0, -1), Vec3(0, 1, 0))};
  const LosOracle los = [&](const Vec3& o, const Vec3& p) {
    return plate_los(o, p, plate_center, half);
  };
  const Outcome out = simulate_both(scene, pts, g, views);
  for (std::size_t j = 0; j < views.size(); ++j) {
    compare(out.embree.visibility, j, pts, g, views[j], los);
    // The shadow is not empty: many points pass the projector's geometric tests but its
    // segment crosses the plate.
    std::size_t shadow = 0;
    const Pose proj = views[j] * g.projector->pose;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      shadow += device_oracle(g.projector->frustum, proj, pts.positions[i], pts.normals[i],
                              default_spec()) == Tri::kIn &&
                los(proj.position, pts.positions[i]) == Tri::kOut;
    }
    EXPECT_GT(shadow, 300u);
    std::vector<std::uint8_t> got(pts.size(), 0);
    for (const std::uint32_t i : out.embree.visibility.column(j)) got[i] = 1;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (los(proj.position, pts.positions[i]) == Tri::kOut) {
        ASSERT_FALSE(got[i]) << "point " << i << " is in the projector's shadow";
      }
    }
  }
}

// (d) A thin-walled cup: the inner floor is seen from above, hidden by the wall from the side
// (where it would pass frustum and incidence); the outer wall is seen from the side.
TEST(Simulation, CupFloorAndWalls) {
  const double r = 0.05, height = 0.06, wall = 0.003;
  const int segments = 48;
  const TriangleMesh cup = shapes::cup(r, height, wall, segments);
  const SurfacePoints pts = sample(cup, 2e-3);
  const double r_in = r - wall;
  const auto radial = [&](std::size_t i) { return pts.positions[i].head<2>().norm(); };
  const auto is_floor = [&](std::size_t i) {
    return pts.normals[i].z() > 0.99 && pts.positions[i].z() < height / 2 && radial(i) < r_in;
  };
  const auto is_outer = [&](std::size_t i) {
    const Vec3& n = pts.normals[i];
    return std::abs(n.z()) < 1e-6 && n.head<2>().dot(pts.positions[i].head<2>()) > 0 &&
           radial(i) > r_in + wall / 2;
  };
  // Floor line of sight: the segment leaves the inner (convex) cylinder once; it is free iff it
  // reaches the rim height inside the opening polygon (inscribed radius r_in cos(pi/48)).
  const LosOracle floor_los = [&](const Vec3& o, const Vec3& p) {
    if (o.z() <= height) return Tri::kOut;
    const double t = (height - p.z()) / (o.z() - p.z());
    const double rho = (p + t * (o - p)).head<2>().norm();
    if (rho < r_in * std::cos(kPi / segments) - kEps) return Tri::kIn;
    if (rho > r_in + kEps) return Tri::kOut;
    return Tri::kUnsure;
  };
  std::size_t floor_count = 0, outer_count = 0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    floor_count += is_floor(i);
    outer_count += is_outer(i);
  }
  ASSERT_GT(floor_count, 800u);
  ASSERT_GT(outer_count, 2000u);

  const ScannerModel g = ScannerModel::gocator3520();
  const Vec3 side_dir(std::cos(25 * kDeg), 0, std::sin(25 * kDeg));
  const Vec3 mid(0, 0, height / 2);
  const std::vector<Pose> views = {looking_down(Vec3(0, 0, wall + 0.36)),
                                   look(mid + 0.36 * side_dir, -side_dir, Vec3(0, 1, 0))};
  const Outcome out = simulate_both(cup, pts, g, views);

  const Comparison above = compare(out.embree.visibility, 0, pts, g, views[0], floor_los, is_floor);
  EXPECT_GT(above.visible, floor_count / 3);
  const Comparison side = compare(out.embree.visibility, 1, pts, g, views[1], floor_los, is_floor);
  EXPECT_EQ(side.visible, 0u);
  // ...and it is the wall that hides the floor from the side: the projector alone would pass
  // frustum and incidence for many floor points.
  std::size_t cheap = 0;
  const Pose proj = views[1] * g.projector->pose;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    cheap += is_floor(i) && device_oracle(g.projector->frustum, proj, pts.positions[i],
                                          pts.normals[i], default_spec()) == Tri::kIn;
  }
  EXPECT_GT(cheap, floor_count / 2);
  // Outer wall: convex, so facing means free.
  const Comparison outer = compare(out.embree.visibility, 1, pts, g, views[1], free_los, is_outer);
  EXPECT_GT(outer.visible, outer_count / 5);
  const Comparison outer_above =
      compare(out.embree.visibility, 0, pts, g, views[0], free_los, is_outer);
  EXPECT_EQ(outer_above.visible, 0u);  // 90 deg incidence from above
}

// (e) Fusion: a small plate in one segment only. Truth table over (projector, camera_left,
// camera_right) hidden x fusion any / all, with the exact number of rays cast.
TEST(Simulation, FusionTruthTable) {
  const Vec3 p(0.0, 0.0, 0.0);
  SurfacePoints pts;
  pts.positions = {p, Vec3(0.3, 0.3, 0)};  // the second point is outside every frustum
  pts.normals = {Vec3::UnitZ(), Vec3::UnitZ()};
  pts.triangles = {0, 0};
  const Pose view = looking_down(Vec3(0, 0, 0.36));
  ScannerModel g = ScannerModel::gocator3520();
  const std::vector<Device> devices = {*g.projector, g.cameras[0], g.cameras[1]};
  for (const Device& d : devices) {  // precondition: the point passes every cheap test
    ASSERT_EQ(check_point(d.frustum, view * d.pose, p, Vec3::UnitZ(), default_spec()),
              PointCheck::kVisible);
  }
  for (int mask = 0; mask < 8; ++mask) {
    TriangleMesh mesh = shapes::plane(0.05, 1, 0.0);  // the ground under the point
    for (int k = 0; k < 3; ++k) {
      if (!(mask >> k & 1)) continue;
      // A 10 mm plate halfway along the segment from device k to p, crossing no other segment.
      const Vec3 mid = 0.5 * ((view * devices[k].pose).position + p);
      TriangleMesh plate = shapes::plane(0.01, 1, mid.z());
      plate.transform(1.0, Vec3(mid.x(), mid.y(), 0));
      mesh.append(plate);
    }
    const bool ph = mask & 1, c1 = mask & 2, c2 = mask & 4;
    for (CameraFusion fusion : {CameraFusion::kAny, CameraFusion::kAll}) {
      SCOPED_TRACE("mask " + std::to_string(mask) +
                   (fusion == CameraFusion::kAny ? " any" : " all"));
      g.fusion = fusion;
      const bool cams = fusion == CameraFusion::kAny ? (!c1 || !c2) : (!c1 && !c2);
      const bool expected = !ph && cams;
      const Outcome out = simulate_both(mesh, pts, g, {view});
      ASSERT_EQ(out.embree.visible_counts[0], expected ? 1u : 0u);
      if (expected) {
        EXPECT_EQ(out.embree.visibility.column(0)[0], 0u);
      }
      // Rays: projector 1; then any: left 1, right only if left is hidden; all: left, right
      // only if left is free.
      std::size_t rays = 1;
      if (!ph) rays += fusion == CameraFusion::kAny ? (c1 ? 2 : 1) : (c1 ? 1 : 2);
      EXPECT_EQ(out.embree.rays_cast, rays);
      EXPECT_EQ(out.embree.candidates, 3u);
    }
  }
}

// (f) Many views around the cup: thread counts and casters agree (checked in simulate_both), the
// columns come in view order (each column equals the same view simulated alone).
TEST(Simulation, ThreadsAndCastersAgreeOnManyViews) {
  const TriangleMesh cup = shapes::cup(0.05, 0.06, 0.003, 32);
  const SurfacePoints pts = sample(cup, 3e-3);
  const ScannerModel g = ScannerModel::gocator3520();
  std::vector<Pose> views;
  for (int k = 0; k < 12; ++k) {
    const double az = k * 2 * kPi / 12, el = (k % 3 - 1) * 40 * kDeg;
    const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    views.push_back(look(Vec3(0, 0, 0.03) + 0.36 * d, -d, Vec3(-std::sin(az), std::cos(az), 0.1)));
  }
  const Outcome out = simulate_both(cup, pts, g, views);
  EXPECT_GT(out.embree.visibility.nnz(), 5000u);
  const auto caster = make_embree_caster(cup);
  const SimulationScene scene(pts, *caster);
  for (std::size_t j : {0u, 5u, 11u}) {
    const SimulationResult one = simulate_views(scene, g, std::span(&views[j], 1), {});
    ASSERT_EQ(one.visibility.num_views(), 1u);
    const auto a = one.visibility.column(0);
    const auto b = out.embree.visibility.column(j);
    EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << "view " << j;
  }
  // Fusion all (a stereo pair model) measures a subset of fusion any, view by view.
  ScannerModel all = g;
  all.fusion = CameraFusion::kAll;
  SimulationOptions o;
  const SimulationResult r_all = simulate_views(scene, all, views, o);
  for (std::size_t j = 0; j < views.size(); ++j) {
    const auto a = r_all.visibility.column(j);
    const auto b = out.embree.visibility.column(j);
    EXPECT_TRUE(std::includes(b.begin(), b.end(), a.begin(), a.end()));
  }
}

TEST(Simulation, BestViewIsTheExactArgmax) {
  // Oracle: the argmax of simulate_views' column sizes (lowest index among ties), over many
  // views of a cup, with and without a point mask, fusion any and all, thresholds below, at and
  // above the best, and 1 or 2 threads.
  const TriangleMesh cup = shapes::cup(0.05, 0.06, 0.003, 32);
  const SurfacePoints pts = sample(cup, 3e-3);
  const auto caster = make_embree_caster(cup);
  const SimulationScene scene(pts, *caster);
  std::vector<Pose> views;
  for (int k = 0; k < 24; ++k) {
    const double az = k * 2 * kPi / 12, el = (k % 4 - 1.5) * 25 * kDeg;
    const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    views.push_back(look(Vec3(0, 0, 0.03) + (0.3 + 0.01 * (k % 5)) * d, -d,
                         Vec3(-std::sin(az), std::cos(az), 0.1 * k)));
  }
  ScannerModel any = ScannerModel::gocator3520();
  {
    // A copy of the best view in front: an exact tie that the lower index (the copy) must win.
    const SimulationResult r = simulate_views(scene, any, views, {});
    const auto best = std::max_element(r.visible_counts.begin(), r.visible_counts.end());
    const Pose copy = views[std::size_t(best - r.visible_counts.begin())];
    views.insert(views.begin(), copy);
  }
  std::vector<std::uint8_t> mask(pts.size());
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = (i * 7919) % 3 == 0;
  ScannerModel all = any;
  all.fusion = CameraFusion::kAll;
  ScannerModel cameras_only = any;  // no projector: the cameras' rays alone decide
  cameras_only.projector.reset();
  ASSERT_EQ(cameras_only.validate(), "");
  int checked = 0;
  for (const ScannerModel* scanner : {&any, &all, &cameras_only}) {
    for (bool use_mask : {false, true}) {
      SimulationOptions o;
      if (use_mask) o.point_mask = mask;
      const SimulationResult full = simulate_views(scene, *scanner, views, o);
      std::size_t arg = 0;
      for (std::size_t j = 0; j < views.size(); ++j) {
        if (full.visible_counts[j] > full.visible_counts[arg]) arg = j;
      }
      const std::size_t top = full.visible_counts[arg];
      ASSERT_GT(top, 50u);
      if (scanner == &any && !use_mask) EXPECT_EQ(arg, 0u);
      for (const std::size_t threshold : {std::size_t{0}, top / 2, top - 1, top, top + 5}) {
        for (int threads : {1, 2}) {
          o.threads = threads;
          const BestView b = best_view(scene, *scanner, views, o, threshold);
          if (threshold >= top) {
            EXPECT_FALSE(b.index.has_value());
            EXPECT_EQ(b.visible, 0u);
          } else {
            EXPECT_EQ(b.index, std::optional<std::size_t>(arg))
                << "threshold " << threshold << " threads " << threads;
            EXPECT_EQ(b.visible, top);
            const auto want = full.visibility.column(arg);
            EXPECT_TRUE(std::equal(b.column.begin(), b.column.end(), want.begin(), want.end()))
                << "the winner's column, threshold " << threshold;
          }
          EXPECT_LE(b.views_cast, views.size());
          EXPECT_LE(b.rays_cast, full.rays_cast);
          ++checked;
        }
      }
    }
  }
  EXPECT_EQ(checked, 60);
  EXPECT_FALSE(best_view(scene, any, std::span<const Pose>{}, {}).index.has_value());
}

TEST(Simulation, BestViewGivesUpOnLosersTheSameWayOnAnyThreadCount) {
  // A cast view stops as soon as it can no longer beat the best so far. Oracle: the rays it
  // casts are fewer than simulating every view it cast in full (the cup hides much, so losers
  // stop early), the answer is simulate_views' argmax, and the rays and views cast are the same
  // for 1, 2 and 3 threads (the checks fall at fixed chunk ends).
  const TriangleMesh cup = shapes::cup(0.05, 0.06, 0.003, 32);
  const SurfacePoints pts = sample(cup, 2e-3);
  const auto caster = make_embree_caster(cup);
  const SimulationScene scene(pts, *caster);
  const ScannerModel g = ScannerModel::gocator3520();
  std::vector<Pose> views;
  for (int k = 0; k < 16; ++k) {
    const double az = k * 0.9, el = (k % 4 - 1.5) * 20 * kDeg;
    const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    views.push_back(look(Vec3(0, 0, 0.03) + 0.33 * d, -d, Vec3(-std::sin(az), std::cos(az), 0.2)));
  }
  const SimulationResult full = simulate_views(scene, g, views, {});
  const auto top = std::max_element(full.visible_counts.begin(), full.visible_counts.end());
  std::optional<BestView> first;
  for (int threads : {1, 2, 3}) {
    SimulationOptions o;
    o.threads = threads;
    const BestView b = best_view(scene, g, views, o);
    EXPECT_EQ(b.index, std::optional<std::size_t>(top - full.visible_counts.begin()));
    EXPECT_EQ(b.visible, *top);
    if (!first) {
      first = b;
      EXPECT_GT(b.views_cast, 2u);
      EXPECT_LT(b.rays_cast, full.rays_cast);
    } else {
      EXPECT_EQ(b.rays_cast, first->rays_cast) << threads << " threads";
      EXPECT_EQ(b.views_cast, first->views_cast) << threads << " threads";
    }
  }
}

TEST(Simulation, BestViewHintChangesOnlyTheRaysCast) {
  // A hint (a nearby pose and what it measures) reorders the rays of views that may lose: the
  // answer, the winner's column and the thread invariance stay; a true hint (the perturbed pose
  // itself, simulated) makes the losers give up on fewer rays than no hint; a false one (nothing
  // measured: every point that passes its cheap tests counted hidden) still answers the same.
  const TriangleMesh cup = shapes::cup(0.05, 0.06, 0.003, 32);
  const SurfacePoints pts = sample(cup, 2e-3);
  const auto caster = make_embree_caster(cup);
  const SimulationScene scene(pts, *caster);
  const ScannerModel g = ScannerModel::gocator3520();
  const Vec3 d0 = Vec3(1, 0.3, 0.8).normalized();
  const Pose reference = look(Vec3(0, 0, 0.03) + 0.33 * d0, -d0, Vec3(0, 0, 1));
  std::vector<Pose> views;  // small moves of the reference, as the refinement makes
  for (int k = 0; k < 15; ++k) {
    const Vec3 shift(0.02 * std::cos(k * 0.8), 0.02 * std::sin(k * 0.8), 0.004 * (k % 3 - 1));
    const Quat roll(Eigen::AngleAxisd((k % 5 - 2) * 10 * kDeg, Vec3::UnitZ()));
    views.push_back(reference * Pose(shift, roll));
  }
  const SimulationResult full = simulate_views(scene, g, views, {});
  const auto top = std::max_element(full.visible_counts.begin(), full.visible_counts.end());
  const std::size_t arg = std::size_t(top - full.visible_counts.begin());
  const SimulationResult ref = simulate_views(scene, g, std::span<const Pose>(&reference, 1), {});
  const std::vector<std::uint32_t> measured(ref.visibility.column(0).begin(),
                                            ref.visibility.column(0).end());
  const BestViewHint truthful{reference, measured};
  const BestViewHint empty{reference, {}};
  const BestView plain = best_view(scene, g, views, {});
  for (const BestViewHint* hint : {&truthful, &empty}) {
    std::optional<BestView> first;
    for (int threads : {1, 2, 3}) {
      SimulationOptions o;
      o.threads = threads;
      const BestView b = best_view(scene, g, views, o, 0, hint);
      ASSERT_EQ(b.index, std::optional<std::size_t>(arg));
      EXPECT_EQ(b.visible, *top);
      const auto col = full.visibility.column(arg);
      EXPECT_TRUE(std::equal(b.column.begin(), b.column.end(), col.begin(), col.end()));
      if (!first) {
        first = b;
      } else {
        EXPECT_EQ(b.rays_cast, first->rays_cast) << threads << " threads";
      }
    }
    if (hint == &truthful) EXPECT_LT(first->rays_cast, plain.rays_cast);
  }
  const std::vector<std::uint32_t> outside = {std::uint32_t(pts.size())};
  const BestViewHint bad{reference, outside};
  EXPECT_THROW((void)best_view(scene, g, views, {}, 0, &bad), Error);

  // Rolls about the optical axis keep the projector (at the scanner origin) where it was: with a
  // cache their projector rays are cast once. Same answers, fewer rays, on any thread count; a
  // second call reuses the cache (fewer rays still), and a reference elsewhere resets it.
  std::vector<Pose> rolls;
  for (int k = 0; k < 12; ++k) {
    rolls.push_back(reference * Pose(Vec3::Zero(), Quat(Eigen::AngleAxisd((k - 6) * 12.5 * kDeg,
                                                                          Vec3::UnitZ()))));
  }
  const SimulationResult roll_full = simulate_views(scene, g, rolls, {});
  const auto roll_top =
      std::max_element(roll_full.visible_counts.begin(), roll_full.visible_counts.end());
  const BestViewHint no_cache{reference, measured};
  const std::size_t uncached = best_view(scene, g, rolls, {}, 0, &no_cache).rays_cast;
  std::optional<std::size_t> cached_rays;
  for (int threads : {1, 2, 3}) {
    SightCache cache;
    const BestViewHint with_cache{reference, measured, &cache};
    SimulationOptions o;
    o.threads = threads;
    const BestView b = best_view(scene, g, rolls, o, 0, &with_cache);
    EXPECT_EQ(b.index, std::optional<std::size_t>(roll_top - roll_full.visible_counts.begin()));
    EXPECT_EQ(b.visible, *roll_top);
    const auto col = roll_full.visibility.column(*b.index);
    EXPECT_TRUE(std::equal(b.column.begin(), b.column.end(), col.begin(), col.end()));
    EXPECT_LT(b.rays_cast, uncached);
    if (cached_rays) EXPECT_EQ(b.rays_cast, *cached_rays) << threads << " threads";
    cached_rays = b.rays_cast;
    EXPECT_EQ(cache.state.size(), pts.size());
    const BestView again = best_view(scene, g, rolls, o, 0, &with_cache);
    EXPECT_EQ(again.index, b.index);
    EXPECT_EQ(again.visible, b.visible);
    EXPECT_LT(again.rays_cast, b.rays_cast);
    const BestViewHint elsewhere{views[3], {}, &cache};
    (void)best_view(scene, g, views, o, 0, &elsewhere);
    EXPECT_TRUE(cache.origin.isApprox(views[3].position));
  }
}

TEST(Simulation, BestViewOnAConvexPartCastsOneBatch) {
  // On a convex part a point that passes the cheap tests is seen (nothing else is in the way), so
  // the bounds are nearly exact: one batch of two views decides among 20, almost always.
  const TriangleMesh ball = shapes::sphere(0.05, 4);
  const SurfacePoints pts = sample(ball, 2e-3);
  const auto caster = make_embree_caster(ball);
  const SimulationScene scene(pts, *caster);
  const ScannerModel g = ScannerModel::gocator3520();
  std::vector<Pose> views;
  for (int k = 0; k < 20; ++k) {
    const double az = k * 0.7, el = (k % 5 - 2) * 20 * kDeg;
    const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
    views.push_back(look((0.33 + 0.004 * k) * d, -d, Vec3(-std::sin(az), std::cos(az), 0.3)));
  }
  const SimulationResult full = simulate_views(scene, g, views, {});
  const auto top = std::max_element(full.visible_counts.begin(), full.visible_counts.end());
  const BestView b = best_view(scene, g, views, {});
  EXPECT_EQ(b.index, std::optional<std::size_t>(top - full.visible_counts.begin()));
  EXPECT_EQ(b.visible, *top);
  EXPECT_LE(b.views_cast, 4u);
  EXPECT_LT(b.rays_cast, full.rays_cast / 4);
}

TEST(Simulation, CulledCellsAgreeWithPointByPointChecks) {
  // The simulation skips whole blocks and cells (outside the projector's frustum, or with every
  // normal turned from a device), passes whole cells (inside a device's frustum with every normal
  // facing it within theta_max at a fine enough resolution) and classifies cells against each
  // device; none of it may change an answer or a count. Reference: every point checked on its own
  // (PreparedDevice::check), line of sight by the brute-force caster, on a sphere (smooth normals:
  // tight cones, half of them turned away), a cup and a box with a cavity, from views at every
  // distance of the depth of field and grazing ones.
  const ScannerModel g = ScannerModel::gocator3520();
  // The default spec, and one whose resolution limit falls inside the depth of field (so cells
  // near it cannot pass whole: the resolution bound must hold).
  double dphi = g.projector->frustum.angular_resolution();
  for (const Device& c : g.cameras) dphi = std::max(dphi, c.frustum.angular_resolution());
  MeasurementSpec tight = default_spec();
  tight.delta_max = 0.36 * dphi;
  for (const MeasurementSpec& spec : {default_spec(), tight}) {
    std::uint64_t state = 12345;
    const auto uniform = [&] {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      return double(state >> 11) * 0x1.0p-53;
    };
    for (const TriangleMesh& mesh : {shapes::sphere(0.08, 4), shapes::cup(0.05, 0.06, 0.003, 32),
                                     shapes::box_with_cavity(Vec3(0.16, 0.12, 0.1), 0.05, 0.07)}) {
      const SurfacePoints pts = sample(mesh, 2.5e-3);
      const auto brute = make_brute_force_caster(mesh);
      const SimulationScene scene(pts, *brute);
      std::vector<Pose> views;
      for (int k = 0; k < 24; ++k) {
        const double az = 2 * kPi * uniform(), el = std::asin(2 * uniform() - 1);
        const Vec3 d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
        const Vec3 aim = 0.04 * Vec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
        const double dist = 0.25 + 0.25 * uniform();
        const Vec3 up = Vec3(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5);
        views.push_back(look(aim + dist * d,
                             (aim - (aim + dist * d)).normalized() + 0.3 * (up - up.dot(d) * d),
                             up));
      }
      SimulationOptions o;
      o.spec = spec;
      const SimulationResult got = simulate_views(scene, g, views, o);
      std::size_t candidates = 0, measured = 0;
      for (std::size_t j = 0; j < views.size(); ++j) {
        const PreparedDevice proj(g.projector->frustum, views[j] * g.projector->pose, spec);
        std::vector<PreparedDevice> cams;
        for (const Device& c : g.cameras) cams.emplace_back(c.frustum, views[j] * c.pose, spec);
        std::vector<std::uint32_t> want;
        for (std::size_t i = 0; i < pts.size(); ++i) {
          const Vec3& p = pts.positions[i];
          const Vec3& n = pts.normals[i];
          if (proj.check(p, n) != PointCheck::kVisible) continue;
          ++candidates;
          bool seen = false;
          for (const PreparedDevice& c : cams) {
            if (c.check(p, n) != PointCheck::kVisible) continue;
            ++candidates;
            const auto clear = [&](const Vec3& from) {
              std::uint8_t hidden = 0;
              brute->occluded(from, std::span(&p, 1), std::span(&hidden, 1));
              return hidden == 0;
            };
            seen = seen || clear(c.origin());
          }
          const auto hidden_from_projector = [&] {
            std::uint8_t hidden = 0;
            brute->occluded(proj.origin(), std::span(&p, 1), std::span(&hidden, 1));
            return hidden != 0;
          };
          if (seen && !hidden_from_projector()) want.push_back(std::uint32_t(i));
        }
        measured += want.size();
        const auto col = got.visibility.column(j);
        EXPECT_TRUE(std::equal(col.begin(), col.end(), want.begin(), want.end()))
            << "view " << j << ": " << col.size() << " measured, reference " << want.size();
      }
      EXPECT_EQ(got.candidates, candidates);
      EXPECT_GT(measured, 10 * views.size()) << "too few measured points to test anything";
    }
  }
}

TEST(SimulationScene, PointsInSphereMatchesBruteForce) {
  const TriangleMesh cup = shapes::cup(0.05, 0.06, 0.003, 32);
  const SurfacePoints pts = sample(cup, 3e-3);
  const auto caster = make_brute_force_caster(cup);
  const SimulationScene scene(pts, *caster);
  EXPECT_EQ(scene.points().size(), pts.size());
  EXPECT_EQ(&scene.caster(), caster.get());
  std::vector<std::uint32_t> got;
  const std::vector<std::pair<Vec3, double>> queries = {
      {{0, 0, 0.03}, 0.02}, {{0.05, 0, 0.06}, 0.011},  {{0, 0, 0}, 1.0},
      {{1, 1, 1}, 0.1},     {{-0.04, 0.03, 0.0}, 0.0}, {{0.02, -0.05, 0.01}, 0.035}};
  for (const auto& [c, radius] : queries) {
    scene.points_in_sphere(c, radius, got);
    std::vector<std::uint32_t> want;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if ((pts.positions[i] - c).norm() <= radius) want.push_back(static_cast<std::uint32_t>(i));
    }
    EXPECT_EQ(got, want) << "centre " << c.transpose() << " radius " << radius;
  }
}

TEST(SimulationScene, SmallSpheresAtEveryPointMatchBruteForce) {
  // The scan check's pattern: a small sphere around many points (a few grid rows, searched by
  // key, not the whole cell list). Radii include the exact distance to a neighbour (a point on
  // the sphere is inside: distances compare squared, as documented) and spheres partly or wholly
  // outside the grid.
  const TriangleMesh cup = shapes::cup(0.05, 0.06, 0.003, 32);
  const SurfacePoints pts = sample(cup, 1.5e-3);
  ASSERT_GT(pts.size(), 8000u);
  const auto caster = make_brute_force_caster(cup);
  const SimulationScene scene(pts, *caster);
  std::vector<std::uint32_t> got;
  std::size_t nonempty = 0;
  for (std::size_t q = 0; q < pts.size(); q += 37) {
    const Vec3& c = pts.positions[q];
    const Vec3& other = pts.positions[(q * 7 + 3) % pts.size()];
    for (const double radius : {0.0, 1e-3, 2.5e-3, 7e-3, (other - c).norm()}) {
      scene.points_in_sphere(c, radius, got);
      std::vector<std::uint32_t> want;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        if ((pts.positions[i] - c).squaredNorm() <= radius * radius)
          want.push_back(static_cast<std::uint32_t>(i));
      }
      ASSERT_EQ(got, want) << "point " << q << " radius " << radius;
      nonempty += want.empty() ? 0 : 1;
    }
  }
  EXPECT_GT(nonempty, 500u);
  for (const Vec3& c : {Vec3(0.2, 0.2, 0.2), Vec3(-0.051, 0, 0.03), Vec3(0, 0, 0.0605)}) {
    scene.points_in_sphere(c, 4e-3, got);
    std::vector<std::uint32_t> want;
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if ((pts.positions[i] - c).squaredNorm() <= 4e-3 * 4e-3)
        want.push_back(static_cast<std::uint32_t>(i));
    }
    EXPECT_EQ(got, want) << c.transpose();
  }
}

TEST(Simulation, RejectsInvalidInput) {
  const TriangleMesh plane = shapes::plane(0.1, 1, 0.0);
  const SurfacePoints pts = sample(plane, 5e-3);
  const auto caster = make_embree_caster(plane);
  const SimulationScene scene(pts, *caster);
  const std::vector<Pose> views = {looking_down(Vec3(0, 0, 0.36))};
  SimulationOptions o;
  o.spec.delta_max = 0.05e-3;  // finer than the Gocator's 0.08 mm
  EXPECT_THROW(simulate_views(scene, ScannerModel::gocator3520(), views, o), Error);
  o.spec.delta_max = 1e-3;
  o.spec.theta_max = 0;
  EXPECT_THROW(simulate_views(scene, ScannerModel::gocator3520(), views, o), Error);
  ScannerModel bad = ScannerModel::gocator3520();
  bad.cameras.clear();
  EXPECT_THROW(simulate_views(scene, bad, views, SimulationOptions{}), Error);
  SurfacePoints broken = pts;
  broken.normals.pop_back();
  EXPECT_THROW(SimulationScene(broken, *caster), Error);
  // No views: an empty matrix over all points.
  const SimulationResult none = simulate_views(scene, ScannerModel::gocator3520(), {}, {});
  EXPECT_EQ(none.visibility.num_views(), 0u);
  EXPECT_EQ(none.visibility.num_points(), pts.size());
}

}  // namespace
}  // namespace sightline
