// The one exception type of the library. Its message is a single line that a user can act on,
// naming the file (when there is one) and the problem, e.g. "part.ply: face 12 has index 99 but
// the mesh has 40 vertices". The command line prints it and exits non-zero.
#pragma once

#include <stdexcept>
#include <string>

namespace sightline {

class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "file: problem" (or just "problem" when file is empty).
[[nodiscard]] inline std::string with_file(const std::string& file, const std::string& problem) {
  return file.empty() ? problem : file + ": " + problem;
}

}  // namespace sightline
