// OFF reader (ASCII): "OFF" (also COFF, NOFF, CNOFF, STOFF: extra per-vertex values are
// ignored), counts "nv nf [ne]" (on the same line as the keyword or the next), nv vertex lines,
// nf face lines "n i1 .. in [colour]". '#' starts a comment.
#include "mesh/mesh_readers.hpp"

namespace sightline::mesh_detail {
namespace {

/// Next line that is not empty after removing a comment.
bool next_content_line(LineCursor& lines, std::string_view& line) {
  while (lines.next(line)) {
    const auto hash = line.find('#');
    if (hash != std::string_view::npos) line = line.substr(0, hash);
    LineTokens probe(line);
    if (!probe.next().empty()) return true;
  }
  return false;
}

}  // namespace

RawMesh read_off(std::string_view data) {
  LineCursor lines(data);
  std::string_view line;
  if (!next_content_line(lines, line)) throw Error("not an OFF file (no header)");
  LineTokens head(line);
  const std::string_view kw = head.next();
  if (kw.size() < 3 || kw.substr(kw.size() - 3) != "OFF" ||
      kw.find_first_not_of("STCNOF") != std::string_view::npos) {
    throw Error("not an OFF file (it does not start with 'OFF')");
  }
  std::string_view rest = head.next();
  if (rest == "BINARY") throw Error("binary OFF is not supported");
  std::int64_t counts[3] = {-1, -1, 0};
  int got = 0;
  auto take_counts = [&](LineTokens& tk, std::string_view first) {
    for (std::string_view s = first; !s.empty() && got < 3; s = tk.next()) {
      if (!parse_int(s, counts[got]) || counts[got] < 0) {
        throw Error("line " + std::to_string(lines.line()) + ": bad count " + quoted(s));
      }
      ++got;
    }
  };
  take_counts(head, rest);
  if (got == 0) {
    if (!next_content_line(lines, line)) throw Error("truncated: no vertex and face counts");
    LineTokens tk(line);
    take_counts(tk, tk.next());
  }
  if (got < 2) throw Error("line " + std::to_string(lines.line()) + ": expected 'nv nf ne'");
  const auto nv = static_cast<std::uint64_t>(counts[0]);
  const auto nf = static_cast<std::uint64_t>(counts[1]);
  // Each vertex line needs at least 6 bytes ("0 0 0\n"), each face line 2: refuse counts the
  // file cannot hold before allocating.
  if (nv > data.size() / 6 + 1 || nf > data.size() / 2 + 1 || 6 * nv + 2 * nf > data.size() + 2) {
    throw Error("truncated: the header declares " + std::to_string(nv) + " vertices and " +
                std::to_string(nf) + " faces but the file has only " + std::to_string(data.size()) +
                " bytes");
  }
  RawMesh mesh;
  mesh.vertices.reserve(nv);
  for (std::uint64_t i = 0; i < nv; ++i) {
    if (!next_content_line(lines, line)) {
      throw Error("truncated: expected " + std::to_string(nv) + " vertices, found " +
                  std::to_string(i));
    }
    LineTokens tk(line);
    Vec3 p;
    for (int a = 0; a < 3; ++a) {
      const std::string_view s = tk.next();
      if (!parse_double(s, p[a])) {
        throw Error("line " + std::to_string(lines.line()) + ": vertex " + std::to_string(i) +
                    (s.empty() ? std::string(" has fewer than 3 coordinates")
                               : ": " + quoted(s) + " is not a number"));
      }
    }
    mesh.vertices.push_back(p);
  }
  std::vector<std::uint32_t> poly;
  for (std::uint64_t f = 0; f < nf; ++f) {
    if (!next_content_line(lines, line)) {
      throw Error("truncated: expected " + std::to_string(nf) + " faces, found " +
                  std::to_string(f));
    }
    LineTokens tk(line);
    std::int64_t n = 0;
    const std::string_view ns = tk.next();
    if (!parse_int(ns, n) || n < 0) {
      throw Error("line " + std::to_string(lines.line()) + ": face " + std::to_string(f) +
                  ": bad vertex count " + quoted(ns));
    }
    poly.clear();
    for (std::int64_t j = 0; j < n; ++j) {
      const std::string_view s = tk.next();
      std::int64_t idx = 0;
      if (s.empty()) {
        throw Error("line " + std::to_string(lines.line()) + ": face " + std::to_string(f) +
                    " lists " + std::to_string(n) + " vertices but has only " + std::to_string(j));
      }
      if (!parse_int(s, idx)) {
        throw Error("line " + std::to_string(lines.line()) + ": face " + std::to_string(f) +
                    ": bad index " + quoted(s));
      }
      if (idx < 0 || static_cast<std::uint64_t>(idx) >= nv) {
        throw Error("line " + std::to_string(lines.line()) + ": " +
                    index_problem("face " + std::to_string(f), idx, nv));
      }
      poly.push_back(static_cast<std::uint32_t>(idx));
    }
    if (poly.size() < 3) {
      ++mesh.short_faces;
      continue;
    }
    for (std::size_t j = 1; j + 1 < poly.size(); ++j) {
      mesh.triangles.push_back({poly[0], poly[j], poly[j + 1]});
    }
  }
  return mesh;
}

}  // namespace sightline::mesh_detail
