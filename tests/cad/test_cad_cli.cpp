// CAD files on the command line: example writes them, inspect and plan read them, stdout stays
// clean JSON (OpenCASCADE prints banners unless silenced), bad CAD gives one line and no output.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace fs = std::filesystem;

namespace {

struct CliRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class CadCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("sightline_cad_cli_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  CliRun run(const std::string& args) const {
    const std::string cmd = std::string(SIGHTLINE_CLI) + " " + args + " >" +
                            (dir_ / "out.txt").string() + " 2>" + (dir_ / "err.txt").string();
    const int status = std::system(cmd.c_str());
    CliRun r;
    r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = slurp(dir_ / "out.txt");
    r.err = slurp(dir_ / "err.txt");
    return r;
  }
  fs::path dir_;
};

TEST_F(CadCli, ExampleInspectAndPlanAStepPart) {
  const std::string part = (dir_ / "bored.step").string();
  ASSERT_EQ(run("example --shape bored-box -o " + part).code, 0);
  const CliRun inspect = run("inspect " + part + " --json");
  ASSERT_EQ(inspect.code, 0) << inspect.err;
  const nlohmann::json j = nlohmann::json::parse(inspect.out);  // nothing but JSON on stdout
  EXPECT_EQ(j["format"], "step");
  EXPECT_EQ(j["reader"], "opencascade");
  EXPECT_EQ(j["cad"]["solids"], 1);
  ASSERT_EQ(j["faces"].size(), 7U);
  EXPECT_EQ(j["faces"][6]["surface"], "cylinder");

  const std::string plan = (dir_ / "plan.json").string();
  const CliRun p =
      run("plan " + part + " --delta 3mm --refine 0 --faces 6,2 -o " + plan + " --json");
  ASSERT_EQ(p.code, 0) << p.err;
  const nlohmann::json s = nlohmann::json::parse(p.out);
  ASSERT_EQ(s["input"]["faces"].size(), 7U);
  EXPECT_TRUE(s["input"]["faces"][0]["coverage"].is_null());  // not a target
  EXPECT_GT(s["input"]["faces"][6]["coverage"].get<double>(), 0.5);
  EXPECT_EQ(s["input"]["settings"]["faces"], nlohmann::json::array({6, 2}));
  EXPECT_TRUE(fs::exists(plan));

  // inspect reads the plan back: per face its area, points and coverage by the selected views.
  const CliRun back = run("inspect " + plan + " --json");
  ASSERT_EQ(back.code, 0) << back.err;
  const nlohmann::json b = nlohmann::json::parse(back.out);
  EXPECT_EQ(b["faces"], s["input"]["faces"]);
  const CliRun text = run("inspect " + plan);
  EXPECT_NE(text.out.find("face   6 cylinder"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("face   0 plane"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("not a target"), std::string::npos) << text.out;
}

TEST_F(CadCli, BadCadGivesOneLineAndWritesNothing) {
  const fs::path bad = dir_ / "garbage.step";
  std::ofstream(bad) << "not a STEP file\n";
  const std::string plan = (dir_ / "plan.json").string();
  const CliRun r = run("plan " + bad.string() + " -o " + plan);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find(bad.string() + ": not a readable STEP file"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_FALSE(fs::exists(plan));

  const std::string part = (dir_ / "bored.igs").string();
  ASSERT_EQ(run("example --shape bored-box -o " + part).code, 0);
  const CliRun f = run("plan " + part + " --faces 9 -q -o " + plan);
  EXPECT_NE(f.code, 0);
  EXPECT_NE(f.err.find(part + ": --faces: the part has no face 9"), std::string::npos) << f.err;
  EXPECT_FALSE(fs::exists(plan));
  const CliRun c = run("inspect " + part + " --chordal -1mm");
  EXPECT_NE(c.code, 0);
  EXPECT_NE(c.err.find("--chordal"), std::string::npos) << c.err;
}

}  // namespace
