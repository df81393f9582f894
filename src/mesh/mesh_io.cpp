// load_mesh: read (own readers for PLY/OBJ/STL/OFF, assimp for the rest), check, clean, scale.
// clean_mesh: merge coincident vertices, drop degenerate and duplicate triangles, topology
// statistics, optional re-orientation. save_mesh_ply: binary little-endian PLY, atomically.
#include "sightline/mesh/mesh_io.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <new>
#include <numeric>
#include <system_error>

#include "mesh/mesh_readers.hpp"
#include "sightline/core/error.hpp"
#include "sightline/io/atomic_file.hpp"

namespace sightline {

std::string MeshLoadOptions::validate() const {
  if (!std::isfinite(fit_length) || fit_length < 0.0) {
    return "fit_length must be a finite length >= 0 (got " + std::to_string(fit_length) + ")";
  }
  if (units != InputUnits::kMillimetre && units != InputUnits::kMetre) return "unknown units";
  return {};
}

namespace {

using Tri = std::array<std::uint32_t, 3>;

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string read_whole_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open the file for reading");
  std::string data;
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  if (size < 0) throw Error("cannot determine the file size");
  in.seekg(0, std::ios::beg);
  data.resize(static_cast<std::size_t>(size));
  in.read(data.data(), size);
  if (in.gcount() != size) throw Error("read error");
  return data;
}

/// Union-find over triangle indices.
struct DisjointSets {
  explicit DisjointSets(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  std::size_t find(std::size_t x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  std::vector<std::size_t> parent;
};

/// One triangle side: the undirected edge (lo, hi), the triangle, and whether the triangle
/// traverses it from lo to hi.
struct HalfEdge {
  std::uint32_t lo, hi;
  std::uint32_t tri;
  bool forward;
};

std::vector<HalfEdge> sorted_half_edges(const std::vector<Tri>& tris) {
  std::vector<HalfEdge> edges;
  edges.reserve(3 * tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = tris[t][k];
      const std::uint32_t b = tris[t][(k + 1) % 3];
      edges.push_back({std::min(a, b), std::max(a, b), static_cast<std::uint32_t>(t), a < b});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.lo != y.lo ? x.lo < y.lo : (x.hi != y.hi ? x.hi < y.hi : x.tri < y.tri);
  });
  return edges;
}

}  // namespace

namespace {

// Step 1: the representative of every vertex among exactly coincident ones (the lowest index).
std::vector<std::uint32_t> merged_vertices(const TriangleMesh& input) {
  const std::size_t nv = input.vertices.size();
  std::vector<std::uint32_t> order(nv);
  std::iota(order.begin(), order.end(), 0U);
  const auto less = [&](std::uint32_t a, std::uint32_t b) {
    const Vec3& p = input.vertices[a];
    const Vec3& q = input.vertices[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<std::uint32_t> rep(nv);
  for (std::size_t i = 0; i < nv;) {
    std::size_t j = i;
    while (j < nv && input.vertices[order[j]] == input.vertices[order[i]]) {
      rep[order[j]] = order[i];
      ++j;
    }
    i = j;
  }

  return rep;
}

// Step 2: the triangles over the representatives, without the degenerate ones.
// `source` gets the input index of every kept triangle.
std::vector<Tri> nondegenerate_triangles(const TriangleMesh& input,
                                         const std::vector<std::uint32_t>& rep,
                                         MeshStatistics& stats,
                                         std::vector<std::uint32_t>& source) {
  std::vector<Tri> tris;
  tris.reserve(input.triangles.size());
  source.clear();
  stats.degenerate_dropped = 0;
  for (std::size_t i = 0; i < input.triangles.size(); ++i) {
    const Tri& t0 = input.triangles[i];
    const Tri t = {rep[t0[0]], rep[t0[1]], rep[t0[2]]};
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) {
      ++stats.degenerate_dropped;
      continue;
    }
    // The test is scale-invariant: edges are divided by their largest coordinate first, so a
    // valid triangle at 1e200 (whose squared lengths overflow) is not taken for a degenerate one.
    const Vec3& a = input.vertices[t[0]];
    Vec3 ab = input.vertices[t[1]] - a;
    Vec3 ac = input.vertices[t[2]] - a;
    const double extent = std::max(ab.cwiseAbs().maxCoeff(), ac.cwiseAbs().maxCoeff());
    if (!(extent > 0.0) || !std::isfinite(extent)) {
      ++stats.degenerate_dropped;
      continue;
    }
    ab /= extent;
    ac /= extent;
    const Vec3 bc = ac - ab;
    const double longest2 = std::max({ab.squaredNorm(), ac.squaredNorm(), bc.squaredNorm()});
    const double cross = ab.cross(ac).norm();
    if (!(cross > 1e-14 * longest2)) {
      ++stats.degenerate_dropped;
      continue;
    }
    tris.push_back(t);
    source.push_back(static_cast<std::uint32_t>(i));
  }

  return tris;
}

// Step 3: duplicates (the same vertex set, any order and winding) dropped; the first one stays.
void drop_duplicate_triangles(std::vector<Tri>& tris, std::vector<std::uint32_t>& source,
                              MeshStatistics& stats) {
  std::vector<std::pair<Tri, std::uint32_t>> keys(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t) {
    Tri k = tris[t];
    std::sort(k.begin(), k.end());
    keys[t] = {k, static_cast<std::uint32_t>(t)};
  }
  std::sort(keys.begin(), keys.end());
  std::vector<char> keep(tris.size(), 1);
  for (std::size_t i = 1; i < keys.size(); ++i) {
    if (keys[i].first == keys[i - 1].first) keep[keys[i].second] = 0;
  }
  std::vector<Tri> kept;
  std::vector<std::uint32_t> kept_source;
  kept.reserve(tris.size());
  kept_source.reserve(tris.size());
  for (std::size_t t = 0; t < tris.size(); ++t) {
    if (keep[t]) {
      kept.push_back(tris[t]);
      kept_source.push_back(source[t]);
    }
  }
  stats.duplicates_dropped = tris.size() - kept.size();
  tris.swap(kept);
  source.swap(kept_source);
}

// Step 4: unreferenced vertices dropped, keeping the input order.
TriangleMesh compact_vertices(const TriangleMesh& input, std::vector<Tri> tris) {
  const std::size_t nv = input.vertices.size();
  TriangleMesh out;
  std::vector<std::uint32_t> remap(nv, std::numeric_limits<std::uint32_t>::max());
  for (const Tri& t : tris) {
    for (const std::uint32_t v : t) remap[v] = 0;
  }
  for (std::size_t v = 0; v < nv; ++v) {
    if (remap[v] == 0) {
      remap[v] = static_cast<std::uint32_t>(out.vertices.size());
      out.vertices.push_back(input.vertices[v]);
    }
  }
  for (Tri& t : tris) {
    for (std::uint32_t& v : t) v = remap[v];
  }
  out.triangles = std::move(tris);

  return out;
}

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// Step 5: edge groups and components. Per triangle side k: the neighbour across a manifold edge
// and whether the two traverse it in the same direction (i.e. disagree in winding).
struct Topology {
  std::vector<std::array<std::uint32_t, 3>> nbr;
  std::vector<std::array<char, 3>> same_dir;
  std::vector<char> nbr_count;
  std::vector<std::size_t> comp;  // component root of each triangle
  std::vector<char> comp_open;    // by root: has a boundary or non-manifold edge
};

Topology topology(const TriangleMesh& out, MeshStatistics& stats) {
  const std::size_t nt = out.triangles.size();
  Topology topo;
  const std::vector<HalfEdge> edges = sorted_half_edges(out.triangles);
  auto& nbr = topo.nbr;
  auto& same_dir = topo.same_dir;
  auto& nbr_count = topo.nbr_count;
  nbr.assign(nt, {kNone, kNone, kNone});
  same_dir.assign(nt, {0, 0, 0});
  nbr_count.assign(nt, 0);
  DisjointSets sets(nt);
  auto& comp_open = topo.comp_open;
  comp_open.assign(nt, 0);
  stats.boundary_edges = stats.non_manifold_edges = stats.inconsistent_edges = 0;
  std::vector<std::pair<std::size_t, std::size_t>> open_edges;  // [begin, end) groups not manifold
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].lo == edges[i].lo && edges[j].hi == edges[i].hi) ++j;
    const std::size_t n = j - i;
    for (std::size_t k = i + 1; k < j; ++k) sets.unite(edges[i].tri, edges[k].tri);
    if (n == 1) {
      ++stats.boundary_edges;
      open_edges.emplace_back(i, j);
    } else if (n == 2) {
      const HalfEdge& e = edges[i];
      const HalfEdge& f = edges[i + 1];
      const bool same = e.forward == f.forward;
      if (same) ++stats.inconsistent_edges;
      nbr[e.tri][nbr_count[e.tri]] = f.tri;
      same_dir[e.tri][nbr_count[e.tri]++] = same;
      nbr[f.tri][nbr_count[f.tri]] = e.tri;
      same_dir[f.tri][nbr_count[f.tri]++] = same;
    } else {
      ++stats.non_manifold_edges;
      open_edges.emplace_back(i, j);
    }
    i = j;
  }
  auto& comp = topo.comp;
  comp.resize(nt);
  stats.components = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    comp[t] = sets.find(t);
    if (comp[t] == t) ++stats.components;
  }
  for (const auto& [b, e] : open_edges) comp_open[comp[edges[b].tri]] = 1;

  return topo;
}

