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

/// Convenience: writes `content` atomically.
void write_text_atomically(const std::filesystem::path& path, const std::string& content);

}  // namespace sightline::io
