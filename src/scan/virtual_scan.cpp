#include "sightline/scan/virtual_scan.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"

namespace sightline {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A uniform double in [0, 1) from a counter-based hash: per-pixel randomness without a generator
// state, so every pixel's draw depends only on (seed, view, camera, pixel).
double hash01(std::uint64_t base, std::uint64_t counter) {
  return static_cast<double>(mix64(base ^ mix64(counter)) >> 11) * (1.0 / 9007199254740992.0);
}

double gaussian(double u1, double u2) {  // Box-Muller, u1 in [0, 1)
  return std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(2.0 * kPi * u2);
}

Vec3 random_unit(Rng& rng) {
  for (;;) {
    const Vec3 v(gaussian(uniform01(rng), uniform01(rng)), gaussian(uniform01(rng), uniform01(rng)),
                 gaussian(uniform01(rng), uniform01(rng)));
    if (v.norm() > 1e-9) return v.normalized();
  }
}

bool valid_pose(const Pose& p) {
  return p.position.allFinite() && p.orientation.coeffs().allFinite();
}

// The pixel rectangle [x0, x1) x [y0, y1) through which a camera can see the mesh's bounding box
// (all pixels when a corner is behind the camera).
struct PixelRect {
  int x0, x1, y0, y1;
};

PixelRect visible_rect(const BoundingBox& box, const Pose& world_T_cam, const Frustum& f) {
  PixelRect full{0, f.res_x, 0, f.res_y};
  if (box.empty()) return {0, 0, 0, 0};
  const Pose cam_T_world = world_T_cam.inverse();
  const double tx = std::tan(0.5 * f.fov_x), ty = std::tan(0.5 * f.fov_y);
  double umin = 1e300, umax = -1e300, vmin = 1e300, vmax = -1e300;
  for (int c = 0; c < 8; ++c) {
    const Vec3 corner((c & 1) ? box.max.x() : box.min.x(), (c & 2) ? box.max.y() : box.min.y(),
                      (c & 4) ? box.max.z() : box.min.z());
    const Vec3 q = cam_T_world.apply(corner);
    if (!(q.z() > 1e-9)) return full;
    umin = std::min(umin, q.x() / q.z());
    umax = std::max(umax, q.x() / q.z());
    vmin = std::min(vmin, q.y() / q.z());
    vmax = std::max(vmax, q.y() / q.z());
  }
  // u = tx * ((i + 0.5) / res_x * 2 - 1)  <=>  i = (u / tx + 1) / 2 * res_x - 0.5
  auto to_pixel = [](double u, double t, int res) { return (u / t + 1.0) * 0.5 * res - 0.5; };
  PixelRect r;
  r.x0 = std::clamp(static_cast<int>(std::floor(to_pixel(umin, tx, f.res_x))) - 1, 0, f.res_x);
  r.x1 = std::clamp(static_cast<int>(std::ceil(to_pixel(umax, tx, f.res_x))) + 2, 0, f.res_x);
  r.y0 = std::clamp(static_cast<int>(std::floor(to_pixel(vmin, ty, f.res_y))) - 1, 0, f.res_y);
  r.y1 = std::clamp(static_cast<int>(std::ceil(to_pixel(vmax, ty, f.res_y))) + 2, 0, f.res_y);
  return r;
}

// Tiles of kTile x kTile pixels that some triangle's projection may cover (conservative: the
// pixel bounding box of its projected corners, one pixel of margin). Rays through other tiles
// cannot meet the mesh and are not cast. Triangles wholly beyond z_far are skipped (their hits
// would be rejected anyway and they occlude nothing nearer); a triangle reaching behind the camera
// marks every tile.
constexpr int kTile = 8;

struct TileMask {
  int cols = 0, rows = 0;
  std::vector<std::uint8_t> on;
  [[nodiscard]] bool at(int i, int j) const {
    return on[std::size_t(j / kTile) * cols + i / kTile];
  }
};

TileMask tile_mask(const TriangleMesh& mesh, const Pose& world_T_cam, const Frustum& f,
                   int threads) {
  TileMask m;
  m.cols = (f.res_x + kTile - 1) / kTile;
  m.rows = (f.res_y + kTile - 1) / kTile;
  m.on.assign(std::size_t(m.cols) * m.rows, 0);
  const Pose cam_T_world = world_T_cam.inverse();
  const double tx = std::tan(0.5 * f.fov_x), ty = std::tan(0.5 * f.fov_y);
  // Each vertex projected once (a vertex is shared by about six triangles): its pixel (i, j) and
  // its depth.
  struct Projected {
    double i, j, z;
  };
  std::vector<Projected> q(mesh.vertices.size());
  parallel_for(
      q.size(), threads,
      [&](std::size_t v0, std::size_t v1) {
        for (std::size_t v = v0; v < v1; ++v) {
          const Vec3 p = cam_T_world.apply(mesh.vertices[v]);
          q[v] = {(p.x() / p.z() / tx + 1.0) * 0.5 * f.res_x - 0.5,
                  (p.y() / p.z() / ty + 1.0) * 0.5 * f.res_y - 0.5, p.z()};
        }
      },
      4096);
  for (const auto& t : mesh.triangles) {
    const Projected &a = q[t[0]], &b = q[t[1]], &c = q[t[2]];
    if (a.z > f.z_far && b.z > f.z_far && c.z > f.z_far) continue;
    if (!(a.z > 1e-9 && b.z > 1e-9 && c.z > 1e-9)) {
      std::fill(m.on.begin(), m.on.end(), std::uint8_t{1});
      return m;
    }
    const double i0 = std::min({a.i, b.i, c.i}), i1 = std::max({a.i, b.i, c.i});
    const double j0 = std::min({a.j, b.j, c.j}), j1 = std::max({a.j, b.j, c.j});
    if (i1 < -1 || j1 < -1 || i0 > f.res_x || j0 > f.res_y) continue;
    const int ti0 = std::clamp(int(std::floor(i0 - 1)), 0, f.res_x - 1) / kTile;
    const int ti1 = std::clamp(int(std::ceil(i1 + 1)), 0, f.res_x - 1) / kTile;
    const int tj0 = std::clamp(int(std::floor(j0 - 1)), 0, f.res_y - 1) / kTile;
    const int tj1 = std::clamp(int(std::ceil(j1 + 1)), 0, f.res_y - 1) / kTile;
    for (int tj = tj0; tj <= tj1; ++tj)
      std::fill(m.on.begin() + std::ptrdiff_t(tj) * m.cols + ti0,
                m.on.begin() + std::ptrdiff_t(tj) * m.cols + ti1 + 1, std::uint8_t{1});
  }
  return m;
}

struct RowOut {
  std::vector<Vec3> points, normals;
  ScanCounts counts;
};

// One camera of one view: rays through its pixel grid, the tests, the noise. `normals` holds
// mesh.triangle_normal(t) per triangle (computed once per scan).
void scan_camera(const TriangleMesh& mesh, const std::vector<Vec3>& normals,
                 const RayCaster& caster, const ScannerModel& scanner, std::size_t cam,
                 std::size_t view, const Pose& actual, const ScanOptions& o, ViewScan& out) {
  const Device& camera = scanner.cameras[cam];
  const Frustum& f = camera.frustum;
  const Pose world_T_cam = actual * camera.pose;
  const PreparedDevice cam_test(f, world_T_cam, o.spec);
  // The other devices a point needs: the projector, and under fusion "all" every other camera.
  std::vector<PreparedDevice> needed;
  if (scanner.projector)
    needed.emplace_back(scanner.projector->frustum, actual * scanner.projector->pose, o.spec);
  if (scanner.fusion == CameraFusion::kAll) {
    for (std::size_t c = 0; c < scanner.cameras.size(); ++c)
      if (c != cam)
        needed.emplace_back(scanner.cameras[c].frustum, actual * scanner.cameras[c].pose, o.spec);
  }
  const PixelRect rect = visible_rect(mesh.bounds(), world_T_cam, f);
  const TileMask tiles = tile_mask(mesh, world_T_cam, f, o.threads);
  const int step = o.subsample;
  const int first_row = rect.y0 + ((step - rect.y0 % step) % step);
  const int first_col = rect.x0 + ((step - rect.x0 % step) % step);
  const int rows = first_row < rect.y1 ? (rect.y1 - first_row + step - 1) / step : 0;
  const double tx = std::tan(0.5 * f.fov_x), ty = std::tan(0.5 * f.fov_y);
  const Mat3 R = world_T_cam.rotation();
  const Vec3 o_cam = world_T_cam.position;
  const Pose scanner_T_world = actual.inverse();
  const Mat3 Rinv = scanner_T_world.rotation();
  const std::uint64_t base = derive_seed(o.seed, view * 64 + cam);
  const ScanNoise& noise = scanner.noise;
  const double cos_dropout = std::cos(noise.dropout_start);

  std::vector<double> u_of(std::size_t(std::max(f.res_x, 0)));  // per pixel column
  for (int i = 0; i < f.res_x; ++i) u_of[std::size_t(i)] = tx * ((i + 0.5) / f.res_x * 2.0 - 1.0);
  std::vector<RowOut> row_out(static_cast<std::size_t>(std::max(rows, 0)));
  parallel_for(
      row_out.size(), o.threads,
      [&](std::size_t r0, std::size_t r1) {
        std::vector<Vec3> origins, dirs, hit_points, hit_normals, occ_origins, occ_targets;
        std::vector<RayHit> hits;
        std::vector<std::uint8_t> hidden, keep;
        std::vector<std::uint32_t> occ_index;
        std::vector<std::uint32_t> pixel_of;
        std::vector<int> column;
        std::vector<double> range_of, cos_of;
        for (std::size_t r = r0; r < r1; ++r) {
          throw_if_cancelled(o.cancel);
          const int j = first_row + static_cast<int>(r) * step;
          const double v = ty * ((j + 0.5) / f.res_y * 2.0 - 1.0);
          origins.clear();
          dirs.clear();
          column.clear();
          for (int i = first_col; i < rect.x1; i += step) {
            if (!tiles.at(i, j)) continue;
            const double u = u_of[std::size_t(i)];
            origins.push_back(o_cam);
            dirs.push_back(R * Vec3(u, v, 1.0).normalized());
            column.push_back(i);
          }
          RowOut& ro = row_out[r];
          ro.counts.rays += dirs.size();
          hits.resize(dirs.size());
          // Beyond z_far along the optical axis nothing can be measured: q_z = t / |(u, v, 1)|,
          // so t_max = z_far * sqrt(1 + u^2 + v^2) at the row's widest pixel.
          const double t_max = f.z_far * std::sqrt(1.0 + tx * tx + v * v) * (1.0 + 1e-9);
          caster.intersect(origins, dirs, hits, t_max);
          hit_points.clear();
          hit_normals.clear();
          pixel_of.clear();
          range_of.clear();
          cos_of.clear();
          for (std::size_t k = 0; k < hits.size(); ++k) {
            if (!hits[k].hit()) {
              ++ro.counts.misses;
              continue;
            }
            const Vec3 p = o_cam + hits[k].t * dirs[k];
            const Vec3& n = normals[hits[k].triangle];
            const PointCheck c = cam_test.check(p, n);
            if (c != PointCheck::kVisible) {
              if (c == PointCheck::kIncidence || c == PointCheck::kResolution)
                ++ro.counts.camera_rejects;
              else
                ++ro.counts.misses;
              continue;
            }
            double cos_theta = -n.dot(dirs[k]);
            bool ok = true;
            for (const PreparedDevice& d : needed) {
              if (d.check(p, n) != PointCheck::kVisible) {
                ok = false;
                break;
              }
              cos_theta = std::min(cos_theta, -n.dot((p - d.origin()).normalized()));
            }
            if (!ok) {
              ++ro.counts.projector_rejects;
              continue;
            }
            hit_points.push_back(p);
            hit_normals.push_back(n);
            pixel_of.push_back(static_cast<std::uint32_t>(j) * static_cast<std::uint32_t>(f.res_x) +
                               static_cast<std::uint32_t>(column[k]));
            range_of.push_back(hits[k].t);
            cos_of.push_back(cos_theta);
          }
          // Lines of sight to the other devices, in pixel order (neighbouring pixels' segments
          // are coherent: the per-origin overload would reorder them along a Morton curve over
          // the row's points, which scatters a row's packets). A point already hidden from one
          // device is not traced to the next.
          keep.assign(hit_points.size(), 1);
          for (const PreparedDevice& d : needed) {
            occ_targets.clear();
            occ_index.clear();
            for (std::size_t k = 0; k < keep.size(); ++k)
              if (keep[k]) {
                occ_targets.push_back(hit_points[k]);
                occ_index.push_back(static_cast<std::uint32_t>(k));
              }
            occ_origins.assign(occ_targets.size(), d.origin());
            hidden.assign(occ_targets.size(), 0);
            caster.occluded(occ_origins, occ_targets, hidden);
            for (std::size_t m = 0; m < hidden.size(); ++m)
              if (hidden[m]) keep[occ_index[m]] = 0;
          }
          ro.points.reserve(hit_points.size());
          ro.normals.reserve(hit_points.size());
          for (std::size_t k = 0; k < hit_points.size(); ++k) {
            if (!keep[k]) {
              ++ro.counts.shadowed;
              continue;
            }
            double range = range_of[k];
            const Vec3 dir = (hit_points[k] - o_cam) / range;
            if (o.noise) {
              const std::uint64_t c = std::uint64_t{pixel_of[k]} * 4;
              // acos only on the dropout ramp (incidence beyond dropout_start).
              const double drop = cos_of[k] >= cos_dropout
                                      ? 0.0
                                      : noise.dropout(std::acos(std::clamp(cos_of[k], -1.0, 1.0)),
                                                      o.spec.theta_max);
              if (drop > 0.0 && hash01(base, c) < drop) {
                ++ro.counts.dropouts;
                continue;
              }
              if (hash01(base, c + 1) < noise.outlier_fraction) {
                range += (2.0 * hash01(base, c + 2) - 1.0) * noise.outlier_range;
                ++ro.counts.outliers;
              } else {
                range += noise.sigma(range) * gaussian(hash01(base, c + 2), hash01(base, c + 3));
              }
            }
            ro.points.push_back(scanner_T_world.apply(o_cam + range * dir));
            ro.normals.push_back(Rinv * hit_normals[k]);
            ++ro.counts.points;
          }
        }
      },
      4);
  // Rows in order (the cloud does not depend on the thread count), copied in parallel.
  std::vector<std::size_t> offset(row_out.size() + 1, out.points.size());
  for (std::size_t r = 0; r < row_out.size(); ++r) {
    offset[r + 1] = offset[r] + row_out[r].points.size();
    out.counts += row_out[r].counts;
  }
  out.points.resize(offset.back());
  out.normals.resize(offset.back());
  out.cameras.resize(offset.back(), static_cast<std::uint8_t>(cam));
  parallel_for(
      row_out.size(), o.threads,
      [&](std::size_t r0, std::size_t r1) {
        for (std::size_t r = r0; r < r1; ++r) {
          std::copy(row_out[r].points.begin(), row_out[r].points.end(),
                    out.points.begin() + std::ptrdiff_t(offset[r]));
          std::copy(row_out[r].normals.begin(), row_out[r].normals.end(),
                    out.normals.begin() + std::ptrdiff_t(offset[r]));
          std::vector<Vec3>().swap(row_out[r].points);  // freed as copied
          std::vector<Vec3>().swap(row_out[r].normals);
        }
      },
      16);
}

}  // namespace

