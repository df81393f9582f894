// Mesh input: every format and variant is written by the test itself into a temp dir and read
// back; the oracles are the known geometry of a cube / tetrahedron / grid box (counts, area,
// bounding box, Euler characteristic, signed volume) and brute-force edge checks.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "sightline/core/error.hpp"
#include "sightline/mesh/mesh_io.hpp"

namespace sightline {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using Tri = std::array<std::uint32_t, 3>;

// ---------------------------------------------------------------- fixtures and oracles

class MeshIo : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("sightline_mesh_io_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& content) {
    const fs::path p = dir_ / name;
    std::ofstream out(p, std::ios::binary);
    out.write(content.data(), static_cast<std::streamsize>(content.size()));
    return p;
  }

  /// what() of the Error load_mesh throws, or "NO ERROR".
  static std::string load_error(const fs::path& p, const MeshLoadOptions& o = {}) {
    try {
      (void)load_mesh(p, o);
    } catch (const Error& e) {
      return e.what();
    }
    return "NO ERROR";
  }

  fs::path dir_;
};

// The unit cube [0,10]^3 (mm) with outward quads (counter-clockwise seen from outside).
const std::vector<Vec3> kCubeV = {{0, 0, 0},  {10, 0, 0},  {10, 10, 0},  {0, 10, 0},
                                  {0, 0, 10}, {10, 0, 10}, {10, 10, 10}, {0, 10, 10}};
const std::vector<std::vector<int>> kCubeQuads = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                                                  {2, 3, 7, 6}, {0, 4, 7, 3}, {1, 2, 6, 5}};
std::vector<Tri> cube_triangles() {
  std::vector<Tri> t;
  for (const auto& q : kCubeQuads) {
    t.push_back({std::uint32_t(q[0]), std::uint32_t(q[1]), std::uint32_t(q[2])});
    t.push_back({std::uint32_t(q[0]), std::uint32_t(q[2]), std::uint32_t(q[3])});
  }
  return t;
}
TriangleMesh cube_mesh() {
  return TriangleMesh{kCubeV, cube_triangles()};
}

// The tetrahedron (0,0,0), (1,0,0), (0,1,0), (0,0,1), outward.
const std::vector<Vec3> kTetV = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
const std::vector<Tri> kTetT = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
const double kTetArea = 1.5 + std::sqrt(3.0) / 2.0;

double signed_volume(const TriangleMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles) {
    v += m.vertices[t[0]].dot(m.vertices[t[1]].cross(m.vertices[t[2]]));
  }
  return v / 6.0;
}

double area_of(const TriangleMesh& m) {
  double a = 0.0;
  for (const auto& t : m.triangles) {
    a += 0.5 *
         (m.vertices[t[1]] - m.vertices[t[0]]).cross(m.vertices[t[2]] - m.vertices[t[0]]).norm();
  }
  return a;
}

/// Brute force over all triangle pairs: manifold edges traversed in the same direction by both.
std::size_t brute_inconsistent(const TriangleMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::pair<std::size_t, bool>>> e;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const auto a = m.triangles[t][k], b = m.triangles[t][(k + 1) % 3];
      e[{std::min(a, b), std::max(a, b)}].push_back({t, a < b});
    }
  }
  std::size_t n = 0;
  for (const auto& [key, uses] : e) {
    if (uses.size() == 2 && uses[0].second == uses[1].second) ++n;
  }
  return n;
}

/// Every triangle's normal points away from `centre` (for convex closed shapes).
bool all_normals_outward(const TriangleMesh& m, const Vec3& centre) {
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const Vec3 c = (m.corner(t, 0) + m.corner(t, 1) + m.corner(t, 2)) / 3.0;
    if (m.area_vector(t).dot(c - centre) <= 0.0) return false;
  }
  return true;
}

