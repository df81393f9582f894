#include "sightline/pipeline/plan.hpp"

#include <fmt/core.h>

#include <cmath>
#include <cstdlib>

#include "sightline/core/units.hpp"
#include "sightline/robot/collision.hpp"

namespace sightline {

namespace {

std::string mm(double metres) {
  return fmt::format("{:.4g} mm", metres * 1e3);
}
std::string deg(double radians) {
  return fmt::format("{:.4g} deg", rad2deg(radians));
}
std::string sec(double s) {
  return fmt::format("{:.4g} s", s);
}

bool finite_at_least(double v, double low) {
  return std::isfinite(v) && v >= low;
}

}  // namespace

std::string PlanSettings::validate() const {
  if (!view_method_available(method))
    return std::string("--method ") + to_string(method) +
           " is not available: this build has no VTK baselines";
  if (!(kappa == 0 || (kappa > 0 && kappa <= 1)))
    return fmt::format("--kappa must be in (0, 1] (0 = the default), got {:.4g}", kappa);
  if (!(min_cov == 0 || (std::isfinite(min_cov) && min_cov >= 1)))
    return fmt::format("--min-cov must be >= 1 (0 = the default), got {:.4g}", min_cov);
  if (!finite_at_least(delta_d, 0)) return "--delta-d must be a length >= 0, got " + mm(delta_d);
  if (!finite_at_least(delta_beta, 0) || delta_beta > deg2rad(90))
    return "--delta-beta must be an angle in [0, 90] deg, got " + deg(delta_beta);
  if (refine_steps < 0) return fmt::format("--refine must be >= 0, got {}", refine_steps);
  if (refine_starts < 1) return fmt::format("--refine-starts must be >= 1, got {}", refine_starts);
  if (race_rounds < 0) return fmt::format("--race-rounds must be >= 0, got {}", race_rounds);
  if (climb_rounds < 0) return fmt::format("--climb must be >= 0, got {}", climb_rounds);
  if (!(refine_sample > 0 && refine_sample <= 1))
    return fmt::format("--refine-sample must be a fraction in (0, 1], got {:.4g}", refine_sample);
  if (!finite_at_least(depth_shift, 0))
    return "--depth-shift must be a length >= 0, got " + mm(depth_shift);
  if (!finite_at_least(refine_shift, 0))
    return "--refine-shift must be a length >= 0, got " + mm(refine_shift);
  if (!finite_at_least(refine_tilt, 0) || refine_tilt > deg2rad(90))
    return "--refine-tilt must be an angle in [0, 90] deg, got " + deg(refine_tilt);
  if (evaluation_views < 1)
    return fmt::format("--eval-views must be >= 1, got {}", evaluation_views);
  if (!(coverage >= 0 && coverage <= 1))
    return fmt::format("--coverage must be in [0, 1] (0 = no selection), got {:.4g}", coverage);
  if (!cell.empty() && coverage == 0)
    return "--coverage 0 (no selection) cannot be used with --cell";
  if (scp_rounds == 0) return "--scp-rounds must be >= 1";
  if (!finite_at_least(scp_time, 0) || scp_time > 1e6)
    return "--scp-time must be a duration >= 0 (0 = no cap), got " + sec(scp_time);
  if (tour_rounds == 0) return "--tour-rounds must be >= 1";
  if (!finite_at_least(tour_time, 0) || tour_time > 1e6)
    return "--tour-time must be a duration >= 0 (0 = no cap), got " + sec(tour_time);
  if (!finite_at_least(certify_time, 0) || certify_time > 1e6)
    return "--certify-time must be a duration >= 0 (0 = no limit), got " + sec(certify_time);
  if (certify && !cell.empty()) return "--certify is not available with --cell";
  if (!finite_at_least(capture_time, 0) || capture_time > 1e6)
    return "--capture-time must be a duration >= 0, got " + sec(capture_time);
  if (path_iterations == 0) return "--path-iterations must be >= 1";
  if (!std::isfinite(path_time) || !(path_time > 0) || path_time > 1e6)
    return "--path-time must be a duration > 0, got " + sec(path_time);
  if (threads < 0) return "--threads must be >= 0 (0 = all cores)";
  return {};
}

std::filesystem::path data_directory(const std::filesystem::path& given) {
  if (!given.empty()) return given;
  if (const char* env = std::getenv("SIGHTLINE_DATA_DIR"); env && *env) return env;
  return SIGHTLINE_DATA_DIR;
}

namespace {

ViewPlannerOptions planner_options(const PlanSettings& s, const CancelToken* cancel) {
  ViewPlannerOptions o;
  o.method = s.method;
  const bool cell = !s.cell.empty();
  o.sparse.sparse.kappa = s.kappa > 0 ? s.kappa : (cell ? 0.2 : 0.25);
  o.sparse.min_cov = s.min_cov > 0 ? s.min_cov : (cell ? 35.0 : 15.0);
  if (s.delta_d > 0) o.sparse.sparse.delta_d = s.delta_d;
  if (s.delta_beta > 0) o.sparse.sparse.delta_beta = s.delta_beta;
  o.refinement.steps = s.refine_steps;
  o.refinement.climb_rounds = s.climb_rounds;
  o.refinement.starts = s.refine_starts;
  o.refinement.race_rounds = s.race_rounds;
  o.refinement.sample_fraction = s.refine_sample;
  o.refinement.max_scored = s.refine_sample_cap;
  o.refinement.depth_shift = s.depth_shift;
  o.refinement.shift = s.refine_shift;
  o.refinement.tilt_deg = rad2deg(s.refine_tilt);
  o.evaluation_views = s.evaluation_views;
  o.seed = s.seed;
  o.threads = s.threads;
  o.cancel = cancel;
  return o;
}

SetCoverOptions cover_options(const PlanSettings& s) {
  SetCoverOptions o;
  o.coverage_target = s.coverage;
  o.max_no_improve = s.scp_rounds;
  o.bound_nodes = s.bound_nodes;
  o.time_limit = s.scp_time;
  o.fall_back_to_achievable = !s.require_coverage;
  return o;
}

TourOptions tour_options(const PlanSettings& s) {
  TourOptions o;
  o.max_no_improve = s.tour_rounds;
  o.time_limit = s.tour_time;
  return o;
}

Cell load_cell(const PlanSettings& s, const TriangleMesh& part) {
  try {
    return cell_by_name_or_file(s.cell, data_directory(s.data_dir), part);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.find(s.cell) != std::string::npos) throw;
    throw Error("cell '" + s.cell + "': " + what);
  }
}

}  // namespace