// Step 6: orientation.
void orient_components(TriangleMesh& out, const Topology& topo, MeshStatistics& stats) {
  const std::size_t nt = out.triangles.size();
  const auto& nbr = topo.nbr;
  const auto& same_dir = topo.same_dir;
  const auto& nbr_count = topo.nbr_count;
  const auto& comp = topo.comp;
  const auto& comp_open = topo.comp_open;
  // 6. Orientation. BFS over manifold edges from the lowest-index unvisited triangle, flipping
  // each neighbour to agree with the triangle it is reached from. A patch (the triangles one BFS
  // reaches) then keeps the orientation of the majority of its input triangles (ties: the
  // seed's). A closed component (no boundary or non-manifold edge, hence one patch) is finally
  // flipped as a whole if its signed volume is negative, so its normals point outward. Open
  // components have no inside: they keep their majority orientation.
  std::vector<char> flip(nt, 0);
  std::vector<char> seen(nt, 0);
  std::vector<std::uint32_t> queue;
  for (std::size_t s = 0; s < nt; ++s) {
    if (seen[s]) continue;
    queue.clear();
    queue.push_back(static_cast<std::uint32_t>(s));
    seen[s] = 1;
    std::size_t flipped = 0;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const std::uint32_t t = queue[q];
      for (int k = 0; k < nbr_count[t]; ++k) {
        const std::uint32_t u = nbr[t][k];
        if (seen[u]) continue;
        seen[u] = 1;
        flip[u] = static_cast<char>(flip[t] ^ same_dir[t][k]);
        flipped += flip[u];
        queue.push_back(u);
      }
    }
    if (2 * flipped > queue.size()) {
      for (const std::uint32_t t : queue) flip[t] = static_cast<char>(!flip[t]);
    }
  }
  // Signed volume per closed component, about the component's first vertex (less cancellation).
  std::vector<double> volume(nt, 0.0);
  std::vector<std::uint32_t> anchor(nt, kNone);
  for (std::size_t t = 0; t < nt; ++t) {
    const std::size_t c = comp[t];
    if (comp_open[c]) continue;
    if (anchor[c] == kNone) anchor[c] = out.triangles[t][0];
    const Vec3& o = out.vertices[anchor[c]];
    const Vec3 a = out.corner(t, 0) - o;
    const Vec3 b = out.corner(t, 1) - o;
    const Vec3 d = out.corner(t, 2) - o;
    const double v = a.dot(b.cross(d));
    volume[c] += flip[t] ? -v : v;
  }
  for (std::size_t t = 0; t < nt; ++t) {
    if (!comp_open[comp[t]] && volume[comp[t]] < 0.0) flip[t] = static_cast<char>(!flip[t]);
  }
  for (std::size_t t = 0; t < nt; ++t) {
    if (flip[t]) {
      std::swap(out.triangles[t][1], out.triangles[t][2]);
      ++stats.flipped_triangles;
    }
  }
  // Recount the disagreeing manifold edges with the new winding.
  stats.inconsistent_edges = 0;
  for (std::size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < nbr_count[t]; ++k) {
      const std::uint32_t u = nbr[t][k];
      if (u > t && (same_dir[t][k] ^ flip[t] ^ flip[u])) ++stats.inconsistent_edges;
    }
  }
}

}  // namespace

