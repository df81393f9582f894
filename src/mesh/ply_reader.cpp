// PLY reader: ASCII, binary little and big endian; "face" polygons (fan-triangulated) and
// "tristrips" (vertex_indices with -1 restarting a strip, alternating winding). Other elements
// and properties are skipped.
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>

#include "mesh/mesh_readers.hpp"

namespace sightline::mesh_detail {
namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };
enum class PlyFormat { kAscii, kBinaryLE, kBinaryBE };

std::optional<PlyType> parse_type(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::kInt8;
  if (s == "uchar" || s == "uint8") return PlyType::kUint8;
  if (s == "short" || s == "int16") return PlyType::kInt16;
  if (s == "ushort" || s == "uint16") return PlyType::kUint16;
  if (s == "int" || s == "int32") return PlyType::kInt32;
  if (s == "uint" || s == "uint32") return PlyType::kUint32;
  if (s == "float" || s == "float32") return PlyType::kFloat32;
  if (s == "double" || s == "float64") return PlyType::kFloat64;
  return std::nullopt;
}

std::size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 1;
}

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::kUint8;
  PlyType value_type = PlyType::kFloat32;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> props;
};

/// Reads scalars from the binary body with bounds checks.
class BinaryReader {
 public:
  BinaryReader(std::string_view body, bool big_endian)
      : p_(body.data()),
        end_(body.data() + body.size()),
        swap_(big_endian != (std::endian::native == std::endian::big)) {}

  [[nodiscard]] std::size_t remaining() const { return static_cast<std::size_t>(end_ - p_); }

  /// False when the data ends first.
  bool read(PlyType t, double& out) {
    const std::size_t n = type_size(t);
    if (remaining() < n) return false;
    unsigned char b[8];
    std::memcpy(b, p_, n);
    p_ += n;
    if (swap_) {
      for (std::size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
    }
    switch (t) {
      case PlyType::kInt8:
        out = static_cast<std::int8_t>(b[0]);
        break;
      case PlyType::kUint8:
        out = b[0];
        break;
      case PlyType::kInt16:
        out = load<std::int16_t>(b);
        break;
      case PlyType::kUint16:
        out = load<std::uint16_t>(b);
        break;
      case PlyType::kInt32:
        out = load<std::int32_t>(b);
        break;
      case PlyType::kUint32:
        out = load<std::uint32_t>(b);
        break;
      case PlyType::kFloat32:
        out = load<float>(b);
        break;
      case PlyType::kFloat64:
        out = load<double>(b);
        break;
    }
    return true;
  }
  bool skip(std::size_t n) {
    if (remaining() < n) return false;
    p_ += n;
    return true;
  }

 private:
  template <typename T>
  static T load(const unsigned char* b) {
    T v;
    std::memcpy(&v, b, sizeof(T));
    return v;
  }
  const char* p_;
  const char* end_;
  bool swap_;
};

/// One value source for both encodings.
class ValueSource {
 public:
  ValueSource(PlyFormat f, std::string_view body, std::size_t first_line)
      : ascii_(f == PlyFormat::kAscii),
        bin_(body, f == PlyFormat::kBinaryBE),
        tok_(body, first_line) {}

  /// Returns false at the end of data; throws on a malformed ASCII number.
  bool value(PlyType t, double& out) {
    if (!ascii_) return bin_.read(t, out);
    const std::string_view s = tok_.next();
    if (s.empty()) return false;
    if (!parse_double(s, out)) {
      throw Error("line " + std::to_string(tok_.line()) + ": " + quoted(s) + " is not a number");
    }
    return true;
  }
  bool skip(PlyType t) {
    if (!ascii_) return bin_.skip(type_size(t));
    return !tok_.next().empty();
  }
  [[nodiscard]] std::size_t remaining() const {
    return ascii_ ? tok_.remaining() : bin_.remaining();
  }
  [[nodiscard]] bool ascii() const { return ascii_; }

 private:
  bool ascii_;
  BinaryReader bin_;
  TokenCursor tok_;
};

std::string truncated(const PlyElement& e, std::uint64_t i) {
  return "truncated: the file ends in " + e.name + " " + std::to_string(i) + " of the " +
         std::to_string(e.count) + " its header declares";
}

/// Reads a list length and checks it against what is left, so a corrupt count cannot make us
/// allocate or loop for long.
std::uint64_t read_list_count(ValueSource& src, const PlyProperty& p, const PlyElement& e,
                              std::uint64_t i) {
  double c = 0.0;
  if (!src.value(p.count_type, c)) throw Error(truncated(e, i));
  if (!(c >= 0.0) || c != static_cast<double>(static_cast<std::uint64_t>(c))) {
    throw Error(e.name + " " + std::to_string(i) + ": bad list length " + std::to_string(c));
  }
  const auto n = static_cast<std::uint64_t>(c);
  const std::size_t per = src.ascii() ? 1 : type_size(p.value_type);
  if (n > src.remaining() / per) throw Error(truncated(e, i));
  return n;
}

}  // namespace

