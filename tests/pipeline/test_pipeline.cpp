// The library's one pipeline (Part, plan_part, robot programs, the plan document). Oracles: the
// same stages composed by hand, the cell plan the programs come from, and the documented schema.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <numeric>
#include <regex>
#include <sstream>
#include <thread>

#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/motion/cycle_time.hpp"
#include "sightline/pipeline/plan.hpp"

namespace fs = std::filesystem;

namespace sightline {
namespace {

// The cup of the examples, in millimetres (the default input unit).
TriangleMesh cup_mm(double scale = 1.0) {
  TriangleMesh cup = shapes::cup(0.06, 0.12, 0.004, 32);
  cup.transform(1000.0 * scale, Vec3::Zero());
  return cup;
}

PartSettings coarse(double delta = 3e-3) {
  PartSettings s;
  s.delta_max = delta;
  s.seed = 5;
  return s;
}

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sightline_pipeline_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

TEST(Part, MatchesTheStagesComposedByHand) {
  const TriangleMesh raw = cup_mm();
  const Part part = Part::from_mesh(raw, coarse(), "cup");
  // By hand: clean + scale (load_mesh on memory), then the Poisson-disk sampler, same seed.
  MeshLoadOptions mo;
  const MeshLoadResult loaded = load_mesh(raw, mo, "cup");
  SamplingOptions so;
  so.delta_max = 3e-3;
  so.seed = 5;
  const SamplingResult sampled = sample_surface(loaded.mesh, so);
  ASSERT_GT(sampled.points.size(), 1000u);
  EXPECT_EQ(part.points().positions, sampled.points.positions);
  EXPECT_EQ(part.points().normals, sampled.points.normals);
  EXPECT_EQ(part.mesh().vertices, loaded.mesh.vertices);
  EXPECT_EQ(part.name(), "cup");
  EXPECT_EQ(part.scanner().name, "gocator3520");
  EXPECT_DOUBLE_EQ(part.spec().delta_max, 3e-3);
  // The same part from a file.
  const fs::path dir = temp_dir("part");
  save_mesh_ply(dir / "cup.ply", raw);
  const Part from_file = Part::load(dir / "cup.ply", coarse());
  EXPECT_EQ(from_file.points().positions, part.points().positions);
  EXPECT_EQ(from_file.name(), (dir / "cup.ply").string());
  // Simulation through the part equals the stage.
  const std::vector<Pose> views{
      Pose(Vec3(0, 0, 0.45), Quat(Eigen::AngleAxisd(M_PI, Vec3::UnitX())))};
  SimulationOptions sim;
  sim.spec = part.spec();
  const SimulationResult expected = simulate_views(part.scene(), part.scanner(), views, sim);
  const SimulationResult got = part.simulate(views);
  EXPECT_GT(got.visible_counts[0], 50u);
  EXPECT_EQ(got.visibility, expected.visibility);
  fs::remove_all(dir);
}

TEST(Part, BadInputNamesTheFileOrTheSetting) {
  PartSettings s = coarse();
  s.delta_max = -1e-3;
  EXPECT_NE(s.validate().find("--delta"), std::string::npos) << s.validate();
  s = coarse();
  s.theta_max = 0;
  EXPECT_NE(s.validate().find("--theta-max"), std::string::npos);
  s = coarse(1e-5);  // finer than the Gocator's 0.08 mm: refused before the mesh is read
  try {
    (void)Part::load("/nonexistent/part.ply", s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--delta 0.01 mm is finer"), std::string::npos)
        << e.what();
  }
  try {
    (void)Part::load("/nonexistent/part.ply", coarse());
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/part.ply: no such file");
  }
  // A part far too large for its delta (here a 4.8 m cup at 3 mm: 1.9e7 points) is refused up
  // front with the likely causes, before any sampling.
  try {
    (void)Part::from_mesh(cup_mm(40.0), coarse(), "huge cup");
    FAIL() << "no error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("huge cup: ", 0), 0u) << what;
    EXPECT_NE(what.find("exceed the limit of 5000000"), std::string::npos) << what;
    EXPECT_NE(what.find("--units"), std::string::npos) << what;
  }
  s = coarse();
  s.sensor = "no-such-sensor";
  EXPECT_THROW((void)Part::from_mesh(cup_mm(), s), Error);
}

TEST(PlanSettings, MessagesNameTheFlag) {
  const auto check = [](PlanSettings s, const char* flag) {
    const std::string why = s.validate();
    EXPECT_NE(why.find(flag), std::string::npos) << flag << ": " << why;
  };
  PlanSettings s;
  EXPECT_TRUE(s.validate().empty());
  s.scp_time = -1;
  check(s, "--scp-time");
  s = {};
  s.tour_time = -1;
  check(s, "--tour-time");
  s = {};
  s.certify_time = -2;
  check(s, "--certify-time");
  s = {};
  s.capture_time = -1;
  check(s, "--capture-time");
  s = {};
  s.path_time = 0;
  check(s, "--path-time");
  s = {};
  s.coverage = 1.5;
  check(s, "--coverage");
  s = {};
  s.kappa = 2;
  check(s, "--kappa");
  s = {};
  s.refine_starts = 0;
  check(s, "--refine-starts");
  s = {};
  s.scp_rounds = 0;
  check(s, "--scp-rounds");
  s = {};
  s.cell = "abb-dual";
  s.certify = true;
  check(s, "--certify");
}

TEST(PlanPart, EqualsTheStagesComposedByHand) {
  const Part part = Part::from_mesh(cup_mm(), coarse(), "cup");
  PlanSettings s;
  s.seed = 3;
  s.refine_steps = 5;
  const PartPlan plan = plan_part(part, s);
  ASSERT_TRUE(plan.selection.has_value());
  EXPECT_FALSE(plan.cell.has_value());
  ViewPlannerOptions o;
  o.spec = part.spec();
  o.seed = 3;
  o.refinement.steps = 5;
  const ViewPlan views = plan_views(part.mesh(), part.scene(), part.scanner(), o);
  EXPECT_EQ(plan.views.candidates.views.size(), views.candidates.views.size());
  EXPECT_EQ(plan.views.candidates.visibility, views.candidates.visibility);
  EXPECT_EQ(plan.views.evaluation.curve, views.evaluation.curve);
  ViewSelectionOptions so;
  so.seed = 3;
  const ViewSelection sel = select_views(views.candidates, part.mesh_stats().bounds, so);
  EXPECT_EQ(plan.selection->ordered, sel.ordered);
  EXPECT_EQ(plan.selection->cover.views, sel.cover.views);
  EXPECT_EQ(plan.selection->tour.tour.cost, sel.tour.tour.cost);
  // Evaluation only.
  s.coverage = 0;
  EXPECT_FALSE(plan_part(part, s).selection.has_value());
  // Invalid settings are refused before any work.
  s.scp_time = -1;
  EXPECT_THROW((void)plan_part(part, s), Error);
}

TEST(PlanDocument, HasTheDocumentedSchema) {
  const Part part = Part::from_mesh(cup_mm(), coarse(), "cup");
  PlanSettings s;
  s.refine_steps = 3;
  const PartPlan plan = plan_part(part, s);
  const auto j = nlohmann::json::parse(plan_document(part, plan));
  for (const char* key :
       {"format", "input", "sensor", "parameters", "viewpoints", "greedy", "evaluation",
        "statistics", "timings", "selected", "tour", "reproducible"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["format"], "sightline-plan");
  EXPECT_EQ(j["input"]["mesh"], "cup");
  EXPECT_EQ(j["input"]["points"], part.points().size());
  EXPECT_EQ(j["viewpoints"].size(), plan.views.candidates.views.size());
  EXPECT_EQ(j["selected"]["count"], plan.selection->cover.views.size());
  EXPECT_EQ(j["selected"]["optimal"], plan.selection->cover.optimal());
  EXPECT_EQ(j["selected"]["lower_bound"], plan.selection->cover.lower_bound);
  EXPECT_EQ(j["tour"]["order"].get<std::vector<std::size_t>>(), plan.selection->ordered);
  EXPECT_TRUE(j["reproducible"]["deterministic"].get<bool>());
  // Every selected view is a candidate with its pose.
  for (const auto& v : j["selected"]["views"]) {
    const std::size_t idx = v["viewpoint"];
    ASSERT_LT(idx, j["viewpoints"].size());
    EXPECT_EQ(v["position"], j["viewpoints"][idx]["position"]);
  }
}

TEST(WritePlan, RefusesAMissingFolderAndWritesAtomically) {
  const Part part = Part::from_mesh(cup_mm(), coarse(), "cup");
  PlanSettings s;
  s.refine_steps = 0;
  const PartPlan plan = plan_part(part, s);
  try {
    (void)write_plan("/nonexistent/folder/plan.json", part, plan);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/folder/plan.json"), std::string::npos);
  }
  const fs::path dir = temp_dir("write");
  EXPECT_TRUE(write_plan(dir / "plan.json", part, plan).empty());  // no cell: no programs
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1u);  // no temporary left behind
  fs::remove_all(dir);
}

// A closed vessel: a sphere of radius 30 mm sealed inside one of 60 mm. The inner surface (20 % of
// the area) is never seen from outside, so a 90 % target is out of reach: the plan covers every
// coverable point instead (the union of all candidates), warns, and says target_met false; with
// require_coverage it is an error.
TEST(PlanPart, UnreachableTargetPlansTheBestAchievableCoverage) {
  TriangleMesh vessel = shapes::sphere(0.06, 3);
  TriangleMesh inner = shapes::sphere(0.03, 3);
  vessel.append(inner);
  vessel.transform(1000.0, Vec3::Zero());
  const Part part = Part::from_mesh(vessel, coarse(), "vessel");
  PlanSettings s;
  s.refine_steps = 0;
  s.coverage = 0.9;
  std::vector<std::string> warnings;
  RunControl control;
  control.warning = [&](const std::string& w) { warnings.push_back(w); };
  const PartPlan plan = plan_part(part, s, control);
  ASSERT_TRUE(plan.selection);
  const SetCoverResult& c = plan.selection->cover;
  EXPECT_FALSE(plan.target_met());
  EXPECT_FALSE(c.target_met);
  EXPECT_LT(c.best_achievable, 0.8 + 0.01);  // the inner sphere's share is never seen
  EXPECT_GT(c.best_achievable, 0.5);
  // Everything coverable is covered: the union of all candidates.
  EXPECT_DOUBLE_EQ(c.coverage, plan.views.candidates.visibility.total_coverage());
  EXPECT_DOUBLE_EQ(c.coverage, c.best_achievable);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("vessel: the coverage target 90.0 % is out of reach"),
            std::string::npos)
      << warnings[0];
  const auto j = nlohmann::json::parse(plan_document(part, plan));
  EXPECT_FALSE(j["status"]["target_met"].get<bool>());
  EXPECT_TRUE(j["status"]["complete"].get<bool>());
  EXPECT_DOUBLE_EQ(j["status"]["coverage_target"].get<double>(), 0.9);
  EXPECT_DOUBLE_EQ(j["selected"]["best_achievable"].get<double>(), c.best_achievable);
  // Scripts that want an error get one, naming the part and the achievable coverage.
  s.require_coverage = true;
  try {
    (void)plan_part(part, s);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(
        std::string(e.what()).find("vessel: no plan: the coverage target 90.0 % cannot be met"),
        std::string::npos)
        << e.what();
  }
}

// The gaps of a cell plan's scans are toured from where the robots stopped: the first leg leaves
// exactly the earlier plan's last configuration, its time is the motion model's from there, the
// last leg returns home, and no other order of the added views (at the configurations chosen) is
// faster on that open path (brute force over the orders).
TEST(PlanGaps, CellTourStartsAtTheEarlierPlansLastConfiguration) {
  const Part part = Part::from_mesh(cup_mm(), coarse(), "cup");
  PlanSettings s;
  s.cell = "abb-dual";
  s.refine_steps = 3;
  const PartPlan first = plan_part(part, s);
  ASSERT_TRUE(first.cell_plan);
  const CellPlan& fp = *first.cell_plan;
  ASSERT_GE(fp.ordered_views.size(), 2u);
  // Measured: what the first plan's first view sees (the others' scans lost).
  const std::vector<Pose> first_view{first.views.candidates.views[fp.ordered_views.front()]};
  const SimulationResult sim = part.simulate(first_view);
  MeasuredStart start;
  start.measured.assign(part.points().size(), 0);
  for (std::uint32_t i : sim.visibility.column(0)) start.measured[i] = 1;
  start.last_pose = first.views.candidates.views[fp.ordered_views.back()];
  start.last_cell = first.cell->name;
  start.last_configuration = fp.configurations.back();
  start.source = "check.json";
  const PartPlan gaps = plan_gaps(part, s, start);
  ASSERT_TRUE(gaps.cell_plan && gaps.gaps);
  EXPECT_TRUE(gaps.gaps->tour_from_last_pose);
  const CellPlan& gp = *gaps.cell_plan;
  const Cell& cell = *gaps.cell;
  ASSERT_TRUE(gp.start);
  EXPECT_EQ(*gp.start, fp.configurations.back());  // joint values equal, not merely close
  ASSERT_FALSE(gp.legs.empty());
  ASSERT_FALSE(gp.legs.front().from_view.has_value());
  EXPECT_EQ(gp.legs.front().path.waypoints.front(), fp.configurations.back());
  EXPECT_EQ(gp.legs.back().path.waypoints.back(), cell.home);
  EXPECT_FALSE(gp.legs.back().to_view.has_value());
  // The tour's legs are the motion model's rest-to-rest times, the first from the start.
  const motion::JointSpace space{cell.axis_lower(), cell.axis_upper(), cell.axis_speeds()};
  const auto time = [&](const std::vector<double>& a, const std::vector<double>& b) {
    return motion::segment_time(space, a, b, gp.timing);
  };
  const std::size_t n = gp.configurations.size();
  ASSERT_GE(n, 2u) << "the brute force needs an order to choose";
  std::printf("gap tour: %zu added views, %.3f s from the start\n", n, gp.tour.tour.cost);
  ASSERT_EQ(gp.tour.tour.leg_costs.size(), n + 1);
  EXPECT_DOUBLE_EQ(gp.tour.tour.leg_costs.front(), time(*gp.start, gp.configurations.front()));
  EXPECT_DOUBLE_EQ(gp.tour.tour.leg_costs.back(), time(gp.configurations.back(), cell.home));
  std::vector<std::size_t> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    double c = time(*gp.start, gp.configurations[perm[0]]);
    for (std::size_t k = 1; k < n; ++k)
      c += time(gp.configurations[perm[k - 1]], gp.configurations[perm[k]]);
    best = std::min(best, c + time(gp.configurations[perm.back()], cell.home));
  } while (std::next_permutation(perm.begin(), perm.end()));
  EXPECT_LE(gp.tour.tour.cost, best + 1e-9);
  EXPECT_GE(gp.tour.tour.cost, best - 1e-9);
  // The document says where the tour starts; the first leg is from "start".
  const auto doc = nlohmann::json::parse(plan_document(part, gaps));
  EXPECT_TRUE(doc["measured"]["tour_from_last_pose"].get<bool>());
  EXPECT_EQ(doc["cell"]["start"].get<std::vector<double>>(), fp.configurations.back());
  EXPECT_EQ(doc["cell"]["paths"]["legs"][0]["from"], "start");
  // Another cell's configuration is not used: the tour starts at home and says why.
  MeasuredStart other = start;
  other.last_cell = "another-cell";
  const PartPlan from_home = plan_gaps(part, s, other);
  EXPECT_FALSE(from_home.gaps->tour_from_last_pose);
  EXPECT_FALSE(from_home.cell_plan->start.has_value());
  EXPECT_NE(from_home.gaps->tour_start.find("another-cell"), std::string::npos);
  EXPECT_EQ(from_home.cell_plan->legs.front().path.waypoints.front(), cell.home);
}

// The programs follow the cell plan they come from: the scanner arm first, one waypoint per path
// waypoint with that robot's six joints, a capture at the end of every leg but the last, and the
// times of the cycle-time model.
TEST(RobotPrograms, FollowTheCellPlan) {
  const Part part = Part::from_mesh(cup_mm(), coarse(), "cup");
  PlanSettings s;
  s.cell = "abb-dual";
  s.refine_steps = 3;
  const PartPlan plan = plan_part(part, s);
  ASSERT_TRUE(plan.cell && plan.cell_plan);
  const Cell& cell = *plan.cell;
  const CellPlan& cp = *plan.cell_plan;
  ASSERT_EQ(cp.failed_legs, 0u);
  ASSERT_EQ(plan.programs.size(), cell.robots.size());
  EXPECT_EQ(plan.programs[0].task, "T_ROB1");
  EXPECT_EQ(plan.programs[0].robot, cell.robots[std::size_t(cell.scanner.robot)].name);
  for (std::size_t t = 0; t < plan.programs.size(); ++t) {
    const int robot = t == 0 ? cell.scanner.robot : (cell.scanner.robot == 0 ? 1 : 0);
    const auto& prog = plan.programs[t];
    ASSERT_EQ(prog.legs.size(), cp.legs.size());
    double clock = 0;
    std::size_t captures = 0;
    for (std::size_t l = 0; l < cp.legs.size(); ++l) {
      const auto& waypoints = cp.legs[l].path.waypoints;
      ASSERT_EQ(prog.legs[l].size(), waypoints.size());
      for (std::size_t w = 0; w < waypoints.size(); ++w) {
        const auto& wp = prog.legs[l][w];
        if (w > 0) clock += cp.cycle.legs[l].segment_seconds[w - 1];
        EXPECT_NEAR(wp.time, clock, 1e-12);
        for (int k = 0; k < 6; ++k)
          EXPECT_EQ(wp.joints[std::size_t(k)],
                    waypoints[w][std::size_t(cell.axis_offset(robot) + k)]);
        captures += wp.capture;
        EXPECT_EQ(wp.capture, w + 1 == waypoints.size() && l + 1 < cp.legs.size());
      }
      clock += cp.cycle.legs[l].capture_seconds;
    }
    EXPECT_EQ(captures, cp.ordered_views.size());
  }
  // Written beside the plan, listed in it.
  const fs::path dir = temp_dir("programs");
  const auto files = write_plan(dir / "plan.json", part, plan);
  // A RAPID module per robot, the trajectory CSV, the views as ROS pose lists (part and base
  // frames) and a ROS joint trajectory per robot.
  EXPECT_EQ(files.size(), cell.robots.size() + 1 + 2 + cell.robots.size());
  for (const auto& f : files) EXPECT_TRUE(fs::exists(f)) << f;
  std::ifstream in(dir / "plan.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["cell"]["programs"].size(), files.size());
  fs::remove_all(dir);
}

// A cancelled token stops a long plan promptly with Cancelled (the plan of a 480 mm cup at 1 mm
// takes several seconds; it is cancelled 0.3 s into the planning).
// A plan whose leg has no collision-free path cannot run as written: it is written without robot
// programs and marked incomplete, and the programs an earlier complete plan wrote at the same path
// are removed (they would disagree with it); files it did not write stay.
TEST(WritePlan, AnIncompleteCellPlanLeavesNoProgramsThatDisagree) {
  const Part part = Part::from_mesh(cup_mm(), coarse(), "cup");
  PlanSettings s;
  s.cell = "abb-dual";
  s.refine_steps = 0;
  const PartPlan plan = plan_part(part, s);
  ASSERT_TRUE(plan.cell_plan);
  ASSERT_EQ(plan.cell_plan->failed_legs, 0u);
  EXPECT_EQ(plan.incomplete_reason(), "");
  const fs::path dir = temp_dir("incomplete");
  std::ofstream(dir / "notes.txt") << "mine";
  const std::vector<std::string> files = write_plan(dir / "plan.json", part, plan);
  ASSERT_FALSE(files.empty());
  for (const auto& f : files) EXPECT_TRUE(fs::exists(f)) << f;

  PartPlan broken = plan;  // leg 1 found no path
  broken.cell_plan->legs[1].valid = false;
  broken.cell_plan->failed_legs = 1;
  EXPECT_NE(
      broken.incomplete_reason().find("1 of " + std::to_string(broken.cell_plan->legs.size()) +
                                      " path legs have no collision-free path (legs 1;"),
      std::string::npos)
      << broken.incomplete_reason();
  EXPECT_TRUE(write_plan(dir / "plan.json", part, broken).empty());
  for (const auto& f : files) EXPECT_FALSE(fs::exists(f)) << f;
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
  std::ifstream in(dir / "plan.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_FALSE(j["status"]["complete"].get<bool>());
  EXPECT_FALSE(j["cell"]["complete"].get<bool>());
  EXPECT_TRUE(j["cell"]["programs"].empty());
  EXPECT_NE(j["status"]["problem"].get<std::string>().find("no robot programs written"),
            std::string::npos);
  std::size_t left = 0;
  for (const auto& e : fs::directory_iterator(dir)) left += e.is_regular_file();
  EXPECT_EQ(left, 2u);  // plan.json and notes.txt
  fs::remove_all(dir);
}

TEST(PlanPart, CancelStopsAPlanPromptly) {
  const Part part = Part::from_mesh(cup_mm(4.0), coarse(1e-3), "big cup");
  CancelToken token;
  RunControl control;
  control.cancel = &token;
  std::chrono::steady_clock::time_point cancelled_at;
  std::thread canceller([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    cancelled_at = std::chrono::steady_clock::now();
    token.cancel();
  });
  bool threw = false;
  try {
    (void)plan_part(part, PlanSettings{}, control);
  } catch (const Cancelled& e) {
    threw = true;
    EXPECT_EQ(std::string(e.what()), "cancelled");
  }
  const auto stopped_at = std::chrono::steady_clock::now();
  canceller.join();
  EXPECT_TRUE(threw);
  // Responsiveness, generously bounded (the target is 1 s; this is a loaded CI machine).
  const double response = std::chrono::duration<double>(stopped_at - cancelled_at).count();
  std::printf("cancelled plan stopped %.3f s after the cancel\n", response);
  EXPECT_LT(response, 3.0);
}

}  // namespace
}  // namespace sightline

namespace sightline {
namespace {

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

// The programs command what the timing model assumes: each move's speeddata is the peak tool0
// speed of the model's timed motion (recomputed here from 1 ms samples through the cell's FK),
// the move times add up to the cycle's motion time, each capture waits the model's dwell, and
// the CSV's samples are the model's positions at their times.
TEST(RobotPrograms, CommandTheTimingModel) {
  const Part part = Part::from_mesh(cup_mm(), coarse(), "cup");
  PlanSettings s;
  s.cell = "abb-dual";
  s.refine_steps = 3;
  s.capture_time = 1.5;
  const PartPlan plan = plan_part(part, s);
  ASSERT_TRUE(plan.cell && plan.cell_plan);
  const Cell& cell = *plan.cell;
  const CellPlan& cp = *plan.cell_plan;
  ASSERT_TRUE(cp.timing.accelerated());
  const fs::path dir = temp_dir("timed");
  (void)write_plan(dir / "plan.json", part, plan);
  const std::regex speed_re(R"(CONST speeddata sl_v(\d+)_w(\d+) := \[(\d+),(\d+),(\d+),(\d+)\];)");
  const std::regex time_re(R"(! ([0-9.]+) s)"), wait_re(R"(WaitTime ([0-9.]+);)");
  for (std::size_t t = 0; t < plan.programs.size(); ++t) {
    const auto& prog = plan.programs[t];
    const int robot = t == 0 ? cell.scanner.robot : (cell.scanner.robot == 0 ? 1 : 0);
    ASSERT_TRUE(prog.timed);
    const std::string text = read_text(dir / (prog.task + ".mod"));
    std::size_t moves = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), speed_re);
         it != std::sregex_iterator(); ++it, ++moves) {
      const std::size_t l = std::stoul((*it)[1]), w = std::stoul((*it)[2]);
      ASSERT_LT(l, prog.legs.size());
      ASSERT_LT(w, prog.legs[l].size());
      const auto& profile = cp.cycle.legs[l].profile;
      double peak = 0;  // m/s, 1 ms central differences over the move
      for (double u = profile.waypoint_times[w - 1]; u <= profile.waypoint_times[w]; u += 1e-3) {
        const double a = std::max(0.0, u - 5e-4), b = std::min(profile.seconds, u + 5e-4);
        const Vec3
            pa = cell.world_T_tool0(motion::sample_leg(profile, a).position, robot).translation(),
            pb = cell.world_T_tool0(motion::sample_leg(profile, b).position, robot).translation();
        peak = std::max(peak, (pb - pa).norm() / (b - a));
      }
      const double v_tcp = std::stod((*it)[3]);
      EXPECT_EQ(v_tcp, std::max(1.0, std::ceil(1000 * prog.legs[l][w].tcp_speed - 1e-9)));
      EXPECT_GE(v_tcp, 1000 * peak * 0.995) << prog.task << " leg " << l << " move " << w;
      EXPECT_LE(v_tcp, 1000 * peak * 1.01 + 1) << prog.task << " leg " << l << " move " << w;
    }
    std::size_t expected_moves = 0;
    for (const auto& leg : prog.legs) expected_moves += leg.size() - 1;
    EXPECT_EQ(moves, expected_moves);
    double timed = 0;
    for (auto it = std::sregex_iterator(text.begin(), text.end(), time_re);
         it != std::sregex_iterator(); ++it)
      timed += std::stod((*it)[1]);
    EXPECT_NEAR(timed, cp.cycle.motion_seconds, 1e-3 * double(expected_moves));
    if (t == 0) {  // the scanner task dwells settle + wait = --capture-time at each capture
      double waited = 0;
      for (auto it = std::sregex_iterator(text.begin(), text.end(), wait_re);
           it != std::sregex_iterator(); ++it)
        waited += std::stod((*it)[1]);
      EXPECT_NEAR(waited, 1.5 * double(cp.ordered_views.size()), 1e-9);
      EXPECT_NEAR(cp.cycle.capture_seconds, waited, 1e-9);
    }
  }
  // The CSV's samples (waypoint -1) are the model's positions at their times.
  std::ifstream csv(dir / "plan_trajectory.csv");
  std::string line;
  std::getline(csv, line);
  std::size_t samples = 0;
  double previous = -1;
  std::string previous_robot;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string tok; std::getline(ls, tok, ',');) f.push_back(tok);
    ASSERT_EQ(f.size(), 11u) << line;
    const double time = std::stod(f[1]);
    if (f[0] == previous_robot) EXPECT_GE(time, previous - 1e-9) << line;
    previous = time;
    previous_robot = f[0];
    if (f[3] != "-1" || f[0] != "T_ROB1") continue;
    ++samples;
    const std::size_t l = std::stoul(f[2]);
    double start = 0;  // the leg's start on the program clock
    for (std::size_t k = 0; k < l; ++k) start += cp.cycle.legs[k].total_seconds;
    const auto q = motion::sample_leg(cp.cycle.legs[l].profile, time - start).position;
    for (int j = 0; j < 6; ++j) {
      EXPECT_NEAR(std::stod(f[5 + std::size_t(j)]),
                  rad2deg(q[std::size_t(cell.axis_offset(cell.scanner.robot) + j)]), 2e-3)
          << line;
    }
  }
  EXPECT_GT(samples, std::size_t(cp.cycle.motion_seconds / 0.02) - 2 * cp.legs.size());
  // plan.json states the model beside the cycle time.
  std::ifstream in(dir / "plan.json");
  const auto j = nlohmann::json::parse(in)["cell"]["cycle_time"];
  EXPECT_NEAR(j["total_seconds"].get<double>(), cp.cycle.total_seconds, 1e-9);
  EXPECT_LE(j["lower_bound_seconds"].get<double>(), j["total_seconds"].get<double>());
  EXPECT_GE(j["stop_at_waypoints_seconds"].get<double>(), j["total_seconds"].get<double>() - 1e-9);
  EXPECT_FALSE(j["model"].get<std::string>().empty());
  EXPECT_GE(j["assumptions"].size(), 4u);
  EXPECT_EQ(j["axis_accelerations_deg_s2"].size(), 12u);
  fs::remove_all(dir);
}

}  // namespace sightline