ScanCounts& ScanCounts::operator+=(const ScanCounts& o) {
  rays += o.rays;
  misses += o.misses;
  camera_rejects += o.camera_rejects;
  projector_rejects += o.projector_rejects;
  shadowed += o.shadowed;
  dropouts += o.dropouts;
  outliers += o.outliers;
  points += o.points;
  return *this;
}

std::string ScanOptions::validate() const {
  if (auto why = spec.validate(); !why.empty()) return why;
  if (subsample < 1 || subsample > 1000)
    return "subsample must be an integer from 1 to 1000, got " + std::to_string(subsample);
  if (!std::isfinite(pose_error_position) || pose_error_position < 0 || pose_error_position > 1)
    return "pose_error_position must be a length in [0, 1 m]";
  if (!std::isfinite(pose_error_angle) || pose_error_angle < 0 || pose_error_angle > kPi)
    return "pose_error_angle must be an angle in [0, 180 deg]";
  if (threads < 0) return "threads must be >= 0 (0 = all cores)";
  return {};
}

Pose pose_error(std::uint64_t seed, std::size_t view, double position, double angle) {
  Rng rng(derive_seed(seed ^ 0x5ca9e770ULL, view));
  const Vec3 shift = random_unit(rng) * position;
  const Vec3 axis = random_unit(rng);
  return Pose(shift, Quat(Eigen::AngleAxisd(angle, axis)));
}

