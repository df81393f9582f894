#include "commands.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>

#include <fmt/core.h>

#include "report.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/io/points_ply.hpp"
#include "sightline/io/robot_programs.hpp"
#include "sightline/io/views_json.hpp"
#include "sightline/mesh/mesh_io.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/planner/cell_plan.hpp"
#include "sightline/planner/view_planner.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "sightline/robot/cell.hpp"
#include "sightline/robot/collision.hpp"
#include "sightline/sampling/surface_points.hpp"
#include "sightline/sensor/scanner.hpp"
#include "sightline/visibility/simulation.hpp"

namespace sightline::cli {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet) {}
  template <typename... A>
  void say(fmt::format_string<A...> f, A&&... a) const {
    if (quiet_) return;
    std::fputs(("[sightline] " + fmt::format(f, std::forward<A>(a)...) + "\n").c_str(), stderr);
  }

 private:
  bool quiet_;
};

MeshLoadOptions mesh_options(const CommonOptions& c) {
  MeshLoadOptions o;
  o.units = c.units == "m" ? InputUnits::kMetre : InputUnits::kMillimetre;
  o.fit_length = c.fit.empty() ? 0.0 : parse_length(c.fit);
  o.orient = c.orient;
  if (auto why = o.validate(); !why.empty()) throw Error(why);
  return o;
}

MeasurementSpec measurement_spec(const CommonOptions& c, const ScannerModel& scanner) {
  MeasurementSpec spec;
  spec.delta_max = parse_length(c.delta);
  spec.theta_max = parse_angle(c.theta_max);
  if (auto why = spec.validate(); !why.empty()) throw Error(why);
  if (spec.delta_max < scanner.delta_min) {
    throw Error(fmt::format(
        "no plan: delta_max {:.4g} mm is finer than the {:.4g} mm the sensor '{}' resolves",
        spec.delta_max * 1e3, scanner.delta_min * 1e3, scanner.name));
  }
  return spec;
}

void print_json(const json& j) {
  std::cout << j.dump(2) << std::endl;
}

}  // namespace

json mesh_stats_json(const MeshStatistics& s) {
  return json{{"vertices", s.vertices},
              {"triangles", s.triangles},
              {"input_triangles", s.input_triangles},
              {"degenerate_dropped", s.degenerate_dropped},
              {"duplicates_dropped", s.duplicates_dropped},
              {"boundary_edges", s.boundary_edges},
              {"non_manifold_edges", s.non_manifold_edges},
              {"components", s.components},
              {"inconsistent_edges", s.inconsistent_edges},
              {"flipped_triangles", s.flipped_triangles},
              {"area_m2", s.area},
              {"bbox_min_m", {s.bounds.min.x(), s.bounds.min.y(), s.bounds.min.z()}},
              {"bbox_max_m", {s.bounds.max.x(), s.bounds.max.y(), s.bounds.max.z()}},
              {"scale_applied", s.scale_applied},
              {"format", s.format},
              {"reader", s.reader}};
}

int run_inspect(const CommonOptions& common, const std::string& mesh_path) {
  const auto t0 = Clock::now();
  const MeshLoadResult loaded = load_mesh(mesh_path, mesh_options(common));
  const MeshStatistics& s = loaded.stats;
  json j = mesh_stats_json(s);
  j["file"] = mesh_path;
  j["seconds"] = since(t0);
  if (common.json) {
    print_json(j);
  } else {
    const Vec3 size = s.bounds.size() * 1e3;
    std::cout << fmt::format(
        "{}: {} vertices, {} triangles ({} read, {} degenerate and {} duplicate dropped)\n"
        "  area {:.6g} mm^2, bounding box {:.4g} x {:.4g} x {:.4g} mm\n"
        "  {} boundary edges, {} non-manifold edges, {} components, {} inconsistently wound "
        "edges{}\n",
        mesh_path, s.vertices, s.triangles, s.input_triangles, s.degenerate_dropped,
        s.duplicates_dropped, s.area * 1e6, size.x(), size.y(), size.z(), s.boundary_edges,
        s.non_manifold_edges, s.components, s.inconsistent_edges,
        s.flipped_triangles ? fmt::format(" ({} triangles flipped)", s.flipped_triangles) : "");
    if (s.inconsistent_edges > 0 && !common.orient) {
      std::cout << "  warning: inconsistent winding gives wrong normals; --orient repairs it\n";
    }
  }
  return 0;
}