/// Checks a loaded mm cube of side 10 against its geometry.
void expect_cube(const MeshLoadResult& r) {
  EXPECT_EQ(r.stats.vertices, 8U);
  EXPECT_EQ(r.stats.triangles, 12U);
  EXPECT_EQ(r.mesh.num_vertices(), 8U);
  EXPECT_EQ(r.mesh.num_triangles(), 12U);
  EXPECT_NEAR(r.stats.area, 6e-4, 1e-15);
  EXPECT_NEAR(area_of(r.mesh), 6e-4, 1e-15);
  EXPECT_NEAR((r.stats.bounds.min - Vec3::Zero()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((r.stats.bounds.max - Vec3::Constant(0.01)).norm(), 0.0, 1e-15);
  EXPECT_EQ(r.stats.boundary_edges, 0U);
  EXPECT_EQ(r.stats.non_manifold_edges, 0U);
  EXPECT_EQ(r.stats.components, 1U);
  EXPECT_EQ(r.stats.inconsistent_edges, 0U);
  EXPECT_EQ(r.stats.degenerate_dropped, 0U);
  EXPECT_EQ(r.stats.duplicates_dropped, 0U);
  EXPECT_NEAR(signed_volume(r.mesh), 1e-6, 1e-18);
  EXPECT_TRUE(all_normals_outward(r.mesh, Vec3::Constant(0.005)));
  EXPECT_DOUBLE_EQ(r.stats.scale_applied, 1e-3);
  EXPECT_EQ(r.mesh.validate(), "");
}

// ---------------------------------------------------------------- file writers

enum class Enc { kAscii, kLE, kBE };

class Bytes {
 public:
  explicit Bytes(bool big) : big_(big) {}
  template <typename T>
  void put(T v) {
    unsigned char b[sizeof(T)];
    std::memcpy(b, &v, sizeof(T));
    if (big_ == (std::endian::native == std::endian::little)) std::reverse(b, b + sizeof(T));
    s.append(reinterpret_cast<const char*>(b), sizeof(T));
  }
  std::string s;

 private:
  bool big_;
};

/// A PLY with extra properties and elements that a reader has to skip. `faces` are polygons,
/// or, with strips, one tristrips list (-1 separated).
std::string ply_file(Enc enc, const std::vector<Vec3>& v,
                     const std::vector<std::vector<int>>& faces, bool strips = false) {
  std::ostringstream h;
  h << "ply\nformat "
    << (enc == Enc::kAscii ? "ascii"
        : enc == Enc::kLE  ? "binary_little_endian"
                           : "binary_big_endian")
    << " 1.0\ncomment test file\nelement vertex " << v.size()
    << "\nproperty float x\nproperty uchar red\nproperty float y\nproperty float z\n"
       "property double confidence\n";
  if (strips) {
    h << "element tristrips " << faces.size() << "\nproperty list int int vertex_indices\n";
  } else {
    h << "element face " << faces.size()
      << "\nproperty list uchar int vertex_indices\nproperty int flags\n";
  }
  h << "element material 2\nproperty list uchar float values\nend_header\n";
  std::string out = h.str();
  if (enc == Enc::kAscii) {
    std::ostringstream b;
    for (const Vec3& p : v) b << p.x() << " 7 " << p.y() << " " << p.z() << " 0.5\n";
    for (const auto& f : faces) {
      b << f.size();
      for (int i : f) b << " " << i;
      if (!strips) b << " 3";
      b << "\n";
    }
    b << "2 1.5 2.5\n0\n";
    return out + b.str();
  }
  Bytes b(enc == Enc::kBE);
  for (const Vec3& p : v) {
    b.put(static_cast<float>(p.x()));
    b.put(static_cast<std::uint8_t>(7));
    b.put(static_cast<float>(p.y()));
    b.put(static_cast<float>(p.z()));
    b.put(0.5);
  }
  for (const auto& f : faces) {
    if (strips) {
      b.put(static_cast<std::int32_t>(f.size()));
    } else {
      b.put(static_cast<std::uint8_t>(f.size()));
    }
    for (int i : f) b.put(static_cast<std::int32_t>(i));
    if (!strips) b.put(static_cast<std::int32_t>(3));
  }
  b.put(static_cast<std::uint8_t>(2));
  b.put(1.5F);
  b.put(2.5F);
  b.put(static_cast<std::uint8_t>(0));
  return out + b.s;
}

std::string stl_ascii(const TriangleMesh& m) {
  std::ostringstream s;
  s << "solid cube\n";
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    const Vec3 n = m.triangle_normal(t);
    s << "  facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n    outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Vec3 p = m.corner(t, k);
      s << "      vertex " << p.x() << " " << p.y() << " " << p.z() << "\n";
    }
    s << "    endloop\n  endfacet\n";
  }
  s << "endsolid cube\n";
  return s.str();
}

std::string stl_binary(const TriangleMesh& m, const std::string& header) {
  Bytes b(false);
  std::string h = header;
  h.resize(80, ' ');
  b.s = h;
  b.put(static_cast<std::uint32_t>(m.num_triangles()));
  for (std::size_t t = 0; t < m.num_triangles(); ++t) {
    const Vec3 n = m.triangle_normal(t);
    for (int a = 0; a < 3; ++a) b.put(static_cast<float>(n[a]));
    for (int k = 0; k < 3; ++k) {
      for (int a = 0; a < 3; ++a) b.put(static_cast<float>(m.corner(t, k)[a]));
    }
    b.put(static_cast<std::uint16_t>(0));
  }
  return b.s;
}

/// An axis-aligned box [-0.5, 0.5]^3 (m) with each face an n x n grid of quads, every face
/// generated with its own vertices (as STL would); `skip_top` leaves the +z face out.
TriangleMesh grid_box(int n, bool skip_top) {
  TriangleMesh m;
  const auto c = [n](int i) { return -0.5 + static_cast<double>(i) / n; };
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      if (skip_top && axis == 2 && side == 1) continue;
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      const auto base = static_cast<std::uint32_t>(m.vertices.size());
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; j <= n; ++j) {
          Vec3 p;
          p[axis] = side ? 0.5 : -0.5;
          p[u] = c(i);
          p[w] = c(j);
          m.vertices.push_back(p);
        }
      }
      const auto id = [&](int i, int j) {
        return base + static_cast<std::uint32_t>(i * (n + 1) + j);
      };
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          // (u, w) is right-handed about +axis: counter-clockwise seen from +axis.
          Tri t1 = {id(i, j), id(i + 1, j), id(i + 1, j + 1)};
          Tri t2 = {id(i, j), id(i + 1, j + 1), id(i, j + 1)};
          if (!side) {
            std::swap(t1[1], t1[2]);
            std::swap(t2[1], t2[2]);
          }
          m.triangles.push_back(t1);
          m.triangles.push_back(t2);
        }
      }
    }
  }
  return m;
}