TriangleMesh clean_mesh(const TriangleMesh& input, bool orient, MeshStatistics& stats) {
  if (const std::string problem = input.validate(); !problem.empty()) throw Error(problem);
  stats.input_triangles = input.triangles.size();
  const std::vector<std::uint32_t> rep = merged_vertices(input);
  std::vector<std::uint32_t> source;  // input index of each kept triangle
  std::vector<Tri> tris = nondegenerate_triangles(input, rep, stats, source);
  drop_duplicate_triangles(tris, source, stats);
  TriangleMesh out = compact_vertices(input, std::move(tris));
  if (input.has_faces()) {
    out.face_ids.reserve(source.size());
    for (const std::uint32_t i : source) out.face_ids.push_back(input.face_ids[i]);
  }
  const Topology topo = topology(out, stats);
  stats.flipped_triangles = 0;
  if (orient && !out.triangles.empty()) orient_components(out, topo, stats);
  stats.vertices = out.vertices.size();
  stats.triangles = out.triangles.size();
  stats.area = out.area();
  stats.bounds = out.bounds();
  return out;
}

namespace {

// The checks, cleaning and scaling shared by files and in-memory meshes (throws Error without the
// file name; the callers add it).
void finish_mesh(TriangleMesh mesh, const MeshLoadOptions& options, MeshLoadResult& result,
                 std::size_t short_faces = 0) {
  for (std::size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!mesh.vertices[v].allFinite()) {
      throw Error("vertex " + std::to_string(v) + " has a non-finite coordinate (" +
                  std::to_string(mesh.vertices[v].x()) + ", " +
                  std::to_string(mesh.vertices[v].y()) + ", " +
                  std::to_string(mesh.vertices[v].z()) + ")");
    }
  }
  result.stats.short_faces_dropped = short_faces;
  if (mesh.triangles.empty()) {
    throw Error(short_faces > 0 ? "no triangles: all " + std::to_string(short_faces) +
                                      " faces have fewer than 3 vertices"
                                : std::string("no triangles (the file has no faces)"));
  }
  if (mesh.vertices.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw Error("too many vertices (" + std::to_string(mesh.vertices.size()) + ")");
  }