namespace {

// Peak tool0 speed (m/s), reorientation speed (rad/s) and external axis speed (rad/s) of robot
// `r` over [t0, t1] of a timed leg: central differences (h = 0.1 ms) every 2 ms (>= 40 steps).
struct Peaks {
  double tcp = 0, ori = 0, ext = 0;
};
Peaks peak_speeds(const Cell& cell, int r, const motion::LegProfile& leg, double t0, double t1) {
  Peaks p;
  const int kSteps = std::max(40, static_cast<int>(std::ceil((t1 - t0) / 2e-3)));
  constexpr double h = 1e-4;
  const int table = cell.turntable_axis();
  for (int i = 0; i <= kSteps; ++i) {
    const double t = t0 + (t1 - t0) * i / kSteps;
    const double a = std::max(0.0, t - h), b = std::min(leg.seconds, t + h);
    if (!(b > a)) continue;
    const auto sa = motion::sample_leg(leg, a), sb = motion::sample_leg(leg, b);
    const Iso3 fa = cell.world_T_tool0(sa.position, r), fb = cell.world_T_tool0(sb.position, r);
    p.tcp = std::max(p.tcp, (fb.translation() - fa.translation()).norm() / (b - a));
    p.ori =
        std::max(p.ori, Eigen::AngleAxisd(fa.linear().transpose() * fb.linear()).angle() / (b - a));
    const auto s = motion::sample_leg(leg, t);
    if (table >= 0) p.ext = std::max(p.ext, std::abs(s.velocity[std::size_t(table)]));
  }
  return p;
}

}  // namespace

