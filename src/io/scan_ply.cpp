#include "sightline/io/scan_ply.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "sightline/core/error.hpp"
#include "sightline/io/atomic_file.hpp"

namespace sightline::io {

void write_scan_ply(const std::filesystem::path& path, const ScanCloud& c) {
  const std::size_t n = c.points.size();
  auto check = [&](std::size_t size, const char* what) {
    if (size != 0 && size != n)
      throw Error(with_file(path.string(), "scan cloud: " + std::to_string(n) + " points but " +
                                               std::to_string(size) + " " + what));
  };
  check(c.normals.size(), "normals");
  check(c.views.size(), "view indices");
  check(c.cameras.size(), "camera indices");
  write_file_atomically(
      path,
      [&](std::ostream& out) {
        out << "ply\nformat binary_little_endian 1.0\ncomment sightline scan (m)\n";
        if (!c.frame.empty()) out << "comment frame " << c.frame << "\n";
        out << "element vertex " << n << "\n"
            << "property float x\nproperty float y\nproperty float z\n"
            << "property float nx\nproperty float ny\nproperty float nz\n"
            << "property int view\nproperty uchar camera\nend_header\n";
        std::vector<char> buf;
        buf.reserve(29 * 4096);
        for (std::size_t i = 0; i < n; ++i) {
          const Vec3 nn = c.normals.empty() ? Vec3::Zero() : c.normals[i];
          const float v[6] = {float(c.points[i].x()), float(c.points[i].y()),
                              float(c.points[i].z()), float(nn.x()),
                              float(nn.y()),          float(nn.z())};
          const std::int32_t view = c.views.empty() ? 0 : c.views[i];
          const std::uint8_t cam = c.cameras.empty() ? 0 : c.cameras[i];
          const std::size_t at = buf.size();
          buf.resize(at + 29);
          std::memcpy(buf.data() + at, v, 24);  // x86-64: little endian
          std::memcpy(buf.data() + at + 24, &view, 4);
          buf[at + 28] = static_cast<char>(cam);
          if (buf.size() >= 29 * 4096) {
            out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
            buf.clear();
          }
        }
        out.write(buf.data(), static_cast<std::streamsize>(buf.size()));
      },
      true);
}

namespace {

enum class Type { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

bool parse_type(const std::string& t, Type& out) {
  if (t == "char" || t == "int8")
    out = Type::kI8;
  else if (t == "uchar" || t == "uint8")
    out = Type::kU8;
  else if (t == "short" || t == "int16")
    out = Type::kI16;
  else if (t == "ushort" || t == "uint16")
    out = Type::kU16;
  else if (t == "int" || t == "int32")
    out = Type::kI32;
  else if (t == "uint" || t == "uint32")
    out = Type::kU32;
  else if (t == "float" || t == "float32")
    out = Type::kF32;
  else if (t == "double" || t == "float64")
    out = Type::kF64;
  else
    return false;
  return true;
}

std::size_t type_size(Type t) {
  switch (t) {
    case Type::kI8:
    case Type::kU8:
      return 1;
    case Type::kI16:
    case Type::kU16:
      return 2;
    case Type::kI32:
    case Type::kU32:
    case Type::kF32:
      return 4;
    case Type::kF64:
      return 8;
  }
  return 0;
}

template <typename T>
T load(const char* p, bool swap) {
  char b[sizeof(T)];
  std::memcpy(b, p, sizeof(T));
  if (swap)
    for (std::size_t i = 0; i < sizeof(T) / 2; ++i) std::swap(b[i], b[sizeof(T) - 1 - i]);
  T v;
  std::memcpy(&v, b, sizeof(T));
  return v;
}

double value(Type t, const char* p, bool swap) {
  switch (t) {
    case Type::kI8:
      return static_cast<double>(static_cast<std::int8_t>(*p));
    case Type::kU8:
      return static_cast<double>(static_cast<std::uint8_t>(*p));
    case Type::kI16:
      return load<std::int16_t>(p, swap);
    case Type::kU16:
      return load<std::uint16_t>(p, swap);
    case Type::kI32:
      return load<std::int32_t>(p, swap);
    case Type::kU32:
      return load<std::uint32_t>(p, swap);
    case Type::kF32:
      return load<float>(p, swap);
    case Type::kF64:
      return load<double>(p, swap);
  }
  return 0;
}

struct Property {
  std::string name;
  Type type;
};

}  // namespace

ScanCloud read_scan_ply(const std::filesystem::path& path) {
  const std::string name = path.string();
  auto fail = [&](const std::string& why) -> Error { return Error(with_file(name, why)); };
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw fail("no such scan file");
  if (!std::filesystem::is_regular_file(path, ec)) throw fail("not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw fail("cannot open the scan file");
  std::string line;
  if (!std::getline(in, line) || (line != "ply" && line != "ply\r"))
    throw fail("not a PLY file (no 'ply' magic)");
  std::string format;
  std::size_t vertices = 0;
  bool in_vertex = false, seen_vertex = false;
  std::vector<Property> props;
  ScanCloud cloud;
  std::size_t header_lines = 0;
  for (;;) {
    if (!std::getline(in, line)) throw fail("truncated header (no end_header)");
    if (++header_lines > 10000) throw fail("header longer than 10000 lines");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string key;
    ls >> key;
    if (key == "end_header") break;
    if (key == "format") {
      ls >> format;
    } else if (key == "comment") {
      std::string w, f;
      ls >> w >> f;
      if (w == "frame") cloud.frame = f;
    } else if (key == "element") {
      std::string el;
      long long count = -1;
      ls >> el >> count;
      if (count < 0) throw fail("bad element line '" + line.substr(0, 60) + "'");
      in_vertex = el == "vertex";
      if (in_vertex) {
        if (seen_vertex) throw fail("two vertex elements");
        seen_vertex = true;
        vertices = static_cast<std::size_t>(count);
      } else if (!seen_vertex) {
        throw fail("elements before the vertex element are not supported");
      }
    } else if (key == "property") {
      if (!in_vertex) continue;
      std::string t, pname;
      ls >> t;
      if (t == "list") throw fail("list properties in the vertex element are not supported");
      ls >> pname;
      Property p{pname, Type::kF32};
      if (!parse_type(t, p.type)) throw fail("unknown property type '" + t.substr(0, 20) + "'");
      props.push_back(p);
    }
  }
  const bool ascii = format == "ascii";
  const bool little = format == "binary_little_endian";
  if (!ascii && !little && format != "binary_big_endian")
    throw fail("unknown PLY format '" + format.substr(0, 30) + "'");
  int ix = -1, iy = -1, iz = -1, inx = -1, iny = -1, inz = -1, iview = -1, icam = -1;
  std::size_t stride = 0;
  for (std::size_t k = 0; k < props.size(); ++k) {
    const std::string& p = props[k].name;
    const int ki = static_cast<int>(k);
    if (p == "x") ix = ki;
    if (p == "y") iy = ki;
    if (p == "z") iz = ki;
    if (p == "nx") inx = ki;
    if (p == "ny") iny = ki;
    if (p == "nz") inz = ki;
    if (p == "view") iview = ki;
    if (p == "camera") icam = ki;
    stride += type_size(props[k].type);
  }
  if (ix < 0 || iy < 0 || iz < 0) throw fail("the vertex element has no x, y, z properties");
  const bool normals = inx >= 0 && iny >= 0 && inz >= 0;
  if (vertices > (std::size_t{1} << 31)) throw fail("more than 2^31 vertices");
  std::vector<double> row(props.size());
  auto store = [&](std::size_t i) {
    const Vec3 p(row[std::size_t(ix)], row[std::size_t(iy)], row[std::size_t(iz)]);
    if (!p.allFinite()) throw fail("vertex " + std::to_string(i) + " has a non-finite coordinate");
    cloud.points.push_back(p);
    if (normals)
      cloud.normals.emplace_back(row[std::size_t(inx)], row[std::size_t(iny)],
                                 row[std::size_t(inz)]);
    if (iview >= 0) {
      const double v = row[std::size_t(iview)];
      if (!(v >= 0 && v < 2147483647.0))
        throw fail("vertex " + std::to_string(i) + " has a negative or invalid view index");
      cloud.views.push_back(static_cast<std::int32_t>(v));
    }
    if (icam >= 0) cloud.cameras.push_back(static_cast<std::uint8_t>(row[std::size_t(icam)]));
  };
  cloud.points.reserve(vertices);
  if (ascii) {
    for (std::size_t i = 0; i < vertices; ++i) {
      for (std::size_t k = 0; k < props.size(); ++k) {
        std::string tok;
        if (!(in >> tok))
          throw fail("truncated: " + std::to_string(i) + " of " + std::to_string(vertices) +
                     " vertices");
        char* end = nullptr;
        row[k] = std::strtod(tok.c_str(), &end);
        if (end == tok.c_str() || *end != '\0')
          throw fail("vertex " + std::to_string(i) + " has a value that is not a number");
      }
      store(i);
    }
  } else {
    const bool swap = (std::endian::native == std::endian::little) != little;
    std::vector<char> buf(stride * 4096);
    for (std::size_t i = 0; i < vertices;) {
      const std::size_t batch = std::min<std::size_t>(4096, vertices - i);
      in.read(buf.data(), static_cast<std::streamsize>(batch * stride));
      if (static_cast<std::size_t>(in.gcount()) != batch * stride)
        throw fail("truncated: the header announces " + std::to_string(vertices) + " vertices");
      for (std::size_t b = 0; b < batch; ++b, ++i) {
        const char* p = buf.data() + b * stride;
        for (std::size_t k = 0; k < props.size(); ++k) {
          row[k] = value(props[k].type, p, swap);
          p += type_size(props[k].type);
        }
        store(i);
      }
    }
  }
  return cloud;
}

}  // namespace sightline::io
