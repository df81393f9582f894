#include "sightline/check/scan_check.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <numeric>

#include <fmt/core.h>

#include "check/icp.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/io/scan_ply.hpp"

namespace sightline {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kBlock = 1 << 16;  // fixed blocks: sums do not depend on the threads

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

double angle_deg(const Quat& q) {
  return Eigen::AngleAxisd(q).angle() * 180.0 / kPi;
}

// Marks in `marks` the surface points the cloud (posed by `pose`) measures: a scan point lies
// within `tol` (with a compatible normal when the cloud has normals: the min_NN criterion, also
// marked in `plain` when given), and, with `rim_test`, the scan points near it are not all to one
// side: the tangential offset of their centroid is at most 4 / (3 pi) tol, the offset a point
// exactly on the edge of a uniformly scanned patch sees (more outside, less inside). Sums are
// fixed-point integers, so the result does not depend on the order or the threads. When `devs`
// is given, also the point-to-plane distance of each scan point to its nearest surface point
// (NaN when none lies within tol).
void measure(const SimulationScene& scene, const ViewCloud& vc, const Pose& pose, double tol,
             double cos_normal, bool rim_test, int threads, std::vector<std::uint8_t>& marks,
             std::vector<std::uint8_t>* plain, std::vector<float>* devs) {
  const std::span<const Vec3> cloud = vc.points;
  const bool normals = vc.normals.size() == vc.points.size();
  const SurfacePoints& sp = scene.points();
  const std::size_t n = sp.size();
  const std::size_t blocks = (cloud.size() + kBlock - 1) / kBlock;
  if (devs) devs->assign(cloud.size(), std::numeric_limits<float>::quiet_NaN());
  const Mat3 R = pose.rotation();
  constexpr double kUnit = 1e-8;  // m per fixed-point unit of the offset sums
  std::vector<std::int64_t> count(n, 0), sum(3 * n, 0);
  parallel_for(blocks, threads, [&](std::size_t b0, std::size_t b1) {
    std::vector<std::uint32_t> near;
    for (std::size_t b = b0; b < b1; ++b) {
      const std::size_t end = std::min(cloud.size(), (b + 1) * kBlock);
      for (std::size_t i = b * kBlock; i < end; ++i) {
        const Vec3 p = R * cloud[i] + pose.position;
        scene.points_in_sphere(p, tol, near);
        double best = std::numeric_limits<double>::infinity();
        std::uint32_t best_k = 0;
        const Vec3 nn = normals ? Vec3(R * vc.normals[i]) : Vec3::Zero();
        bool any = false;
        for (std::uint32_t k : near) {
          if (normals && sp.normals[k].dot(nn) < cos_normal) continue;
          any = true;
          std::atomic_ref<std::int64_t>(count[k]).fetch_add(1, std::memory_order_relaxed);
          const Vec3 off = p - sp.positions[k];
          for (int a = 0; a < 3; ++a)
            std::atomic_ref<std::int64_t>(sum[3 * k + std::size_t(a)])
                .fetch_add(std::llround(off[a] / kUnit), std::memory_order_relaxed);
          const double d2 = off.squaredNorm();
          if (d2 < best) {
            best = d2;
            best_k = k;
          }
        }
        if (devs && any)
          (*devs)[i] = static_cast<float>(sp.normals[best_k].dot(p - sp.positions[best_k]));
      }
    }
  });
  const double rim = 4.0 / (3.0 * kPi) * tol;
  for (std::size_t k = 0; k < n; ++k) {
    if (count[k] == 0) continue;
    if (plain) (*plain)[k] = 1;
    if (rim_test) {
      Vec3 c(double(sum[3 * k]), double(sum[3 * k + 1]), double(sum[3 * k + 2]));
      c *= kUnit / double(count[k]);
      const Vec3 tangential = c - sp.normals[k].dot(c) * sp.normals[k];
      if (tangential.norm() > rim) continue;
    }
    marks[k] = 1;
  }
}

Deviation deviation_of(const std::vector<float>& all) {
  Deviation d;
  std::vector<float> absolute;
  absolute.reserve(all.size());
  double sum = 0, sum2 = 0;
  for (float v : all) {
    if (std::isnan(v)) {
      ++d.far;
      continue;
    }
    sum += v;
    sum2 += double(v) * v;
    absolute.push_back(std::abs(v));
  }
  d.points = absolute.size();
  if (d.points == 0) return d;
  d.mean = sum / double(d.points);
  d.rms = std::sqrt(sum2 / double(d.points));
  const std::size_t k = std::min(absolute.size() - 1, std::size_t(0.95 * double(absolute.size())));
  std::nth_element(absolute.begin(), absolute.begin() + std::ptrdiff_t(k), absolute.end());
  d.p95 = absolute[k];
  d.max = *std::max_element(absolute.begin(), absolute.end());
  return d;
}

std::vector<UnmeasuredRegion> regions_of(const Part& part, const std::vector<std::uint8_t>& m) {
  const SurfacePoints& sp = part.points();
  const std::size_t n = sp.size();
  std::vector<std::uint32_t> parent(n);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  // Neighbours: surface points closer than 2 delta_max (Poisson-disk spacing is delta..2 delta).
  const double r = 2.0 * part.spec().delta_max;
  std::vector<std::uint32_t> near;
  for (std::uint32_t i = 0; i < n; ++i) {
    if (m[i]) continue;
    part.scene().points_in_sphere(sp.positions[i], r, near);
    for (std::uint32_t k : near) {
      if (m[k] || k == i) continue;
      const std::uint32_t a = find(i), b = find(k);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  }
  std::map<std::uint32_t, UnmeasuredRegion> by_root;
  const double area_per_point = part.mesh_stats().area / double(std::max<std::size_t>(n, 1));
  for (std::uint32_t i = 0; i < n; ++i) {
    if (m[i]) continue;
    UnmeasuredRegion& reg = by_root[find(i)];
    reg.indices.push_back(i);
    reg.centroid += sp.positions[i];
    reg.normal += sp.normals[i];
  }
  std::vector<UnmeasuredRegion> out;
  for (auto& [root, reg] : by_root) {
    reg.points = reg.indices.size();
    reg.area = double(reg.points) * area_per_point;
    reg.centroid /= double(reg.points);
    if (reg.normal.norm() > 1e-12) reg.normal.normalize();
    out.push_back(std::move(reg));
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return a.points > b.points; });
  return out;
}

}  // namespace