// ---------------------------------------------------------------- formats

TEST_F(MeshIo, PlyAsciiBinaryLeBeAndStripsGiveTheSameCube) {
  std::vector<std::vector<int>> quads(kCubeQuads.begin(), kCubeQuads.end());
  const auto a = load_mesh(write("a.ply", ply_file(Enc::kAscii, kCubeV, quads)));
  const auto le = load_mesh(write("le.ply", ply_file(Enc::kLE, kCubeV, quads)));
  const auto be = load_mesh(write("be.ply", ply_file(Enc::kBE, kCubeV, quads)));
  // One strip around the four sides (alternating winding, 8 triangles), then top and bottom,
  // with a trailing restart.
  const std::vector<std::vector<int>> strip = {
      {4, 0, 5, 1, 6, 2, 7, 3, 4, 0, -1, 4, 5, 7, 6, -1, 0, 3, 1, 2, -1}};
  const auto s = load_mesh(write("s.ply", ply_file(Enc::kBE, kCubeV, strip, true)));
  const auto sa = load_mesh(write("sa.ply", ply_file(Enc::kAscii, kCubeV, strip, true)));
  for (const auto* r : {&a, &le, &be, &s, &sa}) {
    SCOPED_TRACE(r->stats.format);
    expect_cube(*r);
    EXPECT_EQ(r->stats.format, "ply");
    EXPECT_EQ(r->stats.reader, "sightline");
    EXPECT_EQ(r->stats.input_triangles, 12U);
  }
  EXPECT_EQ(a.mesh.vertices, le.mesh.vertices);
  EXPECT_EQ(a.mesh.triangles, le.mesh.triangles);
  EXPECT_EQ(a.mesh.vertices, be.mesh.vertices);
  EXPECT_EQ(a.mesh.triangles, be.mesh.triangles);
  EXPECT_EQ(a.mesh.triangles, cube_triangles());
  EXPECT_EQ(s.mesh.vertices, a.mesh.vertices);
  EXPECT_EQ(s.mesh.triangles, sa.mesh.triangles);
}

TEST_F(MeshIo, ObjQuadsNegativeIndicesCrlf) {
  std::string obj = "# cube\r\nmtllib x.mtl\r\no cube\r\n";
  for (const Vec3& p : kCubeV)
    obj += "v " + std::to_string(p.x()) + " " + std::to_string(p.y()) + " " +
           std::to_string(p.z()) + "\r\n";
  obj += "vt 0 0\r\nvn 0 0 1\r\ng faces\r\nusemtl m\r\ns off\r\n";
  for (std::size_t f = 0; f < kCubeQuads.size(); ++f) {
    obj += "f";
    for (int i : kCubeQuads[f]) {
      if (f % 3 == 0) {
        obj += " " + std::to_string(i - 8);  // negative: -8 is the first vertex
      } else if (f % 3 == 1) {
        obj += " " + std::to_string(i + 1) + "/1/1";
      } else {
        obj += " " + std::to_string(i - 8) + "//1";
      }
    }
    obj += "\r\n";
  }
  const auto r = load_mesh(write("cube.obj", obj));
  expect_cube(r);
  EXPECT_EQ(r.stats.format, "obj");
  EXPECT_EQ(r.stats.reader, "sightline");
  EXPECT_EQ(r.mesh.triangles, cube_triangles());
  // The same with LF and with CR-only line endings.
  std::string lf = obj, cr = obj;
  lf.erase(std::remove(lf.begin(), lf.end(), '\r'), lf.end());
  cr.erase(std::remove(cr.begin(), cr.end(), '\n'), cr.end());
  EXPECT_EQ(load_mesh(write("lf.obj", lf)).mesh.triangles, cube_triangles());
  EXPECT_EQ(load_mesh(write("cr.obj", cr)).mesh.triangles, cube_triangles());
}

TEST_F(MeshIo, ObjPolygonIsFanTriangulated) {
  // A regular pentagon: 3 triangles, 5 boundary edges, area (5/2) sin(72 deg) for radius 1.
  std::string obj;
  for (int k = 0; k < 5; ++k) {
    const double a = 2.0 * M_PI * k / 5.0;
    obj += "v " + std::to_string(std::cos(a)) + " " + std::to_string(std::sin(a)) + " 0\n";
  }
  obj += "f 1 2 3 4 5\n";
  MeshLoadOptions o;
  o.units = InputUnits::kMetre;
  const auto r = load_mesh(write("pent.obj", obj), o);
  EXPECT_EQ(r.stats.triangles, 3U);
  EXPECT_EQ(r.stats.boundary_edges, 5U);
  EXPECT_EQ(r.stats.components, 1U);
  EXPECT_NEAR(r.stats.area, 2.5 * std::sin(2.0 * M_PI / 5.0), 1e-5);
  for (std::size_t t = 0; t < 3; ++t) EXPECT_GT(r.mesh.area_vector(t).z(), 0.0);
}

