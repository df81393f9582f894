// JSON, Markdown and PNG output of plans and benchmarks (schema: docs/plan-format.md).
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sightline/mesh/mesh_io.hpp"
#include "sightline/planner/view_planner.hpp"
#include "sightline/planner/view_selection.hpp"

namespace sightline::cli {

nlohmann::json mesh_stats_json(const MeshStatistics& s);

struct CommonOptions;
struct PlanCommandOptions;
/// The planner options a plan command stands for (shared by `plan` and `bench`).
ViewPlannerOptions planner_options(const CommonOptions& common, const PlanCommandOptions& p,
                                   const MeasurementSpec& spec);

struct PlanReportInputs {
  std::string mesh_path;
  MeshStatistics mesh_stats;
  ScannerModel scanner;
  ViewPlannerOptions options;
  std::size_t points = 0;
  double sampling_seconds = 0;
};

nlohmann::json plan_to_json(const PlanReportInputs& in, const ViewPlan& plan);
nlohmann::json selection_to_json(const ViewSelection& s, const ViewCandidates& candidates);
nlohmann::json evaluation_json(const CoverageEvaluation& e);
/// The set cover's result: count, coverage, stop, proved lower bound and its source, caps.
nlohmann::json cover_json(const SetCoverResult& c);
/// Why the tour search stopped (and whether the safety cap did it).
nlohmann::json tour_stop_json(const TourResult& t);

/// One benchmark cell: a model x method, averaged over runs.
struct BenchCell {
  std::vector<double> c2, c4, c6, auc, seconds, views;
  std::vector<std::vector<double>> curves;
};
using BenchTable = std::map<std::string, std::map<std::string, BenchCell>>;  // method -> model

/// Markdown laid out like the paper's Table II: rows C2, C4, C6, AUC, T per method, a column per
/// model, then the mean; values are means over runs.
std::string bench_markdown(const BenchTable& table, const std::vector<std::string>& methods,
                           const std::vector<std::string>& models, int runs);

/// PNG plot of the mean coverage curves per method (the paper's Fig. 10 b), written atomically.
void write_curves_png(const std::string& path, const BenchTable& table,
                      const std::vector<std::string>& methods);

}  // namespace sightline::cli
