#include "sightline/planner/cell_plan.hpp"
#include "sightline/core/timer.hpp"

#include <fmt/core.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "sightline/core/child_options.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/random.hpp"

namespace sightline {
namespace {

Eigen::VectorXd to_vector(const CellConfiguration& q) {
  return Eigen::Map<const Eigen::VectorXd>(q.data(), Eigen::Index(q.size()));
}

}  // namespace

std::string CellPlanOptions::validate() const {
  if (auto why = reach.validate(); !why.empty()) return why;
  if (auto why = cover.validate(); !why.empty()) return why;
  if (auto why = tour.validate(); !why.empty()) return why;
  if (auto why = paths.validate(); !why.empty()) return why;
  return {};
}

CellPlan plan_in_cell(const CollisionWorld& world, const ViewCandidates& candidates,
                      const CellPlanOptions& options) {
  if (auto why = options.validate(); !why.empty()) throw Error("cell plan: " + why);
  const Cell& cell = world.cell();
  CellPlan plan;
  plan.candidates = candidates.views.size();
  plan.coverage_all = candidates.visibility.total_coverage();

  // Reachability of every candidate, up front.
  auto t0 = std::chrono::steady_clock::now();
  const ReachabilityOptions ro =
      child_options(options.reach, options.seed, options.threads, options.cancel);
  const ReachabilityResult reach = reachable_configurations(world, candidates.views, ro);
  plan.reach_totals = reach.totals;
  for (std::size_t j = 0; j < reach.viewpoints.size(); ++j) {
    if (reach.viewpoints[j].reachable()) plan.reachable_views.push_back(j);
  }
  plan.reachable = plan.reachable_views.size();
  plan.reach_seconds = seconds_since(t0);
  if (plan.reachable == 0) {
    throw Error(
        fmt::format("no plan: none of the {} simulated viewpoints is reachable in cell '{}'",
                    plan.candidates, cell.name));
  }
  const VisibilityMatrix reachable = candidates.visibility.select_columns(plan.reachable_views);
  plan.coverage_reachable = reachable.total_coverage();

  // Fewest reachable views.
  t0 = std::chrono::steady_clock::now();
  const SetCoverOptions co =
      child_options(options.cover, options.seed, options.threads, options.cancel);
  plan.cover = vns_set_cover(reachable, co);
  plan.cover_seconds = seconds_since(t0);
  if (!plan.cover.feasible()) {
    throw Error(fmt::format(
        "no plan: {} of {} viewpoints are unreachable in cell '{}'; the reachable ones cover "
        "{:.2f} % of the surface, below the {:.1f} % target (all together: {:.2f} %)",
        plan.candidates - plan.reachable, plan.candidates, cell.name, 100 * plan.coverage_reachable,
        100 * co.coverage_target, 100 * plan.coverage_all));
  }

  // Clustered robot tour over the configuration clusters.
  t0 = std::chrono::steady_clock::now();
  TourProblem problem;
  problem.home = to_vector(cell.home);
  if (options.start) {
    const CellConfiguration& q = *options.start;
    if (q.size() != cell.home.size())
      throw Error(fmt::format("cell plan: the start configuration has {} axes, cell '{}' has {}",
                              q.size(), cell.name, cell.home.size()));
    if (!std::all_of(q.begin(), q.end(), [](double x) { return std::isfinite(x); }))
      throw Error("cell plan: the start configuration has a non-finite value");
    if (!cell.within_limits(q))
      throw Error(
          fmt::format("cell plan: the start configuration is outside the axis limits of "
                      "cell '{}'",
                      cell.name));
    problem.start = to_vector(*options.start);
    plan.start = options.start;
  }
  const auto speeds = cell.axis_speeds();
  motion::JointSpace space{cell.axis_lower(), cell.axis_upper(), speeds};
  plan.timing = options.timing;
  if (options.cell_timing) {
    plan.timing.max_acceleration = cell.axis_accelerations();
    plan.timing.speed_fraction = cell.motion.speed_fraction;
    plan.timing.acceleration_fraction = cell.motion.acceleration_fraction;
    plan.timing.blend = cell.motion.blend;
  }
  if (auto why = plan.timing.validate(space.dimension()); !why.empty())
    throw Error("cell plan: timing: " + why);
  if (options.tour_speed_only || !plan.timing.accelerated()) {
    problem.cost = axis_time_cost(to_vector(speeds));
    plan.tour_cost_model = "speed only: max_j |dq_j| / v_j (full speed, instant acceleration)";
  } else {
    // The rest-to-rest time of the synchronised straight move under the timing model.
    problem.cost = [space, timing = plan.timing](const Eigen::VectorXd& a,
                                                 const Eigen::VectorXd& b) {
      return motion::segment_time(space, std::vector<double>(a.data(), a.data() + a.size()),
                                  std::vector<double>(b.data(), b.data() + b.size()), timing);
    };
    plan.tour_cost_model =
        "the timing model's rest-to-rest synchronised straight move (trapezoid or triangle)";
  }
  for (std::size_t c : plan.cover.views) {
    std::vector<Eigen::VectorXd> cluster;
    for (const auto& q : reach.viewpoints[plan.reachable_views[c]].configurations) {
      cluster.push_back(to_vector(q));
    }
    problem.targets.push_back(std::move(cluster));
  }
  const TourOptions to = child_options(options.tour, options.seed, options.threads, options.cancel);
  plan.tour = vns_tour(problem, to);
  plan.nearest_neighbour = nearest_neighbour_tour(problem);
  for (std::size_t t : plan.tour.tour.order) {
    const std::size_t view = plan.reachable_views[plan.cover.views[t]];
    plan.ordered_views.push_back(view);
    plan.configurations.push_back(
        reach.viewpoints[view].configurations[plan.tour.tour.configuration[t]]);
  }
  plan.tour_seconds = seconds_since(t0);

  // Joint paths between consecutive configurations, each re-validated densely.
  t0 = std::chrono::steady_clock::now();
  CollisionChecker checker = world.checker();
  CellConfiguration scratch(cell.home.size());
  const motion::StateValidity validity = [&](std::span<const double> q) {
    scratch.assign(q.begin(), q.end());
    return !checker.in_collision(scratch);
  };
  std::vector<const CellConfiguration*> stops{plan.start ? &*plan.start : &cell.home};
  std::vector<std::optional<std::size_t>> stop_views{std::nullopt};  // start or home
  for (std::size_t k = 0; k < plan.configurations.size(); ++k) {
    stops.push_back(&plan.configurations[k]);
    stop_views.push_back(plan.ordered_views[k]);
  }
  stops.push_back(&cell.home);
  stop_views.push_back(std::nullopt);
  std::vector<std::vector<std::vector<double>>> leg_waypoints;
  std::vector<bool> capture_at_end;
  for (std::size_t k = 0; k + 1 < stops.size(); ++k) {
    CellLeg leg;
    leg.from_view = stop_views[k];
    leg.to_view = stop_views[k + 1];
    // Legs are planned one after another (RRT-Connect is serial), leg k with its own stream.
    const motion::PathPlannerOptions po =
        child_options(options.paths, options.seed, 100 + k, 0, options.cancel);
    throw_if_cancelled(options.cancel);
    leg.path = motion::plan_joint_path(space, validity, *stops[k], *stops[k + 1], po);
    if (leg.path.solved()) {
      const auto check = motion::validate_path(space, validity, leg.path.waypoints, po.resolution);
      leg.valid = check.valid;
      leg.problem = check.problem;
      leg_waypoints.push_back(leg.path.waypoints);
    } else {
      leg.problem = leg.path.failure;
      leg_waypoints.push_back({*stops[k], *stops[k + 1]});  // timed as a straight move
    }
    if (!leg.valid) ++plan.failed_legs;
    capture_at_end.push_back(k + 2 < stops.size());
    plan.legs.push_back(std::move(leg));
  }
  plan.path_seconds = seconds_since(t0);
  // The blends leave the validated polylines: check them at the planner's resolution (no axis
  // moves more than `resolution` between checked states); a leg whose blend collides is timed,
  // and programmed, stopping at every waypoint.
  std::vector<bool> stop_legs(leg_waypoints.size(), false);
  for (std::size_t l = 0; l < leg_waypoints.size() && plan.timing.accelerated(); ++l) {
    const motion::LegProfile leg = motion::time_leg(space, leg_waypoints[l], plan.timing);
    stop_legs[l] =
        !motion::blends_valid(space, plan.timing, leg, validity, options.paths.resolution);
    plan.blend_collisions += stop_legs[l] ? 1 : 0;
  }
  plan.cycle =
      motion::estimate_cycle_time(space, leg_waypoints, plan.timing, capture_at_end, stop_legs);
  return plan;
}

}  // namespace sightline