TEST_F(MeshIo, StlAsciiAndBinaryIncludingSolidHeader) {
  const TriangleMesh cube = cube_mesh();
  const auto a = load_mesh(write("a.stl", stl_ascii(cube)));
  const auto b = load_mesh(write("b.stl", stl_binary(cube, "binary cube")));
  const auto s = load_mesh(write("s.stl", stl_binary(cube, "solid cube exported as binary")));
  for (const auto* r : {&a, &b, &s}) {
    expect_cube(*r);  // 36 STL corners merged into 8 vertices, closed, one component
    EXPECT_EQ(r->stats.format, "stl");
    EXPECT_EQ(r->stats.reader, "sightline");
    EXPECT_EQ(r->stats.input_triangles, 12U);
  }
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
  EXPECT_EQ(s.mesh.triangles, b.mesh.triangles);
}

TEST_F(MeshIo, OffWithCommentsAndColours) {
  std::string off = "OFF\r\n# a cube\r\n8 6 12\r\n";
  for (const Vec3& p : kCubeV)
    off +=
        std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\r\n";
  off += "\r\n";
  for (const auto& q : kCubeQuads) {
    off += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) +
           " " + std::to_string(q[3]) + " 255 0 0  # red\r\n";
  }
  const auto r = load_mesh(write("cube.off", off));
  expect_cube(r);
  EXPECT_EQ(r.stats.format, "off");
  EXPECT_EQ(r.mesh.triangles, cube_triangles());
  // Counts on the keyword line.
  std::string off2 = "OFF 8 6 0\n" + off.substr(off.find("0.000000 0.000000 0.000000"));
  EXPECT_EQ(load_mesh(write("cube2.off", off2)).mesh.triangles, cube_triangles());
}

TEST_F(MeshIo, AssimpFallbackForOtherFormats) {
  const std::string dae = R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
 <library_geometries><geometry id="g"><mesh>
  <source id="p"><float_array id="pa" count="12">0 0 0 1 0 0 0 1 0 0 0 1</float_array>
   <technique_common><accessor source="#pa" count="4" stride="3">
    <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/>
   </accessor></technique_common></source>
  <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
  <triangles count="4"><input semantic="VERTEX" source="#v" offset="0"/><p>0 2 1 0 1 3 0 3 2 1 2 3</p></triangles>
 </mesh></geometry></library_geometries>
 <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"/></node></visual_scene></library_visual_scenes>
 <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
  MeshLoadOptions o;
  o.units = InputUnits::kMetre;
  const auto r = load_mesh(write("tet.dae", dae), o);
  EXPECT_EQ(r.stats.reader, "assimp");
  EXPECT_EQ(r.stats.format, "dae");
  EXPECT_EQ(r.stats.vertices, 4U);
  EXPECT_EQ(r.stats.triangles, 4U);
  EXPECT_NEAR(r.stats.area, kTetArea, 1e-6);
  EXPECT_EQ(r.stats.boundary_edges, 0U);
  EXPECT_EQ(r.stats.components, 1U);
  EXPECT_NEAR(std::abs(signed_volume(r.mesh)), 1.0 / 6.0, 1e-6);
}

TEST_F(MeshIo, SaveLoadRoundTripIsExactAndAtomic) {
  MeshStatistics st;
  const TriangleMesh box = clean_mesh(grid_box(3, false), false, st);
  const fs::path p = dir_ / "box.ply";
  save_mesh_ply(p, box);
  MeshLoadOptions o;
  o.units = InputUnits::kMetre;
  const auto r = load_mesh(p, o);
  EXPECT_EQ(r.mesh.vertices, box.vertices);
  EXPECT_EQ(r.mesh.triangles, box.triangles);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir_)) ++files;
  EXPECT_EQ(files, 1U);  // no temporary left behind
  EXPECT_THROW(save_mesh_ply(dir_ / "missing_dir" / "x.ply", box), Error);
  TriangleMesh bad = box;
  bad.triangles[0][0] = 9999;
  EXPECT_THROW(save_mesh_ply(dir_ / "bad.ply", bad), Error);
  EXPECT_FALSE(fs::exists(dir_ / "bad.ply"));
}

// ---------------------------------------------------------------- bad input

