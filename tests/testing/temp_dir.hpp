// A fresh, empty folder under the system's temporary directory for one test.
#pragma once

#include <filesystem>
#include <string>

namespace sightline::test_data {

inline std::filesystem::path temp_dir(const std::string& name) {
  const std::filesystem::path d = std::filesystem::temp_directory_path() / ("sightline_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace sightline::test_data
