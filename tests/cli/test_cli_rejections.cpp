// Bad input as users type it, table-driven: every case must exit non-zero with exactly one line
// on stderr (no progress: -q where the command takes it), naming the file or the flag and the
// problem, and write nothing (the scratch folder is compared file by file before and after).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "sightline/mesh/mesh_io.hpp"
#include "sightline/mesh/shapes.hpp"

namespace fs = std::filesystem;
using namespace sightline;

namespace {

struct Case {
  const char* name;      // the test's name
  const char* args;      // {d} = the scratch folder, {data} = the source tree's data/
  const char* expected;  // must appear in the error line
};

// clang-format off
const Case kCases[] = {
  // ---- mesh files (inspect)
  {"InspectMissing", "inspect {d}/missing.ply", "missing.ply: no such file"},
  {"InspectEmpty", "inspect {d}/empty.ply", "empty.ply: the file is empty"},
  {"InspectFolder", "inspect {d}/models_ok", "models_ok: is a directory"},
  {"InspectFifo", "inspect {d}/fifo.ply", "fifo.ply: not a regular file"},
  {"InspectNoExtension", "inspect {d}/noext", "noext: unknown mesh format"},
  {"InspectUnknownExtension", "inspect {d}/part.xyz123", "unknown mesh format '.xyz123'"},
  {"InspectNotPly", "inspect {d}/garbage.ply", "garbage.ply: "},
  {"InspectEscapeBytes", "inspect {d}/esc.ply", "\\x1b[31mjunk"},
  {"InspectTruncatedBinary", "inspect {d}/trunc.ply", "trunc.ply: "},
  {"InspectIndexOutOfRange", "inspect {d}/badidx.ply", "face 0 has index 7"},
  {"InspectIndexBeyondInt64", "inspect {d}/hugeidx.ply", "face 0 has index 4e+102"},
  {"InspectNanVertex", "inspect {d}/nan.obj", "non-finite"},
  {"InspectStlJunk", "inspect {d}/junk.stl", "expected 'vertex'"},
  {"InspectOffBadCount", "inspect {d}/badcount.off", "bad count"},
  {"InspectOffHugeCount", "inspect {d}/hugecount.off", "bad count"},
  {"InspectOnlyShortFaces", "inspect {d}/short.off", "fewer than 3 vertices"},
  {"InspectOnlyDegenerate", "inspect {d}/degen.obj", "no triangles left"},
  {"InspectObjIndexZero", "inspect {d}/zero.obj", "index 0"},
  {"InspectBadUnits", "inspect {d}/cup.ply --units furlong", "--units"},
  {"InspectNegativeFit", "inspect {d}/cup.ply --fit=-1mm", "--fit"},
  {"InspectFitUnknownUnit", "inspect {d}/cup.ply --fit 5parsecs", "--fit '5parsecs': unknown length unit"},
  {"InspectTwoMeshes", "inspect {d}/cup.ply {d}/cup.ply", "cup.ply"},
  {"InspectNoMesh", "inspect", "mesh"},
  // ---- sampling and the spec (sample)
  {"SampleFinerThanSensor", "sample {d}/cup.ply --delta 0.05mm -o {d}/o.ply -q", "--delta 0.05 mm is finer"},
  {"SampleNegativeDelta", "sample {d}/cup.ply --delta=-1mm -o {d}/o.ply -q", "--delta"},
  {"SampleDeltaNotANumber", "sample {d}/cup.ply --delta abc -o {d}/o.ply -q", "--delta"},
  {"SampleDeltaZero", "sample {d}/cup.ply --delta 0 -o {d}/o.ply -q", "--delta"},
  {"SampleMissingFolder", "sample {d}/cup.ply -o {d}/nofolder/o.ply -q", "nofolder"},
  {"SampleOntoFolder", "sample {d}/cup.ply -o {d}/models_ok -q", "models_ok"},
  {"SampleNoOutput", "sample {d}/cup.ply -q", "-o"},
  {"SampleMillimetresReadAsMetres", "sample {d}/cup.ply --units m -o {d}/o.ply -q", "check --units"},
  {"SampleSmallerThanDelta", "sample {d}/cup.ply --fit 0.5mm -o {d}/o.ply -q", "below --delta"},
  {"SampleHugeCoordinates", "sample {d}/huge.ply -o {d}/o.ply -q", "too large to measure"},
  {"SampleNegativeSeed", "sample {d}/cup.ply --seed=-5 -o {d}/o.ply -q", "--seed"},
  {"SampleSeedTooLarge", "sample {d}/cup.ply --seed 18446744073709551616 -o {d}/o.ply -q", "--seed"},
  {"SampleSeedNotInteger", "sample {d}/cup.ply --seed 1.5 -o {d}/o.ply -q", "--seed"},
  {"SampleNegativeThreads", "sample {d}/cup.ply --threads=-3 -o {d}/o.ply -q", "--threads"},
  {"SampleThreadsNotANumber", "sample {d}/cup.ply --threads many -o {d}/o.ply -q", "--threads"},
  {"SampleUnknownSensor", "sample {d}/cup.ply --sensor nosuch -o {d}/o.ply -q", "nosuch"},
  {"SampleSensorYamlMissingField", "sample {d}/cup.ply --sensor {d}/nofrustum.yaml -o {d}/o.ply -q", "nofrustum.yaml"},
  {"SampleSensorYamlSyntax", "sample {d}/cup.ply --sensor {d}/syntax.yaml -o {d}/o.ply -q", "syntax.yaml"},
  {"SampleSensorYamlUnknownKey", "sample {d}/cup.ply --sensor {d}/typo_sensor.yaml -o {d}/o.ply -q", "typo_sensor.yaml"},
  {"SampleSensorYamlListAsKey", "sample {d}/cup.ply --sensor {d}/listkey_sensor.yaml -o {d}/o.ply -q", "listkey_sensor.yaml: line 2"},
  {"SampleThetaTooLarge", "sample {d}/cup.ply --theta-max 100deg -o {d}/o.ply -q", "--theta-max"},
  {"SampleThetaNegative", "sample {d}/cup.ply --theta-max=-5deg -o {d}/o.ply -q", "--theta-max"},
  {"SampleMissingMesh", "sample {d}/missing.ply -o {d}/o.ply -q", "missing.ply"},
  // ---- views files (simulate)
  {"SimulateMissingViews", "simulate {d}/cup.ply --views {d}/missing.json -q", "missing.json"},
  {"SimulateViewsFolder", "simulate {d}/cup.ply --views {d}/models_ok -q", "models_ok"},
  {"SimulateViewsNotJson", "simulate {d}/cup.ply --views {d}/notjson.json -q", "notjson.json"},
  {"SimulateViewsOutOfRange", "simulate {d}/cup.ply --views {d}/huge.json -q", "huge.json"},
  {"SimulateViewsEmptyList", "simulate {d}/cup.ply --views {d}/emptyviews.json -q", "the list is empty"},
  {"SimulateViewsArray", "simulate {d}/cup.ply --views {d}/array.json -q", "array.json"},
  {"SimulateViewsNoOrientation", "simulate {d}/cup.ply --views {d}/noorient.json -q", "noorient.json"},
  {"SimulateViewsZeroQuaternion", "simulate {d}/cup.ply --views {d}/zeroquat.json -q", "zeroquat.json"},
  {"SimulateViewsShortPosition", "simulate {d}/cup.ply --views {d}/shortpos.json -q", "shortpos.json"},
  {"SimulateNoViews", "simulate {d}/cup.ply -q", "--views"},
  // ---- plan options: refused before any work, naming the flag
  {"PlanCoverageAboveOne", "plan {d}/cup.ply --coverage 1.5 -q", "--coverage"},
  {"PlanCoverageNegative", "plan {d}/cup.ply --coverage=-0.1 -q", "--coverage"},
  {"PlanKappa", "plan {d}/cup.ply --kappa 2 -q", "--kappa"},
  {"PlanMinCov", "plan {d}/cup.ply --min-cov=-1 -q", "--min-cov"},
  {"PlanMethod", "plan {d}/cup.ply --method magic -q", "--method"},
  {"PlanScpTime", "plan {d}/cup.ply --scp-time=-1s -q", "--scp-time"},
  {"PlanTourTime", "plan {d}/cup.ply --tour-time=-1s -q", "--tour-time"},
  {"PlanCertifyTime", "plan {d}/cup.ply --certify --certify-time=-1s -q", "--certify-time"},
  {"PlanCaptureTimeWithoutCell", "plan {d}/cup.ply --capture-time=-1s -q", "--capture-time"},
  {"PlanPathTimeZero", "plan {d}/cup.ply --path-time 0 -q", "--path-time"},
  {"PlanScpTimeUnit", "plan {d}/cup.ply --scp-time 3parsecs -q", "--scp-time"},
  {"PlanDeltaD", "plan {d}/cup.ply --delta-d=-1mm -q", "--delta-d"},
  {"PlanDeltaBeta", "plan {d}/cup.ply --delta-beta=-5deg -q", "--delta-beta"},
  {"PlanRefine", "plan {d}/cup.ply --refine=-1 -q", "--refine"},
  {"PlanRefineStarts", "plan {d}/cup.ply --refine-starts 0 -q", "--refine-starts"},
  {"PlanRaceRounds", "plan {d}/cup.ply --race-rounds=-1 -q", "--race-rounds"},
  {"PlanRefineSampleZero", "plan {d}/cup.ply --refine-sample 0 -q", "--refine-sample"},
  {"PlanRefineSampleNan", "plan {d}/cup.ply --refine-sample nan -q", "--refine-sample"},
  {"PlanRefineSampleCapNegative", "plan {d}/cup.ply --refine-sample-cap=-5 -q", "--refine-sample-cap"},
  {"PlanRefineSampleCapFraction", "plan {d}/cup.ply --refine-sample-cap 2.5 -q", "--refine-sample-cap"},
  {"PlanClimb", "plan {d}/cup.ply --climb=-1 -q", "--climb"},
  {"PlanDepthShift", "plan {d}/cup.ply --depth-shift=-1mm -q", "--depth-shift"},
  {"PlanRefineShift", "plan {d}/cup.ply --refine-shift abc -q", "--refine-shift"},
  {"PlanRefineTilt", "plan {d}/cup.ply --refine-tilt=-5deg -q", "--refine-tilt"},
  {"PlanEvalViews", "plan {d}/cup.ply --eval-views 0 -q", "--eval-views"},
  {"PlanScpRounds", "plan {d}/cup.ply --scp-rounds 0 -q", "--scp-rounds"},
  {"PlanTourRounds", "plan {d}/cup.ply --tour-rounds 0 -q", "--tour-rounds"},
  {"PlanPathIterations", "plan {d}/cup.ply --path-iterations 0 -q", "--path-iterations"},
  {"PlanBoundNodes", "plan {d}/cup.ply --bound-nodes=-1 -q", "--bound-nodes"},
  {"PlanCertifyMethod", "plan {d}/cup.ply --certify-method magic -q", "--certify-method"},
  {"PlanUnknownCell", "plan {d}/cup.ply --cell nosuch -o {d}/p.json -q", "nosuch"},
  {"PlanCellWithoutOutput", "plan {d}/cup.ply --cell abb-dual -q", "--cell needs -o"},
  {"PlanRenderWithoutOutput", "plan {d}/cup.ply --render -q", "--render needs -o"},
  {"PlanOutputMissingFolder", "plan {d}/cup.ply -o {d}/nofolder/p.json -q", "nofolder"},
  {"PlanOutputOntoFolder", "plan {d}/cup.ply -o {d}/models_ok -q", "models_ok"},
  {"PlanCellUnknownKey", "plan {d}/cup.ply --cell {d}/typo_cell.yaml -o {d}/p.json -q", "typo_cell.yaml"},
  {"PlanCellYamlSyntax", "plan {d}/cup.ply --cell {d}/syntax.yaml -o {d}/p.json -q", "syntax.yaml"},
  {"PlanCellListAsKey", "plan {d}/cup.ply --cell {d}/listkey_cell.yaml -o {d}/p.json -q", "listkey_cell.yaml: YAML error at line 1"},
  {"PlanCellMissingUrdf", "plan {d}/cup.ply --cell {d}/nourdf_cell.yaml -o {d}/p.json -q", "nourdf_cell.yaml"},
  {"PlanMissingMesh", "plan {d}/missing.ply -q", "missing.ply"},
  {"PlanBadSensor", "plan {d}/cup.ply --sensor {d}/nofrustum.yaml -q", "nofrustum.yaml"},
  {"PlanSmallerThanDelta", "plan {d}/cup.ply --fit 0.5mm -q", "below --delta"},
  {"PlanUnattainableCoverageRequired", "plan {d}/vessel.ply --delta 4mm --refine 0 --coverage 0.95 --require-coverage -o {d}/p.json -q", "cannot be met"},
  {"PlanCoverageMissingValue", "plan {d}/cup.ply --coverage", "--coverage"},
  {"PlanUnknownFlag", "plan {d}/cup.ply --bogus", "--bogus"},
  {"PlanDeltaNegativeUnits", "plan {d}/cup.ply --delta=-1 -q", "--delta"},
  // ---- plans read back (view, render)
  {"ViewMissingPlan", "view {d}/missing.json -o {d}/v.html -q", "missing.json"},
  {"ViewNotJson", "view {d}/notjson.json -o {d}/v.html -q", "notjson.json"},
  {"ViewNotAPlan", "view {d}/array.json -o {d}/v.html -q", "array.json"},
  {"ViewPlanMeshMissing", "view {d}/nomesh_plan.json -o {d}/v.html -q", "nomesh_plan.json"},
  {"ViewOutputMissingFolder", "view {d}/plan.json -o {d}/nofolder/v.html -q", "nofolder"},
  {"ViewNoOutput", "view {d}/plan.json -q", "-o"},
  {"RenderZeroSize", "render {d}/plan.json -o {d}/r.png --size 0x0 -q", "--size"},
  {"RenderSizeNotANumber", "render {d}/plan.json -o {d}/r.png --size big -q", "--size"},
  {"RenderViewOutOfRange", "render {d}/plan.json -o {d}/r.png --camera view:99 -q", "view:99"},
  {"RenderUnknownCamera", "render {d}/plan.json -o {d}/r.png --camera bogus -q", "--camera"},
  {"RenderOntoFolder", "render {d}/plan.json -o {d}/models_ok -q", "models_ok"},
  // ---- benchmarks
  {"BenchMissingFolder", "bench --models {d}/nomodels --out {d}/b -q", "nomodels"},
  {"BenchNoMeshes", "bench --models {d}/models_empty --out {d}/b -q", "no meshes"},
  {"BenchOnlyTypo", "bench --models {d}/models_ok --only cupp --out {d}/b -q", "no mesh named 'cupp'"},
  {"BenchBadModel", "bench --models {d}/models_bad --out {d}/b -q", "bad.ply"},
  {"BenchRunsZero", "bench --models {d}/models_ok --runs 0 --out {d}/b -q", "--runs"},
  {"BenchUnknownMethod", "bench --models {d}/models_ok --methods magic --out {d}/b -q", "magic"},
  // ---- generated examples
  {"ExampleUnknownShape", "example --shape blob -o {d}/e.ply", "blob"},
  {"ExampleNotPly", "example --shape cup -o {d}/e.obj", "e.obj"},
  {"ExampleMissingFolder", "example --shape cup -o {d}/nofolder/e.ply", "nofolder"},
  // ---- the command line itself
  {"UnknownSubcommand", "plna {d}/cup.ply", "unknown command 'plna'"},
  {"NoSubcommand", "", "subcommand"},
};
// clang-format on

struct CliRun {
  int code = -1;
  std::string err;
};

CliRun run(const std::string& args) {
  static int counter = 0;
  const fs::path err_file =
      fs::temp_directory_path() /
      ("sightline_rej_err_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
  const std::string cmd =
      std::string(SIGHTLINE_CLI) + " " + args + " </dev/null >/dev/null 2>" + err_file.string();
  CliRun r;
  const int status = std::system(cmd.c_str());
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_file);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  fs::remove(err_file);
  return r;
}

void write(const fs::path& p, const std::string& content) {
  std::ofstream out(p, std::ios::binary);
  out << content;
}

// Every file under `dir` with its size and modification time: "nothing written" means equal.
std::map<std::string, std::string> listing(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    struct stat st {};
    ::lstat(e.path().c_str(), &st);
    out[e.path().string()] = std::to_string(st.st_size) + "@" + std::to_string(st.st_mtim.tv_sec) +
                             "." + std::to_string(st.st_mtim.tv_nsec);
  }
  return out;
}

