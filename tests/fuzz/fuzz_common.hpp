// Shared by the libFuzzer harnesses (scripts/fuzz.sh, docs/hardening.md). Each harness writes the
// input to a file in a private scratch folder and calls the public reader the command line uses.
// The contract under test: any bytes give a result or a sightline::Error with one printable line;
// any other exception (a raw library message), a crash, a leak, a sanitizer report or an input
// slower than the time limit is a finding.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "sightline/core/error.hpp"

namespace sightline::fuzz {

/// A scratch folder for this process (removed at exit).
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    const char* shm = "/dev/shm";
    std::filesystem::path base = std::filesystem::is_directory(shm)
                                     ? std::filesystem::path(shm)
                                     : std::filesystem::temp_directory_path();
    auto d = base / ("sightline-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch(), ec);
    });
    return d;
  }();
  return dir;
}

/// Writes the fuzzer's bytes to scratch()/name and returns the path.
inline std::filesystem::path write_input(const std::string& name, const std::uint8_t* data,
                                         std::size_t size) {
  const auto path = scratch() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path;
}

/// Runs `read`; a sightline::Error must be one printable line, anything else aborts (a finding).
template <typename F>
void expect_result_or_error(F&& read) {
  try {
    read();
  } catch (const Error& e) {
    for (const char* p = e.what(); *p; ++p) {
      const auto c = static_cast<unsigned char>(*p);
      if (c < 0x20 || c == 0x7f) {
        std::fprintf(stderr, "error message with control byte 0x%02x: %s\n", c, e.what());
        std::abort();
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "raw exception escaped the reader: %s\n", e.what());
    std::abort();
  }
}

}  // namespace sightline::fuzz