RawMesh read_ply(std::string_view data) {
  // ---- header ----
  LineCursor lines(data);
  std::string_view line;
  if (!lines.next(line) || line != "ply") {
    throw Error("not a PLY file (it does not start with the line 'ply')");
  }
  std::optional<PlyFormat> format;
  std::vector<PlyElement> elements;
  bool end_header = false;
  std::size_t header_end = 0;
  while (lines.next(line)) {
    LineTokens tk(line);
    const std::string_view kw = tk.next();
    const std::string where = "PLY header line " + std::to_string(lines.line());
    if (line.data() + line.size() == data.data() + data.size() && kw != "end_header") {
      break;  // the data ends inside the header
    }
    if (kw.empty() || kw == "comment" || kw == "obj_info") continue;
    if (kw == "end_header") {
      end_header = true;
      // The body starts after this line's terminator.
      const char* after = line.data() + line.size();
      const char* end = data.data() + data.size();
      if (after < end && *after == '\r') ++after;
      if (after < end && *after == '\n') ++after;
      header_end = static_cast<std::size_t>(after - data.data());
      break;
    }
    if (kw == "format") {
      const std::string_view f = tk.next();
      if (f == "ascii") {
        format = PlyFormat::kAscii;
      } else if (f == "binary_little_endian") {
        format = PlyFormat::kBinaryLE;
      } else if (f == "binary_big_endian") {
        format = PlyFormat::kBinaryBE;
      } else {
        throw Error(where + ": unknown format " + quoted(f));
      }
    } else if (kw == "element") {
      PlyElement e;
      e.name = std::string(tk.next());
      std::int64_t count = -1;
      if (e.name.empty() || !parse_int(tk.next(), count) || count < 0) {
        throw Error(where + ": bad element line " + quoted(line));
      }
      e.count = static_cast<std::uint64_t>(count);
      elements.push_back(std::move(e));
    } else if (kw == "property") {
      if (elements.empty()) throw Error(where + ": property before any element");
      PlyProperty p;
      std::string_view t = tk.next();
      if (t == "list") {
        p.is_list = true;
        const std::string_view ct = tk.next();
        const std::string_view vt = tk.next();
        const auto c = parse_type(ct);
        const auto v = parse_type(vt);
        if (!c || !v) throw Error(where + ": unknown list type in " + quoted(line));
        if (*c == PlyType::kFloat32 || *c == PlyType::kFloat64) {
          throw Error(where + ": list length type must be an integer type");
        }
        p.count_type = *c;
        p.value_type = *v;
      } else {
        const auto v = parse_type(t);
        if (!v) throw Error(where + ": unknown property type " + quoted(t));
        p.value_type = *v;
      }
      p.name = std::string(tk.next());
      if (p.name.empty()) throw Error(where + ": property without a name");
      elements.back().props.push_back(std::move(p));
    } else {
      throw Error(where + ": unknown keyword " + quoted(kw));
    }
  }
  if (!end_header) throw Error("truncated: the PLY header has no end_header line");
  if (!format) throw Error("the PLY header has no format line");

  // ---- check counts against the size before allocating anything ----
  const std::string_view body = data.substr(header_end);
  std::uint64_t vertex_count = 0;
  const PlyElement* vertex_el = nullptr;
  for (const PlyElement& e : elements) {
    if (e.props.empty()) continue;  // occupies no bytes
    std::uint64_t min_bytes = 0;    // per entry
    for (const PlyProperty& p : e.props) {
      min_bytes +=
          *format == PlyFormat::kAscii ? 2 : type_size(p.is_list ? p.count_type : p.value_type);
    }
    if (e.count > (body.size() + 1) / min_bytes) {
      throw Error("truncated: the header declares " + std::to_string(e.count) + " " + e.name +
                  " entries but only " + std::to_string(body.size()) + " bytes follow the header");
    }
    if (e.name == "vertex") {
      vertex_el = &e;
      vertex_count = e.count;
    }
  }
  if (vertex_el == nullptr) throw Error("the PLY header has no vertex element");
  if (vertex_count > std::numeric_limits<std::uint32_t>::max()) {
    throw Error("too many vertices (" + std::to_string(vertex_count) + ")");
  }
  int ix = -1, iy = -1, iz = -1;
  for (std::size_t k = 0; k < vertex_el->props.size(); ++k) {
    const PlyProperty& p = vertex_el->props[k];
    if (p.is_list) continue;
    if (p.name == "x") ix = static_cast<int>(k);
    if (p.name == "y") iy = static_cast<int>(k);
    if (p.name == "z") iz = static_cast<int>(k);
  }
  if (ix < 0 || iy < 0 || iz < 0) throw Error("the vertex element lacks an x, y or z property");

  // ---- body ----
  RawMesh mesh;
  mesh.vertices.resize(vertex_count, Vec3::Zero());
  const auto nv = static_cast<std::size_t>(vertex_count);
  ValueSource src(*format, body, lines.line() + 1);
  std::vector<std::int64_t> poly;
  for (const PlyElement& e : elements) {
    if (e.props.empty()) continue;
    const bool is_vertex = &e == vertex_el;
    const bool is_face = e.name == "face";
    const bool is_strip = e.name == "tristrips";
    int index_prop = -1;
    if (is_face || is_strip) {
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        if (e.props[k].is_list &&
            (e.props[k].name == "vertex_indices" || e.props[k].name == "vertex_index")) {
          index_prop = static_cast<int>(k);
          break;
        }
      }
      if (index_prop < 0) {
        throw Error("the " + e.name + " element has no vertex_indices list");
      }
    }
    for (std::uint64_t i = 0; i < e.count; ++i) {
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const PlyProperty& p = e.props[k];
        if (!p.is_list) {
          if (is_vertex && (static_cast<int>(k) == ix || static_cast<int>(k) == iy ||
                            static_cast<int>(k) == iz)) {
            double v = 0.0;
            if (!src.value(p.value_type, v)) throw Error(truncated(e, i));
            const int axis = static_cast<int>(k) == ix ? 0 : (static_cast<int>(k) == iy ? 1 : 2);
            mesh.vertices[i][axis] = v;
          } else if (!src.skip(p.value_type)) {
            throw Error(truncated(e, i));
          }
          continue;
        }
        const std::uint64_t n = read_list_count(src, p, e, i);
        if (static_cast<int>(k) != index_prop) {
          for (std::uint64_t j = 0; j < n; ++j) {
            if (!src.skip(p.value_type)) throw Error(truncated(e, i));
          }
          continue;
        }
        poly.clear();
        for (std::uint64_t j = 0; j < n; ++j) {
          double v = 0.0;
          if (!src.value(p.value_type, v)) throw Error(truncated(e, i));
          if (!(std::fabs(v) < 0x1p62)) {  // beyond int64 (or NaN): the cast would be UB
            char shown[32];
            std::snprintf(shown, sizeof shown, "%g", v);
            throw Error((is_face ? "face " : "tristrip ") + std::to_string(i) + " has index " +
                        shown + " but the mesh has " + std::to_string(nv) + " vertices");
          }
          auto idx = static_cast<std::int64_t>(v);
          if (v != static_cast<double>(idx)) {
            throw Error(e.name + " " + std::to_string(i) + ": index " + std::to_string(v) +
                        " is not an integer");
          }
          if (is_strip &&
              (idx == -1 || (p.value_type == PlyType::kUint32 && idx == 0xFFFFFFFFLL))) {
            idx = -1;  // strip restart
          } else if (idx < 0 || static_cast<std::uint64_t>(idx) >= nv) {
            throw Error(
                index_problem((is_face ? "face " : "tristrip ") + std::to_string(i), idx, nv));
          }
          poly.push_back(idx);
        }
        if (is_face) {
          const auto c = [&](std::size_t j) { return static_cast<std::uint32_t>(poly[j]); };
          if (poly.size() < 3) {
            ++mesh.short_faces;
            continue;
          }
          for (std::size_t j = 1; j + 1 < poly.size(); ++j) {
            mesh.triangles.push_back({c(0), c(j), c(j + 1)});
          }
        } else {
          // Triangle strips: within each strip, every other triangle swaps its first two
          // corners so that all keep the strip's winding.
          std::size_t start = 0;
          for (std::size_t j = 0; j <= poly.size(); ++j) {
            if (j < poly.size() && poly[j] >= 0) continue;
            for (std::size_t m = start + 2; m < j; ++m) {
              const auto a = static_cast<std::uint32_t>(poly[m - 2]);
              const auto b = static_cast<std::uint32_t>(poly[m - 1]);
              const auto d = static_cast<std::uint32_t>(poly[m]);
              if ((m - start) % 2 == 0) {
                mesh.triangles.push_back({a, b, d});
              } else {
                mesh.triangles.push_back({b, a, d});
              }
            }
            start = j + 1;
          }
        }
      }
    }
  }
  return mesh;
}

}  // namespace sightline::mesh_detail
