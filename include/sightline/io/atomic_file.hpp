// Output files are never half-written: content goes to a temporary file beside the target, which
// is renamed over it only once complete (rename is atomic on POSIX file systems).
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>

namespace sightline::io {

/// Calls write(stream) on a temporary file next to `path`, then renames it to `path`. If write
/// throws or the stream fails, the temporary is removed, `path` is untouched, and Error is thrown
/// naming `path`.
void write_file_atomically(const std::filesystem::path& path,
                           const std::function<void(std::ostream&)>& write, bool binary = false);

/// Checks, before any work, that `path` can become an output file: its folder exists and `path`
/// is not itself a folder. Throws Error naming `path`.
void check_output_path(const std::filesystem::path& path);

/// Convenience: writes `content` atomically.
void write_text_atomically(const std::filesystem::path& path, const std::string& content);

}  // namespace sightline::io
