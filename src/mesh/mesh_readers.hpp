// Internal to sightline_mesh: the per-format readers behind load_mesh. Each reader parses the
// whole file content (already in memory) into a raw indexed mesh in file units, checks every
// index against the vertex count and every count against the data size, and throws
// sightline::Error with the problem only (load_mesh prefixes the file name).
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "sightline/core/error.hpp"
#include "sightline/core/geometry.hpp"

namespace sightline::mesh_detail {

/// Raw reader output: triangles may still be degenerate (counted by cleaning); a face with fewer
/// than three corners is not a triangle at all: it is dropped and counted in short_faces. Indices
/// are in range.
struct RawMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::size_t short_faces = 0;
};

RawMesh read_ply(std::string_view data);
RawMesh read_obj(std::string_view data);
RawMesh read_stl(std::string_view data);
RawMesh read_off(std::string_view data);
/// Any format assimp supports (other than the four above, which have own readers).
RawMesh read_with_assimp(const std::filesystem::path& path);
/// True when assimp has an importer for this extension (".glb", with the dot, lower case).
bool assimp_supports(const std::string& extension);

// ---- small parsing helpers shared by the text readers ----

/// Parses a whole token as a double. Accepts a leading '+'; a value out of double's range
/// becomes +-inf (so that the non-finite check names the vertex).
inline bool parse_double(std::string_view tok, double& out) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  if (tok.empty()) return false;
  const char* first = tok.data();
  const char* last = tok.data() + tok.size();
  const auto [ptr, ec] = std::from_chars(first, last, out);
  if (ec == std::errc::result_out_of_range && ptr == last) {
    // Overflow (1e999) or underflow (1e-999): decide by the exponent's sign.
    const auto e = tok.find_first_of("eE");
    const bool tiny = e != std::string_view::npos && e + 1 < tok.size() && tok[e + 1] == '-';
    const bool negative = tok.front() == '-';
    out = tiny ? 0.0 : (negative ? -1.0 : 1.0) * std::numeric_limits<double>::infinity();
    return true;
  }
  return ec == std::errc() && ptr == last;
}

/// Parses a whole token as an integer (also accepts an integral decimal such as "3.0").
inline bool parse_int(std::string_view tok, std::int64_t& out) {
  if (!tok.empty() && tok.front() == '+') tok.remove_prefix(1);
  if (tok.empty()) return false;
  const char* last = tok.data() + tok.size();
  const auto [ptr, ec] = std::from_chars(tok.data(), last, out);
  if (ec == std::errc() && ptr == last) return true;
  double d = 0.0;
  // The range check comes first: converting a double beyond int64 (or NaN) is undefined.
  if (!parse_double(tok, d) || !(std::abs(d) <= 9.0e15) ||
      d != static_cast<double>(static_cast<std::int64_t>(d))) {
    return false;
  }
  out = static_cast<std::int64_t>(d);
  return true;
}

inline bool is_space(char c) {
  return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
}

/// Whitespace-separated tokens over a buffer (newlines count as whitespace), with line numbers.
class TokenCursor {
 public:
  explicit TokenCursor(std::string_view data, std::size_t first_line = 1)
      : p_(data.data()), end_(data.data() + data.size()), line_(first_line) {}
  /// The next token, or an empty view at the end of the data.
  std::string_view next() {
    while (p_ < end_ && is_space(*p_)) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
    const char* b = p_;
    while (p_ < end_ && !is_space(*p_)) ++p_;
    return {b, static_cast<std::size_t>(p_ - b)};
  }
  /// Skips to the start of the next line.
  void skip_line() {
    while (p_ < end_ && *p_ != '\n') ++p_;
  }
  [[nodiscard]] std::size_t line() const { return line_; }
  [[nodiscard]] std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }

 private:
  const char* p_;
  const char* end_;
  std::size_t line_;
};

/// Splits a buffer into lines at '\n', '\r\n' or a lone '\r' (mixed endings are fine).
class LineCursor {
 public:
  explicit LineCursor(std::string_view data) : p_(data.data()), end_(data.data() + data.size()) {}
  bool next(std::string_view& line) {
    if (p_ >= end_) return false;
    const char* b = p_;
    while (p_ < end_ && *p_ != '\n' && *p_ != '\r') ++p_;
    line = {b, static_cast<std::size_t>(p_ - b)};
    if (p_ < end_ && *p_ == '\r') ++p_;
    if (p_ < end_ && *p_ == '\n') ++p_;
    ++line_;
    return true;
  }
  /// 1-based number of the line last returned.
  [[nodiscard]] std::size_t line() const { return line_; }

 private:
  const char* p_;
  const char* end_;
  std::size_t line_ = 0;
};

/// Tokens within one line (spaces and tabs).
class LineTokens {
 public:
  explicit LineTokens(std::string_view line) : rest_(line) {}
  std::string_view next() {
    std::size_t i = 0;
    while (i < rest_.size() && is_space(rest_[i])) ++i;
    std::size_t j = i;
    while (j < rest_.size() && !is_space(rest_[j])) ++j;
    const std::string_view tok = rest_.substr(i, j - i);
    rest_.remove_prefix(j);
    return tok;
  }

 private:
  std::string_view rest_;
};

/// "face F has index I but the mesh has N vertices".
inline std::string index_problem(const std::string& what, std::int64_t index, std::size_t nv) {
  return what + " has index " + std::to_string(index) + " but the mesh has " + std::to_string(nv) +
         " vertices";
}

}  // namespace sightline::mesh_detail
