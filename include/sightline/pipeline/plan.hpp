// Plan a prepared part, with or without a robot cell: the one entry point every front end calls.
// Candidates (sparse planner or a baseline) -> dense simulation -> greedy evaluation; then either
// the set cover and a task-space tour (no cell), or reachability, set cover, robot tour, joint
// paths, cycle time and robot programs (cell). The plan document (docs/plan-format.md) is written
// here too, so the command line and Python save the same file.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sightline/io/robot_programs.hpp"
#include "sightline/pipeline/part.hpp"
#include "sightline/planner/cell_plan.hpp"
#include "sightline/planner/view_planner.hpp"
#include "sightline/planner/view_selection.hpp"
#include "sightline/robot/cell.hpp"

namespace sightline {

/// Everything `sightline plan` takes beyond the part, in SI units, with the command line's
/// defaults. Messages name each setting as the command line spells it.
struct PlanSettings {
  ViewMethod method = ViewMethod::kSparse;  ///< --method
  double kappa = 0;       ///< --kappa, fraction of sparse points; 0 = 0.25, or 0.2 with a cell
  double min_cov = 0;     ///< --min-cov, covers per sparse point; 0 = 15, or 35 with a cell
  double delta_d = 0;     ///< --delta-d, m: spatial bin size; 0 = eq. (3)
  double delta_beta = 0;  ///< --delta-beta, rad: orientation bin size; 0 = min FOV / 4
  int refine_steps = RefinementOptions{}.steps;         ///< --refine (0 = the paper's method)
  int refine_starts = RefinementOptions{}.starts;       ///< --refine-starts
  int race_rounds = RefinementOptions{}.race_rounds;    ///< --race-rounds
  int climb_rounds = RefinementOptions{}.climb_rounds;  ///< --climb
  /// --refine-sample: fraction of the uncovered points a perturbation is scored on, in (0, 1]
  double refine_sample = RefinementOptions{}.sample_fraction;
  /// --refine-sample-cap: at most this many points scored (0 = no cap)
  std::size_t refine_sample_cap = RefinementOptions{}.max_scored;
  double depth_shift = 0.06;                ///< --depth-shift, m
  double refine_shift = 0.08;               ///< --refine-shift, m
  double refine_tilt = 0.2617993877991494;  ///< --refine-tilt, rad (15 deg)
  int evaluation_views = 20;                ///< --eval-views
  double coverage = 0.9;  ///< --coverage, eta_vis; 0 = no selection (evaluation only, no cell)
  /// --require-coverage: a --coverage no pose (or no reachable pose) attains is an error ("no
  /// plan"); by default the plan covers the best achievable coverage, warns, and records
  /// target_met false.
  bool require_coverage = false;
  /// --allow-incomplete: a cell plan with a leg RRT-Connect could not solve is accepted (exit 0;
  /// still no robot programs). By default the command line writes plan.json marked incomplete
  /// and exits non-zero.
  bool allow_incomplete = false;
  std::size_t scp_rounds = SetCoverOptions{}.max_no_improve;  ///< --scp-rounds
  std::uint64_t bound_nodes = SetCoverOptions{}.bound_nodes;  ///< --bound-nodes
  double scp_time = 10.0;  ///< --scp-time, s: safety cap of the set cover
  std::size_t tour_rounds = TourOptions{}.max_no_improve;  ///< --tour-rounds
  double tour_time = 10.0;   ///< --tour-time, s: safety cap of the tour search
  bool certify = false;      ///< --certify: also solve the set cover exactly (no cell)
  double certify_time = 60;  ///< --certify-time, s
  ExactCoverMethod certify_method = ExactCoverMethod::kBranchAndBound;  ///< --certify-method
  std::string cell;  ///< --cell: "" = none; a bundled name (abb-dual, ...) or a cell YAML file
  std::filesystem::path data_dir;  ///< where bundled cells live; "" = $SIGHTLINE_DATA_DIR, else
                                   ///< the source tree's data/ folder
  double capture_time = 1.0;       ///< --capture-time, s per capture (cycle time)
  std::size_t path_iterations = motion::PathPlannerOptions{}.max_iterations;  ///< --path-iterations
  double path_time = 5.0;  ///< --path-time, s: safety cap of each RRT-Connect leg
  std::uint64_t seed = 1;  ///< --seed of every randomized step
  int threads = 0;         ///< --threads (0 = all); never changes the result

