// libFuzzer harness: a sensor YAML (load_scanner_yaml, docs/sensors.md).
#include "fuzz_common.hpp"
#include "sightline/sensor/scanner.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = sightline::fuzz::write_input("sensor.yaml", data, size);
  sightline::fuzz::expect_result_or_error([&] { (void)sightline::load_scanner_yaml(path); });
  return 0;
}
