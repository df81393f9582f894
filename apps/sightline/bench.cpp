// `sightline bench`: every model x method x run in one process (SPEC 10, the paper's Table II).
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "report.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "sightline/sampling/surface_points.hpp"

namespace sightline::cli {

using json = nlohmann::json;
namespace fs = std::filesystem;

int run_bench(const CommonOptions& common, const BenchCommandOptions& bench) {
  if (!fs::is_directory(bench.models_dir)) {
    throw Error(with_file(bench.models_dir, "models folder does not exist"));
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(bench.models_dir)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".off") continue;
    if (!bench.only_models.empty() &&
        std::find(bench.only_models.begin(), bench.only_models.end(),
                  e.path().filename().string()) == bench.only_models.end() &&
        std::find(bench.only_models.begin(), bench.only_models.end(), e.path().stem().string()) ==
            bench.only_models.end()) {
      continue;
    }
    files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const std::string& name : bench.only_models) {  // a typo in --only is an error, not a skip
    const bool found = std::any_of(files.begin(), files.end(), [&](const auto& f) {
      return f.filename().string() == name || f.stem().string() == name;
    });
    if (!found) throw Error(with_file(bench.models_dir, "no mesh named '" + name + "' (--only)"));
  }
  if (files.empty())
    throw Error(with_file(bench.models_dir, "no meshes (.obj/.ply/.stl/.off) found"));
  for (const auto& m : bench.methods) (void)parse_view_method(m);
  fs::create_directories(bench.out_dir);

  const ScannerModel scanner = scanner_by_name_or_file(common.sensor);
  MeasurementSpec spec;
  spec.delta_max = parse_length(common.delta);
  spec.theta_max = parse_angle(common.theta_max);
  if (auto why = spec.validate(); !why.empty()) throw Error(why);

  BenchTable table;
  std::vector<std::string> models;
  json runs_json = json::array();
  for (const fs::path& file : files) {
    MeshLoadOptions mo;
    mo.fit_length = parse_length(bench.fit);
    const MeshLoadResult loaded = load_mesh(file, mo);
    const std::string model = file.stem().string();
    models.push_back(model);
    const auto caster = make_embree_caster(loaded.mesh);
    for (int run = 1; run <= bench.runs; ++run) {
      SamplingOptions so;
      so.delta_max = spec.delta_max;
      so.seed = std::uint64_t(run);
      so.threads = common.threads;
      const SamplingResult sampled = sample_surface(loaded.mesh, so);
      const SimulationScene scene(sampled.points, *caster);
      for (const std::string& method : bench.methods) {
        PlanCommandOptions po = bench.plan;
        po.method = method;
        ViewPlannerOptions o = planner_options(common, po, spec);
        o.seed = std::uint64_t(run);
        const ViewPlan plan = plan_views(loaded.mesh, scene, scanner, o);
        BenchCell& cell = table[method][model];
        cell.c2.push_back(plan.evaluation.c2);
        cell.c4.push_back(plan.evaluation.c4);
        cell.c6.push_back(plan.evaluation.c6);
        cell.auc.push_back(plan.evaluation.auc);
        cell.seconds.push_back(plan.timings.total);
        cell.views.push_back(double(plan.candidates.views.size()));
        cell.curves.push_back(plan.evaluation.curve);
        json r = {{"model", model},
                  {"method", method},
                  {"run", run},
                  {"points", sampled.points.size()},
                  {"viewpoints_simulated", plan.candidates.views.size()},
                  {"rays_cast", plan.rays_cast},
                  {"evaluation", evaluation_json(plan.evaluation)},
                  {"timings",
                   {{"candidates", plan.timings.candidates},
                    {"simulation", plan.timings.simulation},
                    {"refinement", plan.timings.refinement},
                    {"evaluation", plan.timings.evaluation},
                    {"total", plan.timings.total}}}};
        runs_json.push_back(r);
        if (!common.quiet) {
          std::fprintf(stderr,
                       "[sightline] %-26s %-16s run %2d: %5zu views C2 %.3f C4 %.3f C6 %.3f AUC "
                       "%.3f T %.3f s\n",
                       model.c_str(), method.c_str(), run, plan.candidates.views.size(),
                       plan.evaluation.c2, plan.evaluation.c4, plan.evaluation.c6,
                       plan.evaluation.auc, plan.timings.total);
        }
      }
    }
  }
  json doc = {{"format", "sightline-bench"},
              {"sensor", scanner.name},
              {"delta_max_m", spec.delta_max},
              {"theta_max_deg", rad2deg(spec.theta_max)},
              {"fit", bench.fit},
              {"runs_per_cell", bench.runs},
              {"threads", common.threads},
              {"runs", runs_json}};
  const std::string md = bench_markdown(table, bench.methods, models, bench.runs);
  io::write_text_atomically(fs::path(bench.out_dir) / "bench.json", doc.dump(1) + "\n");
  io::write_text_atomically(fs::path(bench.out_dir) / "table2.md", md);
  write_curves_png((fs::path(bench.out_dir) / "coverage_curves.png").string(), table,
                   bench.methods);
  if (common.json) {
    std::puts(doc.dump(2).c_str());
  } else {
    std::fputs(md.c_str(), stdout);
  }
  return 0;
}

}  // namespace sightline::cli