std::vector<io::RobotProgram> robot_programs(const Cell& cell, const CellPlan& cp) {
  std::vector<int> robots{cell.scanner.robot};  // the scanner arm first (T_ROB1)
  for (int r = 0; r < int(cell.robots.size()); ++r)
    if (r != cell.scanner.robot) robots.push_back(r);
  std::vector<io::RobotProgram> programs;
  for (std::size_t t = 0; t < robots.size(); ++t) {
    io::RobotProgram prog;
    prog.task = "T_ROB" + std::to_string(t + 1);
    prog.robot = cell.robots[std::size_t(robots[t])].name;
    // Joint names and controller ranges (KRL/TP range checks, ROS trajectory).
    describe_program_axes(cell, robots[t], t == 0 && cell.turntable_axis() >= 0, prog);
    // The timing model's moves, commanded by the programs (docs/motion.md).
    prog.timed = cp.timing.accelerated();
    prog.speed_fraction = cp.timing.speed_fraction;
    prog.acceleration_fraction = cp.timing.acceleration_fraction;
    const int off = cell.axis_offset(robots[t]);
    const auto robot_part = [&](const std::vector<double>& q) {
      return JointVector(q.begin() + off, q.begin() + off + 6);
    };
    double clock = 0;
    for (std::size_t l = 0; l < cp.legs.size(); ++l) {
      const auto& waypoints =
          cp.legs[l].path.solved() ? cp.legs[l].path.waypoints : std::vector<std::vector<double>>{};
      const motion::LegProfile& profile = cp.cycle.legs[l].profile;
      const double leg_start = clock;
      std::vector<io::ProgramWaypoint> leg;
      for (std::size_t w = 0; w < waypoints.size(); ++w) {
        if (w > 0) clock += cp.cycle.legs[l].segment_seconds[w - 1];
        io::ProgramWaypoint wp;
        wp.joints = robot_part(waypoints[w]);
        if (prog.timed && profile.waypoints.size() == waypoints.size()) {
          wp.stop = !(profile.corner_factor[w] > 0.0);
          wp.corner_factor = profile.corner_factor[w];
          if (w > 0) {
            wp.move_time = cp.cycle.legs[l].segment_seconds[w - 1];
            const Peaks pk = peak_speeds(cell, robots[t], profile, profile.waypoint_times[w - 1],
                                         profile.waypoint_times[w]);
            wp.tcp_speed = pk.tcp;
            wp.orientation_speed = pk.ori;
            wp.external_speed = pk.ext;
          }
          if (!wp.stop) {
            // The blend's reach from the corner: in axis space (all axes, as timed) and at
            // this robot's tool0.
            wp.blend_axis = motion::blend_reach(profile, w);
            const double tau = profile.blend_seconds[w], tw = profile.waypoint_times[w];
            const Vec3 corner = cell.world_T_tool0(waypoints[w], robots[t]).translation();
            for (double te : {tw - tau / 2, tw + tau / 2}) {
              const auto s = motion::sample_leg(profile, te);
              wp.blend_tcp = std::max(
                  wp.blend_tcp,
                  (cell.world_T_tool0(s.position, robots[t]).translation() - corner).norm());
            }
          }
        }
        wp.capture = (w + 1 == waypoints.size()) && l + 1 < cp.legs.size();
        if (t == 0 && cell.turntable_axis() >= 0) {  // the scanner task drives the turntable
          wp.external.push_back(waypoints[w][std::size_t(cell.turntable_axis())]);
        }
        wp.time = clock;
        leg.push_back(std::move(wp));
      }
      if (prog.timed && !leg.empty()) {
        // Timed samples every 20 ms between the waypoints (the trajectory CSV).
        for (const auto& s : motion::sample_leg_uniform(profile, 0.02)) {
          if (s.time <= 0.0 || s.time >= profile.seconds) continue;
          io::ProgramSample smp;
          smp.time = leg_start + s.time;
          smp.leg = prog.legs.size();
          smp.joints = robot_part(s.position);
          if (t == 0 && cell.turntable_axis() >= 0)
            smp.external.push_back(s.position[std::size_t(cell.turntable_axis())]);
          prog.samples.push_back(std::move(smp));
        }
      }
      clock += cp.cycle.legs[l].capture_seconds;
      if (!leg.empty()) prog.legs.push_back(std::move(leg));
    }
    programs.push_back(std::move(prog));
  }
  return programs;
}

CellPlanOptions cell_plan_options(const PlanSettings& settings, const CancelToken* cancel) {
  CellPlanOptions co;
  co.cover = cover_options(settings);
  co.tour = tour_options(settings);
  co.paths.time_limit = settings.path_time;
  co.paths.max_iterations = settings.path_iterations;
  co.timing.capture_time = settings.capture_time;
  co.seed = settings.seed;
  co.threads = settings.threads;
  co.cancel = cancel;
  return co;
}

namespace {
// Where the tour starts (plan_gaps): a task-space pose without a cell, the robots' configuration
// with one.
struct TourStart {
  std::optional<Pose> home;
  std::optional<CellConfiguration> configuration;
};
PartPlan plan_part_unguarded(const Part& part, const PlanSettings& settings,
                             const RunControl& control, const TourStart& start = {});
}  // namespace

PartPlan plan_part(const Part& part, const PlanSettings& settings, const RunControl& control) {
  try {
    return plan_part_unguarded(part, settings, control);
  } catch (const std::bad_alloc&) {
    throw Error(with_file(part.name(), "out of memory while planning (" +
                                           std::to_string(part.points().size()) +
                                           " surface points: use a coarser --delta)"));
  }
}

