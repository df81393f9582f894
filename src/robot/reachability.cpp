// Reachable viewpoints: redundancy sampling, IK of both arms, staged collision checks.
#include "sightline/robot/reachability.hpp"

#include <chrono>
#include <cmath>
#include <numbers>

#include "sightline/core/error.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"

namespace sightline {

std::string ReachabilityOptions::validate() const {
  if (max_configurations < 1) return "max_configurations must be >= 1";
  if (max_samples < 1) return "max_samples must be >= 1";
  if (max_per_sample < 1) return "max_per_sample must be >= 1";
  if (threads < 0) return "threads must be >= 0";
  if (!(fk_tolerance > 0) || !std::isfinite(fk_tolerance))
    return "fk_tolerance must be finite and > 0";
  return {};
}

namespace {

// The IK solutions of one arm, one per geometric configuration: of the turn variants of a
// solution (equal after wrapping to (-pi, pi]) the one with the smallest largest |q_i|.
std::vector<Joints> solve_distinct(const CellRobot& robot, const Iso3& base_T_tool0,
                                   const IkOptions& ik, IkStats& stats) {
  std::vector<Joints> all = solve_ik(robot.opw, robot.limits, base_T_tool0, ik, &stats);
  std::vector<Joints> out;
  std::vector<Joints> keys;
  auto norm_inf = [](const Joints& q) {
    double m = 0;
    for (double v : q) m = std::max(m, std::abs(v));
    return m;
  };
  for (const Joints& q : all) {
    Joints k;
    for (int i = 0; i < 6; ++i) k[i] = wrap_to_pi(q[i]);
    bool merged = false;
    for (std::size_t j = 0; j < keys.size(); ++j) {
      bool same = true;
      for (int i = 0; i < 6 && same; ++i) {
        double d = std::abs(k[i] - keys[j][i]);
        d = std::min(d, 2.0 * std::numbers::pi - d);
        same = d < 1e-9;
      }
      if (same) {
        if (norm_inf(q) < norm_inf(out[j])) out[j] = q;
        merged = true;
        break;
      }
    }
    if (!merged) {
      keys.push_back(k);
      out.push_back(q);
    }
  }
  return out;
}

Iso3 sample_flange(const FlangeSampling& s, Rng& rng) {
  Vec3 p;
  for (int i = 0; i < 3; ++i) p[i] = s.center[i] + (uniform01(rng) - 0.5) * s.size[i];
  Vec3 d;
  for (int i = 0; i < 3; ++i) d[i] = (2.0 * uniform01(rng) - 1.0) * s.range[i];
  Iso3 t = pose_from_xyz_rpy(p, s.rpy);
  t.linear() = t.linear() *
               (Eigen::AngleAxisd(d.x(), Vec3::UnitX()) * Eigen::AngleAxisd(d.y(), Vec3::UnitY()) *
                Eigen::AngleAxisd(d.z(), Vec3::UnitZ()))
                   .toRotationMatrix();
  return t;
}

void add(ReachabilityStats& a, const ReachabilityStats& b) {
  a.samples += b.samples;
  a.part_ik_solutions += b.part_ik_solutions;
  a.scanner_ik_solutions += b.scanner_ik_solutions;
  a.rejected_limits += b.rejected_limits;
  a.rejected_collision += b.rejected_collision;
  a.configurations += b.configurations;
}

struct Solver {
  const CollisionWorld& world;
  const Cell& cell;
  const ReachabilityOptions& opt;
  IkOptions ik;

  // Scanner-arm solutions for the scanner at world_T_scanner.
  std::vector<Joints> scanner_solutions(const Iso3& world_T_scanner, ReachabilityStats& st) const {
    const CellRobot& sr = cell.robots[static_cast<std::size_t>(cell.scanner.robot)];
    const Iso3 base_T_tool0 =
        sr.world_T_base.inverse() * world_T_scanner * cell.scanner.tool0_T_scanner.inverse();
    IkStats is;
    auto sols = solve_distinct(sr, base_T_tool0, ik, is);
    st.scanner_ik_solutions += is.analytic - is.duplicates - is.rejected_fk;
    st.rejected_limits += is.rejected_limits;
    return sols;
  }

