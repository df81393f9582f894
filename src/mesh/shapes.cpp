#include "sightline/mesh/shapes.hpp"

#include <cmath>
#include <numbers>
#include <string>
#include <unordered_map>
#include <vector>

#include "sightline/core/error.hpp"

namespace sightline::shapes {
namespace {

using Index = std::uint32_t;

/// Mesh under construction; faces are oriented by an explicit outward direction so that the
/// winding cannot be wrong by a sign slip in an index table.
struct Builder {
  TriangleMesh mesh;

  Index add(const Vec3& p) {
    mesh.vertices.push_back(p);
    return static_cast<Index>(mesh.vertices.size() - 1);
  }
  void triangle(Index a, Index b, Index c, const Vec3& outward) {
    const Vec3& pa = mesh.vertices[a];
    const Vec3 n = (mesh.vertices[b] - pa).cross(mesh.vertices[c] - pa);
    if (n.dot(outward) >= 0.0) {
      mesh.triangles.push_back({a, b, c});
    } else {
      mesh.triangles.push_back({a, c, b});
    }
  }
  /// Planar quad a-b-c-d (in cyclic order, either sense), split along a-c.
  void quad(Index a, Index b, Index c, Index d, const Vec3& outward) {
    const Vec3& pa = mesh.vertices[a];
    const Vec3 n = (mesh.vertices[b] - pa).cross(mesh.vertices[c] - pa) +
                   (mesh.vertices[c] - pa).cross(mesh.vertices[d] - pa);
    if (n.dot(outward) >= 0.0) {
      mesh.triangles.push_back({a, b, c});
      mesh.triangles.push_back({a, c, d});
    } else {
      mesh.triangles.push_back({a, c, b});
      mesh.triangles.push_back({a, d, c});
    }
  }
};

/// Surface of an axis-aligned box on a (possibly non-uniform) lattice of coordinates per axis.
/// Vertices are shared through their lattice index, so the surface is closed. `skip_top(i, j)`
/// leaves out cell (i, j) of the +z face (for a cavity).
template <typename SkipTop>
void lattice_box(Builder& b, const std::array<std::vector<double>, 3>& coords, SkipTop skip_top,
                 std::unordered_map<std::uint64_t, Index>& ids) {
  auto vertex = [&](std::array<std::size_t, 3> ijk) {
    const std::uint64_t key = (static_cast<std::uint64_t>(ijk[0]) << 42) |
                              (static_cast<std::uint64_t>(ijk[1]) << 21) | ijk[2];
    auto it = ids.find(key);
    if (it != ids.end()) return it->second;
    const Index id = b.add(Vec3(coords[0][ijk[0]], coords[1][ijk[1]], coords[2][ijk[2]]));
    ids.emplace(key, id);
    return id;
  };
  for (int a = 0; a < 3; ++a) {
    const int u = (a + 1) % 3;
    const int v = (a + 2) % 3;
    for (int side = 0; side < 2; ++side) {
      Vec3 outward = Vec3::Zero();
      outward[a] = side == 0 ? -1.0 : 1.0;
      const std::size_t fixed = side == 0 ? 0 : coords[a].size() - 1;
      for (std::size_t i = 0; i + 1 < coords[u].size(); ++i) {
        for (std::size_t j = 0; j + 1 < coords[v].size(); ++j) {
          if (a == 2 && side == 1 && skip_top(i, j)) continue;  // u = x, v = y for a = z
          auto at = [&](std::size_t di, std::size_t dj) {
            std::array<std::size_t, 3> ijk{};
            ijk[a] = fixed;
            ijk[u] = i + di;
            ijk[v] = j + dj;
            return vertex(ijk);
          };
          b.quad(at(0, 0), at(1, 0), at(1, 1), at(0, 1), outward);
        }
      }
    }
  }
}

std::vector<double> uniform_coords(double lo, double hi, int n) {
  std::vector<double> c(static_cast<std::size_t>(n) + 1);
  for (int i = 0; i <= n; ++i) c[static_cast<std::size_t>(i)] = lo + (hi - lo) * i / n;
  c.back() = hi;
  return c;
}

void require(bool ok, const std::string& problem) {
  if (!ok) throw Error(problem);
}

}  // namespace

TriangleMesh sphere(double radius, int subdivisions, const Vec3& center) {
  require(std::isfinite(radius) && radius > 0.0, "sphere: radius must be positive and finite");
  require(subdivisions >= 0 && subdivisions <= 10, "sphere: subdivisions must be in [0, 10]");
  require(center.allFinite(), "sphere: centre must be finite");
  const double phi = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3> v = {{-1, phi, 0}, {1, phi, 0}, {-1, -phi, 0}, {1, -phi, 0},
                         {0, -1, phi}, {0, 1, phi}, {0, -1, -phi}, {0, 1, -phi},
                         {phi, 0, -1}, {phi, 0, 1}, {-phi, 0, -1}, {-phi, 0, 1}};
  for (Vec3& p : v) p.normalize();
  std::vector<std::array<Index, 3>> f = {
      {0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
      {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  // Orient outward (the polyhedron is convex about the origin).
  for (auto& t : f) {
    if ((v[t[1]] - v[t[0]]).cross(v[t[2]] - v[t[0]]).dot(v[t[0]]) < 0.0) std::swap(t[1], t[2]);
  }
  for (int s = 0; s < subdivisions; ++s) {
    std::unordered_map<std::uint64_t, Index> mid;
    mid.reserve(f.size() * 2);
    auto midpoint = [&](Index a, Index b) {
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const auto id = static_cast<Index>(v.size() - 1);
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::array<Index, 3>> g;
    g.reserve(f.size() * 4);
    for (const auto& t : f) {
      const Index ab = midpoint(t[0], t[1]);
      const Index bc = midpoint(t[1], t[2]);
      const Index ca = midpoint(t[2], t[0]);
      g.push_back({t[0], ab, ca});
      g.push_back({t[1], bc, ab});
      g.push_back({t[2], ca, bc});
      g.push_back({ab, bc, ca});
    }
    f.swap(g);
  }
  TriangleMesh m;
  m.vertices.reserve(v.size());
  for (const Vec3& p : v) m.vertices.push_back(center + radius * p);
  m.triangles = std::move(f);
  return m;
}

TriangleMesh box(const Vec3& size, int n, const Vec3& center) {
  require(size.allFinite() && (size.array() > 0.0).all(), "box: sizes must be positive and finite");
  require(n >= 1 && n <= 4096, "box: n must be in [1, 4096]");
  require(center.allFinite(), "box: centre must be finite");
  std::array<std::vector<double>, 3> coords;
  for (int a = 0; a < 3; ++a) {
    coords[a] = uniform_coords(center[a] - 0.5 * size[a], center[a] + 0.5 * size[a], n);
  }
  Builder b;
  std::unordered_map<std::uint64_t, Index> ids;
  lattice_box(
      b, coords, [](std::size_t, std::size_t) { return false; }, ids);
  return std::move(b.mesh);
}

TriangleMesh plane(double side, int n, double z) {
  require(std::isfinite(side) && side > 0.0, "plane: side must be positive and finite");
  require(n >= 1 && n <= 65535, "plane: n must be in [1, 65535]");
  require(std::isfinite(z), "plane: z must be finite");
  const std::vector<double> c = uniform_coords(-0.5 * side, 0.5 * side, n);
  Builder b;
  const std::size_t row = c.size();
  for (std::size_t j = 0; j < row; ++j) {
    for (std::size_t i = 0; i < row; ++i) b.add(Vec3(c[i], c[j], z));
  }
  auto id = [&](std::size_t i, std::size_t j) { return static_cast<Index>(j * row + i); };
  for (std::size_t j = 0; j + 1 < row; ++j) {
    for (std::size_t i = 0; i + 1 < row; ++i) {
      b.quad(id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1), Vec3::UnitZ());
    }
  }
  return std::move(b.mesh);
}

TriangleMesh cup(double outer_radius, double height, double wall, int segments) {
  require(std::isfinite(outer_radius) && outer_radius > 0.0,
          "cup: outer radius must be positive and finite");
  require(std::isfinite(height) && height > 0.0, "cup: height must be positive and finite");
  require(std::isfinite(wall) && wall > 0.0 && wall < outer_radius && wall < height,
          "cup: wall must be positive and smaller than the radius and the height");
  require(segments >= 3 && segments <= 1'000'000, "cup: segments must be in [3, 1000000]");
  const double r_out = outer_radius;
  const double r_in = outer_radius - wall;
  const auto s = static_cast<std::size_t>(segments);
  Builder b;
  auto ring = [&](double r, double z) {
    const Index first = static_cast<Index>(b.mesh.vertices.size());
    for (std::size_t k = 0; k < s; ++k) {
      const double a = 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(s);
      b.add(Vec3(r * std::cos(a), r * std::sin(a), z));
    }
    return first;
  };
  const Index bottom_center = b.add(Vec3(0, 0, 0));
  const Index outer_bottom = ring(r_out, 0.0);
  const Index outer_top = ring(r_out, height);
  const Index inner_top = ring(r_in, height);
  const Index inner_floor = ring(r_in, wall);
  const Index floor_center = b.add(Vec3(0, 0, wall));
  for (std::size_t k = 0; k < s; ++k) {
    const auto k0 = static_cast<Index>(k);
    const auto k1 = static_cast<Index>((k + 1) % s);
    const double a =
        2.0 * std::numbers::pi * (static_cast<double>(k) + 0.5) / static_cast<double>(s);
    const Vec3 radial(std::cos(a), std::sin(a), 0.0);
    b.triangle(bottom_center, outer_bottom + k0, outer_bottom + k1, -Vec3::UnitZ());
    b.quad(outer_bottom + k0, outer_bottom + k1, outer_top + k1, outer_top + k0, radial);
    b.quad(outer_top + k0, outer_top + k1, inner_top + k1, inner_top + k0, Vec3::UnitZ());
    b.quad(inner_top + k0, inner_top + k1, inner_floor + k1, inner_floor + k0, -radial);
    b.triangle(floor_center, inner_floor + k0, inner_floor + k1, Vec3::UnitZ());
  }
  return std::move(b.mesh);
}

TriangleMesh box_with_cavity(const Vec3& size, double cavity_side, double cavity_depth) {
  require(size.allFinite() && (size.array() > 0.0).all(),
          "box_with_cavity: sizes must be positive and finite");
  require(std::isfinite(cavity_side) && cavity_side > 0.0 && cavity_side < size.x() &&
              cavity_side < size.y(),
          "box_with_cavity: cavity side must be positive and smaller than the box's x and y sizes");
  require(std::isfinite(cavity_depth) && cavity_depth > 0.0 && cavity_depth < size.z(),
          "box_with_cavity: cavity depth must be positive and smaller than the box's z size");
  const double hc = 0.5 * cavity_side;
  std::array<std::vector<double>, 3> coords = {
      std::vector<double>{-0.5 * size.x(), -hc, hc, 0.5 * size.x()},
      std::vector<double>{-0.5 * size.y(), -hc, hc, 0.5 * size.y()},
      std::vector<double>{-0.5 * size.z(), 0.5 * size.z()}};
  Builder b;
  std::unordered_map<std::uint64_t, Index> ids;
  lattice_box(
      b, coords, [](std::size_t i, std::size_t j) { return i == 1 && j == 1; }, ids);
  auto top = [&](std::uint64_t i, std::uint64_t j) { return ids.at((i << 42) | (j << 21) | 1); };
  // Rim of the opening, counter-clockwise seen from +z, and the floor below it.
  const std::array<Index, 4> rim = {top(1, 1), top(2, 1), top(2, 2), top(1, 2)};
  const double z_floor = 0.5 * size.z() - cavity_depth;
  std::array<Index, 4> floor{};
  for (int k = 0; k < 4; ++k) {
    const Vec3& p = b.mesh.vertices[rim[k]];
    floor[k] = b.add(Vec3(p.x(), p.y(), z_floor));
  }
  for (int k = 0; k < 4; ++k) {
    const int k1 = (k + 1) % 4;
    // The wall's outward (out of the solid) normal points towards the cavity's axis.
    const Vec3 mid = 0.5 * (b.mesh.vertices[rim[k]] + b.mesh.vertices[rim[k1]]);
    const Vec3 inward(-mid.x(), -mid.y(), 0.0);
    b.quad(rim[k], rim[k1], floor[k1], floor[k], inward.normalized());
  }
  b.quad(floor[0], floor[1], floor[2], floor[3], Vec3::UnitZ());
  return std::move(b.mesh);
}

std::optional<TriangleMesh> example(std::string_view name) {
  if (name == "cup") return cup(0.06, 0.12, 0.004, 64);
  if (name == "sphere") return sphere(0.08, 5);
  if (name == "cavity-box") return box_with_cavity(Vec3(0.16, 0.12, 0.1), 0.05, 0.07);
  // A 20 mm square hole 90 mm deep: no scanner pose sees its floor with the projector and a
  // camera at once (docs/viewer.md), the viewer's "never measurable" example.
  if (name == "deep-hole") return box_with_cavity(Vec3(0.16, 0.12, 0.1), 0.02, 0.09);
  return std::nullopt;
}

}  // namespace sightline::shapes
