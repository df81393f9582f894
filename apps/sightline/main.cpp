// sightline: the command line. Parsing only (CLI11 lives in this one translation unit); the work
// is in commands.cpp and the library.
#include <CLI/CLI.hpp>

#include <malloc.h>

#include <charconv>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "commands.hpp"

using namespace sightline::cli;

namespace {

// Ctrl-C (or SIGTERM) cancels the running command cooperatively: the library stops within about
// a second and nothing is written; a second signal ends the process at once.
sightline::CancelToken g_cancel;
extern "C" void on_interrupt(int sig) {
  g_cancel.cancel();
  std::signal(sig, SIG_DFL);
}

// Seeds and counts are unsigned 64-bit integers, written as digits: no sign, no wrap-around (CLI11
// reads "-1" into a size_t as 2^64-1), no clamping.
const CLI::Validator kUnsigned(
    [](std::string& text) -> std::string {
      std::uint64_t v = 0;
      const char* end = text.data() + text.size();
      const auto [ptr, ec] = std::from_chars(text.data(), end, v);
      if (text.empty() || ec != std::errc() || ptr != end || text[0] == '+' || text[0] == '-')
        return "must be an integer from 0 to 18446744073709551615, got '" + text + "'";
      return {};
    },
    "UINT64");
const CLI::Validator& kSeed = kUnsigned;

// Numbers with a lower bound; messages say the bound (CLI11's own print the largest double).
CLI::Validator at_least(double low, bool strict) {
  return CLI::Validator(
      [low, strict](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        const bool ok = end && *end == '\0' && !text.empty() && std::isfinite(v) &&
                        (strict ? v > low : v >= low);
        if (ok) return {};
        return std::string("must be a number ") + (strict ? "> " : ">= ") +
               (low == 0 ? "0" : std::to_string(low)) + ", got '" + text + "'";
      },
      strict ? "POSITIVE" : "NONNEGATIVE");
}
const CLI::Validator kNonNegative = at_least(0, false);
const CLI::Validator kPositive = at_least(0, true);

void add_common(CLI::App* cmd, CommonOptions& c, bool mesh_options, bool scanner_options) {
  cmd->add_flag("--json", c.json, "Print a machine-readable summary on stdout");
  cmd->add_flag("-q,--quiet", c.quiet, "No progress on stderr");
  cmd->add_option("--threads", c.threads,
                  "Worker threads (0 = all cores); results do not depend on it")
      ->check(kNonNegative);
  cmd->add_option("--seed", c.seed, "Seed of every randomized step (an integer, 0 to 2^64-1)")
      ->check(kSeed);
  if (mesh_options) {
    cmd->add_option("--units", c.units, "Units of the mesh file's coordinates")
        ->check(CLI::IsMember({"mm", "m"}));
    cmd->add_option("--fit", c.fit,
                    "Scale so the longest bounding-box side is LENGTH, centred at the origin "
                    "(e.g. 200mm)");
    cmd->add_flag("--orient", c.orient, "Repair inconsistent triangle winding");
    cmd->add_option("--chordal", c.chordal,
                    "CAD (STEP/IGES) tessellation: largest facet-to-surface distance (default: "
                    "delta / 10)");
    cmd->add_option("--angular", c.angular,
                    "CAD tessellation: largest angle between neighbouring facets (default 10deg)");
    cmd->add_option("--faces", c.faces,
                    "Plan for these faces only (ids as inspect lists them, e.g. 3,7); the other "
                    "faces still occlude")
        ->delimiter(',');
  }
  if (scanner_options) {
    cmd->add_option("--sensor", c.sensor, "Scanner: gocator3520 or a YAML file (docs/sensors.md)");
    cmd->add_option("--delta", c.delta, "delta_max, the largest allowed point spacing (e.g. 1mm)");
    cmd->add_option("--theta-max", c.theta_max, "Largest incidence angle (e.g. 70deg)");
  }
}

}  // namespace