namespace {

PartPlan plan_part_unguarded(const Part& part, const PlanSettings& settings,
                             const RunControl& control, const TourStart& start) {
  if (auto why = settings.validate(); !why.empty()) throw Error(why);
  const auto t0 = std::chrono::steady_clock::now();
  PartPlan out;
  out.settings = settings;
  out.planner_options = planner_options(settings, control.cancel);
  out.planner_options.spec = part.spec();
  if (auto why = out.planner_options.validate(); !why.empty()) throw Error(why);
  if (!settings.cell.empty()) {
    out.cell = load_cell(settings, part.mesh());  // fail fast
    // The capture dwell the model assumes is what the programs wait: the trigger's settle, then
    // the rest of --capture-time after the pulse (docs/motion.md).
    io::CaptureTrigger& trigger = out.cell->trigger;
    if (settings.capture_time < trigger.settle) {
      throw Error(fmt::format(
          "--capture-time {:g} s is shorter than the settle time {:g} s of cell '{}' (its "
          "capture_trigger.settle_s)",
          settings.capture_time, trigger.settle, settings.cell));
    }
    trigger.wait = settings.capture_time - trigger.settle;
  }

  control.say(fmt::format("planning with {} ...", to_string(settings.method)));
  try {
    out.views = plan_views(part.mesh(), part.scene(), part.scanner(), out.planner_options);
  } catch (const Cancelled&) {
    throw;
  } catch (const Error& e) {
    throw Error(with_file(part.name(), e.what()));  // "no plan: ..." names the part
  }
  const ViewPlan& vp = out.views;
  control.say(
      fmt::format("{} views simulated; greedy C2 {:.3f} C4 {:.3f} C6 {:.3f} AUC {:.3f} ({:.3f} s)",
                  vp.candidates.views.size(), vp.evaluation.c2, vp.evaluation.c4, vp.evaluation.c6,
                  vp.evaluation.auc, vp.timings.total));

  if (out.cell) {
    const CollisionWorld world(*out.cell);
    CellPlanOptions co = cell_plan_options(settings, control.cancel);
    co.start = start.configuration;
    try {
      out.cell_plan = plan_in_cell(world, vp.candidates, co);
    } catch (const Cancelled&) {
      throw;
    } catch (const Error& e) {
      throw Error(with_file(part.name(), e.what()));
    }
    const CellPlan& cp = *out.cell_plan;
    out.programs = robot_programs(*out.cell, cp);
    control.say(fmt::format(
        "cell {}: {} of {} viewpoints reachable ({:.2f} % coverage reachable, {:.2f} % "
        "without the cell); {} views selected ({}); tour {:.1f} s (nearest neighbour {:.1f} s); "
        "{} of {} path legs failed; cycle time {:.1f} s",
        out.cell->name, cp.reachable, cp.candidates, 100 * cp.coverage_reachable,
        100 * cp.coverage_all, cp.ordered_views.size(), to_string(cp.cover.stop), cp.tour.tour.cost,
        cp.nearest_neighbour.cost, cp.failed_legs, cp.legs.size(), cp.cycle.total_seconds));
  } else if (settings.coverage > 0) {
    ViewSelectionOptions so;
    so.cover = cover_options(settings);
    so.tour = tour_options(settings);
    so.certify = settings.certify;
    so.certify_time_limit = settings.certify_time;
    so.certify_method = settings.certify_method;
    so.seed = settings.seed;
    so.threads = settings.threads;
    so.cancel = control.cancel;
    if (start.home) {
      so.home = *start.home;
      so.home_given = true;
    }
    try {
      out.selection = select_views(vp.candidates, part.mesh_stats().bounds, so);
    } catch (const Cancelled&) {
      throw;
    } catch (const Error& e) {
      throw Error(with_file(part.name(), e.what()));
    }
    const ViewSelection& sel = *out.selection;
    control.say(fmt::format(
        "set cover: {} views for {:.1f} % ({}, bound {}; plain greedy: {}){}; tour {:.1f} s ({}; "
        "nearest neighbour {:.1f} s)",
        sel.cover.views.size(), 100 * sel.cover.coverage, to_string(sel.cover.stop),
        sel.cover.lower_bound, sel.greedy.views.size(),
        sel.exact ? fmt::format(", exact: {} ({}, bound {})", sel.exact->views.size(),
                                to_string(sel.exact->status), sel.exact->lower_bound)
                  : std::string(),
        sel.tour.tour.cost, to_string(sel.tour.stop), sel.nearest_neighbour.cost));
  }
  if (!out.target_met()) {
    const SetCoverResult& c = out.cell_plan ? out.cell_plan->cover : out.selection->cover;
    control.warn(with_file(
        part.name(),
        fmt::format("the coverage target {:.1f} % is out of reach ({}); planned to the best "
                    "achievable {:.2f} % (--require-coverage makes this an error)",
                    100 * settings.coverage,
                    out.cell_plan ? "the reachable viewpoints together cover no more"
                                  : "the simulated viewpoints together cover no more",
                    100 * c.coverage)));
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace

bool PartPlan::target_met() const {
  if (cell_plan) return cell_plan->cover.target_met;
  if (selection) return selection->cover.target_met;
  return true;
}

std::string PartPlan::incomplete_reason() const {
  if (!cell_plan || cell_plan->failed_legs == 0) return {};
  std::string legs;
  for (std::size_t l = 0; l < cell_plan->legs.size(); ++l) {
    if (cell_plan->legs[l].valid) continue;
    legs += (legs.empty() ? "" : ", ") + std::to_string(l);
  }
  return fmt::format(
      "incomplete plan: {} of {} path legs have no collision-free path (legs {}; see cell.paths "
      "in plan.json); no robot programs written, and the cycle time times those legs as "
      "straight moves",
      cell_plan->failed_legs, cell_plan->legs.size(), legs);
}

PartPlan plan_gaps(const Part& part, const PlanSettings& settings, const MeasuredStart& start,
                   const RunControl& control) {
  if (auto why = settings.validate(); !why.empty()) throw Error(why);
  const std::size_t n = part.points().size();
  if (start.measured.size() != n)
    throw Error(with_file(start.source, fmt::format("has {} measured flags, the part {} surface "
                                                    "points",
                                                    start.measured.size(), n)));
  std::size_t measured = 0;
  for (std::uint8_t m : start.measured) measured += m ? 1 : 0;
  const double have = double(measured) / double(n);
  if (settings.coverage == 0) throw Error("--measured needs a coverage target (--coverage > 0)");
  if (have >= settings.coverage)
    throw Error(
        with_file(start.source, fmt::format("measured coverage {:.2f} % already meets --coverage "
                                            "{:.2f} %: no views to add",
                                            100 * have, 100 * settings.coverage)));
  std::vector<std::uint8_t> keep(n);
  for (std::size_t i = 0; i < n; ++i) keep[i] = start.measured[i] ? 0 : 1;
  const Part rest = part.subset(keep);
  PlanSettings s = settings;
  s.coverage =
      std::min(1.0, (settings.coverage * double(n) - double(measured)) / double(n - measured));
  control.say(
      fmt::format("{} of {} surface points measured ({:.2f} %); planning the other {} to "
                  "{:.2f} % of them",
                  measured, n, 100 * have, n - measured, 100 * s.coverage));
  // Where the tour starts: where the checked plan's last view left the scanner.
  TourStart from;
  std::string tour_start;
  if (settings.cell.empty()) {
    from.home = start.last_pose;
    tour_start = start.last_pose ? "the checked plan's last view (the tour returns there)"
                                 : "1 m above the part (the check names no plan)";
  } else if (!start.last_configuration) {
    tour_start = start.last_pose ? "the cell's home (the checked plan has no cell)"
                                 : "the cell's home (the check names no plan)";
  } else {
    const Cell cell = load_cell(s, part.mesh());
    if (start.last_cell != cell.name || start.last_configuration->size() != cell.home.size()) {
      tour_start = fmt::format(
          "the cell's home (the checked plan was made in cell '{}' with {} axes, not in '{}')",
          start.last_cell, start.last_configuration->size(), cell.name);
    } else {
      from.configuration = *start.last_configuration;
      tour_start = "the checked plan's last view configuration (the tour ends at the cell's home)";
    }
  }
  if (start.last_pose && !from.home && !from.configuration)  // a plan, but not usable here
    control.warn(with_file(start.source, "the tour of the gaps starts at " + tour_start));
  PartPlan out;
  try {
    out = plan_part_unguarded(rest, s, control, from);
  } catch (const std::bad_alloc&) {
    throw Error(with_file(part.name(), "out of memory while planning the gaps"));
  }
  out.settings.coverage = settings.coverage;
  GapAccount g;
  g.source = start.source;
  g.points = n;
  g.measured = measured;
  g.target_remaining = s.coverage;
  g.tour_from_last_pose = from.home.has_value() || from.configuration.has_value();
  g.tour_start = tour_start;
  const double covered = out.selection ? out.selection->cover.coverage
                                       : (out.cell_plan ? out.cell_plan->cover.coverage : 0.0);
  g.coverage_total = (double(measured) + covered * double(n - measured)) / double(n);
  out.gaps = g;
  return out;
}

}  // namespace sightline
