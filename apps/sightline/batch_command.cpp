// sightline batch: a thin launcher. The catalogue engine is Python on Dask distributed
// (python/sightline/batch.py, docs/batch.md): this replaces the process with the interpreter the
// build was configured with, running `-m sightline.batch` on the build's package, so Ctrl-C and
// the exit code are the engine's own.
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "commands.hpp"

namespace sightline::cli {
namespace {

std::string env_or(const char* name, const char* fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : std::string(fallback);
}

// Whether `dir` holds the package with its compiled module (sightline/_sightline*.so).
bool has_module(const std::filesystem::path& dir) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(dir / "sightline" / "batch.py", ec)) return false;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "sightline", ec))
    if (entry.path().filename().string().rfind("_sightline", 0) == 0) return true;
  return false;
}

}  // namespace

int run_batch(const std::vector<std::string>& args) {
  // SIGHTLINE_PYTHON / SIGHTLINE_PYTHONPATH override the build's interpreter and package folder.
  const std::string python = env_or("SIGHTLINE_PYTHON", SIGHTLINE_PYTHON);
  const std::string dir = env_or("SIGHTLINE_PYTHONPATH", SIGHTLINE_PYTHON_DIR);
  if (!has_module(dir)) {
    std::fprintf(stderr,
                 "sightline: error: batch needs the Python module: %s/sightline/ has no "
                 "batch.py and _sightline module (build the target _sightline; docs/batch.md)\n",
                 dir.c_str());
    return 1;
  }
  const char* old = std::getenv("PYTHONPATH");
  const std::string path = old && *old ? dir + ":" + old : dir;
  setenv("PYTHONPATH", path.c_str(), 1);
  // -P: the working folder is not put on sys.path (a sightline/ folder there cannot shadow the
  // build's package).
  std::vector<std::string> words = {python, "-P", "-m", "sightline.batch"};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  std::fflush(nullptr);
  execvp(argv[0], argv.data());
  std::fprintf(stderr, "sightline: error: batch: cannot run %s: %s\n", python.c_str(),
               std::strerror(errno));
  return 1;
}

}  // namespace sightline::cli