  /// Empty if usable, else the problem naming the setting. Checked by plan_part before any work;
  /// front ends call it before preparing the part.
  [[nodiscard]] std::string validate() const;
};

/// What is already measured when planning the gaps (`plan --measured check.json`, docs/scan.md).
struct MeasuredStart {
  std::vector<std::uint8_t> measured;  ///< per surface point of the part: 1 = measured
  std::optional<Pose> last_pose;       ///< T_part_scanner of the last view taken (tour start)
  /// The checked plan's cell (its name) and the robots' configuration at its last view (every
  /// axis of the cell, rad): where a cell tour of the gaps starts. Empty when the checked plan
  /// had no cell.
  std::string last_cell;
  std::optional<std::vector<double>> last_configuration;
  std::string source;  ///< the check file, for messages and the document
};

/// A gap plan's accounting (PartPlan::gaps): its selection covers the unmeasured points only.
struct GapAccount {
  std::string source;
  std::size_t points = 0;       ///< surface points of the part
  std::size_t measured = 0;     ///< measured before the new views
  double target_remaining = 0;  ///< coverage target of the unmeasured points
  double coverage_total = 0;    ///< measured + newly covered, over all points
  /// The tour starts where the checked plan's last view left the scanner (without a cell: its
  /// pose, the tour returns there; with a cell: the robots' configuration, the tour ends home).
  bool tour_from_last_pose = false;
  std::string tour_start;  ///< in words: where the tour starts and why (e.g. why at home)
};

struct PartPlan {
  PlanSettings settings;
  ViewPlannerOptions planner_options;      ///< as derived from the settings
  ViewPlan views;                          ///< candidates, A_vis, greedy evaluation
  std::optional<ViewSelection> selection;  ///< no cell, coverage > 0
  std::optional<Cell> cell;                ///< with a cell
  std::optional<CellPlan> cell_plan;       ///< with a cell
  std::vector<io::RobotProgram> programs;  ///< with a cell: scanner arm first (T_ROB1)
  std::optional<GapAccount> gaps;          ///< plan_gaps only
  double seconds = 0;                      ///< wall time of plan_part

  /// The coverage target was attained (false: planned to the best achievable, see warnings).
  [[nodiscard]] bool target_met() const;
  /// Empty when the plan can run as written, else why not (a cell leg without a collision-free
  /// path: then no robot programs are written).
  [[nodiscard]] std::string incomplete_reason() const;
};

/// Plans the part. Throws Error with the reason ("no plan: ...", naming the part) or Cancelled.
[[nodiscard]] PartPlan plan_part(const Part& part, const PlanSettings& settings,
                                 const RunControl& control = {});

/// Plans views for what is not yet measured: the measured points start covered, the planner, set
/// cover and tour work on the rest (a subset part), to bring the whole part to
/// settings.coverage. Without a cell the tour starts from start.last_pose when given (and returns
/// there); with a cell from start.last_configuration when the checked plan was made in the same
/// cell (then it ends at the cell's home; otherwise it starts at home, with a warning). Throws
/// Error when the measured flags do not fit the part, when the measured coverage already meets the
/// target, or as plan_part does.
[[nodiscard]] PartPlan plan_gaps(const Part& part, const PlanSettings& settings,
                                 const MeasuredStart& start, const RunControl& control = {});

/// The robot programs of a cell plan: one per robot, the scanner arm first, each leg's waypoints
/// with the capture at its end (except the last leg home) and times from the cycle-time model.
[[nodiscard]] std::vector<io::RobotProgram> robot_programs(const Cell& cell, const CellPlan& plan);

/// The cell plan's options plan_part uses for `settings` (set cover, tour, paths, capture time,
/// seed, threads), e.g. to rerun plan_in_cell with one option changed (bench_motion).
[[nodiscard]] CellPlanOptions cell_plan_options(const PlanSettings& settings,
                                                const CancelToken* cancel = nullptr);
/// Coverage of one face of the part by the plan's selected views.
struct FaceCoverage {
  std::uint32_t face = 0;
  std::size_t points = 0;   ///< the face's target points (0 for a face outside --faces)
  std::size_t covered = 0;  ///< of those, measured by at least one selected view
  [[nodiscard]] double coverage() const { return points ? double(covered) / double(points) : 0.0; }
};

/// Per face of the part (Part::faces(), by id), the target points the selected views measure
/// (the set cover's views, or the cell plan's). Empty when the part has no faces or the plan no
/// selection.
[[nodiscard]] std::vector<FaceCoverage> face_coverage(const Part& part, const PartPlan& plan);

/// The plan document (docs/plan-format.md) as JSON text; `program_files` are listed under
/// cell.programs.
[[nodiscard]] std::string plan_document(const Part& part, const PartPlan& plan,
                                        const std::vector<std::string>& program_files = {});

/// The mesh statistics as the plan document reports them (input.mesh_stats), as JSON text.
[[nodiscard]] std::string mesh_statistics_document(const MeshStatistics& stats);

/// How a CAD file was read, as the plan document reports it (input.cad), as JSON text.
[[nodiscard]] std::string cad_input_document(const CadInput& cad);

/// The part's faces as the plan document reports them (input.faces, without a plan: `covered`
/// and `coverage` null), as JSON text (an array; empty when the part has no faces).
[[nodiscard]] std::string part_faces_document(const Part& part);

/// What `inspect` reports of a part's mesh, as JSON text: the mesh statistics, and for a CAD
/// file `cad` (how it was read) and `faces` (per face: id, surface, exact and mesh area,
/// triangles, solid).
[[nodiscard]] std::string part_mesh_document(const PartMesh& mesh);

/// Writes the robot programs (with a cell, when every leg is valid) beside `plan_json` and then
/// the plan document, each atomically; then removes the program files an earlier plan.json at
/// that path listed and this plan did not write again, so no program disagrees with the plan.
/// Returns the program files. Throws Error naming the file when its folder does not exist or
/// cannot be written.
std::vector<std::string> write_plan(const std::filesystem::path& plan_json, const Part& part,
                                    const PartPlan& plan);

/// Where bundled cells and robots live: settings.data_dir, else $SIGHTLINE_DATA_DIR, else the
/// source tree's data/ folder.
[[nodiscard]] std::filesystem::path data_directory(const std::filesystem::path& given = {});

}  // namespace sightline
