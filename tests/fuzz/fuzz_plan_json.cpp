// libFuzzer harness: plan.json read back (viewer::read_plan, the input of view and render).
// A mesh named "part.ply" is written beside the input, so documents naming it pass the
// mesh-exists check and the rest of the document is exercised.
#include "fuzz_common.hpp"
#include "sightline/mesh/mesh_io.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/viewer/plan_file.hpp"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  sightline::save_mesh_ply(sightline::fuzz::scratch() / "part.ply",
                           sightline::shapes::sphere(0.05, 1));
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = sightline::fuzz::write_input("plan.json", data, size);
  sightline::fuzz::expect_result_or_error([&] { (void)sightline::viewer::read_plan(path); });
  return 0;
}
