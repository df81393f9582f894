#include "report.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <numeric>

#include "sightline/core/units.hpp"

namespace sightline::cli {

using json = nlohmann::json;

namespace {
json pose_json(const Pose& p) {
  const Quat& q = p.orientation;
  return json{{"position", {p.position.x(), p.position.y(), p.position.z()}},
              {"orientation", {q.x(), q.y(), q.z(), q.w()}}};
}
double mean(const std::vector<double>& v) {
  return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
}
}  // namespace

json cover_json(const SetCoverResult& c) {
  return json{{"count", c.views.size()},
              {"coverage", c.coverage},
              {"stop", to_string(c.stop)},
              {"optimal", c.optimal()},
              {"lower_bound", c.lower_bound},
              {"bound", to_string(c.bound)},
              {"bound_nodes", c.bound_nodes},
              {"bound_exhausted", c.bound_exhausted},
              {"greedy_count", c.greedy_views},
              {"vns_ran", c.vns_ran},
              {"iterations", c.iterations},
              {"total_iterations", c.total_iterations},
              {"polish_swaps", c.polish_swaps},
              {"time_capped", c.time_capped},
              {"search_seconds", c.seconds}};
}

json tour_stop_json(const TourResult& t) {
  return json{{"stop", to_string(t.stop)},
              {"iterations", t.iterations},
              {"time_capped", t.time_capped()},
              {"search_seconds", t.seconds}};
}

json evaluation_json(const CoverageEvaluation& e) {
  return json{
      {"coverage_curve", e.curve}, {"c2", e.c2}, {"c4", e.c4}, {"c6", e.c6}, {"auc", e.auc}};
}

json plan_to_json(const PlanReportInputs& in, const ViewPlan& plan) {
  const ViewPlannerOptions& o = in.options;
  json doc;
  doc["format"] = "sightline-plan";
  doc["format_version"] = 1;
  doc["sightline_version"] = SIGHTLINE_VERSION;
  doc["input"] = {{"mesh", in.mesh_path},
                  {"mesh_stats", mesh_stats_json(in.mesh_stats)},
                  {"points", in.points},
                  {"sampling_seconds", in.sampling_seconds}};
  doc["sensor"] = {{"name", in.scanner.name}, {"delta_min_m", in.scanner.delta_min}};
  doc["parameters"] = {{"method", to_string(o.method)},
                       {"delta_max_m", o.spec.delta_max},
                       {"theta_max_deg", rad2deg(o.spec.theta_max)},
                       {"seed", o.seed},
                       {"threads", o.threads},
                       {"kappa", o.sparse.sparse.kappa},
                       {"min_cov", o.sparse.min_cov},
                       {"delta_d_m", plan.sparse_stats.delta_d},
                       {"delta_beta_deg", rad2deg(plan.sparse_stats.delta_beta)},
                       {"refine_steps", o.method == ViewMethod::kSparse ? o.refinement.steps : 0},
                       {"climb_rounds", o.refinement.climb_rounds},
                       {"climb_shrinks", o.refinement.climb_shrinks},
                       {"refine_starts", o.refinement.starts},
                       {"race_rounds", o.refinement.race_rounds},
                       {"evaluation_views", o.evaluation_views}};
  json vps = json::array();
  const VisibilityMatrix& a = plan.candidates.visibility;
  for (std::size_t j = 0; j < plan.candidates.views.size(); ++j) {
    json v = pose_json(plan.candidates.views[j]);
    v["index"] = j;
    v["visible"] = a.column(j).size();
    vps.push_back(std::move(v));
  }
  doc["viewpoints"] = std::move(vps);
  doc["greedy"] = {{"sequence", plan.greedy.views},
                   {"gains", plan.greedy.gains},
                   {"coverage", plan.greedy.curve}};
  doc["evaluation"] = evaluation_json(plan.evaluation);
  json stats = {{"viewpoints_simulated", plan.candidates.views.size()},
                {"rays_cast", plan.rays_cast},
                {"union_coverage", a.total_coverage()}};
  if (o.method == ViewMethod::kSparse) {
    const auto& s = plan.sparse_stats;
    stats["sparse"] = {{"sparse_points", s.sparse_points},
                       {"axes_sampled", s.axes_sampled},
                       {"axes_kept", s.axes_kept},
                       {"position_bins", s.position_bins},
                       {"centroids", s.centroids},
                       {"binned_nnz", s.binned_nnz},
                       {"extrapolated_nnz", s.extrapolated_nnz}};
    const auto& it = plan.sampling_stats;
    stats["selection"] = {
        {"iterations", it.iterations},
        {"views_simulated", it.views_simulated},
        {"stop",
         it.stop == SamplingStopReason::kNothingPicked ? "nothing picked" : "iteration limit"}};
    const auto& r = plan.refinement_stats;
    stats["refinement"] = {{"steps", r.steps},
                           {"views_simulated", r.views_simulated},
                           {"views_bounded", r.views_bounded},
                           {"improved", r.improved}};
  } else {
    stats["baseline"] = {{"requested_views", plan.baseline_requested},
                         {"decimated_faces", plan.decimated_faces}};
  }
  doc["statistics"] = std::move(stats);
  doc["timings"] = {{"candidates", plan.timings.candidates},
                    {"simulation", plan.timings.simulation},
                    {"refinement", plan.timings.refinement},
                    {"evaluation", plan.timings.evaluation},
                    {"total", plan.timings.total}};
  return doc;
}

json selection_to_json(const ViewSelection& s, const ViewCandidates& candidates) {
  json views = json::array();
  for (std::size_t k = 0; k < s.ordered.size(); ++k) {
    const std::size_t j = s.ordered[k];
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

std::string bench_markdown(const BenchTable& table, const std::vector<std::string>& methods,
                           const std::vector<std::string>& models, int runs) {
  std::string md = "| method | metric |";
  for (const auto& m : models) md += " " + m + " |";
  md += " mean |\n|---|---|";
  for (std::size_t i = 0; i <= models.size(); ++i) md += "---|";
  md += "\n";
  struct Metric {
    const char* name;
    std::vector<double> BenchCell::*field;
    const char* fmt;
  };
  const Metric metrics[] = {
      {"C2", &BenchCell::c2, "{:.3f}"},         {"C4", &BenchCell::c4, "{:.3f}"},
      {"C6", &BenchCell::c6, "{:.3f}"},         {"AUC", &BenchCell::auc, "{:.3f}"},
      {"T (s)", &BenchCell::seconds, "{:.3f}"}, {"views", &BenchCell::views, "{:.0f}"}};
  for (const auto& method : methods) {
    if (!table.count(method)) continue;
    for (const auto& metric : metrics) {
      md += "| " + method + " | " + metric.name + " |";
      double total = 0;
      int n = 0;
      for (const auto& model : models) {
        auto it = table.at(method).find(model);
        if (it == table.at(method).end()) {
          md += " - |";
          continue;
        }
        const double v = mean(it->second.*(metric.field));
        md += " " + fmt::format(fmt::runtime(metric.fmt), v) + " |";
        total += v;
        ++n;
      }
      md +=
          " " + (n ? fmt::format(fmt::runtime(metric.fmt), total / n) : std::string("-")) + " |\n";
    }
  }
  md += fmt::format(
      "\nMeans over {} run(s) (seeds 1..{}). T: seconds, everything but surface "
      "sampling. views: viewpoints simulated.\n",
      runs, runs);
  return md;
}

}  // namespace sightline::cli
