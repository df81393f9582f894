// The command line as a user meets it: exit codes, one-line errors naming the file, no partial
// output, machine-readable summaries.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include "testing/cli_run.hpp"

#include <chrono>
#include <csignal>
#include <optional>
#include <thread>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "sightline/mesh/mesh_io.hpp"
#include "sightline/mesh/shapes.hpp"

namespace fs = std::filesystem;
using namespace sightline;

namespace {

using sightline::testing::CliRun;

CliRun run(const std::string& args) {
  return sightline::testing::run_cli(SIGHTLINE_CLI, args);
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sightline_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    TriangleMesh cup = shapes::cup(0.06, 0.12, 0.004, 32);
    cup.transform(1000.0, Vec3::Zero());  // millimetres
    save_mesh_ply(dir_ / "cup.ply", cup);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string p(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

}  // namespace

TEST_F(Cli, VersionAndHelp) {
  EXPECT_EQ(run("--version").code, 0);
  const CliRun h = run("--help");
  EXPECT_EQ(h.code, 0);
  for (const char* sub : {"inspect", "sample", "simulate", "plan", "bench", "example"}) {
    EXPECT_NE(h.out.find(sub), std::string::npos) << sub;
  }
  EXPECT_NE(run("").code, 0);  // a subcommand is required
}

TEST_F(Cli, InspectJsonMatchesGeometry) {
  const CliRun r = run("inspect " + p("cup.ply") + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["boundary_edges"], 0);
  EXPECT_EQ(j["components"], 1);
  EXPECT_NEAR(j["bbox_max_m"][2].get<double>() - j["bbox_min_m"][2].get<double>(), 0.12, 1e-9);
  const CliRun fit = run("inspect " + p("cup.ply") + " --fit 200mm --json");
  const auto jf = nlohmann::json::parse(fit.out);
  EXPECT_NEAR(jf["bbox_max_m"][2].get<double>() - jf["bbox_min_m"][2].get<double>(), 0.2, 1e-9);
}

TEST_F(Cli, BadMeshGivesOneLineErrorNamingTheFile) {
  { std::ofstream(p("empty.stl")); }
  {
    std::ofstream f(p("nan.obj"));
    f << "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n";
  }
  {
    std::ofstream f(p("range.obj"));
    f << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n";
  }
  {
    std::ofstream f(p("part.xyz"));
    f << "1 2 3\n";
  }
  for (const std::string name : {"missing.ply", "empty.stl", "nan.obj", "range.obj", "part.xyz"}) {
    const CliRun r = run("inspect " + p(name));
    EXPECT_NE(r.code, 0) << name;
    EXPECT_NE(r.err.find(name), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

TEST_F(Cli, SampleWritesPointsAndNothingOnFailure) {
  const CliRun r = run("sample " + p("cup.ply") + " --delta 3mm -o " + p("pts.ply") + " --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_GT(j["points"].get<int>(), 100);
  EXPECT_TRUE(fs::exists(p("pts.ply")));
  // The file holds exactly that many vertices (x y z nx ny nz floats after the header).
  const auto size = fs::file_size(p("pts.ply"));
  EXPECT_GT(size, j["points"].get<std::size_t>() * 24);
  const CliRun bad = run("sample " + p("cup.ply") + " --delta 0mm -o " + p("bad.ply"));
  EXPECT_NE(bad.code, 0);
  EXPECT_FALSE(fs::exists(p("bad.ply")));
}

TEST_F(Cli, SimulateViewsFile) {
  {
    // Looking straight down into the cup from 355 mm above its rim (scanner +z = world -z).
    std::ofstream f(p("views.json"));
    f << R"({"views": [{"position": [0, 0, 0.475], "orientation": [1, 0, 0, 0]}]})";
  }
  const CliRun r =
      run("simulate " + p("cup.ply") + " --views " + p("views.json") + " --delta 3mm --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["views"].size(), 1u);
  EXPECT_GT(j["views"][0]["visible"].get<int>(), 0);
  EXPECT_GT(j["rays_cast"].get<int>(), 0);
  {
    std::ofstream f(p("broken.json"));
    f << R"({"views": [{"position": [0, 0], "orientation": [1, 0, 0, 0]}]})";
  }
  const CliRun bad = run("simulate " + p("cup.ply") + " --views " + p("broken.json"));
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("broken.json"), std::string::npos) << bad.err;
}

TEST_F(Cli, PlanWritesDocumentedSchema) {
  const CliRun r = run("plan " + p("cup.ply") + " --delta 3mm -o " + p("plan.json") + " --json -q");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(p("plan.json"));
  const auto j = nlohmann::json::parse(in);
  for (const char* key : {"input", "parameters", "viewpoints", "greedy", "evaluation", "timings"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["evaluation"]["coverage_curve"].size(), 20u);
  const auto& curve = j["evaluation"]["coverage_curve"];
  double sum = 0;
  for (const auto& c : curve) sum += c.get<double>();
  EXPECT_NEAR(j["evaluation"]["auc"].get<double>(), sum / 20, 1e-12);
  EXPECT_EQ(j["evaluation"]["c6"], curve[5]);
  // Every greedy index names a viewpoint.
  for (const auto& g : j["greedy"]["sequence"])
    EXPECT_LT(g.get<std::size_t>(), j["viewpoints"].size());
  // An impossible spec: finer than the sensor resolves: error, no file.
  const CliRun bad = run("plan " + p("cup.ply") + " --delta 0.01mm -o " + p("none.json"));
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.err.find("--delta 0.01 mm is finer than the 0.08 mm"), std::string::npos)
      << bad.err;
  EXPECT_FALSE(fs::exists(p("none.json")));
  // A part smaller than delta_max (the cup fitted to 0.5 mm, 1 mm spacing): no surface to
  // measure at that spacing; one line naming the file and the reason, no file.
  const CliRun tiny =
      run("plan " + p("cup.ply") + " --fit 0.5mm --delta 1mm -o " + p("tiny.json") + " -q");
  EXPECT_NE(tiny.code, 0);
  EXPECT_NE(tiny.err.find("cup.ply"), std::string::npos) << tiny.err;
  EXPECT_NE(tiny.err.find("below --delta"), std::string::npos) << tiny.err;
  EXPECT_NE(tiny.err.find("--units m"), std::string::npos) << tiny.err;
  EXPECT_EQ(std::count(tiny.err.begin(), tiny.err.end(), '\n'), 1) << tiny.err;
  EXPECT_FALSE(fs::exists(p("tiny.json")));
}

TEST_F(Cli, PlanCertifiesTheSetCover) {
  // Both exact methods prove the same optimum, never above the VNS's count.
  std::size_t counts[2] = {0, 0};
  int k = 0;
  for (const char* method : {"branch-and-bound", "integer-program"}) {
    const CliRun r = run("plan " + p("cup.ply") + " --delta 3mm --coverage 0.9 --scp-time 1s " +
                         "--tour-time 1s --certify --certify-method " + method + " -o " +
                         p("certified.json") + " -q");
    ASSERT_EQ(r.code, 0) << r.err;
    std::ifstream in(p("certified.json"));
    const auto j = nlohmann::json::parse(in);
    const auto& exact = j["selected"]["exact"];
    EXPECT_EQ(exact["status"], "optimal") << method;
    counts[k++] = exact["count"].get<std::size_t>();
    EXPECT_EQ(exact["lower_bound"], exact["count"]);
    EXPECT_GE(exact["coverage"].get<double>(), 0.9);
    EXPECT_LE(exact["count"].get<std::size_t>(), j["selected"]["count"].get<std::size_t>());
  }
  EXPECT_EQ(counts[0], counts[1]);
  EXPECT_NE(run("plan " + p("cup.ply") + " --certify-method simplex -o " + p("x.json")).code, 0);
}

TEST_F(Cli, PlanInTheBundledCellWritesRobotPrograms) {
  const CliRun r =
      run("plan " + p("cup.ply") + " --delta 3mm --cell abb-dual --scp-time 2s --tour-time 2s -o " +
          p("plan.json") + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(p("plan.json"));
  const auto j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.contains("cell"));
  EXPECT_EQ(j["cell"]["paths"]["failed"], 0);
  EXPECT_GT(j["cell"]["reachable"].get<int>(), 0);
  EXPECT_GE(j["cell"]["selected"]["coverage"].get<double>(), 0.9);
  for (const char* f : {"T_ROB1.mod", "T_ROB2.mod", "plan_trajectory.csv"}) {
    EXPECT_TRUE(fs::exists(p(f))) << f;
  }
  // One MoveAbsJ per waypoint of the scanner arm's legs.
  std::size_t waypoints = 0;
  for (const auto& leg : j["cell"]["paths"]["legs"]) waypoints += leg["waypoints"].size();
  std::ifstream mod(p("T_ROB1.mod"));
  const std::string text((std::istreambuf_iterator<char>(mod)), {});
  std::size_t moves = 0;
  for (std::size_t at = text.find("MoveAbsJ"); at != std::string::npos;
       at = text.find("MoveAbsJ", at + 1))
    ++moves;
  EXPECT_EQ(moves, waypoints);
}

namespace {

// The plan without what may differ between runs: wall-clock times and the thread count.
void strip_run_dependent(nlohmann::json& j) {
  if (j.is_object()) {
    for (const char* k : {"timings", "search_seconds", "planning_seconds", "sampling_seconds",
                          "bound_seconds", "threads", "programs"})
      j.erase(k);
    for (auto& [key, value] : j.items()) strip_run_dependent(value);
  } else if (j.is_array()) {
    for (auto& v : j) strip_run_dependent(v);
  }
}

// Two busy processes, one per core, for as long as the object lives.
class CpuLoad {
 public:
  explicit CpuLoad(int processes) {
    for (int i = 0; i < processes; ++i) {
      const pid_t pid = ::fork();
      if (pid == 0) {
        volatile unsigned long x = 0;
        for (;;) x = x + 1;  // spins until killed
      }
      if (pid > 0) pids_.push_back(pid);
    }
  }
  ~CpuLoad() {
    for (pid_t pid : pids_) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, nullptr, 0);
    }
  }
  [[nodiscard]] std::size_t running() const { return pids_.size(); }

 private:
  std::vector<pid_t> pids_;
};

}  // namespace

// "Same seed, same plan, whatever the thread count", and whatever the machine load: every search
// stops on its count budgets (or a proved optimum), never on the wall clock.
TEST_F(Cli, SameSeedSamePlanForAnyThreadCountAndLoad) {
  TriangleMesh box = shapes::box_with_cavity(Vec3(0.16, 0.12, 0.1), 0.05, 0.07);
  box.transform(1000.0, Vec3::Zero());
  save_mesh_ply(dir_ / "box.ply", box);
  struct Case {
    std::string mesh, extra;
  };
  const std::vector<Case> cases = {{"cup.ply", "--delta 2mm"},
                                   {"box.ply", "--delta 2mm"},
                                   {"cup.ply", "--delta 3mm --cell abb-dual"}};
  for (std::size_t c = 0; c < cases.size(); ++c) {
    SCOPED_TRACE(cases[c].mesh + " " + cases[c].extra);
    std::vector<nlohmann::json> plans;
    for (int variant = 0; variant < 3; ++variant) {  // 1 thread, 2 threads, 2 threads loaded
      const std::string sub = "run" + std::to_string(c) + "_" + std::to_string(variant);
      fs::create_directories(dir_ / sub);
      const std::string out = p(sub + "/plan.json");
      const std::string threads = variant == 0 ? "1" : "2";
      std::optional<CpuLoad> load;
      if (variant == 2) load.emplace(2);
      const CliRun r = run("plan " + p(cases[c].mesh) + " " + cases[c].extra +
                           " --seed 7 --threads " + threads + " -o " + out + " -q");
      if (variant == 2) ASSERT_EQ(load->running(), 2u);
      load.reset();
      ASSERT_EQ(r.code, 0) << r.err;
      std::ifstream in(out);
      nlohmann::json j = nlohmann::json::parse(in);
      ASSERT_TRUE(j["reproducible"]["deterministic"].get<bool>()) << j["reproducible"].dump();
      strip_run_dependent(j);
      plans.push_back(std::move(j));
    }
    ASSERT_TRUE(plans[0].contains("selected") || plans[0].contains("cell"));
    EXPECT_TRUE(plans[0] == plans[1]) << nlohmann::json::diff(plans[0], plans[1]).dump();
    EXPECT_TRUE(plans[0] == plans[2]) << nlohmann::json::diff(plans[0], plans[2]).dump();
  }
}

TEST_F(Cli, PlanInTheKukaAndFanucCellsWritesKrlTpAndRosFiles) {
  struct Case {
    const char* cell;
    const char* controller;
    std::vector<std::string> programs;  // besides the CSV and the ROS files
    const char* target;                 // what starts one joint target in the program text
  };
  const Case cases[] = {{"kuka-turntable", "kuka", {"plan.src", "plan.dat"}, "DECL E6AXIS XP"},
                        {"fanuc-fixed", "fanuc", {"PLAN.ls"}, "P["}};
  for (const Case& c : cases) {
    const CliRun r = run("plan " + p("cup.ply") + " --delta 3mm --cell " + c.cell +
                         " --scp-time 2s --tour-time 2s -o " + p("plan.json") + " -q");
    ASSERT_EQ(r.code, 0) << c.cell << ": " << r.err;
    std::ifstream in(p("plan.json"));
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(j["cell"]["controller"], c.controller);
    EXPECT_EQ(j["cell"]["paths"]["failed"], 0) << c.cell;
    std::vector<std::string> listed;
    for (const auto& f : j["cell"]["programs"])
      listed.push_back(fs::path(f.get<std::string>()).filename());
    std::vector<std::string> want = c.programs;
    for (const char* f : {"plan_trajectory.csv", "plan_views_part.yaml",
                          "plan_views_base_link.yaml", "plan_trajectory_T_ROB1.yaml"})
      want.emplace_back(f);
    for (const auto& f : want) {
      EXPECT_TRUE(fs::exists(p(f))) << c.cell << " " << f;
      EXPECT_NE(std::find(listed.begin(), listed.end(), f), listed.end()) << c.cell << " " << f;
    }
    // One joint target per waypoint of the legs; one pose per selected view.
    std::size_t waypoints = 0;
    for (const auto& leg : j["cell"]["paths"]["legs"]) waypoints += leg["waypoints"].size();
    std::ifstream prog(p(c.programs.back()));  // plan.dat or PLAN.ls: the joint targets
    const std::string text((std::istreambuf_iterator<char>(prog)), {});
    std::size_t targets = 0;
    for (std::size_t at = text.find(std::string("\n") + c.target); at != std::string::npos;
         at = text.find(std::string("\n") + c.target, at + 1))
      ++targets;
    EXPECT_EQ(targets, waypoints) << c.cell;
    std::ifstream poses(p("plan_views_part.yaml"));
    const std::string ptext((std::istreambuf_iterator<char>(poses)), {});
    std::size_t items = 0;
    for (std::size_t at = ptext.find("- position:"); at != std::string::npos;
         at = ptext.find("- position:", at + 1))
      ++items;
    EXPECT_EQ(items, j["cell"]["selected"]["count"].get<std::size_t>()) << c.cell;
    for (const auto& f : want) fs::remove(p(f));
  }
}

// Ctrl-C stops a long plan: the process ends soon after the signal with exit code 130, says so on
// stderr, and writes nothing.
TEST_F(Cli, InterruptStopsAPlanAndWritesNothing) {
  TriangleMesh big = shapes::cup(0.06, 0.12, 0.004, 32);
  big.transform(4000.0, Vec3::Zero());  // a 480 mm cup, in millimetres: several seconds at 1 mm
  save_mesh_ply(dir_ / "big.ply", big);
  const std::string err = p("interrupt.err");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::freopen(err.c_str(), "w", stderr);
    std::freopen("/dev/null", "w", stdout);
    const std::string mesh = p("big.ply"), out = p("big_plan.json");
    ::execl(SIGHTLINE_CLI, SIGHTLINE_CLI, "plan", mesh.c_str(), "--delta", "1mm", "-o", out.c_str(),
            static_cast<char*>(nullptr));
    std::_Exit(127);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "the plan finished before the interrupt";
  const auto sent = std::chrono::steady_clock::now();
  ::kill(pid, SIGINT);
  ::waitpid(pid, &status, 0);
  const double after =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_LT(after, 3.0);  // target 1 s; generous on a loaded machine
  std::ifstream e(err);
  const std::string text((std::istreambuf_iterator<char>(e)), {});
  EXPECT_NE(text.find("interrupted; nothing was written"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(p("big_plan.json")));
  for (const auto& f : fs::directory_iterator(dir_))
    EXPECT_EQ(f.path().string().find(".tmp"), std::string::npos) << f.path();
}

TEST_F(Cli, BadCellFileIsAOneLineErrorAndNoPlan) {
  {
    std::ofstream f(p("bad_cell.yaml"));
    f << "name: broken\nrobots:\n  - name: arm\n    urdf: missing.urdf\n    opw: irb6700_235_265\n";
  }
  const CliRun r = run("plan " + p("cup.ply") + " --delta 3mm --cell " + p("bad_cell.yaml") +
                       " -q -o " + p("none.json"));
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("bad_cell.yaml"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(p("none.json")));
}

TEST_F(Cli, BenchWritesTheTableAndRejectsAnUnknownModel) {
  // The generated cup as a one-model benchmark: JSON, the Table II layout and the plot; a typo
  // in --only is a one-line error naming the folder and the name, with no output folder.
  const CliRun typo = run("bench --models " + dir_.string() + " --only cupp --out " +
                          p("bench_typo") + " --methods sparse --runs 1");
  EXPECT_NE(typo.code, 0);
  EXPECT_NE(typo.err.find("no mesh named 'cupp'"), std::string::npos) << typo.err;
  EXPECT_EQ(std::count(typo.err.begin(), typo.err.end(), '\n'), 1) << typo.err;
  EXPECT_FALSE(fs::exists(p("bench_typo")));
  const CliRun ok = run("bench --models " + dir_.string() + " --only cup --out " + p("bench") +
                        " --methods sparse --runs 2 --delta 3mm -q");
  ASSERT_EQ(ok.code, 0) << ok.err;
  std::ifstream in(p("bench/bench.json"));
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["runs"].size(), 2u);
  for (const auto& r : j["runs"]) {
    EXPECT_EQ(r["method"], "sparse");
    EXPECT_EQ(r["evaluation"]["coverage_curve"].size(), 20u);
  }
  std::ifstream table(p("bench/table2.md"));
  const std::string md((std::istreambuf_iterator<char>(table)), {});
  for (const char* row : {"| sparse | C2 |", "| sparse | C4 |", "| sparse | C6 |",
                          "| sparse | AUC |", "| sparse | T (s) |"}) {
    EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  }
  EXPECT_GT(fs::file_size(p("bench/coverage_curves.png")), 1000u);
}
