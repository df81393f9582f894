// libFuzzer harness: a views JSON (io::read_views_json, the input of `sightline simulate`).
#include "fuzz_common.hpp"
#include "sightline/io/views_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = sightline::fuzz::write_input("views.json", data, size);
  sightline::fuzz::expect_result_or_error([&] { (void)sightline::io::read_views_json(path); });
  return 0;
}