ScanResult scan_views(const TriangleMesh& mesh, const RayCaster& caster,
                      const ScannerModel& scanner, std::span<const Pose> views,
                      const ScanOptions& options) {
  if (auto why = options.validate(); !why.empty()) throw Error("scan: " + why);
  if (auto why = scanner.validate(); !why.empty()) throw Error("scan: scanner: " + why);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  ScanResult result;
  result.views.resize(views.size());
  std::vector<Vec3> normals(mesh.triangles.size());
  parallel_for(
      normals.size(), options.threads,
      [&](std::size_t t0, std::size_t t1) {
        for (std::size_t t = t0; t < t1; ++t) normals[t] = mesh.triangle_normal(t);
      },
      4096);
  for (std::size_t v = 0; v < views.size(); ++v) {
    if (!valid_pose(views[v])) throw Error("scan: view " + std::to_string(v) + " is not finite");
    ViewScan& vs = result.views[v];
    vs.planned = views[v];
    vs.actual = views[v];
    if (options.pose_error_position > 0 || options.pose_error_angle > 0)
      vs.actual = views[v] * pose_error(options.seed, v, options.pose_error_position,
                                        options.pose_error_angle);
  }
  // Views side by side (each writes only its own ViewScan), their rows in parallel inside: the
  // serial parts of one view (its tile masks, the copy of its rows) overlap another's rays.
  parallel_for(
      views.size(), options.threads,
      [&](std::size_t v0, std::size_t v1) {
        for (std::size_t v = v0; v < v1; ++v)
          for (std::size_t c = 0; c < scanner.cameras.size(); ++c) {
            if (scanner.fusion == CameraFusion::kAll && c > 0) break;  // camera 0's pixels
            scan_camera(mesh, normals, caster, scanner, c, v, result.views[v].actual, options,
                        result.views[v]);
          }
      },
      1);
  for (const ViewScan& vs : result.views) result.totals += vs.counts;
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.cpu_seconds = double(std::clock() - c0) / CLOCKS_PER_SEC;
  result.points_per_second =
      result.seconds > 0 ? static_cast<double>(result.totals.points) / result.seconds : 0.0;
  return result;
}

}  // namespace sightline
