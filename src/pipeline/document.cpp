// The plan document (docs/plan-format.md), written by the library so every front end saves the
// same file. nlohmann-json stays inside this translation unit.
#include <fmt/core.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "sightline/core/units.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/pipeline/plan.hpp"

namespace sightline {

using json = nlohmann::json;

namespace {

json pose_json(const Pose& p) {
  const Quat& q = p.orientation;
  return json{{"position", {p.position.x(), p.position.y(), p.position.z()}},
              {"orientation", {q.x(), q.y(), q.z(), q.w()}}};
}

json mesh_stats_json(const MeshStatistics& s) {
  return json{{"vertices", s.vertices},
              {"triangles", s.triangles},
              {"input_triangles", s.input_triangles},
              {"short_faces_dropped", s.short_faces_dropped},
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

json evaluation_json(const CoverageEvaluation& e) {
  return json{
      {"coverage_curve", e.curve}, {"c2", e.c2}, {"c4", e.c4}, {"c6", e.c6}, {"auc", e.auc}};
}

json cover_json(const SetCoverResult& c) {
  return json{{"count", c.views.size()},        {"coverage", c.coverage},
              {"target_met", c.target_met},     {"best_achievable", c.best_achievable},
              {"stop", to_string(c.stop)},      {"optimal", c.optimal()},
              {"lower_bound", c.lower_bound},   {"bound", to_string(c.bound)},
              {"bound_nodes", c.bound_nodes},   {"bound_exhausted", c.bound_exhausted},
              {"greedy_count", c.greedy_views}, {"vns_ran", c.vns_ran},
              {"iterations", c.iterations},     {"total_iterations", c.total_iterations},
              {"polish_swaps", c.polish_swaps}, {"time_capped", c.time_capped},
              {"search_seconds", c.seconds}};
}

json tour_stop_json(const TourResult& t) {
  return json{{"stop", to_string(t.stop)},
              {"iterations", t.iterations},
              {"time_capped", t.time_capped()},
              {"search_seconds", t.seconds}};
}

json views_json(const PartPlan& plan) {
  const ViewPlan& vp = plan.views;
  const ViewPlannerOptions& o = plan.planner_options;
  json doc;
  doc["parameters"] = {{"method", to_string(o.method)},
                       {"delta_max_m", o.spec.delta_max},
                       {"theta_max_deg", rad2deg(o.spec.theta_max)},
                       {"seed", o.seed},
                       {"threads", o.threads},
                       {"kappa", o.sparse.sparse.kappa},
                       {"min_cov", o.sparse.min_cov},
                       {"delta_d_m", vp.sparse_stats.delta_d},
                       {"delta_beta_deg", rad2deg(vp.sparse_stats.delta_beta)},
                       {"refine_steps", o.method == ViewMethod::kSparse ? o.refinement.steps : 0},
                       {"climb_rounds", o.refinement.climb_rounds},
                       {"climb_shrinks", o.refinement.climb_shrinks},
                       {"refine_starts", o.refinement.starts},
                       {"race_rounds", o.refinement.race_rounds},
                       {"refine_sample", o.refinement.sample_fraction},
                       {"refine_sample_cap", o.refinement.max_scored},
                       {"evaluation_views", o.evaluation_views}};
  json vps = json::array();
  const VisibilityMatrix& a = vp.candidates.visibility;
  for (std::size_t j = 0; j < vp.candidates.views.size(); ++j) {
    json v = pose_json(vp.candidates.views[j]);
    v["index"] = j;
    v["visible"] = a.column(j).size();
    vps.push_back(std::move(v));
  }
  doc["viewpoints"] = std::move(vps);
  doc["greedy"] = {
      {"sequence", vp.greedy.views}, {"gains", vp.greedy.gains}, {"coverage", vp.greedy.curve}};
  doc["evaluation"] = evaluation_json(vp.evaluation);
  json stats = {{"viewpoints_simulated", vp.candidates.views.size()},  // the candidates
                {"candidates", vp.candidates.views.size()},
                {"poses_simulated", vp.poses_simulated},
                {"rays_cast", vp.rays_cast},
                {"union_coverage", a.total_coverage()}};
  if (o.method == ViewMethod::kSparse) {
    const auto& s = vp.sparse_stats;
    stats["sparse"] = {{"sparse_points", s.sparse_points},
                       {"axes_sampled", s.axes_sampled},
                       {"axes_kept", s.axes_kept},
                       {"position_bins", s.position_bins},
                       {"centroids", s.centroids},
                       {"binned_nnz", s.binned_nnz},
                       {"extrapolated_nnz", s.extrapolated_nnz}};
    const auto& it = vp.sampling_stats;
    stats["selection"] = {
        {"iterations", it.iterations},
        {"views_simulated", it.views_simulated},
        {"stop",
         it.stop == SamplingStopReason::kNothingPicked ? "nothing picked" : "iteration limit"}};
    const auto& r = vp.refinement_stats;
    stats["refinement"] = {{"steps", r.steps},
                           {"views_simulated", r.views_simulated},
                           {"views_bounded", r.views_bounded},
                           {"scored_points", r.scored},
                           {"improved", r.improved}};
  } else {
    stats["baseline"] = {{"requested_views", vp.baseline_requested},
                         {"decimated_faces", vp.decimated_faces}};
  }
  doc["statistics"] = std::move(stats);
  doc["timings"] = {{"candidates", vp.timings.candidates},
                    {"simulation", vp.timings.simulation},
                    {"refinement", vp.timings.refinement},
                    {"evaluation", vp.timings.evaluation},
                    {"total", vp.timings.total}};
  return doc;
}

json selection_json(const ViewSelection& s, const ViewCandidates& candidates) {
  json views = json::array();
  for (std::size_t j : s.ordered) {
    json v = pose_json(candidates.views[j]);
    v["viewpoint"] = j;
    v["visible"] = candidates.visibility.column(j).size();
    views.push_back(std::move(v));
  }
  json doc = cover_json(s.cover);
  doc["views"] = std::move(views);
  doc["target"] =
      double(s.cover.required) / std::max<std::size_t>(1, candidates.visibility.num_points());
  doc["best_achievable"] = s.cover.best_achievable;
  doc["greedy_baseline"] = {{"count", s.greedy.views.size()},
                            {"coverage", s.greedy.curve.empty() ? 0.0 : s.greedy.curve.back()}};
  if (s.exact) {
    doc["exact"] = {{"status", to_string(s.exact->status)}, {"count", s.exact->views.size()},
                    {"lower_bound", s.exact->lower_bound},  {"coverage", s.exact->coverage},
                    {"method", to_string(s.exact->method)}, {"seconds", s.exact->seconds}};
    if (s.exact->method == ExactCoverMethod::kIntegerProgram) {
      doc["exact"]["merged_rows"] = s.exact->merged_rows;
    } else {
      doc["exact"]["dominated_columns"] = s.exact->dominated_columns;
      doc["exact"]["nodes"] = s.exact->nodes;
    }
  }
  json tour = tour_stop_json(s.tour);
  tour["cost_model"] = "task space: max(|dp| / linear_speed, angle / angular_speed)";
  tour["home"] = pose_json(s.home);
  tour["order"] = s.ordered;
  tour["leg_seconds"] = s.tour.tour.leg_costs;
  tour["seconds"] = s.tour.tour.cost;
  tour["nearest_neighbour_seconds"] = s.nearest_neighbour.cost;
  return json{{"selected", std::move(doc)}, {"tour", std::move(tour)}};
}

// The cycle time with the model that produced it and what it assumes (docs/motion.md).
json cycle_time_json(const Cell& cell, const CellPlan& cp) {
  const motion::CycleTime& c = cp.cycle;
  json legs = json::array();
  for (const auto& l : c.legs) {
    legs.push_back({{"motion_seconds", l.motion_seconds},
                    {"capture_seconds", l.capture_seconds},
                    {"lower_bound_seconds", l.lower_bound_seconds},
                    {"stop_at_waypoints_seconds", l.stop_seconds},
                    {"segment_seconds", l.segment_seconds},
                    {"corner_factors", l.profile.corner_factor},
                    {"blended", l.profile.blended}});
  }
  json accelerations = json::array();
  for (double a : cp.timing.max_acceleration) accelerations.push_back(rad2deg(a));
  json speeds = json::array();
  for (double v : cell.axis_speeds()) speeds.push_back(rad2deg(v));
  json estimated = json::array();
  for (const auto& r : cell.robots) {
    if (!r.acceleration_given) estimated.push_back(r.name);
  }
  json assumptions = json::array(
      {"axis speeds: the URDF maxima (the vendors' data sheets), axis_speeds_deg_s",
       "axis accelerations: the cell data, axis_accelerations_deg_s2; ESTIMATES (no vendor "
       "publishes them); robots without acceleration_deg in the cell use max_speed / 0.5 s",
       "all axes of a segment move in proportion (synchronised), each within its speed and "
       "acceleration; no jerk limit, no payload- or pose-dependent dynamics",
       "every leg starts and ends at rest (fine at each capture); waypoints inside a leg are "
       "passed through parabolic blends (RAPID zones, KRL C_PTP, TP CNT), checked for "
       "collisions; a leg whose blend collides stops at every waypoint",
       "each capture dwells capture_seconds / captures: the trigger's settle, then its wait "
       "after the pulse (a done_input wait is not modelled)",
       "lower_bound_seconds: the earlier speed-only model (every segment at full speed, instant "
       "acceleration); the robot cannot be faster"});
  return json{{"motion_seconds", c.motion_seconds},
              {"capture_seconds", c.capture_seconds},
              {"total_seconds", c.total_seconds},
              {"lower_bound_seconds", c.lower_bound_seconds},
              {"stop_at_waypoints_seconds", c.stop_seconds},
              {"captures", c.captures},
              {"model", motion::describe(cp.timing)},
              {"speed_fraction", cp.timing.speed_fraction},
              {"acceleration_fraction", cp.timing.acceleration_fraction},
              {"blend", cp.timing.blend},
              {"axis_speeds_deg_s", std::move(speeds)},
              {"axis_accelerations_deg_s2", std::move(accelerations)},
              {"accelerations_defaulted", std::move(estimated)},
              {"blended_waypoints", c.blended_waypoints},
              {"blend_collisions", cp.blend_collisions},
              {"tour_cost_model", cp.tour_cost_model},
              {"assumptions", std::move(assumptions)},
              {"legs", std::move(legs)}};
}

json cell_json(const Cell& cell, const CellPlan& cp, const std::vector<std::string>& files) {
  json legs = json::array();
  bool paths_capped = false;
  for (const auto& l : cp.legs) {
    paths_capped = paths_capped || l.path.time_capped;
    const bool from_start = cp.start && &l == &cp.legs.front();
    legs.push_back(
        {{"from", l.from_view ? json(*l.from_view) : json(from_start ? "start" : "home")},
         {"to", l.to_view ? json(*l.to_view) : json("home")},
         {"solved", l.path.solved()},
         {"status", motion::to_string(l.path.status)},
         {"valid", l.valid},
         {"straight_line", l.path.straight_line},
         {"iterations", l.path.iterations},
         {"time_capped", l.path.time_capped},
         {"waypoints", l.path.waypoints},
         {"problem", l.problem},
         {"planning_seconds", l.path.planning_seconds}});
  }
  json views = json::array();
  for (std::size_t k = 0; k < cp.ordered_views.size(); ++k) {
    views.push_back({{"viewpoint", cp.ordered_views[k]}, {"configuration", cp.configurations[k]}});
  }
  json selected = cover_json(cp.cover);
  selected["views"] = std::move(views);
  json tour = tour_stop_json(cp.tour);
  tour["seconds"] = cp.tour.tour.cost;
  tour["leg_seconds"] = cp.tour.tour.leg_costs;
  tour["nearest_neighbour_seconds"] = cp.nearest_neighbour.cost;
  tour["cost_model"] = cp.tour_cost_model;
  return json{
      {"name", cell.name},
      {"source", cell.source.string()},
      {"controller", io::to_string(cell.controller)},
      {"axes", cell.axis_names()},
      {"home", cell.home},
      {"start", cp.start ? json(*cp.start) : json(cell.home)},
      {"candidates", cp.candidates},
      {"reachable", cp.reachable},
      {"unreachable", cp.candidates - cp.reachable},
      {"coverage_all_candidates", cp.coverage_all},
      {"coverage_reachable", cp.coverage_reachable},
      {"selected", std::move(selected)},
      {"tour", std::move(tour)},
      {"paths",
       {{"legs", std::move(legs)}, {"failed", cp.failed_legs}, {"time_capped", paths_capped}}},
      {"cycle_time", cycle_time_json(cell, cp)},
      {"complete", cp.failed_legs == 0},
      {"programs", files},
      {"timings",
       {{"reachability", cp.reach_seconds},
        {"cover", cp.cover_seconds},
        {"tour", cp.tour_seconds},
        {"paths", cp.path_seconds}}}};
}

// Whether a safety cap stopped a search: then the plan depends on machine speed and load.
json reproducibility_json(const PartPlan& plan) {
  json capped = json::array();
  if (plan.selection) {
    if (plan.selection->cover.time_capped) capped.push_back("set cover");
    if (plan.selection->tour.time_capped()) capped.push_back("tour");
  }
  if (plan.cell_plan) {
    if (plan.cell_plan->cover.time_capped) capped.push_back("set cover");
    if (plan.cell_plan->tour.time_capped()) capped.push_back("tour");
    if (std::any_of(plan.cell_plan->legs.begin(), plan.cell_plan->legs.end(),
                    [](const CellLeg& l) { return l.path.time_capped; }))
      capped.push_back("paths");
  }
  const bool deterministic = capped.empty();
  return json{{"deterministic", deterministic},
              {"capped", std::move(capped)},
              {"note", deterministic ? "every search stopped on its iteration budgets or a "
                                       "proof: the same seed gives the same plan on any machine"
                                     : "a wall-clock safety cap stopped a search: this plan "
                                       "depends on machine speed and load"}};
}

// input.cad: how the CAD file was read.
json cad_json(const CadInput& c) {
  return json{{"format", c.format},
              {"file_unit", c.file_unit},
              {"solids", c.solids},
              {"shells", c.shells},
              {"open_shells", c.open_shells},
              {"loose_faces", c.loose_faces},
              {"sewn_faces", c.sewn_faces},
              {"dropped_faces", c.dropped_faces},
              {"chordal_m", c.chordal},
              {"angular_deg", rad2deg(c.angular)},
              {"read_seconds", c.read_seconds},
              {"tessellation_seconds", c.tessellation_seconds},
              {"warnings", c.warnings}};
}

// input.faces: per face its area, points and coverage by the selected views.
json faces_json(const std::vector<PartFace>& part_faces,
                const std::vector<FaceCoverage>& coverage) {
  json faces = json::array();
  for (const PartFace& f : part_faces) {
    json j = {{"id", f.id},
              {"surface", f.surface},
              {"area_m2", f.area},
              {"mesh_area_m2", f.mesh_area},
              {"triangles", f.triangles},
              {"points", f.points},
              {"target", f.target},
              {"solid", f.solid}};
    if (f.id < coverage.size() && f.target) {
      j["covered"] = coverage[f.id].covered;
      j["coverage"] = coverage[f.id].points ? json(coverage[f.id].coverage()) : json(nullptr);
    } else {
      j["covered"] = nullptr;
      j["coverage"] = nullptr;
    }
    faces.push_back(std::move(j));
  }
  return faces;
}

}  // namespace

std::vector<FaceCoverage> face_coverage(const Part& part, const PartPlan& plan) {
  const std::vector<std::uint32_t>& point_faces = part.point_faces();
  std::vector<FaceCoverage> out;
  if (part.faces().empty() || point_faces.empty()) return out;
  const std::vector<std::size_t>* views = nullptr;
  if (plan.cell_plan) {
    views = &plan.cell_plan->ordered_views;
  } else if (plan.selection) {
    views = &plan.selection->ordered;
  }
  if (views == nullptr) return out;
  out.resize(part.faces().size());
  for (std::size_t f = 0; f < out.size(); ++f) out[f].face = static_cast<std::uint32_t>(f);
  const VisibilityMatrix& a = plan.views.candidates.visibility;
  std::vector<char> covered(point_faces.size(), 0);
  for (const std::size_t j : *views)
    for (const std::uint32_t i : a.column(j))
      if (i < covered.size()) covered[i] = 1;
  for (std::size_t i = 0; i < point_faces.size(); ++i) {
    const std::uint32_t f = point_faces[i];
    if (f >= out.size()) continue;
    ++out[f].points;
    out[f].covered += covered[i];
  }
  return out;
}

std::string plan_document(const Part& part, const PartPlan& plan,
                          const std::vector<std::string>& program_files) {
  json doc;
  doc["format"] = "sightline-plan";
  doc["format_version"] = 1;
  doc["sightline_version"] = SIGHTLINE_VERSION;
  doc["input"] = {{"mesh", part.name()},
                  {"mesh_stats", mesh_stats_json(part.mesh_stats())},
                  {"points", part.points().size()},
                  {"sampling_seconds", part.sampling().seconds},
                  {"warnings", part.warnings()}};
  // How the part was prepared, so a reader (sightline view / render) can prepare it again.
  const PartSettings& ps = part.settings();
  doc["input"]["settings"] = {{"units", ps.units == InputUnits::kMetre ? "m" : "mm"},
                              {"fit_m", ps.fit_length},
                              {"orient", ps.orient},
                              {"sensor", ps.sensor},
                              {"delta_max_m", ps.delta_max},
                              {"theta_max_rad", ps.theta_max},
                              {"oversampling", ps.oversampling},
                              {"seed", ps.seed},
                              {"chordal_m", ps.chordal},
                              {"angular_rad", ps.angular},
                              {"faces", ps.faces}};
  if (!part.cad().format.empty()) doc["input"]["cad"] = cad_json(part.cad());
  if (!part.faces().empty())
    doc["input"]["faces"] = faces_json(part.faces(), face_coverage(part, plan));
  doc["sensor"] = {{"name", part.scanner().name}, {"delta_min_m", part.scanner().delta_min}};
  doc.update(views_json(plan));
  if (plan.cell && plan.cell_plan) {
    doc["cell"] = cell_json(*plan.cell, *plan.cell_plan, program_files);
  } else if (plan.selection) {
    const json s = selection_json(*plan.selection, plan.views.candidates);
    doc["selected"] = s["selected"];
    doc["tour"] = s["tour"];
    doc["timings"]["selection"] = plan.selection->seconds;
  }
  if (plan.gaps) {  // plan --measured: the selection covers the unmeasured points only
    const GapAccount& g = *plan.gaps;
    doc["measured"] = {{"check", g.source},
                       {"points", g.points},
                       {"measured_points", g.measured},
                       {"measured_coverage", double(g.measured) / double(g.points)},
                       {"target", plan.settings.coverage},
                       {"target_of_unmeasured", g.target_remaining},
                       {"coverage_total", g.coverage_total},
                       {"tour_from_last_pose", g.tour_from_last_pose},
                       {"tour_start", g.tour_start}};
  }
  doc["reproducible"] = reproducibility_json(plan);
  // Whether the plan is what was asked for and can run as written (docs/plan-format.md).
  const std::string incomplete = plan.incomplete_reason();
  doc["status"] = {{"coverage_target", plan.settings.coverage},
                   {"target_met", plan.target_met()},
                   {"complete", incomplete.empty()},
                   {"problem", incomplete}};
  return doc.dump(1) + "\n";
}

std::string mesh_statistics_document(const MeshStatistics& stats) {
  return mesh_stats_json(stats).dump();
}

std::string cad_input_document(const CadInput& cad) {
  return cad_json(cad).dump();
}

std::string part_faces_document(const Part& part) {
  return faces_json(part.faces(), {}).dump();
}

namespace {

// The program files an earlier plan document at `plan_json` lists (none when there is no such
// file, or it is not a sightline plan).
std::vector<std::string> listed_programs(const std::filesystem::path& plan_json) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(plan_json, ec)) return {};
  std::ifstream in(plan_json);
  const json old = json::parse(in, nullptr, /*allow_exceptions=*/false);
  std::vector<std::string> files;
  if (!old.is_object() || old.value("format", "") != "sightline-plan") return files;
  const auto cell = old.find("cell");
  if (cell == old.end() || !cell->is_object()) return files;
  const auto programs = cell->find("programs");
  if (programs == cell->end() || !programs->is_array()) return files;
  for (const json& f : *programs)
    if (f.is_string()) files.push_back(f.get<std::string>());
  return files;
}

}  // namespace

std::string part_mesh_document(const PartMesh& mesh) {
  json doc = mesh_stats_json(mesh.loaded.stats);
  if (!mesh.cad.format.empty()) doc["cad"] = cad_json(mesh.cad);
  if (!mesh.faces.empty()) {
    doc["faces"] = faces_json(mesh.faces, {});
    for (json& f : doc["faces"]) {  // not sampled, not planned
      f.erase("points");
      f.erase("target");
      f.erase("covered");
      f.erase("coverage");
    }
  }
  return doc.dump();
}

std::vector<std::string> write_plan(const std::filesystem::path& plan_json, const Part& part,
                                    const PartPlan& plan) {
  namespace fs = std::filesystem;
  io::check_output_path(plan_json);
  const std::vector<std::string> earlier = listed_programs(plan_json);
  const fs::path dir = plan_json.has_parent_path() ? plan_json.parent_path() : fs::path(".");
  std::vector<std::string> files;
  if (plan.cell && plan.cell_plan && plan.cell_plan->failed_legs == 0) {
    // The cell's controller family (RAPID, KRL or TP) with its capture trigger; ROS exports.
    const Cell& cell = *plan.cell;
    const std::string stem = plan_json.stem().string();
    for (const auto& f :
         io::write_robot_programs(dir, stem, cell.controller, plan.programs, cell.trigger))
      files.push_back(f.string());
    const fs::path csv = dir / (stem + "_trajectory.csv");
    io::write_trajectory_csv(csv, plan.programs);
    files.push_back(csv.string());
    for (const auto& f : io::write_ros_exports(
             dir, stem, view_pose_lists(cell, plan.cell_plan->configurations), plan.programs))
      files.push_back(f.string());
  }
  io::write_text_atomically(plan_json, plan_document(part, plan, files));
  // Only after the new plan is in place: programs of the earlier plan that this one did not
  // rewrite would disagree with it. Names are taken beside plan.json (the folder they were
  // written to), whatever folder the earlier run was started from.
  std::vector<fs::path> written;
  for (const std::string& f : files) written.push_back(fs::path(f).filename());
  for (const std::string& f : earlier) {
    const fs::path name = fs::path(f).filename();
    if (name.empty() || name == plan_json.filename() ||
        std::find(written.begin(), written.end(), name) != written.end())
      continue;
    std::error_code ec;
    if (fs::is_regular_file(dir / name, ec)) fs::remove(dir / name, ec);
  }
  return files;
}

}  // namespace sightline
