// `sightline bench`: every model x method x run in one process (SPEC 10, the paper's Table II).
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>

#include "commands.hpp"
#include "report.hpp"
#include "sightline/cad/cad.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/pipeline/plan.hpp"

namespace sightline::cli {

using json = nlohmann::json;
namespace fs = std::filesystem;

int run_bench(const CommonOptions& common, const BenchCommandOptions& bench,
              const CancelToken* cancel) {
  if (!fs::is_directory(bench.models_dir)) {
    throw Error(with_file(bench.models_dir, "models folder does not exist"));
  }
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(bench.models_dir)) {
    const std::string ext = e.path().extension().string();
    if (ext != ".obj" && ext != ".ply" && ext != ".stl" && ext != ".off" &&
        !cad::is_cad_file(e.path()))
      continue;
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
    throw Error(
        with_file(bench.models_dir,
                  "no meshes (.obj/.ply/.stl/.off) or CAD parts (.step/.stp/.iges/.igs) found"));
  for (const auto& m : bench.methods) (void)parse_view_method(m);
  std::error_code ec;
  if (fs::exists(bench.out_dir, ec) && !fs::is_directory(bench.out_dir, ec))
    throw Error(with_file(bench.out_dir, "-o names a file, not a folder"));

  // Every model x method x run through the library's pipeline: the part prepared per run seed
  // (surface sampling is outside T), then plan_part with the evaluation only (coverage 0).
  PartSettings part_settings = part_settings_of(common);
  const ScannerModel scanner = scanner_by_name_or_file(part_settings.sensor);
  std::vector<PlanSettings> method_settings;
  for (const std::string& method : bench.methods) {
    PlanCommandOptions po = bench.plan;
    po.method = method;
    po.coverage = 0;
    po.cell.clear();
    method_settings.push_back(plan_settings(common, po));
  }
  // No per-run progress (each run prints its own line); each distinct warning once, not per run.
  RunControl control = run_control(/*quiet=*/true, cancel);
  auto warned = std::make_shared<std::set<std::string>>();
  control.warning = [warned](const std::string& m) {
    if (warned->insert(m).second) print_warning(m);
  };

  // Every model is read before any work, so a bad one fails the bench up front and leaves no
  // output folder behind.
  std::vector<MeshLoadResult> meshes;
  for (const fs::path& file : files) {
    PartSettings read = part_settings;  // a mesh, or a CAD part tessellated (docs/cad.md)
    read.fit_length = flag_value("--fit", bench.fit, parse_length_mm);
    read.units = InputUnits::kMillimetre;
    read.orient = false;
    read.faces.clear();
    meshes.push_back(read_part_mesh(file, read).loaded);
  }

  BenchTable table;
  std::vector<std::string> models;
  json runs_json = json::array();
  for (std::size_t fi = 0; fi < files.size(); ++fi) {
    const fs::path& file = files[fi];
    const MeshLoadResult& loaded = meshes[fi];
    const std::string model = file.stem().string();
    models.push_back(model);
    for (int run = 1; run <= bench.runs; ++run) {
      PartSettings ps = part_settings;  // the mesh is in metres and fitted already
      ps.units = InputUnits::kMetre;
      ps.fit_length = 0;
      ps.seed = std::uint64_t(run);
      const Part part = Part::from_mesh(loaded.mesh, ps, file.string(), control);
      for (std::size_t mi = 0; mi < bench.methods.size(); ++mi) {
        const std::string& method = bench.methods[mi];
        PlanSettings settings = method_settings[mi];
        settings.seed = std::uint64_t(run);
        const PartPlan planned = plan_part(part, settings, control);
        const ViewPlan& plan = planned.views;
        BenchCell& cell = table[method][model];
        cell.c2.push_back(plan.evaluation.c2);
        cell.c4.push_back(plan.evaluation.c4);
        cell.c6.push_back(plan.evaluation.c6);
        cell.auc.push_back(plan.evaluation.auc);
        cell.seconds.push_back(plan.timings.total);
        cell.views.push_back(double(plan.candidates.views.size()));
        cell.curves.push_back(plan.evaluation.curve);
        const json document = json::parse(plan_document(part, planned));
        json r = {{"model", model},
                  {"method", method},
                  {"run", run},
                  {"points", part.points().size()},
                  {"viewpoints_simulated", plan.candidates.views.size()},
                  {"poses_simulated", plan.poses_simulated},
                  {"rays_cast", plan.rays_cast},
                  {"evaluation", document["evaluation"]},
                  {"timings", document["timings"]}};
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
              {"delta_max_m", part_settings.delta_max},
              {"theta_max_deg", rad2deg(part_settings.theta_max)},
              {"fit", bench.fit},
              {"runs_per_cell", bench.runs},
              {"threads", common.threads},
              {"runs", runs_json}};
  const std::string md = bench_markdown(table, bench.methods, models, bench.runs);
  fs::create_directories(bench.out_dir);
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
