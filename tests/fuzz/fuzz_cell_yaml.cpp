// libFuzzer harness: a cell YAML (load_cell, docs/cell.md). The input is written to
// scratch/cells/cell.yaml beside a link to the shipped data/robots, so the bundled cells' relative
// robot paths resolve and mutations reach the kinematics, limits and obstacle checks.
#include "fuzz_common.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/robot/cell.hpp"

namespace {
const sightline::TriangleMesh& part() {
  static const sightline::TriangleMesh mesh = sightline::shapes::sphere(0.05, 1);
  return mesh;
}
}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace fs = std::filesystem;
  fs::create_directories(sightline::fuzz::scratch() / "cells");
  std::error_code ec;
  fs::create_directory_symlink(fs::path(SIGHTLINE_SOURCE_DIR) / "data" / "robots",
                               sightline::fuzz::scratch() / "robots", ec);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = sightline::fuzz::write_input("cells/cell.yaml", data, size);
  sightline::fuzz::expect_result_or_error([&] { (void)sightline::load_cell(path, part()); });
  return 0;
}