int main(int argc, char** argv) {
  // glibc raises its mmap threshold each time a large block is freed, after which large buffers
  // come from the heap and stay resident when freed: the sampler's and the planner's batch
  // buffers then added about 40 MB to the 800 mm dragon's peak (docs/performance.md). A fixed
  // threshold of 16 MiB keeps the largest buffers mapped (returned on free) while the per-call
  // work buffers, up to a few MiB, stay in the heap and are reused without fresh page faults
  // (glibc's 128 KiB default made the refinement 0.3 to 0.5 s slower at 800 mm).
  mallopt(M_MMAP_THRESHOLD, 16 * 1024 * 1024);
  CLI::App app{
      "Sightline: view planning for robot-held 3-D scanners (sparse sampling-based view planning)"};
  app.set_version_flag("--version", std::string("sightline ") + SIGHTLINE_VERSION);
  app.require_subcommand(1);
  // CLI11's errors on one line, like the library's.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return std::string("sightline: error: ") + e.what() + " (sightline --help for usage)\n";
  });
  CommonOptions common;

  std::string mesh, output, views;
  auto* inspect = app.add_subcommand(
      "inspect", "Load a mesh or CAD part and report its statistics (and faces)");
  inspect
      ->add_option("mesh", mesh,
                   "Mesh file (PLY, OBJ, STL, OFF), CAD file (STEP, IGES), or a plan.json of a "
                   "CAD part (per-face area, points and coverage)")
      ->required();
  add_common(inspect, common, true, false);

  auto* sample = app.add_subcommand("sample", "Uniform surface points (Poisson disk at delta_max)");
  sample->add_option("mesh", mesh, "Mesh file")->required();
  sample->add_option("-o,--output", output, "Output PLY point cloud with normals")->required();
  add_common(sample, common, true, true);

  auto* simulate = app.add_subcommand("simulate", "Simulate scanner poses against the surface");
  simulate->add_option("mesh", mesh, "Mesh file")->required();
  simulate->add_option("--views", views, "Views JSON (docs/plan-format.md)")->required();
  add_common(simulate, common, true, true);

  PlanCommandOptions plan;
  auto* plan_cmd = app.add_subcommand("plan", "Plan viewpoints for a part");
  plan_cmd->add_option("mesh", mesh, "Mesh file")->required();
  plan_cmd->add_option("-o,--output", plan.output, "Plan file (JSON, docs/plan-format.md)");
  plan_cmd->add_option("--method", plan.method, "Viewpoint generator")
      ->check(CLI::IsMember({"sparse", "offset-dof", "potential-field"}));
  plan_cmd
      ->add_option("--kappa", plan.kappa,
                   "Fraction of points in the sparse subset (default 0.25; 0.2 with --cell)")
      ->check(CLI::Range(1e-6, 1.0));
  plan_cmd
      ->add_option("--min-cov", plan.min_cov,
                   "Covers each sparse point needs, Algorithm 5 (default 15; 35 with --cell)")
      ->check(CLI::Range(1.0, 1e6));
  plan_cmd->add_option("--delta-d", plan.delta_d, "Spatial bin size (default: eq. 3)");
  plan_cmd->add_option("--delta-beta", plan.delta_beta,
                       "Orientation bin size (default: min FOV / 4)");
  plan_cmd
      ->add_option("--refine", plan.refine_steps,
                   "Greedy views refined by pose perturbation (0 = off, the paper's method)")
      ->check(kNonNegative);
  plan_cmd
      ->add_option("--climb", plan.climb_rounds,
                   "Safety bound on hill-climbing rounds per climb (a climb ends when three "
                   "rounds in a row at halving scales find nothing better)")
      ->check(kNonNegative);
  plan_cmd->add_option("--depth-shift", plan.depth_shift,
                       "Refinement shifts along the optical axis (e.g. 30mm; 0 = none)");
  plan_cmd
      ->add_option("--refine-starts", plan.refine_starts,
                   "Climbs raced per refined view, from the best columns (1 = a single climb)")
      ->check(kPositive);
  plan_cmd
      ->add_option("--race-rounds", plan.race_rounds,
                   "Rounds each raced climb takes before the leader climbs on alone")
      ->check(kNonNegative);
  plan_cmd->add_option("--refine-sample", plan.refine_sample,
                       "Fraction of the uncovered points each refinement perturbation is scored "
                       "on (the poses moved to are simulated on all points)");
  plan_cmd
      ->add_option("--refine-sample-cap", plan.refine_sample_cap,
                   "At most this many points scored per perturbation on large parts, the "
                   "fraction shrinking instead (0 = no cap); faster, slightly lower coverage")
      ->check(kUnsigned);
  plan_cmd->add_option("--refine-shift", plan.refine_shift,
                       "Refinement shifts along the image axes");
  plan_cmd->add_option("--refine-tilt", plan.refine_tilt, "Refinement tilts about the image axes");
  plan_cmd
      ->add_option("--coverage", plan.coverage,
                   "Coverage target of the set cover, eta_vis (0 = skip selection and tour)")
      ->check(CLI::Range(0.0, 1.0));
  plan_cmd
      ->add_option("--scp-rounds", plan.scp_rounds,
                   "Set cover: VNS rounds without improvement per instance (l_max; the stop "
                   "rule, besides a proved optimum)")
      ->check(kPositive);
  plan_cmd
      ->add_option("--bound-nodes", plan.bound_nodes,
                   "Set cover: branch-and-bound nodes per decision for the lower bound (0 = "
                   "only the trivial bound)")
      ->check(kUnsigned);
  plan_cmd->add_option("--scp-time", plan.scp_time,
                       "Set cover: wall-clock safety cap (t_scp); if it binds, the plan depends "
                       "on the machine (plan.json says so)");
  plan_cmd
      ->add_option("--tour-rounds", plan.tour_rounds,
                   "Tour: VNS rounds without improvement per instance (the stop rule)")
      ->check(kPositive);
  plan_cmd->add_option("--tour-time", plan.tour_time,
                       "Tour: wall-clock safety cap (t_rtsp); if it binds, the plan depends on "
                       "the machine");
  plan_cmd->add_flag("--certify", plan.certify,
                     "Also solve the set cover exactly (the exact branch and bound, or CBC with "
                     "--certify-method integer-program) and report the optimum or its bound");
  plan_cmd->add_flag("--require-coverage", plan.require_coverage,
                     "A --coverage no pose attains is an error (default: plan to the best "
                     "achievable coverage, warn, and record target_met false)");
  plan_cmd->add_flag("--allow-incomplete", plan.allow_incomplete,
                     "Exit 0 for a cell plan with a path leg RRT-Connect could not solve "
                     "(default: plan.json marked incomplete, no programs, exit 3)");
  plan_cmd->add_option("--certify-time", plan.certify_time, "Time limit of the exact set cover");
  plan_cmd
      ->add_option("--certify-method", plan.certify_method,
                   "Exact set cover: branch-and-bound (default) or integer-program (CBC)")
      ->check(CLI::IsMember({"branch-and-bound", "integer-program"}));
  plan_cmd->add_option(
      "--cell", plan.cell,
      "Robot cell: abb-dual, single-turntable, kuka-turntable, fanuc-fixed or a cell YAML "
      "(docs/cell.md)");
  plan_cmd->add_option("--capture-time", plan.capture_time, "Time per capture in the cycle time");
  plan_cmd
      ->add_option("--path-iterations", plan.path_iterations,
                   "RRT-Connect iterations per path leg (the stop rule)")
      ->check(kPositive);
  plan_cmd->add_option("--path-time", plan.path_time,
                       "Wall-clock safety cap of each RRT-Connect leg; if it binds, the plan "
                       "depends on the machine");
  plan_cmd->add_option("--eval-views", plan.evaluation_views, "Length of the coverage curve")
      ->check(kPositive);
  plan_cmd->add_option("--measured", plan.measured,
                       "A check report (check.json): plan views only for what it left unmeasured");
  plan_cmd->add_flag("--render", plan.render,
                     "Also write a picture of the plan beside it (<plan>.png, docs/viewer.md)");
  add_common(plan_cmd, common, true, true);

  ViewCommandOptions view_opts;
  auto* view_cmd = app.add_subcommand(
      "view", "Write a self-contained 3-D viewer of a plan (one HTML file, opens offline)");
  view_cmd->add_option("plan", view_opts.plan, "Plan file (plan.json)")->required();
  view_cmd->add_option("-o,--output", view_opts.output, "Viewer file (HTML)")->required();
  view_cmd->add_option("--check", view_opts.check,
                       "A scan check of the plan (check.json): measured points, gaps, ICP");
  add_common(view_cmd, common, false, false);

  auto* render_cmd = app.add_subcommand(
      "render", "Ray-trace a picture of a plan (PNG): coverage colours, frusta, tour");
  render_cmd->add_option("plan", view_opts.plan, "Plan file (plan.json)")->required();
  render_cmd->add_option("-o,--output", view_opts.output, "Picture (PNG)")->required();
  render_cmd->add_option("--size", view_opts.size, "WIDTHxHEIGHT in pixels");
  render_cmd->add_option("--camera", view_opts.camera,
                         "iso, front, top, bottom or view:N (tour order)");
  render_cmd->add_option("--check", view_opts.check,
                         "A scan check of the plan (check.json): colour measured / unmeasured");
  add_common(render_cmd, common, false, false);

  ScanCommandOptions scan_opts;
  auto* scan_cmd = app.add_subcommand(
      "scan", "Virtual scans of a plan's views: PLY clouds per view and merged (docs/scan.md)");
  scan_cmd->add_option("plan", scan_opts.plan, "Plan file (plan.json)")->required();
  scan_cmd->add_option("-o,--output", scan_opts.output, "Output folder")->required();
  scan_cmd->add_option("--subsample", scan_opts.subsample,
                       "One ray per N x N camera pixels (1 = the sensor's full grid)");
  scan_cmd->add_flag("--no-noise", scan_opts.no_noise,
                     "Exact points: no depth noise, dropouts or outliers");
  scan_cmd->add_option("--pose-error", scan_opts.pose_error,
                       "Robot pose error: each view displaced by this length (e.g. 6mm)");
  scan_cmd->add_option("--pose-error-angle", scan_opts.pose_error_angle,
                       "Robot pose error: each view rotated by this angle (e.g. 0.4deg)");
  add_common(scan_cmd, common, false, false);

  CheckCommandOptions check_opts;
  auto* check_cmd = app.add_subcommand(
      "check", "Align scans to the part (ICP) and measure coverage, overlap and deviation");
  check_cmd->add_option("mesh", check_opts.mesh, "The part's mesh")->required();
  check_cmd->add_option("scans", check_opts.scans, "Scan clouds (PLY)")->required();
  check_cmd->add_option("--plan", check_opts.plan,
                        "The plan the scans were taken with: start from its poses");
  check_cmd->add_option("-o,--output", check_opts.output, "Check report (JSON)")->required();
  check_cmd->add_option("--tolerance", check_opts.tolerance,
                        "A surface point is measured when a scan point lies this close "
                        "(default: delta_max)");
  check_cmd->add_option("--regions", check_opts.regions,
                        "Unmeasured regions (PLY; default <check>_unmeasured.ply)");
  add_common(check_cmd, common, true, true);

  BenchCommandOptions bench;
  auto* bench_cmd = app.add_subcommand(
      "bench", "The paper's benchmark (Table II): every model x method x run in one process");
  bench_cmd->add_option("--models", bench.models_dir, "Folder of meshes")->required();
  bench_cmd->add_option("--only", bench.only_models, "Model file names to keep (default: all)")
      ->delimiter(',');
  bench_cmd->add_option("--methods", bench.methods, "Methods, comma separated")->delimiter(',');
  bench_cmd->add_option("--runs", bench.runs, "Seeds per model and method")->check(kPositive);
  bench_cmd->add_option("--out", bench.out_dir, "Output folder (JSON, Markdown, PNG)")->required();
  bench_cmd->add_option("--refine", bench.plan.refine_steps, "Refined greedy views (sparse)");
  bench_cmd->add_option("--climb", bench.plan.climb_rounds,
                        "Safety bound on hill-climbing rounds per climb");
  bench_cmd->add_option("--refine-starts", bench.plan.refine_starts,
                        "Climbs raced per refined view");
  bench_cmd->add_option("--race-rounds", bench.plan.race_rounds,
                        "Rounds of the race before the leader climbs on alone");
  bench_cmd->add_option("--refine-sample", bench.plan.refine_sample,
                        "Fraction of the uncovered points perturbations are scored on");
  bench_cmd
      ->add_option("--refine-sample-cap", bench.plan.refine_sample_cap,
                   "At most this many points scored per perturbation (0 = no cap)")
      ->check(kUnsigned);
  bench_cmd->add_option("--kappa", bench.plan.kappa, "Sparse subset fraction");
  bench_cmd->add_option("--min-cov", bench.plan.min_cov, "Covers per sparse point");
  bench_cmd->add_option("--fit", bench.fit, "Longest side of every model (benchmark convention)");
  add_common(bench_cmd, common, false, true);

  std::string shape = "cup";
  auto* example = app.add_subcommand("example", "Write a generated example part (mm)");
  example->add_option("--shape", shape, "Shape")
      ->check(CLI::IsMember({"cup", "sphere", "cavity-box", "deep-hole", "bored-box", "pocket-box",
                             "drilled-plate"}));
  example
      ->add_option("-o,--output", output,
                   "Output mesh (PLY, millimetres), or for the CAD shapes (bored-box, pocket-box, "
                   "drilled-plate) a STEP or IGES file")
      ->required();

  // The catalogue engine is Python (docs/batch.md): every word after `batch`, --help included,
  // goes to it unparsed.
  auto* batch_cmd = app.add_subcommand(
      "batch", "Plan a catalogue of parts on one machine or a Dask cluster (docs/batch.md)");
  batch_cmd->prefix_command();
  batch_cmd->set_help_flag();

  // A mistyped command is named as such (CLI11 would say "a subcommand is required").
  std::string names;
  bool known = false;
  for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; })) {
    names += (names.empty() ? "" : ", ") + sub->get_name();
    known = known || (argc > 1 && sub->get_name() == argv[1]);
  }
  if (argc > 1 && argv[1][0] != '-' && !known) {
    std::fprintf(stderr, "sightline: error: unknown command '%s' (commands: %s)\n", argv[1],
                 names.c_str());
    return 1;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (*batch_cmd) return run_batch(batch_cmd->remaining());
  try {
    if (*inspect) return run_inspect(common, mesh);
    std::signal(SIGINT, on_interrupt);
    std::signal(SIGTERM, on_interrupt);
    if (*sample) return run_sample(common, mesh, output, &g_cancel);
    if (*simulate) return run_simulate(common, mesh, views, &g_cancel);
    if (*plan_cmd) return run_plan(common, mesh, plan, &g_cancel);
    if (*bench_cmd) return run_bench(common, bench, &g_cancel);
    if (*example) return run_example(shape, output);
    if (*view_cmd) return run_view(common, view_opts, &g_cancel);
    if (*render_cmd) return run_render(common, view_opts, &g_cancel);
    if (*scan_cmd) return run_scan(common, scan_opts, &g_cancel);
    if (*check_cmd) return run_check(common, check_opts, &g_cancel);
  } catch (const sightline::Cancelled&) {
    std::fprintf(stderr, "sightline: interrupted; nothing was written\n");
    return 130;
  } catch (const std::exception& e) {
    // One printable line whatever the message holds (bytes from a corrupt file are quoted by
    // the readers already; this is the last guard).
    std::fprintf(stderr, "sightline: error: %s\n", sightline::one_line(e.what()).c_str());
    return 1;
  }
  return 0;
}
