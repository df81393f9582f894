// Cycle-time benchmark (docs/motion.md, "Benchmark"). Usage:
//   bench_motion MESH [cell=abb-dual] [seed=1]
// In the same run: "new" = the CLI's `plan MESH --fit 200mm --cell CELL --seed SEED` (the
// library's plan_part; its tour minimises the acceleration model's rest-to-rest move time), then
// "today" = plan_in_cell on the same candidates with the same options but the tour on the
// speed-only cost max_j |dq_j| / v_j of earlier versions.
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
      "\"seconds\": %.2f}",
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
    PlanSettings settings;  // the CLI's defaults: `plan MESH --fit 200mm --cell CELL`
    settings.seed = seed;
    settings.cell = cell_name;
    auto t0 = std::chrono::steady_clock::now();
    const PartPlan plan = plan_part(part, settings);  // "new": what the CLI plans
    const double t_new =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Cell& cell = *plan.cell;
    const CellPlan& fresh = *plan.cell_plan;
    // "today": the same candidates and options, the tour on the speed-only cost.
    CellPlanOptions o = cell_plan_options(settings);
    o.tour_speed_only = true;
    t0 = std::chrono::steady_clock::now();
    const CellPlan today = plan_in_cell(CollisionWorld(cell), plan.views.candidates, o);
    const double t_today =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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