  // Clean in file units (exact merging is not disturbed by rounding in the scaling).
  MeshStatistics& stats = result.stats;
  result.mesh = clean_mesh(mesh, options.orient, stats);
  if (result.mesh.triangles.empty()) {
    throw Error("no triangles left after dropping " + std::to_string(stats.degenerate_dropped) +
                " degenerate and " + std::to_string(stats.duplicates_dropped) +
                " duplicate triangles");
  }
  double scale = options.units == InputUnits::kMillimetre ? 1e-3 : 1.0;
  Vec3 offset = Vec3::Zero();
  if (options.fit_length > 0.0) {
    const BoundingBox b = result.mesh.bounds();
    const double longest = b.size().maxCoeff();
    if (!(longest > 0.0)) throw Error("cannot fit: the mesh has zero extent");
    scale = options.fit_length / longest;
    offset = -scale * b.center();
  }
  for (Vec3& p : result.mesh.vertices) p = scale * p + offset;
  stats.scale_applied = scale;
  stats.area = result.mesh.area();
  stats.bounds = result.mesh.bounds();
}

}  // namespace

std::vector<std::string> mesh_warnings(const MeshStatistics& s, bool orient) {
  std::vector<std::string> out;
  if (s.inconsistent_edges > 0 && !orient) {
    out.push_back(std::to_string(s.inconsistent_edges) +
                  " edges are inconsistently wound, so some normals point inward and those "
                  "surfaces count as unseen; --orient repairs it");
  }
  if (s.short_faces_dropped > 0) {
    out.push_back(std::to_string(s.short_faces_dropped) +
                  " faces with fewer than 3 vertices dropped (not triangles)");
  }
  return out;
}