  void solve(const Pose& part_T_scanner_pose, std::uint64_t index, CollisionChecker& checker,
             ViewpointReach& out) const {
    ReachabilityStats& st = out.stats;
    Rng rng(derive_seed(opt.seed, index));
    const Iso3 part_T_scanner = part_T_scanner_pose.isometry();
    const int sr = cell.scanner.robot;
    const std::size_t so = static_cast<std::size_t>(cell.axis_offset(sr));
    CellConfiguration q = cell.home;
    auto full = [&] {
      return static_cast<int>(out.configurations.size()) >= opt.max_configurations;
    };
    // Robots that carry neither the scanner nor the part stay at home.
    for (int r = 0; r < static_cast<int>(cell.robots.size()); ++r) {
      if (r != sr && !(cell.part.mount == PartMount::kRobot && r == cell.part.robot)) {
        (void)checker.robot_in_collision(r, cell.robot_joints(cell.home, r));
      }
    }

    // Tries the scanner-arm solutions with everything else already posed in `checker`.
    // static_hit[k]: 0 unknown, 1 free, 2 colliding with itself or the static world (that does
    // not depend on the other robots, so it is tested once per sample).
    std::vector<char> static_hit;
    auto try_scanner = [&](const std::vector<Joints>& sols, int& kept_here) {
      static_hit.resize(sols.size(), 0);
      for (std::size_t k = 0; k < sols.size(); ++k) {
        const Joints& sq = sols[k];
        if (full() || kept_here >= opt.max_per_sample) return;
        if (static_hit[k] == 2) continue;
        if (static_hit[k] == 0) {
          const bool self = checker.robot_in_collision(sr, sq);
          static_hit[k] = self ? 2 : 1;
          if (self) {
            ++st.rejected_collision;
            continue;
          }
        } else {
          checker.set_robot(sr, sq);
        }
        if (checker.robot_vs_others(sr)) {
          ++st.rejected_collision;
          continue;
        }
        for (int i = 0; i < 6; ++i) q[so + static_cast<std::size_t>(i)] = sq[i];
        out.configurations.push_back(q);
        ++kept_here;
      }
    };

    switch (cell.part.mount) {
      case PartMount::kTable: {
        st.samples = 1;
        const auto sols = scanner_solutions(cell.part.world_T_part * part_T_scanner, st);
        for (const Joints& sq : sols) {
          if (full()) break;
          if (checker.robot_in_collision(sr, sq) || checker.robot_vs_others(sr)) {
            ++st.rejected_collision;
            continue;
          }
          for (int i = 0; i < 6; ++i) q[so + static_cast<std::size_t>(i)] = sq[i];
          out.configurations.push_back(q);
        }
        break;
      }
      case PartMount::kTurntable: {
        const Turntable& t = cell.part.turntable;
        const std::size_t ta = static_cast<std::size_t>(cell.turntable_axis());
        for (int s = 0; s < opt.max_samples && !full(); ++s) {
          ++st.samples;
          const double a = t.lower + uniform01(rng) * (t.upper - t.lower);
          const Iso3 world_T_part =
              t.world_T_axis * Eigen::AngleAxisd(a, Vec3::UnitZ()) * t.table_T_part;
          const auto sols = scanner_solutions(world_T_part * part_T_scanner, st);
          if (sols.empty()) continue;
          if (checker.turntable_in_collision(a)) {
            ++st.rejected_collision;
            continue;
          }
          q[ta] = a;
          static_hit.assign(sols.size(), 0);
          int kept = 0;
          try_scanner(sols, kept);
        }
        break;
      }
      case PartMount::kRobot: {
        const int pr = cell.part.robot;
        const CellRobot& part_robot = cell.robots[static_cast<std::size_t>(pr)];
        const std::size_t po = static_cast<std::size_t>(cell.axis_offset(pr));
        const Iso3 base_T_world = part_robot.world_T_base.inverse();
        for (int s = 0; s < opt.max_samples && !full(); ++s) {
          ++st.samples;
          const Iso3 world_T_flange = sample_flange(cell.sampling, rng);
          IkStats ps;
          const auto part_sols = solve_distinct(part_robot, base_T_world * world_T_flange, ik, ps);
          st.rejected_limits += ps.rejected_limits;
          st.part_ik_solutions += static_cast<int>(part_sols.size());
          if (part_sols.empty()) continue;
          const Iso3 world_T_part = world_T_flange * cell.part.tool0_T_part;
          const auto sols = scanner_solutions(world_T_part * part_T_scanner, st);
          if (sols.empty()) continue;
          static_hit.assign(sols.size(), 0);
          int kept = 0;
          for (const Joints& pq : part_sols) {
            if (full() || kept >= opt.max_per_sample) break;
            if (checker.robot_in_collision(pr, pq)) {
              ++st.rejected_collision;
              continue;
            }
            for (int i = 0; i < 6; ++i) q[po + static_cast<std::size_t>(i)] = pq[i];
            try_scanner(sols, kept);
          }
        }
        break;
      }
    }
    st.configurations = static_cast<int>(out.configurations.size());
  }
};

}  // namespace

ReachabilityResult reachable_configurations(const CollisionWorld& world,
                                            const std::vector<Pose>& part_T_scanner,
                                            const ReachabilityOptions& options) {
  if (auto e = options.validate(); !e.empty()) throw Error("ReachabilityOptions: " + e);
  const auto t0 = std::chrono::steady_clock::now();
  const Cell& cell = world.cell();
  Solver solver{world, cell, options, IkOptions{}};
  solver.ik.fk_position_tolerance = options.fk_tolerance;
  solver.ik.fk_rotation_tolerance = options.fk_tolerance;
  solver.ik.turn_variants = true;

  ReachabilityResult result;
  result.viewpoints.resize(part_T_scanner.size());
  parallel_for(
      part_T_scanner.size(), options.threads,
      [&](std::size_t begin, std::size_t end) {
        CollisionChecker checker = world.checker();
        for (std::size_t i = begin; i < end; ++i) {
          if (is_cancelled(options.cancel)) return;
          solver.solve(part_T_scanner[i], i, checker, result.viewpoints[i]);
        }
      },
      4);
  throw_if_cancelled(options.cancel);
  for (const ViewpointReach& v : result.viewpoints) {
    add(result.totals, v.stats);
    result.reachable += v.reachable() ? 1 : 0;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

}  // namespace sightline
