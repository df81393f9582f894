// Wavefront OBJ reader: "v" and "f" lines (other statements ignored); polygons fan-triangulated;
// indices 1-based, negative ones relative to the vertices read so far; v/vt/vn forms; any line
// endings.
#include "mesh/mesh_readers.hpp"

namespace sightline::mesh_detail {

RawMesh read_obj(std::string_view data) {
  RawMesh mesh;
  LineCursor lines(data);
  std::string_view line;
  std::vector<std::int64_t> poly;
  std::size_t face_no = 0;
  // The largest forward reference (a positive index beyond the vertices read so far) is checked
  // against the final vertex count at the end.
  std::int64_t worst_forward = -1;
  std::size_t worst_face = 0;
  std::size_t worst_line = 0;
  while (lines.next(line)) {
    LineTokens tk(line);
    const std::string_view kw = tk.next();
    if (kw == "v") {
      Vec3 p;
      for (int a = 0; a < 3; ++a) {
        const std::string_view s = tk.next();
        if (s.empty()) {
          throw Error("line " + std::to_string(lines.line()) + ": vertex " +
                      std::to_string(mesh.vertices.size()) + " has fewer than 3 coordinates");
        }
        if (!parse_double(s, p[a])) {
          throw Error("line " + std::to_string(lines.line()) + ": " + quoted(s) +
                      " is not a number");
        }
      }
      mesh.vertices.push_back(p);
    } else if (kw == "f" || kw == "fo") {
      poly.clear();
      const auto nv = static_cast<std::int64_t>(mesh.vertices.size());
      for (std::string_view s = tk.next(); !s.empty(); s = tk.next()) {
        const std::string_view first = s.substr(0, s.find('/'));
        std::int64_t i = 0;
        if (!parse_int(first, i)) {
          throw Error("line " + std::to_string(lines.line()) + ": bad face index " + quoted(s));
        }
        std::int64_t idx = 0;
        if (i > 0) {
          idx = i - 1;
          if (idx >= nv && i > worst_forward) {
            worst_forward = i;
            worst_face = face_no;
            worst_line = lines.line();
          }
        } else if (i < 0) {
          idx = nv + i;
          if (idx < 0) {
            throw Error(
                "line " + std::to_string(lines.line()) + ": " +
                index_problem("face " + std::to_string(face_no), i, static_cast<std::size_t>(nv)));
          }
        } else {
          throw Error("line " + std::to_string(lines.line()) + ": face " + std::to_string(face_no) +
                      " has index 0 (OBJ indices start at 1)");
        }
        if (idx > std::numeric_limits<std::uint32_t>::max()) {
          throw Error(
              "line " + std::to_string(lines.line()) + ": " +
              index_problem("face " + std::to_string(face_no), i, static_cast<std::size_t>(nv)));
        }
        poly.push_back(idx);
      }
      if (poly.size() < 3) {
        ++mesh.short_faces;
      } else {
        const auto c = [&](std::size_t j) { return static_cast<std::uint32_t>(poly[j]); };
        for (std::size_t j = 1; j + 1 < poly.size(); ++j) {
          mesh.triangles.push_back({c(0), c(j), c(j + 1)});
        }
      }
      ++face_no;
    }
  }
  if (worst_forward > static_cast<std::int64_t>(mesh.vertices.size())) {
    throw Error(
        "line " + std::to_string(worst_line) + ": " +
        index_problem("face " + std::to_string(worst_face), worst_forward, mesh.vertices.size()));
  }
  return mesh;
}

}  // namespace sightline::mesh_detail