class CliRejects : public ::testing::TestWithParam<Case> {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("sightline_rejections_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    const fs::path& d = dir_;
    TriangleMesh cup = shapes::cup(0.06, 0.12, 0.004, 32);
    cup.transform(1000.0, Vec3::Zero());  // millimetres
    save_mesh_ply(d / "cup.ply", cup);
    TriangleMesh vessel = shapes::sphere(0.06, 2);  // a sphere sealed inside a sphere
    vessel.append(shapes::sphere(0.03, 2));
    vessel.transform(1000.0, Vec3::Zero());
    save_mesh_ply(d / "vessel.ply", vessel);
    write(d / "empty.ply", "");
    write(d / "noext", "ply\n");
    write(d / "part.xyz123", "data");
    write(d / "garbage.ply", "\x7f\x45LF not a mesh at all");
    write(d / "esc.ply", "ply\nformat ascii 1.0\n\x1b[31mjunk\x01\n");
    const std::string header =
        "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty "
        "float y\nproperty float z\nelement face 1\nproperty list uchar int "
        "vertex_indices\nend_header\n";
    write(d / "trunc.ply", header + std::string(20, '\0'));
    write(d / "badidx.ply",
          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
          "float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 "
          "0\n0 1 0\n3 0 1 7\n");
    write(d / "hugeidx.ply",
          "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty "
          "float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 "
          "0\n0 1 0\n3 0 1 4e102\n");
    write(d / "nan.obj", "v 0 0 0\nv 1 0 nan\nv 0 1 0\nf 1 2 3\n");
    write(d / "junk.stl", "solid x\n facet normal 0 0 1\n outer loop\n junk\n");
    write(d / "badcount.off", "OFF\nthree 1 0\n");
    write(d / "hugecount.off", "OFF\n1e300 1 0\n");
    write(d / "short.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n1 2\n");
    write(d / "degen.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    write(d / "zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n");
    write(d / "huge.ply",
          "ply\nformat ascii 1.0\nelement vertex 4\nproperty double x\nproperty double y\nproperty "
          "double z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n"
          "1e200 0 0\n0 1e200 0\n0 0 1e200\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
    ::mkfifo((d / "fifo.ply").c_str(), 0600);
    // Views files.
    write(d / "notjson.json", "{ this is not json");
    write(d / "huge.json",
          R"({"views": [{"position": [1e999, 0, 0], "orientation": [0, 0, 0, 1]}]})");
    write(d / "emptyviews.json", R"({"views": []})");
    write(d / "array.json", "[1, 2, 3]");
    write(d / "noorient.json", R"({"views": [{"position": [0, 0, 0.5]}]})");
    write(d / "zeroquat.json",
          R"({"views": [{"position": [0, 0, 0.5], "orientation": [0, 0, 0, 0]}]})");
    write(d / "shortpos.json", R"({"views": [{"position": [0, 0], "orientation": [0, 0, 0, 1]}]})");
    // Sensors and cells.
    write(d / "nofrustum.yaml", "name: broken\ndelta_min: 0.0001\nprojector: {}\n");
    write(d / "syntax.yaml", "name: [unclosed\n  : : :\n");
    std::ifstream sensor(fs::path(SIGHTLINE_SOURCE_DIR) / "data/sensors/gocator3520.yaml");
    std::string s((std::istreambuf_iterator<char>(sensor)), {});
    write(d / "typo_sensor.yaml", s + "colour: red\n");
    // Found by fuzzing: a key that is a list made yaml-cpp's conversion error escape raw.
    write(d / "listkey_sensor.yaml", "name: x\n? [a, b]\n: 1\n");
    write(d / "listkey_cell.yaml", "? [a, b]\n: 1\nname: x\n");
    std::ifstream cell(fs::path(SIGHTLINE_SOURCE_DIR) / "data/cells/abb-dual.yaml");
    std::string c((std::istreambuf_iterator<char>(cell)), {});
    const std::string robots = (fs::path(SIGHTLINE_SOURCE_DIR) / "data/robots").string();
    for (std::size_t at; (at = c.find("../robots")) != std::string::npos;) c.replace(at, 9, robots);
    write(d / "typo_cell.yaml", c + "colour: red\n");
    std::string nourdf = c;
    nourdf.replace(nourdf.find("abb_irb4600_60_205.urdf"), 23, "nosuch.urdf");
    write(d / "nourdf_cell.yaml", nourdf);
    // Plans read back: a real one (no cell), and one whose mesh is gone.
    fs::create_directories(d / "models_ok");
    fs::create_directories(d / "models_empty");
    fs::create_directories(d / "models_bad");
    fs::copy_file(d / "cup.ply", d / "models_ok" / "cup.ply");
    fs::copy_file(d / "cup.ply", d / "models_bad" / "a_cup.ply");
    write(d / "models_bad" / "bad.ply", "ply\nformat ascii 1.0\nelement vertex 1\n");
    const std::string plan = "plan " + (d / "cup.ply").string() + " --delta 4mm --refine 0 -q -o " +
                             (d / "plan.json").string();
    ASSERT_EQ(std::system((std::string(SIGHTLINE_CLI) + " " + plan + " >/dev/null").c_str()), 0);
    std::ifstream pf(d / "plan.json");
    std::string doc((std::istreambuf_iterator<char>(pf)), {});
    const std::string mesh = (d / "cup.ply").string();
    doc.replace(doc.find(mesh), mesh.size(), (d / "gone.ply").string());
    write(d / "nomesh_plan.json", doc);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string expand(std::string s) {
    for (std::size_t at; (at = s.find("{d}")) != std::string::npos;)
      s.replace(at, 3, dir_.string());
    return s;
  }

  static fs::path dir_;
};
fs::path CliRejects::dir_;

TEST_P(CliRejects, OneLineNamingTheProblemAndNothingWritten) {
  const Case& c = GetParam();
  const auto before = listing(dir_);
  const CliRun r = run(expand(c.args));
  EXPECT_NE(r.code, 0) << r.err;
  EXPECT_NE(r.code, -1) << "killed by a signal: " << r.err;
  std::size_t lines = 0;
  for (const char ch : r.err) lines += ch == '\n';
  EXPECT_EQ(lines, 1u) << r.err;
  const std::string expected = expand(c.expected);
  EXPECT_NE(r.err.find(expected), std::string::npos)
      << "expected '" << expected << "' in: " << r.err;
  for (const char ch : r.err) {
    const auto b = static_cast<unsigned char>(ch);
    EXPECT_TRUE(ch == '\n' || (b >= 0x20 && b < 0x7f)) << "unprintable byte " << int(b);
  }
  EXPECT_EQ(listing(dir_), before) << "the command wrote or removed files";
}

INSTANTIATE_TEST_SUITE_P(Table, CliRejects, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<Case>& info) {
                           return std::string(info.param.name);
                         });

TEST(CliRejectsTable, HasAtLeastAHundredCases) {
  EXPECT_GE(std::size(kCases), 100u);
}

}  // namespace
