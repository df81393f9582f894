// STL reader, ASCII and binary. A file is binary when its size is exactly 84 + 50 * (the
// triangle count at byte 80), even if it starts with "solid" (many exporters write that);
// otherwise it is ASCII if it starts with "solid", and a binary file of the wrong size if not.
// STL has no shared vertices: every facet gets three new ones (cleaning merges them).
#include <bit>
#include <cstring>

#include "mesh/mesh_readers.hpp"

namespace sightline::mesh_detail {
namespace {

std::uint32_t le_u32(const char* p) {
  unsigned char b[4];
  std::memcpy(b, p, 4);
  return static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8) |
         (static_cast<std::uint32_t>(b[2]) << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
}

float le_f32(const char* p) {
  return std::bit_cast<float>(le_u32(p));
}

RawMesh read_binary(std::string_view data, std::uint64_t n) {
  RawMesh mesh;
  mesh.vertices.reserve(3 * n);
  mesh.triangles.reserve(n);
  for (std::uint64_t i = 0; i < n; ++i) {
    const char* f = data.data() + 84 + 50 * i + 12;  // skip the normal
    const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
    for (int k = 0; k < 3; ++k) {
      mesh.vertices.emplace_back(le_f32(f + 12 * k), le_f32(f + 12 * k + 4),
                                 le_f32(f + 12 * k + 8));
    }
    mesh.triangles.push_back({base, base + 1, base + 2});
  }
  return mesh;
}

RawMesh read_ascii(std::string_view data) {
  RawMesh mesh;
  TokenCursor tok(data);
  const auto where = [&] { return "line " + std::to_string(tok.line()) + ": "; };
  const auto expect = [&](std::string_view word, std::size_t facet) {
    const std::string_view s = tok.next();
    if (s.empty()) {
      throw Error("truncated: the file ends inside facet " + std::to_string(facet));
    }
    if (s != word) {
      throw Error(where() + "expected " + quoted(word) + ", found " + quoted(s));
    }
  };
  const auto number = [&](std::size_t facet) {
    const std::string_view s = tok.next();
    if (s.empty()) throw Error("truncated: the file ends inside facet " + std::to_string(facet));
    double v = 0.0;
    if (!parse_double(s, v)) throw Error(where() + quoted(s) + " is not a number");
    return v;
  };
  std::size_t facet = 0;
  std::string_view s = tok.next();  // "solid"
  tok.skip_line();                  // the solid's name
  bool ended = false;
  for (s = tok.next(); !s.empty(); s = tok.next()) {
    if (s == "endsolid") {
      tok.skip_line();
      ended = true;
      continue;
    }
    if (s == "solid" && ended) {  // several solids in one file
      tok.skip_line();
      ended = false;
      continue;
    }
    if (s != "facet" || ended) {
      throw Error(where() + "expected 'facet' or 'endsolid', found " + quoted(s));
    }
    expect("normal", facet);
    for (int k = 0; k < 3; ++k) number(facet);
    expect("outer", facet);
    expect("loop", facet);
    const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
    std::uint32_t corners = 0;
    for (;;) {
      const std::string_view w = tok.next();
      if (w.empty()) throw Error("truncated: the file ends inside facet " + std::to_string(facet));
      if (w == "endloop") break;
      if (w != "vertex") {
        throw Error(where() + "expected 'vertex' or 'endloop', found " + quoted(w));
      }
      Vec3 p;
      for (int a = 0; a < 3; ++a) p[a] = number(facet);
      mesh.vertices.push_back(p);
      ++corners;
    }
    expect("endfacet", facet);
    if (corners < 3) {
      // A facet with fewer than three corners is no triangle: dropped and counted (its corners
      // stay unreferenced and cleaning removes them).
      ++mesh.short_faces;
    }
    for (std::uint32_t j = 1; j + 1 < corners; ++j) {
      mesh.triangles.push_back({base, base + j, base + j + 1});
    }
    ++facet;
  }
  if (!ended)
    throw Error("truncated: the ASCII STL has no 'endsolid' after facet " + std::to_string(facet));
  return mesh;
}

bool starts_with_solid(std::string_view data) {
  std::size_t i = 0;
  while (i < data.size() && is_space(data[i])) ++i;
  return data.substr(i, 5) == "solid" && (i + 5 == data.size() || is_space(data[i + 5]));
}

}  // namespace

RawMesh read_stl(std::string_view data) {
  const std::uint64_t size = data.size();
  std::uint64_t n = 0;
  if (size >= 84) {
    n = le_u32(data.data() + 80);
    if (84 + 50 * n == size) return read_binary(data, n);
  }
  if (starts_with_solid(data)) {
    if (size >= 84 && data.find('\0') != std::string_view::npos) {
      throw Error(
          "truncated or corrupt: starts with 'solid' but is not ASCII, and as a binary STL "
          "its header says " +
          std::to_string(n) + " triangles (" + std::to_string(84 + 50 * n) +
          " bytes) but the file has " + std::to_string(size) + " bytes");
    }
    return read_ascii(data);
  }
  if (size < 84) {
    throw Error("truncated: " + std::to_string(size) +
                " bytes is too short for a binary STL (at least 84)");
  }
  throw Error(std::string(84 + 50 * n > size ? "truncated" : "size mismatch") +
              ": the binary STL header says " + std::to_string(n) + " triangles (" +
              std::to_string(84 + 50 * n) + " bytes) but the file has " + std::to_string(size) +
              " bytes");
}

}  // namespace sightline::mesh_detail
