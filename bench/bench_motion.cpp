// Cycle-time benchmark (docs/motion.md, "Benchmark"). Usage:
//   bench_motion MESH [cell=abb-dual] [seed=1]
// The mesh at 200 mm (the CLI's `plan --fit 200mm` defaults otherwise), its simulated
// candidates, then the cell plan twice in the same run, identical but for the tour's cost:
//  - "today": the tour minimises the speed-only cost max_j |dq_j| / v_j (earlier versions);
//  - "new": the tour minimises the acceleration model's rest-to-rest move time.
// Both are timed with the new model (the cell's accelerations, blends checked for collisions);
// "today"'s speed-only cycle is the figure earlier versions reported (its lower bound). Prints one
// JSON object.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "sightline/motion/cycle_time.hpp"
#include "sightline/pipeline/plan.hpp"
#include "sightline/planner/cell_plan.hpp"
#include "sightline/robot/cell.hpp"
#include "sightline/robot/collision.hpp"

using namespace sightline;

namespace {

std::string list(const std::vector<std::size_t>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

// The tour's total under a cost: home -> configurations -> home.
double tour_cost(const Cell& cell, const CellPlan& p, const motion::TimingOptions& timing) {
  const motion::JointSpace space{cell.axis_lower(), cell.axis_upper(), cell.axis_speeds()};
  std::vector<CellConfiguration> stops{cell.home};
  stops.insert(stops.end(), p.configurations.begin(), p.configurations.end());
  stops.push_back(cell.home);
  double total = 0;
  for (std::size_t k = 0; k + 1 < stops.size(); ++k)
    total += motion::segment_time(space, stops[k], stops[k + 1], timing);
  return total;
}

std::string report(const char* name, const Cell& cell, const CellPlan& p, double seconds,
                   const motion::TimingOptions& model) {
  motion::TimingOptions speed_only;
  char buf[1024];
  std::snprintf(
      buf, sizeof buf,
      "\"%s\": {\"order\": %s, \"cycle_seconds\": %.4f, \"motion_seconds\": %.4f, "
      "\"capture_seconds\": %.4f, \"lower_bound_seconds\": %.4f, \"stop_at_waypoints_seconds\": "
      "%.4f, \"blended_waypoints\": %zu, \"blend_collisions\": %zu, \"failed_legs\": %zu, "
      "\"tour_cost_speed_only\": %.4f, \"tour_cost_new_model\": %.4f, \"tour_stop\": \"%s\", "
      "\"plan_in_cell_seconds\": %.2f}",
      name, list(p.ordered_views).c_str(), p.cycle.total_seconds, p.cycle.motion_seconds,
      p.cycle.capture_seconds, p.cycle.lower_bound_seconds, p.cycle.stop_seconds,
      p.cycle.blended_waypoints, p.blend_collisions, p.failed_legs, tour_cost(cell, p, speed_only),
      tour_cost(cell, p, model), to_string(p.tour.stop), seconds);
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_motion MESH [cell=abb-dual] [seed=1]\n");
    return 2;
  }
  try {
    const std::string cell_name = argc > 2 ? argv[2] : "abb-dual";
    const std::uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
    PartSettings ps;
    ps.fit_length = 0.2;
    const Part part = Part::load(argv[1], ps);
    PlanSettings settings;  // the CLI's defaults
    settings.seed = seed;
    const double coverage = settings.coverage;
    settings.coverage = 0;  // candidates only; the cell plan selects
    const PartPlan views = plan_part(part, settings);
    const Cell cell =
        cell_by_name_or_file(cell_name, std::string(SIGHTLINE_SOURCE_DIR) + "/data", part.mesh());
    const CollisionWorld world(cell);
    CellPlanOptions co;  // as plan_part sets them from the CLI's defaults
    co.cover.coverage_target = coverage;
    co.cover.max_no_improve = settings.scp_rounds;
    co.cover.bound_nodes = settings.bound_nodes;
    co.cover.time_limit = settings.scp_time;
    co.tour.max_no_improve = settings.tour_rounds;
    co.tour.time_limit = settings.tour_time;
    co.paths.time_limit = settings.path_time;
    co.paths.max_iterations = settings.path_iterations;
    co.timing.capture_time = settings.capture_time;
    co.seed = seed;
    const auto run = [&](bool speed_only_tour, double& seconds) {
      CellPlanOptions o = co;
      o.tour_speed_only = speed_only_tour;
      const auto t0 = std::chrono::steady_clock::now();
      CellPlan p = plan_in_cell(world, views.views.candidates, o);
      seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return p;
    };
    double t_today = 0, t_new = 0;
    const CellPlan today = run(true, t_today);
    const CellPlan fresh = run(false, t_new);
    std::size_t moved = 0;
    for (std::size_t k = 0; k < today.ordered_views.size() && k < fresh.ordered_views.size(); ++k)
      moved += today.ordered_views[k] != fresh.ordered_views[k];
    std::printf(
        "{\"mesh\": \"%s\", \"cell\": \"%s\", \"seed\": %llu, \"views\": %zu, \"model\": \"%s\", "
        "%s, %s, \"same_order\": %s, \"positions_changed\": %zu, \"new_vs_today_cycle\": %.4f}\n",
        std::filesystem::path(argv[1]).filename().string().c_str(), cell_name.c_str(),
        static_cast<unsigned long long>(seed), fresh.ordered_views.size(),
        motion::describe(fresh.timing).c_str(),
        report("today", cell, today, t_today, fresh.timing).c_str(),
        report("new", cell, fresh, t_new, fresh.timing).c_str(),
        today.ordered_views == fresh.ordered_views ? "true" : "false", moved,
        fresh.cycle.total_seconds / today.cycle.total_seconds);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_motion: %s\n", e.what());
    return 1;
  }
  return 0;
}
