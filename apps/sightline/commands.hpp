// The command implementations behind the CLI11 front end (main.cpp). Each takes plain options,
// calls the library, writes its files atomically and returns the process exit code. Progress goes
// to stderr; --json summaries to stdout.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sightline/pipeline/plan.hpp"

namespace sightline::cli {

struct CommonOptions {
  std::string units = "mm";  ///< input units of mesh files
  std::string fit;           ///< "" = keep size; else a length, e.g. "200mm"
  bool orient = false;       ///< repair inconsistent winding
  int threads = 0;
  std::uint64_t seed = 1;
  bool json = false;
  bool quiet = false;
  std::string sensor = "gocator3520";
  std::string delta = "1mm";
  std::string theta_max = "70deg";
  std::string chordal;               ///< CAD tessellation; "" = delta / 10
  std::string angular = "10deg";     ///< CAD tessellation
  std::vector<std::uint32_t> faces;  ///< --faces: target faces; empty = all
};

/// Warnings go to stderr even with --quiet ("sightline: warning: ..."): they say what to check
/// before trusting a result.
void print_warning(const std::string& message);
/// A unit-carrying flag's value ("--fit 200mm"); an unparsable one is an Error naming the flag.
double flag_value(const char* flag, const std::string& text, double (*parse)(const std::string&));
double parse_length_mm(const std::string& text);  ///< parse_length, bare numbers in mm
/// Progress on stderr as "[sightline] ..." (none when quiet), warnings always, the cancel token.
RunControl run_control(bool quiet, const CancelToken* cancel);

int run_inspect(const CommonOptions& common, const std::string& mesh);
int run_sample(const CommonOptions& common, const std::string& mesh, const std::string& output,
               const CancelToken* cancel);
int run_simulate(const CommonOptions& common, const std::string& mesh, const std::string& views,
                 const CancelToken* cancel);

struct PlanCommandOptions {
  std::string method = "sparse";
  double kappa = 0;        ///< 0 = default: 0.25 (synthetic benchmark), 0.2 with a cell (Table III)
  double min_cov = 0;      ///< 0 = default: 15 (synthetic benchmark), 35 with a cell (Table III)
  std::string delta_d;     ///< "" = eq. (3)
  std::string delta_beta;  ///< "" = min(fov)/4
  int refine_steps = 20;
  int refine_starts = RefinementOptions{}.starts;       ///< climbs raced per refined view
  int race_rounds = RefinementOptions{}.race_rounds;    ///< rounds of the race before one climbs on
  int climb_rounds = RefinementOptions{}.climb_rounds;  ///< safety bound on rounds per climb
  double refine_sample = RefinementOptions{}.sample_fraction;      ///< uncovered points scored
  std::size_t refine_sample_cap = RefinementOptions{}.max_scored;  ///< at most this many
  std::string depth_shift = "60mm";   ///< refinement shifts along the optical axis
  std::string refine_shift = "80mm";  ///< refinement shifts along the image axes
  std::string refine_tilt = "15deg";  ///< refinement tilts about the image axes
  int evaluation_views = 20;
  double coverage = 0.9;         ///< eta_vis of the set cover; 0 = no selection (evaluation only)
  std::string scp_time = "10s";  ///< safety cap of the set cover
  std::size_t scp_rounds = SetCoverOptions{}.max_no_improve;
  std::uint64_t bound_nodes = SetCoverOptions{}.bound_nodes;
  std::string tour_time = "10s";  ///< safety cap of the tour search
  std::size_t tour_rounds = TourOptions{}.max_no_improve;
  std::size_t path_iterations = motion::PathPlannerOptions{}.max_iterations;
  bool certify = false;
  bool require_coverage = false;  ///< an unattainable --coverage is an error
  bool allow_incomplete = false;  ///< exit 0 for a cell plan with an unsolved leg
  std::string certify_time = "60s";
  std::string certify_method = "branch-and-bound";
  std::string cell;  ///< "" = no robot cell; else a bundled name or a cell YAML file
  std::string capture_time = "1s";
  std::string path_time = "5s";
  std::string output;    ///< plan.json path ("" = none)
  bool render = false;   ///< --render: also write <plan>.png beside the plan (docs/viewer.md)
  std::string measured;  ///< --measured check.json: plan the gaps (docs/scan.md)
};
int run_plan(const CommonOptions& common, const std::string& mesh, const PlanCommandOptions& plan,
             const CancelToken* cancel);
/// The library's settings a plan command stands for (shared by `plan` and `bench`); throws Error
/// naming the option when one is invalid.
PlanSettings plan_settings(const CommonOptions& common, const PlanCommandOptions& p);
PartSettings part_settings_of(const CommonOptions& common);

struct BenchCommandOptions {
  std::string models_dir;
  std::vector<std::string> methods = {"sparse", "offset-dof", "potential-field"};
  std::vector<std::string> only_models;  ///< empty = every mesh in the folder
  int runs = 10;
  std::string fit = "200mm";
  std::string out_dir;
  PlanCommandOptions plan;
};
int run_bench(const CommonOptions& common, const BenchCommandOptions& bench,
              const CancelToken* cancel);

int run_example(const std::string& shape, const std::string& output);

struct ViewCommandOptions {
  std::string plan;                ///< plan.json
  std::string output;              ///< plan.html / plan.png
  std::string size = "1600x1200";  ///< render only
  std::string camera = "iso";      ///< render only: iso | front | top | view:N
  std::string check;               ///< --check check.json: a scan check shown beside the plan
};
int run_view(const CommonOptions& common, const ViewCommandOptions& v, const CancelToken* cancel);
int run_render(const CommonOptions& common, const ViewCommandOptions& v, const CancelToken* cancel);

struct ScanCommandOptions {
  std::string plan;                       ///< plan.json
  std::string output;                     ///< folder of the clouds
  int subsample = 1;                      ///< every n-th pixel row and column
  bool no_noise = false;                  ///< exact points
  std::string pose_error = "0mm";         ///< robot pose error: displacement
  std::string pose_error_angle = "0deg";  ///< robot pose error: rotation
};
int run_scan(const CommonOptions& common, const ScanCommandOptions& s, const CancelToken* cancel);

struct CheckCommandOptions {
  std::string mesh;
  std::vector<std::string> scans;  ///< PLY clouds
  std::string plan;                ///< "" = start from identity
  std::string output;              ///< check.json
  std::string tolerance;           ///< "" = delta_max
  std::string regions;             ///< "" = <check>_unmeasured.ply beside check.json
};
int run_check(const CommonOptions& common, const CheckCommandOptions& c, const CancelToken* cancel);

/// plan --measured: the gaps left by a check (check_command.cpp).
PartPlan plan_measured(const Part& part, const PlanSettings& settings, const std::string& check,
                       const RunControl& control);

/// `sightline batch ARGS...`: execs the Python catalogue engine (batch_command.cpp, docs/batch.md);
/// returns only when that fails.
int run_batch(const std::vector<std::string>& args);

}  // namespace sightline::cli
