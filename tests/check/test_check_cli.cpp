// The loop through the command line, as a user runs it: plan -> scan -> check -> plan
// --measured on a generated part, and bad input refused with one line naming the file.
#include <gtest/gtest.h>

#include "testing/cli_run.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

using sightline::testing::CliRun;

CliRun run(const std::string& args) {
  return sightline::testing::run_cli(SIGHTLINE_CLI, args);
}

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

void expect_one_line_error(const CliRun& r, const std::string& expect) {
  EXPECT_NE(r.code, 0) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
}

class CheckCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("sightline_check_cli_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
    ASSERT_EQ(run("example --shape cup -o " + (dir_ / "cup.ply").string()).code, 0);
    const CliRun plan =
        run("plan " + (dir_ / "cup.ply").string() + " -o " + (dir_ / "plan.json").string() + " -q");
    ASSERT_EQ(plan.code, 0) << plan.err;
    const CliRun scan = run("scan " + (dir_ / "plan.json").string() + " -o " +
                            (dir_ / "scans").string() + " --subsample 3 --no-noise -q");
    ASSERT_EQ(scan.code, 0) << scan.err;
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string scans() {
    std::string s;
    for (int v = 0; fs::exists(dir_ / fmt(v)); ++v) s += " " + (dir_ / fmt(v)).string();
    return s;
  }
  static std::string fmt(int v) {
    char b[64];
    std::snprintf(b, sizeof b, "scans/view_%03d_scanner.ply", v);
    return b;
  }
  static fs::path dir_;
};
fs::path CheckCli::dir_;

TEST_F(CheckCli, ScanWritesEveryViewInBothFramesAndTheMergedCloud) {
  const json plan = read_json(dir_ / "plan.json");
  const json scan = read_json(dir_ / "scans" / "scan.json");
  const std::size_t views = plan["selected"]["views"].size();
  ASSERT_EQ(scan["views"].size(), views);
  std::size_t total = 0;
  for (const json& v : scan["views"]) {
    EXPECT_TRUE(fs::exists(dir_ / "scans" / v["scanner_file"].get<std::string>()));
    EXPECT_TRUE(fs::exists(dir_ / "scans" / v["part_file"].get<std::string>()));
    EXPECT_EQ(v["error_m"].get<double>(), 0.0);
    total += v["counts"]["points"].get<std::size_t>();
  }
  EXPECT_EQ(scan["totals"]["points"].get<std::size_t>(), total);
  // 29 bytes a point after the header.
  EXPECT_GT(fs::file_size(dir_ / "scans" / "merged_part.ply"), 29 * total);
  EXPECT_LT(fs::file_size(dir_ / "scans" / "merged_part.ply"), 29 * total + 1000);
}

TEST_F(CheckCli, CheckOfThePlansOwnNoiselessScansGivesThePlansCoverage) {
  const CliRun r =
      run("check " + (dir_ / "cup.ply").string() + scans() + " --plan " +
          (dir_ / "plan.json").string() + " -o " + (dir_ / "check.json").string() + " -q");
  ASSERT_EQ(r.code, 0) << r.err;
  const json c = read_json(dir_ / "check.json");
  const double planned = read_json(dir_ / "plan.json")["selected"]["coverage"].get<double>();
  EXPECT_NEAR(c["coverage"]["measured"].get<double>(), planned, 0.005);
  EXPECT_NEAR(c["coverage"]["planned"].get<double>(), planned, 1e-12);
  EXPECT_TRUE(c["aligned"].get<bool>());
  for (const json& v : c["views"]) EXPECT_LT(v["correction_mm"].get<double>(), 0.01);
  EXPECT_TRUE(fs::exists(dir_ / "check_unmeasured.ply"));

  // The gaps: planned from the check, the whole part back to a higher target.
  const CliRun g =
      run("plan " + (dir_ / "cup.ply").string() + " --measured " + (dir_ / "check.json").string() +
          " --coverage 0.95 -o " + (dir_ / "gaps.json").string() + " -q");
  ASSERT_EQ(g.code, 0) << g.err;
  const json gaps = read_json(dir_ / "gaps.json");
  EXPECT_GE(gaps["measured"]["coverage_total"].get<double>(), 0.95);
  EXPECT_TRUE(gaps["measured"]["tour_from_last_pose"].get<bool>());
  EXPECT_GE(gaps["selected"]["count"].get<int>(), 1);

  // A check made on another preparation of the part is refused.
  expect_one_line_error(
      run("plan " + (dir_ / "cup.ply").string() + " --fit 150mm --measured " +
          (dir_ / "check.json").string() + " -o " + (dir_ / "x.json").string() + " -q"),
      "check.json: made on");
}

TEST_F(CheckCli, BadInputIsRefusedWithOneLine) {
  const std::string cup = (dir_ / "cup.ply").string();
  const std::string plan = (dir_ / "plan.json").string();
  const std::string out = (dir_ / "bad.json").string();
  expect_one_line_error(
      run("scan " + (dir_ / "none.json").string() + " -o " + (dir_ / "s2").string() + " -q"),
      "none.json");
  expect_one_line_error(run("scan " + plan + " -o " + (dir_ / "no" / "such").string() + " -q"),
                        "parent folder does not exist");
  expect_one_line_error(
      run("scan " + plan + " -o " + (dir_ / "s3").string() + " --pose-error -2mm -q"),
      "--pose-error");
  {
    std::ofstream(dir_ / "empty.ply") << "ply\nformat ascii 1.0\nelement vertex 0\nproperty float "
                                         "x\nproperty float y\nproperty float z\nend_header\n";
    std::ofstream(dir_ / "nan.ply") << "ply\nformat ascii 1.0\nelement vertex 1\nproperty float "
                                       "x\nproperty float y\nproperty float z\nend_header\n"
                                       "nan 0 0\n";
    std::ofstream(dir_ / "far.ply") << "ply\nformat ascii 1.0\ncomment frame part\nelement vertex "
                                       "3\nproperty float x\nproperty float y\nproperty float "
                                       "z\nend_header\n1 1 1\n1.001 1 1\n1 1.001 1\n";
    std::ofstream(dir_ / "view9.ply")
        << "ply\nformat ascii 1.0\ncomment frame scanner\nelement vertex 1\nproperty float "
           "x\nproperty float y\nproperty float z\nproperty int view\nend_header\n0 0 0.3 9\n";
  }
  expect_one_line_error(
      run("check " + cup + " " + (dir_ / "empty.ply").string() + " -o " + out + " -q"),
      "empty.ply: the scan has no points");
  expect_one_line_error(
      run("check " + cup + " " + (dir_ / "nan.ply").string() + " -o " + out + " -q"),
      "nan.ply: vertex 0 has a non-finite coordinate");
  expect_one_line_error(run("check " + cup + " " + (dir_ / "view9.ply").string() + " --plan " +
                            plan + " -o " + out + " -q"),
                        "view 9 is not in the plan");
  expect_one_line_error(run("check " + cup + " " + (dir_ / fmt(0)).string() + " -o " + out + " -q"),
                        "give --plan");
  EXPECT_FALSE(fs::exists(out));
  // A scan a metre away: ICP does not converge, said so (the report is still written).
  const CliRun far = run("check " + cup + " " + (dir_ / "far.ply").string() + " -o " + out + " -q");
  expect_one_line_error(far, "did not converge");
  ASSERT_TRUE(fs::exists(out));
  EXPECT_FALSE(read_json(out)["aligned"].get<bool>());
}

}  // namespace