SurfacePoints sample_points(const CommonOptions& common, const TriangleMesh& mesh, double delta,
                            const Progress& progress, double* seconds) {
  SamplingOptions so;
  so.delta_max = delta;
  so.seed = common.seed;
  so.threads = common.threads;
  if (auto why = so.validate(); !why.empty()) throw Error(why);
  SamplingResult r = sample_surface(mesh, so);
  progress.say("sampled {} surface points at {:.3g} mm from {} Monte Carlo samples ({:.3f} s)",
               r.points.size(), delta * 1e3, r.monte_carlo_samples, r.seconds);
  if (seconds) *seconds = r.seconds;
  return std::move(r.points);
}

int run_sample(const CommonOptions& common, const std::string& mesh_path,
               const std::string& output) {
  Progress progress(common.quiet);
  const MeshLoadResult loaded = load_mesh(mesh_path, mesh_options(common));
  progress.say("loaded {} ({} triangles)", mesh_path, loaded.mesh.num_triangles());
  const double delta = parse_length(common.delta);
  double seconds = 0;
  const SurfacePoints pts = sample_points(common, loaded.mesh, delta, progress, &seconds);
  io::write_points_ply(output, pts);
  progress.say("wrote {}", output);
  if (common.json) {
    print_json(json{{"file", mesh_path},
                    {"output", output},
                    {"points", pts.size()},
                    {"delta_max_m", delta},
                    {"area_m2", loaded.stats.area},
                    {"target_points", std::llround(loaded.stats.area / (delta * delta))},
                    {"seed", common.seed},
                    {"seconds", seconds}});
  }
  return 0;
}

int run_simulate(const CommonOptions& common, const std::string& mesh_path,
                 const std::string& views_path) {
  Progress progress(common.quiet);
  const std::vector<Pose> views = io::read_views_json(views_path);
  const ScannerModel scanner = scanner_by_name_or_file(common.sensor);
  const MeasurementSpec spec = measurement_spec(common, scanner);
  const MeshLoadResult loaded = load_mesh(mesh_path, mesh_options(common));
  const SurfacePoints pts = sample_points(common, loaded.mesh, spec.delta_max, progress, nullptr);
  const auto caster = make_embree_caster(loaded.mesh);
  const SimulationScene scene(pts, *caster);
  SimulationOptions so;
  so.spec = spec;
  so.threads = common.threads;
  const SimulationResult sim = simulate_views(scene, scanner, views, so);
  const double coverage = sim.visibility.total_coverage();
  progress.say("simulated {} views: union coverage {:.4f}, {} rays ({:.4f} s)", views.size(),
               coverage, sim.rays_cast, sim.seconds);
  if (common.json) {
    json per_view = json::array();
    for (std::size_t v = 0; v < views.size(); ++v) {
      per_view.push_back(
          {{"index", v},
           {"visible", sim.visible_counts[v]},
           {"coverage", pts.size() ? double(sim.visible_counts[v]) / pts.size() : 0.0}});
    }
    print_json(json{{"file", mesh_path},
                    {"views_file", views_path},
                    {"sensor", scanner.name},
                    {"points", pts.size()},
                    {"views", per_view},
                    {"union_coverage", coverage},
                    {"rays_cast", sim.rays_cast},
                    {"candidates", sim.candidates},
                    {"seconds", sim.seconds}});
  } else {
    for (std::size_t v = 0; v < views.size(); ++v) {
      std::cout << fmt::format("view {}: {} points visible\n", v, sim.visible_counts[v]);
    }
    std::cout << fmt::format("union coverage {:.4f} of {} points, {} rays cast, {:.4f} s\n",
                             coverage, pts.size(), sim.rays_cast, sim.seconds);
  }
  return 0;
}

