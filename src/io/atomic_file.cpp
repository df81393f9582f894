#include "sightline/io/atomic_file.hpp"

#include <fstream>
#include <random>
#include <system_error>

#include "sightline/core/error.hpp"

namespace sightline::io {

void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write, bool binary) {
  namespace fs = std::filesystem;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw Error(
        with_file(path.string(), "cannot write: directory '" + dir.string() + "' does not exist"));
  }
  std::random_device rd;
  std::string tmp_name = ".";  // built piecewise: GCC 12 warns (-Wrestrict) on "lit" + string
  tmp_name += path.filename().string();
  tmp_name += ".tmp";
  tmp_name += std::to_string(rd());
  const fs::path tmp = dir / tmp_name;
  try {
    std::ofstream out(tmp, binary ? std::ios::binary | std::ios::out : std::ios::out);
    if (!out) throw Error(with_file(path.string(), "cannot open for writing"));
    write(out);
    out.flush();
    if (!out) throw Error(with_file(path.string(), "write failed (disk full?)"));
    out.close();
    fs::rename(tmp, path);
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

void write_text_atomically(const std::filesystem::path& path, const std::string& content) {
  write_file_atomically(path, [&](std::ostream& out) { out << content; });
}

void check_output_path(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw Error(with_file(path.string(), "the output folder " + dir.string() + " does not exist"));
  if (fs::is_directory(path, ec)) throw Error(with_file(path.string(), "is a folder, not a file"));
}

}  // namespace sightline::io
