// The one exception type of the library. Its message is a single line that a user can act on,
// naming the file (when there is one) and the problem, e.g. "part.ply: face 12 has index 99 but
// the mesh has 40 vertices". The command line prints it and exits non-zero.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace sightline {

/// `text` with control bytes (below 0x20, and 0x7f) written as \xNN: one printable line,
/// whatever a corrupt file put into it (an escape sequence, a newline). UTF-8 passes unchanged.
/// Appends `ch`, or "\xNN" when `escape` says so.
inline void append_escaped(std::string& out, char ch, bool escape) {
  static constexpr char kHex[] = "0123456789abcdef";
  if (!escape) {
    out += ch;
    return;
  }
  const auto byte = static_cast<unsigned char>(ch);
  out += "\\x";
  out += kHex[byte >> 4];
  out += kHex[byte & 15];
}

[[nodiscard]] inline std::string one_line(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char ch : text) {
    const auto byte = static_cast<unsigned char>(ch);
    append_escaped(out, ch, byte < 0x20 || byte == 0x7f);
  }
  return out;
}

/// Its message is always one printable line (one_line): bytes a file contributed through any
/// path (a YAML scalar, a JSON parser's "last read", a file name) cannot garble the terminal.
class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(one_line(message)) {}
  explicit Error(const char* message) : Error(std::string(message)) {}
};

/// "file: problem" (or just "problem" when file is empty).
[[nodiscard]] inline std::string with_file(const std::string& file, const std::string& problem) {
  return file.empty() ? problem : file + ": " + problem;
}

/// Text taken from a file, fit to quote in a one-line message: in single quotes, bytes outside
/// printable ASCII written as \xNN (so an escape sequence or a newline in a corrupt file cannot
/// garble the terminal or split the line), cut after `max_chars` characters with "...".
[[nodiscard]] inline std::string quoted(std::string_view text, std::size_t max_chars = 40) {
  std::string out = "'";
  std::size_t shown = 0;
  for (const char ch : text) {
    if (shown++ == max_chars) {
      out += "...";
      break;
    }
    const auto byte = static_cast<unsigned char>(ch);
    append_escaped(out, ch, byte < 0x20 || byte >= 0x7f);
  }
  return out + "'";
}

}  // namespace sightline
