#include "sightline/planner/view_planner.hpp"
#include "sightline/core/timer.hpp"

#include <chrono>
#include <cstdio>
#include <string>

#include "sightline/core/error.hpp"

namespace sightline {

const char* to_string(ViewMethod method) {
  switch (method) {
    case ViewMethod::kSparse:
      return "sparse";
    case ViewMethod::kOffsetDof:
      return "offset-dof";
    case ViewMethod::kPotentialField:
      return "potential-field";
  }
  return "?";
}

ViewMethod parse_view_method(const std::string& name) {
  if (name == "sparse") return ViewMethod::kSparse;
  if (name == "offset-dof") return ViewMethod::kOffsetDof;
  if (name == "potential-field") return ViewMethod::kPotentialField;
  throw Error("unknown method '" + name + "' (use sparse, offset-dof or potential-field)");
}

namespace {
std::string fmt_mm(double metres) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g mm", metres * 1e3);
  return buf;
}
}  // namespace

bool view_method_available(ViewMethod method) {
#ifdef SIGHTLINE_HAVE_BASELINES
  return true;
#else
  return method == ViewMethod::kSparse;
#endif
}

std::string ViewPlannerOptions::validate() const {
  if (auto why = spec.validate(); !why.empty()) return why;
  if (auto why = sparse.validate(); !why.empty()) return why;
  if (auto why = refinement.validate(); !why.empty()) return why;
  if (auto why = baseline.validate(); !why.empty()) return why;
  if (evaluation_views < 1) return "evaluation_views must be >= 1";
  return {};
}

ViewPlan plan_views(const TriangleMesh& mesh, const SimulationScene& scene,
                    const ScannerModel& scanner, const ViewPlannerOptions& options) {
  if (auto why = options.validate(); !why.empty()) throw Error("planner: " + why);
  if (!view_method_available(options.method)) {
    throw Error(std::string("method ") + to_string(options.method) +
                " is not available: this build has no VTK baselines");
  }
  if (scene.points().size() == 0) throw Error("no plan: the part has no surface points");
  if (const double extent = mesh.bounds().size().maxCoeff(); extent < options.spec.delta_max) {
    throw Error("no plan: the part's largest extent (" + fmt_mm(extent) + ") is below delta_max (" +
                fmt_mm(options.spec.delta_max) +
                "): there is no surface to measure at that spacing (check the mesh units, or "
                "use a finer delta_max)");
  }
  const auto t0 = std::chrono::steady_clock::now();
  ViewPlan plan;
  SimulationOptions sim_options;
  sim_options.spec = options.spec;
  sim_options.threads = options.threads;
  sim_options.cancel = options.cancel;

  if (options.method == ViewMethod::kSparse) {
    SparseSamplingOptions so = options.sparse;
    so.sparse.seed = options.seed;
    so.threads = options.threads;
    so.cancel = options.cancel;
    SparseSamplingResult r = sparse_iterative_sampling(scene, scanner, options.spec, so);
    plan.candidates = std::move(r.candidates);
    plan.sparse_stats = r.sparse;
    plan.sampling_stats = r.stats;
    plan.rays_cast = r.stats.rays_cast;
    plan.timings.candidates = r.stats.sparse_seconds + r.stats.selection_seconds;
    plan.timings.simulation = r.stats.simulation_seconds;
    if (options.refinement.steps > 0 && plan.candidates.views.size() > 0) {
      RefinementOptions ro = options.refinement;
      ro.threads = options.threads;
      ro.seed = options.seed;
      ro.cancel = options.cancel;
      plan.refinement_stats = refine_greedy(scene, scanner, options.spec, plan.candidates, ro);
      plan.rays_cast += plan.refinement_stats.rays_cast;
      plan.timings.refinement = plan.refinement_stats.seconds;
    }
    plan.poses_simulated =
        plan.sampling_stats.views_simulated + plan.refinement_stats.views_simulated;
  } else {
#ifdef SIGHTLINE_HAVE_BASELINES
    BaselineOptions bo = options.baseline;
    bo.seed = options.seed;
    bo.threads = options.threads;
    BaselineViews bv = options.method == ViewMethod::kOffsetDof
                           ? offset_dof_views(mesh, scanner, options.spec, bo)
                           : potential_field_views(mesh, scene.points(), scanner, options.spec, bo);
    plan.baseline_requested = bv.requested;
    plan.decimated_faces = bv.decimated_faces;
    plan.timings.candidates = bv.decimation_seconds + bv.sampling_seconds;
    const auto ts = std::chrono::steady_clock::now();
    SimulationResult sim = simulate_views(scene, scanner, bv.views, sim_options);
    plan.timings.simulation = seconds_since(ts);
    plan.rays_cast = sim.rays_cast;
    plan.poses_simulated = bv.views.size();
    plan.candidates.views = std::move(bv.views);
    plan.candidates.visibility = std::move(sim.visibility);
#endif
  }
  if (plan.candidates.views.empty() || plan.candidates.visibility.nnz() == 0) {
    throw Error(
        "no plan: no viewpoint the scanner can take sees any surface point within the spec "
        "(delta_max, theta_max, depth of field); the part may be enclosed, or too small or too "
        "fine for this sensor");
  }
  const auto te = std::chrono::steady_clock::now();
  plan.greedy = greedy_set_cover(plan.candidates.visibility, std::size_t(options.evaluation_views));
  plan.evaluation = evaluate_greedy(plan.candidates.visibility, options.evaluation_views);
  plan.timings.evaluation = seconds_since(te);
  plan.timings.total = seconds_since(t0);
  return plan;
}

}  // namespace sightline