std::string CheckOptions::validate() const {
  if (!std::isfinite(tolerance) || tolerance < 0) return "--tolerance must be a length >= 0";
  for (double d : icp_distances)
    if (!std::isfinite(d) || !(d > 0)) return "ICP distances must be positive lengths";
  if (icp_iterations < 1) return "ICP iterations must be >= 1";
  if (!std::isfinite(voxel) || voxel < 0) return "the ICP voxel must be a length >= 0";
  if (!(min_fitness >= 0 && min_fitness <= 1)) return "min_fitness must be in [0, 1]";
  if (!std::isfinite(max_rmse) || max_rmse < 0) return "max_rmse must be a length >= 0";
  if (!(normal_angle > 0 && normal_angle <= 3.14159265358979323846))
    return "normal_angle must be in (0, 180] deg";
  if (threads < 0) return "--threads must be >= 0 (0 = all cores)";
  return {};
}

CheckResult check_scans(const Part& part, std::span<const ViewCloud> clouds,
                        const CheckOptions& options) {
  if (auto why = options.validate(); !why.empty()) throw Error("check: " + why);
  if (clouds.empty()) throw Error("check: no scans");
  for (const ViewCloud& c : clouds)
    if (c.points.empty()) throw Error(with_file(c.source, "the scan has no points"));
  const auto t0 = std::chrono::steady_clock::now();
  CheckResult out;
  out.tolerance = options.tolerance > 0 ? options.tolerance : part.spec().delta_max;
  const double tol = out.tolerance;
  std::vector<check_detail::IcpStep> schedule;
  if (options.icp_distances.empty()) {
    for (double f : {20.0, 10.0, 5.0, 2.0})
      schedule.push_back({f * part.spec().delta_max, options.icp_iterations});
  } else {
    for (double d : options.icp_distances) schedule.push_back({d, options.icp_iterations});
  }
  const double delta = part.spec().delta_max;
  const double voxel = options.voxel > 0 ? options.voxel : delta;
  const double max_rmse = options.max_rmse > 0 ? options.max_rmse : 0.25 * tol;
  const double cos_normal = std::cos(options.normal_angle);
  const std::size_t n = part.points().size();

  // Coverage with the starting poses.
  std::vector<std::uint8_t> before(n, 0);
  for (const ViewCloud& c : clouds) {
    throw_if_cancelled(options.cancel);
    measure(part.scene(), c, c.initial, tol, cos_normal, options.rim_test, options.threads, before,
            nullptr, nullptr);
  }
  out.coverage_before =
      double(std::count(before.begin(), before.end(), std::uint8_t{1})) / double(n);

  // Per view, then all together.
  const auto ti = std::chrono::steady_clock::now();
  const check_detail::IcpTarget target(part.points().positions, part.points().normals);
  out.aligned = true;
  for (const ViewCloud& c : clouds) {
    throw_if_cancelled(options.cancel);
    ViewAlignment a;
    a.view = c.view;
    a.source = c.source;
    a.points = c.points.size();
    a.initial = c.initial;
    a.aligned = c.initial;
    a.converged = true;
    if (options.align) {
      const check_detail::IcpOutcome r =
          target.align(c.points, c.normals, c.initial, schedule, voxel, options.threads);
      a.aligned = r.transform;
      a.icp_points = r.source_points;
      // Converged: judged on the part's own surface (point-to-plane within the tolerance), not on
      // Open3D's point-to-point RMSE, which the 1 mm target spacing dominates.
      std::vector<std::uint8_t> marks(n, 0);
      std::vector<float> devs;
      measure(part.scene(), c, a.aligned, tol, cos_normal, false, options.threads, marks, nullptr,
              &devs);
      const Deviation d = deviation_of(devs);
      a.fitness = double(d.points) / double(c.points.size());
      a.rmse = d.rms;
      a.converged = a.fitness >= options.min_fitness && a.rmse <= max_rmse;
      if (!a.converged)
        a.problem = fmt::format(
            "ICP did not converge: {:.1f} % of the points within {:.3g} mm of the part (needs "
            "{:.0f} %), point-to-plane RMS {:.3g} mm (needs <= {:.3g} mm); the scan is far from "
            "the part or not of it",
            100 * a.fitness, tol * 1e3, 100 * options.min_fitness, a.rmse * 1e3, max_rmse * 1e3);
    }
    out.aligned = out.aligned && a.converged;
    out.views.push_back(std::move(a));
  }
  if (options.align) {
    std::vector<Vec3> merged, merged_normals;
    bool all_normals = true;
    for (std::size_t v = 0; v < clouds.size(); ++v) {
      if (!out.views[v].converged) continue;
      const Pose& p = out.views[v].aligned;
      for (const Vec3& q : clouds[v].points) merged.push_back(p.apply(q));
      all_normals = all_normals && clouds[v].normals.size() == clouds[v].points.size();
      for (const Vec3& q : clouds[v].normals) merged_normals.push_back(p.orientation * q);
    }
    if (!all_normals) merged_normals.clear();
    if (!merged.empty()) {
      const check_detail::IcpStep fine[] = {schedule.back()};
      const check_detail::IcpOutcome j =
          target.align(merged, merged_normals, Pose(), fine, voxel, options.threads);
      out.joint_correction = j.transform;
      out.joint_fitness = j.fitness;
      for (ViewAlignment& a : out.views)
        if (a.converged) a.aligned = j.transform * a.aligned;
    }
  }
  out.icp_seconds = seconds_since(ti);
  for (ViewAlignment& a : out.views) {
    const Pose c = a.aligned * a.initial.inverse();
    a.correction_m = c.position.norm();
    a.correction_deg = angle_deg(c.orientation);
  }

  // Metrics after alignment, over the converged views.
  out.measured.assign(n, 0);
  std::vector<std::uint8_t> plain(n, 0);
  std::vector<std::vector<std::uint8_t>> per_view;
  std::vector<float> devs_all, devs;
  for (std::size_t v = 0; v < clouds.size(); ++v) {
    throw_if_cancelled(options.cancel);
    std::vector<std::uint8_t> m(n, 0);
    if (out.views[v].converged) {
      measure(part.scene(), clouds[v], out.views[v].aligned, tol, cos_normal, options.rim_test,
              options.threads, m, &plain, &devs);
      devs_all.insert(devs_all.end(), devs.begin(), devs.end());
      for (std::size_t i = 0; i < n; ++i) out.measured[i] |= m[i];
    }
    out.view_measured.push_back(std::size_t(std::count(m.begin(), m.end(), std::uint8_t{1})));
    per_view.push_back(std::move(m));
  }
  for (std::size_t v = 0; v + 1 < per_view.size(); ++v) {
    std::size_t shared = 0;
    for (std::size_t i = 0; i < n; ++i) shared += per_view[v][i] & per_view[v + 1][i];
    const std::size_t smaller = std::min(out.view_measured[v], out.view_measured[v + 1]);
    out.overlaps.push_back(smaller ? double(shared) / double(smaller) : 0.0);
  }
  out.coverage =
      double(std::count(out.measured.begin(), out.measured.end(), std::uint8_t{1})) / double(n);
  out.coverage_min_nn = double(std::count(plain.begin(), plain.end(), std::uint8_t{1})) / double(n);
  out.deviation = deviation_of(devs_all);
  out.regions = regions_of(part, out.measured);
  out.seconds = seconds_since(t0);
  return out;
}