ViewPlannerOptions planner_options(const CommonOptions& common, const PlanCommandOptions& p,
                                   const MeasurementSpec& spec) {
  ViewPlannerOptions o;
  o.method = parse_view_method(p.method);
  o.spec = spec;
  const bool cell = !p.cell.empty();
  o.sparse.sparse.kappa = p.kappa > 0 ? p.kappa : (cell ? 0.2 : 0.25);
  o.sparse.min_cov = p.min_cov > 0 ? p.min_cov : (cell ? 35.0 : 15.0);
  if (!p.delta_d.empty()) o.sparse.sparse.delta_d = parse_length(p.delta_d);
  if (!p.delta_beta.empty()) o.sparse.sparse.delta_beta = parse_angle(p.delta_beta);
  o.refinement.steps = p.refine_steps;
  o.refinement.climb_rounds = p.climb_rounds;
  o.refinement.starts = p.refine_starts;
  o.refinement.race_rounds = p.race_rounds;
  o.refinement.depth_shift = parse_length(p.depth_shift);
  o.refinement.shift = parse_length(p.refine_shift);
  o.refinement.tilt_deg = rad2deg(parse_angle(p.refine_tilt));
  o.evaluation_views = p.evaluation_views;
  o.seed = common.seed;
  o.threads = common.threads;
  if (auto why = o.validate(); !why.empty()) throw Error(why);
  return o;
}

namespace {

std::filesystem::path data_dir() {
  if (const char* env = std::getenv("SIGHTLINE_DATA_DIR")) return env;
  return SIGHTLINE_DATA_DIR;
}

Cell load_plan_cell(const std::string& name, const TriangleMesh& part) {
  try {
    return cell_by_name_or_file(name, data_dir(), part);
  } catch (const Error& e) {
    const std::string what = e.what();
    if (what.find(name) != std::string::npos) throw;
    throw Error("cell '" + name + "': " + what);
  }
}

json run_cell_plan(const CommonOptions& common, const PlanCommandOptions& p, const Cell& cell,
                   const ViewPlan& plan, const Progress& progress) {
  namespace fs = std::filesystem;
  const CollisionWorld world(cell);
  CellPlanOptions co;
  co.cover.coverage_target = p.coverage > 0 ? p.coverage : 0.9;
  co.cover.time_limit = parse_duration(p.scp_time);
  co.tour.time_limit = parse_duration(p.tour_time);
  co.paths.time_limit = parse_duration(p.path_time);
  co.timing.capture_time = parse_duration(p.capture_time);
  co.seed = common.seed;
  co.threads = common.threads;
  const CellPlan cp = plan_in_cell(world, plan.candidates, co);
  progress.say(
      "cell {}: {} of {} viewpoints reachable ({:.2f} % coverage reachable, {:.2f} % "
      "without the cell); {} views selected; tour {:.1f} s (nearest neighbour {:.1f} s); "
      "{} of {} path legs failed; cycle time {:.1f} s",
      cell.name, cp.reachable, cp.candidates, 100 * cp.coverage_reachable, 100 * cp.coverage_all,
      cp.ordered_views.size(), cp.tour.tour.cost, cp.nearest_neighbour.cost, cp.failed_legs,
      cp.legs.size(), cp.cycle.total_seconds);

  // Robot programs: one task per robot, the scanner arm first (T_ROB1).
  std::vector<int> robots{cell.scanner.robot};
  for (int r = 0; r < int(cell.robots.size()); ++r)
    if (r != cell.scanner.robot) robots.push_back(r);
  std::vector<io::RobotProgram> programs;
  for (std::size_t t = 0; t < robots.size(); ++t) {
    io::RobotProgram prog;
    prog.task = "T_ROB" + std::to_string(t + 1);
    prog.robot = cell.robots[std::size_t(robots[t])].name;
    // Joint names and controller ranges (KRL/TP range checks, ROS trajectory).
    describe_program_axes(cell, robots[t], t == 0 && cell.turntable_axis() >= 0, prog);
    double clock = 0;
    for (std::size_t l = 0; l < cp.legs.size(); ++l) {
      const auto& waypoints =
          cp.legs[l].path.solved ? cp.legs[l].path.waypoints : std::vector<std::vector<double>>{};
      std::vector<io::ProgramWaypoint> leg;
      for (std::size_t w = 0; w < waypoints.size(); ++w) {
        if (w > 0) clock += cp.cycle.legs[l].segment_seconds[w - 1];
        io::ProgramWaypoint wp;
        const int off = cell.axis_offset(robots[t]);
        wp.joints.assign(waypoints[w].begin() + off, waypoints[w].begin() + off + 6);
        wp.capture = (w + 1 == waypoints.size()) && l + 1 < cp.legs.size();
        if (t == 0 && cell.turntable_axis() >= 0) {  // the scanner task drives the turntable
          wp.external.push_back(waypoints[w][std::size_t(cell.turntable_axis())]);
        }
        wp.time = clock;
        leg.push_back(std::move(wp));
      }
      clock += cp.cycle.legs[l].capture_seconds;
      if (!leg.empty()) prog.legs.push_back(std::move(leg));
    }
    programs.push_back(std::move(prog));
  }
  const fs::path out = fs::path(p.output);
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  std::vector<std::string> files;
  if (cp.failed_legs == 0) {
    // The cell's controller family (RAPID, KRL or TP) with its capture trigger; ROS exports.
    const std::string stem = out.stem().string();
    for (const auto& f :
         io::write_robot_programs(dir, stem, cell.controller, programs, cell.trigger))
      files.push_back(f.string());
    const fs::path csv = dir / (out.stem().string() + "_trajectory.csv");
    io::write_trajectory_csv(csv, programs);
    files.push_back(csv.string());
    for (const auto& f :
         io::write_ros_exports(dir, stem, view_pose_lists(cell, cp.configurations), programs))
      files.push_back(f.string());
  }

  json legs = json::array();
  for (const auto& l : cp.legs) {
    legs.push_back({{"from", l.from_view == SIZE_MAX ? json("home") : json(l.from_view)},
                    {"to", l.to_view == SIZE_MAX ? json("home") : json(l.to_view)},
                    {"solved", l.path.solved},
                    {"valid", l.valid},
                    {"straight_line", l.path.straight_line},
                    {"waypoints", l.path.waypoints},
                    {"problem", l.problem},
                    {"planning_seconds", l.path.planning_seconds}});
  }
  json views = json::array();
  for (std::size_t k = 0; k < cp.ordered_views.size(); ++k) {
    views.push_back({{"viewpoint", cp.ordered_views[k]}, {"configuration", cp.configurations[k]}});
  }
  return json{{"name", cell.name},
              {"controller", io::to_string(cell.controller)},
              {"axes", cell.axis_names()},
              {"home", cell.home},
              {"candidates", cp.candidates},
              {"reachable", cp.reachable},
              {"unreachable", cp.candidates - cp.reachable},
              {"coverage_all_candidates", cp.coverage_all},
              {"coverage_reachable", cp.coverage_reachable},
              {"selected",
               {{"count", cp.ordered_views.size()},
                {"coverage", cp.cover.coverage},
                {"stop", to_string(cp.cover.stop)},
                {"views", views}}},
              {"tour",
               {{"seconds", cp.tour.tour.cost},
                {"leg_seconds", cp.tour.tour.leg_costs},
                {"nearest_neighbour_seconds", cp.nearest_neighbour.cost},
                {"stop", to_string(cp.tour.stop)}}},
              {"paths", {{"legs", legs}, {"failed", cp.failed_legs}}},
              {"cycle_time",
               {{"motion_seconds", cp.cycle.motion_seconds},
                {"capture_seconds", cp.cycle.capture_seconds},
                {"total_seconds", cp.cycle.total_seconds}}},
              {"programs", files},
              {"timings",
               {{"reachability", cp.reach_seconds},
                {"cover", cp.cover_seconds},
                {"tour", cp.tour_seconds},
                {"paths", cp.path_seconds}}}};
}

}  // namespace