TEST_F(MeshIo, BadInputThrowsOneLineErrorNamingTheFile) {
  const std::vector<std::vector<int>> quads(kCubeQuads.begin(), kCubeQuads.end());
  const std::string le = ply_file(Enc::kLE, kCubeV, quads);
  const std::string ascii = ply_file(Enc::kAscii, kCubeV, quads);
  const TriangleMesh cube = cube_mesh();
  const std::string stlb = stl_binary(cube, "x");
  std::string off = "OFF\n8 6 0\n";
  for (const Vec3& p : kCubeV)
    off += std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
  std::string off_faces;
  for (const auto& q : kCubeQuads)
    off_faces += "4 " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " +
                 std::to_string(q[2]) + " " + std::to_string(q[3]) + "\n";
  // ASCII PLY: cut off after the 10th face line.
  std::string ascii_cut = ascii;
  {
    const std::size_t body = ascii.find("end_header\n") + 11;
    std::size_t pos = body;
    for (int line = 0; line < 8 + 4; ++line) pos = ascii.find('\n', pos) + 1;
    ascii_cut = ascii.substr(0, pos);
  }
  std::string ascii_nan = ascii;
  {
    // vertex 3 is "0 7 10 0 0.5": make its x NaN.
    const std::size_t body = ascii.find("end_header\n") + 11;
    std::size_t pos = body;
    for (int line = 0; line < 3; ++line) pos = ascii.find('\n', pos) + 1;
    ascii_nan = ascii.substr(0, pos) + "nan" + ascii.substr(ascii.find(' ', pos));
  }
  std::string ascii_bad_index = ascii;
  {
    // face 2 is "4 0 1 5 4 3": make its third index 99.
    const std::size_t body = ascii.find("end_header\n") + 11;
    std::size_t pos = body;
    for (int line = 0; line < 8 + 2; ++line) pos = ascii.find('\n', pos) + 1;
    ascii_bad_index = ascii.substr(0, pos) + "4 0 1 99 4 3" + ascii.substr(ascii.find('\n', pos));
  }
  std::string stl_nan = stlb;
  {
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(stl_nan.data() + 84 + 50 * 1 + 12 + 2 * 12 + 4, &nan, 4);  // facet 1, corner 2, y
  }
  std::string stl_huge = stlb.substr(0, 84);
  stl_huge[80] = stl_huge[81] = stl_huge[82] = stl_huge[83] = '\xff';
  const std::string huge_ply =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
      "property float y\nproperty float z\nelement face 4000000000\n"
      "property list uchar int vertex_indices\nend_header\n" +
      le.substr(le.find("end_header\n") + 11, 100);
  const std::string huge_list =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
      "property float y\nproperty float z\nelement face 1\n"
      "property list uint int vertex_indices\nend_header\n" +
      std::string(36, '\0') + std::string("\xff\xff\xff\x7f", 4) + std::string(12, '\0');
  const std::string strip_bad = ply_file(Enc::kLE, kCubeV, {{0, 1, 2, -1, 3, 8, 4}}, true);

  struct Case {
    std::string name, content, word;
  };
  const std::vector<Case> cases = {
      {"empty.ply", "", "empty"},
      {"empty.stl", "", "empty"},
      {"empty.obj", "", "empty"},
      {"empty.off", "", "empty"},
      {"cut_le.ply", le.substr(0, le.size() - 30), "truncated"},
      {"cut_header.ply", le.substr(0, 40), "truncated"},
      {"cut_ascii.ply", ascii_cut, "truncated"},
      {"cut_bin.stl", stlb.substr(0, stlb.size() - 10), "truncated"},
      {"cut_solid_bin.stl", stl_binary(cube, "solid x").substr(0, 600), "truncated"},
      {"short.stl", stlb.substr(0, 50), "truncated"},
      {"cut_ascii.stl", stl_ascii(cube).substr(0, stl_ascii(cube).find("endloop", 600)),
       "truncated"},
      {"no_endsolid.stl", stl_ascii(cube).substr(0, stl_ascii(cube).find("endsolid")), "truncated"},
      {"cut.off", off + off_faces.substr(0, off_faces.size() - 20), "truncated"},
      {"cut_vertices.off", off.substr(0, 40), "truncated"},
      {"huge.off", "OFF\n1000000000 2000000000 0\n0 0 0\n", "truncated"},
      {"huge.ply", huge_ply, "truncated"},
      {"huge_list.ply", huge_list, "truncated"},
      {"huge.stl", stl_huge, "truncated"},
      {"cube.qqq", "1 2 3\n", "unknown mesh format"},
      {"cube", "1 2 3\n", "unknown mesh format"},
      {"nan.ply", ascii_nan, "vertex 3 has a non-finite"},
      {"inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 inf\nf 1 2 3\n", "vertex 2 has a non-finite"},
      {"overflow.obj", "v 0 0 0\nv 1 0 0\nv 0 1e999 0\nf 1 2 3\n", "vertex 2 has a non-finite"},
      {"nan.stl", stl_nan, "vertex 5 has a non-finite"},
      {"index.ply", ascii_bad_index, "face 2 has index 99"},
      {"index_strip.ply", strip_bad, "has index 8"},
      {"index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 99\n", "face 1 has index 99"},
      {"neg_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", "face 0 has index -4"},
      {"zero_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", "index 0"},
      {"index.off", off + "3 0 1 8\n" + off_faces, "face 0 has index 8"},
      {"nofaces.obj", "v 0 0 0\nv 1 0 0\n", "no triangles"},
      {"degenerate.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\nf 1 1 2\n", "no triangles"},
      {"text.obj", "v 0 0 zero\n", "not a number"},
      {"short_v.obj", "v 0 0\nf 1 1 1\n", "fewer than 3"},
      {"nomagic.ply", "plx\nformat ascii 1.0\nend_header\n", "not a PLY"},
      {"badtype.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty flot x\nend_header\n0\n",
       "unknown property type"},
      {"noformat.ply", "ply\nelement vertex 0\nend_header\n", "no format"},
      {"junk.stl", "solid x\n facet normal 0 0 1\n outer loop\n junk\n", "expected 'vertex'"},
      {"nooff.off", "COLOR\n1 1 1\n", "not an OFF"},
      // Found by fuzzing: a count beyond int64 was converted before its range was checked (UB).
      {"huge_count.ply", "ply\nformat ascii 1.0\nelement vertex 1e300\nend_header\n",
       "bad element line"},
      {"huge_count.off", "OFF\n1e300 1 0\n", "bad count"},
      {"huge_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 1e300\n", "bad face index"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string msg = load_error(write(c.name, c.content));
    EXPECT_THAT(msg, HasSubstr(c.name));
    EXPECT_THAT(msg, HasSubstr(c.word));
    EXPECT_EQ(msg.find('\n'), std::string::npos);
  }
  const std::string missing = load_error(dir_ / "missing.ply");
  EXPECT_THAT(missing, HasSubstr("missing.ply"));
  EXPECT_THAT(missing, HasSubstr("no such file"));
  MeshLoadOptions bad;
  bad.fit_length = -1.0;
  EXPECT_THAT(load_error(write("ok.ply", ascii), bad), HasSubstr("fit_length"));
  EXPECT_THAT(bad.validate(), HasSubstr("fit_length"));
  EXPECT_EQ(MeshLoadOptions{}.validate(), "");
}

// ---------------------------------------------------------------- cleaning and topology

TEST_F(MeshIo, DegenerateAndDuplicateTrianglesAreDroppedAndCounted) {
  std::string obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 2 0 0\n";
  obj += "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";  // the tetrahedron
  obj += "f 1 2 2\n";                             // repeated index
  obj += "f 1 2 5\n";                             // collinear: zero area
  obj += "f 3 2 1\n";                             // duplicate of the first (rotated, same winding)
  obj += "f 4 3 2\n";                             // duplicate of the last with reversed winding
  MeshLoadOptions o;
  o.units = InputUnits::kMetre;
  const auto r = load_mesh(write("tet.obj", obj), o);
  EXPECT_EQ(r.stats.input_triangles, 8U);
  EXPECT_EQ(r.stats.degenerate_dropped, 2U);
  EXPECT_EQ(r.stats.duplicates_dropped, 2U);
  EXPECT_EQ(r.stats.triangles, 4U);
  EXPECT_EQ(r.stats.vertices, 4U);  // the collinear extra vertex is no longer referenced
  EXPECT_EQ(r.stats.boundary_edges, 0U);
  EXPECT_EQ(r.stats.inconsistent_edges, 0U);
  EXPECT_NEAR(r.stats.area, kTetArea, 1e-12);
  EXPECT_NEAR(signed_volume(r.mesh), 1.0 / 6.0, 1e-12);
  // Two STL corners at the same position make a degenerate facet after merging.
  TriangleMesh cube = cube_mesh();
  cube.triangles.push_back({0, 1, 1});
  const auto s = load_mesh(write("cube.stl", stl_ascii(cube)));
  EXPECT_EQ(s.stats.degenerate_dropped, 1U);
  EXPECT_EQ(s.stats.triangles, 12U);
}

TEST_F(MeshIo, FacesWithFewerThanThreeVerticesAreCountedApartFromDegenerateTriangles) {
  // The tetrahedron plus faces of 0, 1 and 2 vertices: those are not triangles, so they are not
  // "degenerate triangles"; they are counted as short faces and warned about.
  const std::string verts = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  const std::string tet_faces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\n"
      "property float y\nproperty float z\nelement face 7\n"
      "property list uchar int vertex_indices\nend_header\n" +
      verts + tet_faces + "0\n1 0\n2 0 1\n";
  const std::string off = "OFF\n4 7 0\n" + verts + tet_faces + "0\n1 0\n2 0 1\n";
  const std::string obj =
      "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
      "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\nf\nf 1\nf 1 2\n";
  TriangleMesh tet;
  tet.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  std::string stl = stl_ascii(tet);
  const std::string two_corner =
      "facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\n";
  stl.insert(stl.find("endsolid"), two_corner + two_corner + two_corner);
  MeshLoadOptions o;
  o.units = InputUnits::kMetre;
  for (const auto& [name, content] : std::vector<std::pair<std::string, std::string>>{
           {"short.ply", ply}, {"short.off", off}, {"short.obj", obj}, {"short.stl", stl}}) {
    SCOPED_TRACE(name);
    const auto r = load_mesh(write(name, content), o);
    EXPECT_EQ(r.stats.short_faces_dropped, 3U);
    EXPECT_EQ(r.stats.degenerate_dropped, 0U);
    EXPECT_EQ(r.stats.triangles, 4U);
    EXPECT_NEAR(r.stats.area, kTetArea, 1e-6);
    const auto warnings = mesh_warnings(r.stats, false);
    ASSERT_EQ(warnings.size(), 1U);
    EXPECT_THAT(warnings[0], HasSubstr("3 faces with fewer than 3 vertices dropped"));
  }
  // Only short faces: no triangles, said so.
  EXPECT_THAT(load_error(write("only.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n1 2\n")),
              HasSubstr("all 2 faces have fewer than 3 vertices"));
}

TEST_F(MeshIo, DegeneracyTestIsScaleInvariant) {
  // The same tetrahedron at 1e-150, 1 and 1e200 (its squared edge lengths overflow a double):
  // nothing is degenerate at any scale, and the areas scale by s^2 where representable.
  for (const double scale : {1e-150, 1.0, 1e200}) {
    SCOPED_TRACE(scale);
    TriangleMesh tet;
    tet.vertices = {{0, 0, 0}, {scale, 0, 0}, {0, scale, 0}, {0, 0, scale}};
    tet.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    MeshStatistics stats;
    const TriangleMesh cleaned = clean_mesh(tet, false, stats);
    EXPECT_EQ(stats.degenerate_dropped, 0U);
    EXPECT_EQ(cleaned.triangles.size(), 4U);
    // A sliver 1e-15 of its length thick is still degenerate at every scale.
    tet.vertices.push_back({2 * scale, 1e-15 * scale, 0});
    tet.triangles.push_back({0, 1, 4});
    MeshStatistics sliver;
    (void)clean_mesh(tet, false, sliver);
    EXPECT_EQ(sliver.degenerate_dropped, 1U);
  }
}

TEST_F(MeshIo, BytesFromACorruptFileAreQuotedPrintably) {
  // An escape sequence and a control byte after the PLY magic appear as \xNN in the one-line
  // message, never raw (they would garble the terminal or split the line).
  const std::string msg = load_error(write("esc.ply", "ply\nformat ascii 1.0\n\x1b[31mjunk\x01\n"));
  EXPECT_THAT(msg, HasSubstr("'\\x1b[31mjunk\\x01'"));
  for (const char ch : msg) EXPECT_TRUE(ch >= 0x20 && ch < 0x7f) << int(ch);
  const std::string off = load_error(write("esc.off", "OFF\n\x1b\x07 3 1\n"));
  EXPECT_THAT(off, HasSubstr("'\\x1b\\x07'"));
  EXPECT_EQ(quoted(std::string(50, 'a'), 40), "'" + std::string(40, 'a') + "...'");
}

TEST_F(MeshIo, GridBoxMergesVerticesAndOpenBoxCountsBoundary) {
  for (int n : {1, 3}) {
    SCOPED_TRACE(n);
    MeshStatistics closed;
    const TriangleMesh c = clean_mesh(grid_box(n, false), false, closed);
    EXPECT_EQ(closed.vertices, static_cast<std::size_t>(6 * n * n + 2));
    EXPECT_EQ(closed.triangles, static_cast<std::size_t>(12 * n * n));
    EXPECT_EQ(closed.boundary_edges, 0U);
    EXPECT_EQ(closed.components, 1U);
    EXPECT_EQ(closed.inconsistent_edges, 0U);
    EXPECT_NEAR(closed.area, 6.0, 1e-12);
    EXPECT_NEAR(signed_volume(c), 1.0, 1e-12);

    MeshStatistics open;
    const TriangleMesh o = clean_mesh(grid_box(n, true), false, open);
    const std::size_t f = 10 * n * n;
    const std::size_t b = 4 * n;  // the rim of the missing top
    EXPECT_EQ(open.triangles, f);
    EXPECT_EQ(open.boundary_edges, b);
    // A disk: V - E + F = 1 with E = (3F + B) / 2.
    EXPECT_EQ(open.vertices, 1 + (3 * f + b) / 2 - f);
    EXPECT_EQ(open.components, 1U);
    EXPECT_EQ(open.non_manifold_edges, 0U);
    EXPECT_NEAR(open.area, 5.0, 1e-12);
  }
}

TEST_F(MeshIo, NonManifoldEdgeAndComponents) {
  // Three triangles on the edge (0,0,0)-(1,0,0).
  TriangleMesh fan{{{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}},
                   {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}};
  MeshStatistics s;
  (void)clean_mesh(fan, false, s);
  EXPECT_EQ(s.non_manifold_edges, 1U);
  EXPECT_EQ(s.boundary_edges, 6U);
  EXPECT_EQ(s.components, 1U);
  EXPECT_EQ(s.inconsistent_edges, 0U);

  // Two tetrahedra touching at one vertex only: two edge-connected components.
  TriangleMesh two{kTetV, kTetT};
  TriangleMesh other{kTetV, kTetT};
  for (Vec3& p : other.vertices) p = -p;  // point reflection: shares the origin, inverts winding
  for (auto& t : other.triangles) std::swap(t[1], t[2]);
  for (const Vec3& p : other.vertices) two.vertices.push_back(p);
  for (auto t : other.triangles) {
    for (auto& v : t) v += 4;
    two.triangles.push_back(t);
  }
  MeshStatistics s2;
  const TriangleMesh m2 = clean_mesh(two, false, s2);
  EXPECT_EQ(s2.vertices, 7U);  // the shared origin merged
  EXPECT_EQ(s2.components, 2U);
  EXPECT_EQ(s2.boundary_edges, 0U);
  EXPECT_NEAR(signed_volume(m2), 2.0 / 6.0, 1e-12);
}

TEST_F(MeshIo, InconsistentCubeIsDetectedAndRepairedByOrient) {
  TriangleMesh bad = cube_mesh();
  for (std::size_t t : {0U, 5U, 9U}) std::swap(bad.triangles[t][1], bad.triangles[t][2]);
  const std::size_t expected = brute_inconsistent(bad);
  ASSERT_GT(expected, 0U);
  const std::string ply = [&] {
    std::vector<std::vector<int>> f;
    for (const auto& t : bad.triangles) f.push_back({int(t[0]), int(t[1]), int(t[2])});
    return ply_file(Enc::kLE, kCubeV, f);
  }();
  const fs::path p = write("bad.ply", ply);
  const auto r = load_mesh(p);
  EXPECT_EQ(r.stats.inconsistent_edges, expected);
  EXPECT_EQ(r.stats.flipped_triangles, 0U);
  EXPECT_EQ(r.mesh.triangles, bad.triangles);

  MeshLoadOptions o;
  o.orient = true;
  const auto f = load_mesh(p, o);
  EXPECT_EQ(f.stats.inconsistent_edges, 0U);
  EXPECT_EQ(brute_inconsistent(f.mesh), 0U);
  EXPECT_EQ(f.stats.flipped_triangles, 3U);
  EXPECT_GT(signed_volume(f.mesh), 0.0);
  EXPECT_TRUE(all_normals_outward(f.mesh, Vec3::Constant(0.005)));

  // Entirely inside-out: consistent, but orient turns all 12 outward.
  TriangleMesh inv = cube_mesh();
  for (auto& t : inv.triangles) std::swap(t[1], t[2]);
  MeshStatistics si;
  const TriangleMesh fixed = clean_mesh(inv, true, si);
  EXPECT_EQ(si.flipped_triangles, 12U);
  EXPECT_EQ(si.inconsistent_edges, 0U);
  EXPECT_NEAR(signed_volume(fixed), 1000.0, 1e-9);
  EXPECT_TRUE(all_normals_outward(fixed, Vec3::Constant(5.0)));
}

TEST_F(MeshIo, OrientOnOpenSurfaceKeepsTheMajority) {
  TriangleMesh box = grid_box(3, true);
  MeshStatistics s0;
  box = clean_mesh(box, false, s0);
  TriangleMesh bad = box;
  for (std::size_t t : {4U, 17U, 40U, 41U, 77U})
    std::swap(bad.triangles[t][1], bad.triangles[t][2]);
  MeshStatistics s;
  const TriangleMesh detected = clean_mesh(bad, false, s);
  EXPECT_EQ(s.inconsistent_edges, brute_inconsistent(bad));
  EXPECT_GT(s.inconsistent_edges, 0U);
  MeshStatistics so;
  const TriangleMesh fixed = clean_mesh(bad, true, so);
  EXPECT_EQ(so.flipped_triangles, 5U);
  EXPECT_EQ(so.inconsistent_edges, 0U);
  EXPECT_EQ(fixed.triangles, box.triangles);
  EXPECT_TRUE(all_normals_outward(fixed, Vec3::Zero()));
}

// ---------------------------------------------------------------- units and fit

TEST_F(MeshIo, UnitsAndFit) {
  // A box of 10 x 20 x 40 mm at (100, -50, 7).
  TriangleMesh m = cube_mesh();
  for (Vec3& p : m.vertices) p = Vec3(100, -50, 7) + Vec3(p.x(), 2 * p.y(), 4 * p.z());
  std::vector<std::vector<int>> quads(kCubeQuads.begin(), kCubeQuads.end());
  const fs::path path = write("box.ply", ply_file(Enc::kLE, m.vertices, quads));
  const double file_area = 2.0 * (10 * 20 + 10 * 40 + 20 * 40);

  const auto mm = load_mesh(path);
  EXPECT_NEAR((mm.stats.bounds.min - Vec3(0.1, -0.05, 0.007)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((mm.stats.bounds.size() - Vec3(0.01, 0.02, 0.04)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(mm.stats.area, file_area * 1e-6, 1e-15);

  MeshLoadOptions om;
  om.units = InputUnits::kMetre;
  const auto me = load_mesh(path, om);
  EXPECT_EQ(me.stats.bounds.min, Vec3(100, -50, 7));
  EXPECT_EQ(me.stats.bounds.max, Vec3(110, -30, 47));
  EXPECT_DOUBLE_EQ(me.stats.scale_applied, 1.0);

  for (const InputUnits u : {InputUnits::kMillimetre, InputUnits::kMetre}) {
    MeshLoadOptions of;
    of.units = u;
    of.fit_length = 0.2;
    const auto f = load_mesh(path, of);
    const Vec3 size = f.stats.bounds.size();
    EXPECT_NEAR(size.maxCoeff(), 0.2, 1e-15);
    EXPECT_NEAR(size.z(), 0.2, 1e-15);
    EXPECT_NEAR(size.x(), 0.05, 1e-15);
    EXPECT_NEAR(size.y(), 0.1, 1e-15);
    EXPECT_NEAR(f.stats.bounds.center().norm(), 0.0, 1e-15);
    EXPECT_NEAR(f.mesh.bounds().center().norm(), 0.0, 1e-15);
    EXPECT_DOUBLE_EQ(f.stats.scale_applied, 0.2 / 40.0);
    EXPECT_NEAR(f.stats.area, file_area * 0.005 * 0.005, 1e-15);
  }
}

}  // namespace
}  // namespace sightline
