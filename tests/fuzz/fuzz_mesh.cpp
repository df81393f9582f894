// libFuzzer harness: the mesh readers and cleaning (load_mesh), one binary per format; the
// extension comes from SIGHTLINE_FUZZ_EXT (".ply", ".obj", ".stl", ".off").
#include "fuzz_common.hpp"
#include "sightline/mesh/mesh_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path =
      sightline::fuzz::write_input(std::string("input") + SIGHTLINE_FUZZ_EXT, data, size);
  sightline::fuzz::expect_result_or_error([&] {
    sightline::MeshLoadOptions options;
    options.orient = size % 2 == 1;  // both cleaning paths
    (void)sightline::load_mesh(path, options);
  });
  return 0;
}