int run_plan(const CommonOptions& common, const std::string& mesh_path,
             const PlanCommandOptions& p) {
  Progress progress(common.quiet);
  const ScannerModel scanner = scanner_by_name_or_file(common.sensor);
  const MeasurementSpec spec = measurement_spec(common, scanner);
  const ViewPlannerOptions options = planner_options(common, p, spec);
  const MeshLoadResult loaded = load_mesh(mesh_path, mesh_options(common));
  progress.say("loaded {} ({} triangles, area {:.6g} mm^2)", mesh_path, loaded.mesh.num_triangles(),
               loaded.stats.area * 1e6);
  std::optional<Cell> cell;  // loaded before the planning, so a bad cell fails fast
  if (!p.cell.empty()) {
    if (p.output.empty())
      throw Error("--cell needs -o plan.json (the robot programs go beside it)");
    cell = load_plan_cell(p.cell, loaded.mesh);
  }
  double sampling_seconds = 0;
  const SurfacePoints pts =
      sample_points(common, loaded.mesh, spec.delta_max, progress, &sampling_seconds);
  const auto caster = make_embree_caster(loaded.mesh);
  const SimulationScene scene(pts, *caster);
  progress.say("planning with {} ...", p.method);
  const ViewPlan plan = [&] {
    try {
      return plan_views(loaded.mesh, scene, scanner, options);
    } catch (const Error& e) {
      throw Error(mesh_path + ": " + e.what());  // "no plan: ..." names the part
    }
  }();
  progress.say("{} views simulated; greedy C2 {:.3f} C4 {:.3f} C6 {:.3f} AUC {:.3f} ({:.3f} s)",
               plan.candidates.views.size(), plan.evaluation.c2, plan.evaluation.c4,
               plan.evaluation.c6, plan.evaluation.auc, plan.timings.total);
  PlanReportInputs inputs{mesh_path, loaded.stats, scanner, options, pts.size(), sampling_seconds};
  json doc = plan_to_json(inputs, plan);
  if (cell) {
    doc["cell"] = run_cell_plan(common, p, *cell, plan, progress);
  } else if (p.coverage > 0) {
    ViewSelectionOptions so;
    so.cover.coverage_target = p.coverage;
    so.cover.time_limit = parse_duration(p.scp_time);
    so.tour.time_limit = parse_duration(p.tour_time);
    so.certify = p.certify;
    so.certify_time_limit = parse_duration(p.certify_time);
    so.certify_method = p.certify_method == "integer-program" ? ExactCoverMethod::kIntegerProgram
                                                              : ExactCoverMethod::kBranchAndBound;
    so.seed = common.seed;
    so.threads = common.threads;
    const ViewSelection sel = select_views(plan.candidates, loaded.stats.bounds, so);
    progress.say(
        "set cover: {} views for {:.1f} % (plain greedy: {}){}; tour {:.1f} s (nearest "
        "neighbour {:.1f} s)",
        sel.cover.views.size(), 100 * sel.cover.coverage, sel.greedy.views.size(),
        sel.exact ? fmt::format(", exact: {} ({}, bound {})", sel.exact->views.size(),
                                to_string(sel.exact->status), sel.exact->lower_bound)
                  : std::string(),
        sel.tour.tour.cost, sel.nearest_neighbour.cost);
    const json s = selection_to_json(sel, plan.candidates);
    doc["selected"] = s["selected"];
    doc["tour"] = s["tour"];
    doc["timings"]["selection"] = sel.seconds;
  }
  if (!p.output.empty()) {
    io::write_text_atomically(p.output, doc.dump(1) + "\n");
    progress.say("wrote {}", p.output);
  }
  if (common.json) {
    json summary = doc;
    summary.erase("viewpoints");
    print_json(summary);
  } else {
    std::cout << fmt::format(
        "{}: {} points, {} viewpoints simulated, C2 {:.3f} C4 {:.3f} C6 {:.3f} "
        "AUC {:.3f}, {:.3f} s\n",
        mesh_path, pts.size(), plan.candidates.views.size(), plan.evaluation.c2, plan.evaluation.c4,
        plan.evaluation.c6, plan.evaluation.auc, plan.timings.total);
    if (doc.contains("selected")) {
      std::cout << fmt::format("selected {} views covering {:.2f} %, tour {:.1f} s\n",
                               doc["selected"]["count"].get<std::size_t>(),
                               100 * doc["selected"]["coverage"].get<double>(),
                               doc["tour"]["seconds"].get<double>());
    }
  }
  return 0;
}

int run_example(const std::string& shape, const std::string& output) {
  TriangleMesh mesh;
  if (shape == "cup") {
    mesh = shapes::cup(0.06, 0.12, 0.004, 64);
  } else if (shape == "sphere") {
    mesh = shapes::sphere(0.08, 5);
  } else if (shape == "cavity-box") {
    mesh = shapes::box_with_cavity(Vec3(0.16, 0.12, 0.1), 0.05, 0.07);
  } else {
    throw Error("unknown example shape '" + shape + "' (cup, sphere, cavity-box)");
  }
  mesh.transform(1000.0, Vec3::Zero());  // written in millimetres, the default input unit
  save_mesh_ply(output, mesh);
  std::fprintf(stderr, "[sightline] wrote %s (%zu triangles, millimetres)\n", output.c_str(),
               mesh.num_triangles());
  return 0;
}

}  // namespace sightline::cli