std::vector<ViewCloud> read_view_clouds(std::span<const std::string> files,
                                        const std::optional<std::vector<Pose>>& planned) {
  std::vector<ViewCloud> out;
  std::map<int, std::size_t> slot;  // view -> index in out
  for (std::size_t f = 0; f < files.size(); ++f) {
    const io::ScanCloud c = io::read_scan_ply(files[f]);
    if (c.points.empty()) throw Error(with_file(files[f], "the scan has no points"));
    const bool scanner_frame = c.frame == "scanner";
    if (scanner_frame && !planned)
      throw Error(with_file(files[f],
                            "the points are in the scanner frame: give --plan (the "
                            "plan the scan was taken with)"));
    for (std::size_t i = 0; i < c.points.size(); ++i) {
      const int view = c.views.empty() ? int(f) : c.views[i];
      auto it = slot.find(view);
      if (it == slot.end()) {
        if (planned && std::size_t(view) >= planned->size())
          throw Error(with_file(files[f], fmt::format("view {} is not in the plan, which has {} "
                                                      "selected views (a scan of another plan?)",
                                                      view, planned->size())));
        ViewCloud vc;
        vc.view = view;
        vc.source = files[f];
        if (scanner_frame) vc.initial = (*planned)[std::size_t(view)];
        it = slot.emplace(view, out.size()).first;
        out.push_back(std::move(vc));
      } else if (out[it->second].source != files[f]) {
        const bool other_scanner =
            out[it->second].initial.position != Pose().position ||
            out[it->second].initial.orientation.coeffs() != Pose().orientation.coeffs();
        if (other_scanner != scanner_frame)
          throw Error(with_file(files[f], fmt::format("view {} is also in {}, in another frame",
                                                      view, out[it->second].source)));
      }
      out[it->second].points.push_back(c.points[i]);
      if (!c.normals.empty()) out[it->second].normals.push_back(c.normals[i]);
    }
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return a.view < b.view; });
  return out;
}

}  // namespace sightline