MeshLoadResult load_mesh(const std::filesystem::path& path, const MeshLoadOptions& options) {
  namespace fs = std::filesystem;
  const std::string name = path.string();
  if (const std::string problem = options.validate(); !problem.empty()) {
    throw Error(with_file(name, "invalid load options: " + problem));
  }
  MeshLoadResult result;
  MeshStatistics& stats = result.stats;
  try {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error("no such file");
    if (fs::is_directory(path, ec)) throw Error("is a directory, not a mesh file");
    if (!fs::is_regular_file(path, ec))  // a FIFO would block a read, a device never ends
      throw Error("not a regular file (a device, pipe or socket), not a mesh file");
    const std::string ext = lower_extension(path);
    mesh_detail::RawMesh raw;
    const auto read = [&](auto reader) {
      const std::string data = read_whole_file(path);
      if (data.empty()) throw Error("the file is empty");
      raw = reader(std::string_view(data));
    };
    if (ext == ".ply") {
      read(mesh_detail::read_ply);
    } else if (ext == ".obj") {
      read(mesh_detail::read_obj);
    } else if (ext == ".stl") {
      read(mesh_detail::read_stl);
    } else if (ext == ".off") {
      read(mesh_detail::read_off);
    } else if (!ext.empty() && mesh_detail::assimp_supports(ext)) {
      if (fs::file_size(path, ec) == 0) throw Error("the file is empty");
      raw = mesh_detail::read_with_assimp(path);
    } else if (ext.empty()) {
      throw Error(
          "unknown mesh format: the file name has no extension (supported: .ply .obj "
          ".stl .off and the formats assimp reads)");
    } else {
      throw Error("unknown mesh format '" + ext +
                  "' (supported: .ply .obj .stl .off and the formats assimp reads)");
    }
    stats.format = ext.substr(1);
    stats.reader =
        (ext == ".ply" || ext == ".obj" || ext == ".stl" || ext == ".off") ? "sightline" : "assimp";

    TriangleMesh mesh;
    mesh.vertices = std::move(raw.vertices);
    mesh.triangles = std::move(raw.triangles);
    finish_mesh(std::move(mesh), options, result, raw.short_faces);
  } catch (const Error& e) {
    throw Error(with_file(name, e.what()));
  } catch (const std::bad_alloc&) {
    throw Error(with_file(name, "out of memory while reading"));
  } catch (const std::filesystem::filesystem_error& e) {
    throw Error(with_file(name, e.code().message()));
  }
  return result;
}

MeshLoadResult load_mesh(const TriangleMesh& mesh, const MeshLoadOptions& options,
                         const std::string& name) {
  if (const std::string problem = options.validate(); !problem.empty()) {
    throw Error(with_file(name, "invalid load options: " + problem));
  }
  MeshLoadResult result;
  result.stats.format = "memory";
  result.stats.reader = "sightline";
  try {
    for (const auto& t : mesh.triangles)
      for (std::uint32_t i : t)
        if (i >= mesh.vertices.size())
          throw Error("a triangle has vertex index " + std::to_string(i) + " but the mesh has " +
                      std::to_string(mesh.vertices.size()) + " vertices");
    finish_mesh(mesh, options, result);
  } catch (const Error& e) {
    throw Error(with_file(name, e.what()));
  } catch (const std::bad_alloc&) {
    throw Error(with_file(name, "out of memory"));
  }
  return result;
}

void save_mesh_ply(const std::filesystem::path& path, const TriangleMesh& mesh) {
  if (const std::string problem = mesh.validate(); !problem.empty()) {
    throw Error(with_file(path.string(), "cannot save an invalid mesh: " + problem));
  }
  io::write_file_atomically(
      path,
      [&](std::ostream& out) {
        out << "ply\nformat binary_little_endian 1.0\ncomment written by sightline\n"
            << "element vertex " << mesh.vertices.size() << "\n"
            << "property double x\nproperty double y\nproperty double z\n"
            << "element face " << mesh.triangles.size() << "\n"
            << "property list uchar uint vertex_indices\nend_header\n";
        const auto put_le = [&](auto value) {
          unsigned char b[sizeof(value)];
          std::memcpy(b, &value, sizeof(value));
          if constexpr (std::endian::native == std::endian::big) {
            std::reverse(std::begin(b), std::end(b));
          }
          out.write(reinterpret_cast<const char*>(b), sizeof(b));
        };
        for (const Vec3& p : mesh.vertices) {
          put_le(p.x());
          put_le(p.y());
          put_le(p.z());
        }
        for (const auto& t : mesh.triangles) {
          put_le(static_cast<std::uint8_t>(3));
          put_le(t[0]);
          put_le(t[1]);
          put_le(t[2]);
        }
      },
      true);
}

}  // namespace sightline
