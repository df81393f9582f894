// Poisson-disk sampling at scale (issue 18, docs/performance.md "Cost model: large parts"): the
// cost per accepted point of sample_surface against the plain sequential pass it replaced (kept
// here only, built from the same internals), on a mesh fitted to several sizes, both in the same
// run and in turn (old, new, old, new ...), with a check that both give the same points.
//
// Usage: bench_sampling [--mesh PATH] [--sizes 200,400,600,800] [--reps 3] [--subdivide-at 800]
//                       [--write-subdivided PATH] [--batch SAMPLES]
// --subdivide-at L adds the mesh at L mm after two rounds of 4-to-1 midpoint subdivision (16x
// the triangles, the same surface); --write-subdivided writes that mesh as OBJ (for `sightline
// plan` in scripts/bench_sampling.sh) and nothing is shipped. Prints one JSON object per line:
// CPU seconds (process CPU time, so the machine's load inflates them less than wall time) at one
// thread for the old and the new pass, wall seconds of the new pass at 2 threads, medians,
// microseconds per accepted point, and /proc/loadavg before and after.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sampling/sampling_detail.hpp"
#include "sightline/mesh/mesh_io.hpp"
#include "sightline/sampling/surface_points.hpp"

using namespace sightline;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string loadavg() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

/// The old sampler's grid (83b0152): an open-addressing hash of cells (edge delta_max), each a
/// linked list of accepted points (indices into `points`, chained through `next`).
class PoissonGrid {
 public:
  PoissonGrid(const Vec3& origin, double cell) : origin_(origin), inv_cell_(1.0 / cell) {
    slots_.assign(1024, Slot{});
    mask_ = slots_.size() - 1;
    // Neighbour offsets sorted by how likely they hold a conflicting point: centre, faces,
    // edges, corners (early exit on the first conflict).
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) offsets_.push_back({dx, dy, dz});
      }
    }
    std::stable_sort(offsets_.begin(), offsets_.end(), [](const auto& a, const auto& b) {
      return std::abs(a[0]) + std::abs(a[1]) + std::abs(a[2]) <
             std::abs(b[0]) + std::abs(b[1]) + std::abs(b[2]);
    });
  }

  /// True if no accepted point q has |p - q| < r (r = the cell edge, squared r2).
  [[nodiscard]] bool is_free(const Vec3& p, double r2) const {
    const Vec3 s = (p - origin_) * inv_cell_;
    const std::array<std::int64_t, 3> c = {static_cast<std::int64_t>(std::floor(s.x())),
                                           static_cast<std::int64_t>(std::floor(s.y())),
                                           static_cast<std::int64_t>(std::floor(s.z()))};
    // Distance (in cells) from p to the low and high faces of its cell, per axis.
    std::array<double, 3> lo{}, hi{};
    for (int a = 0; a < 3; ++a) {
      lo[a] = s[a] - static_cast<double>(c[a]);
      hi[a] = 1.0 - lo[a];
    }
    for (const auto& o : offsets_) {
      double d2 = 0.0;  // squared distance from p to the neighbour cell's box, in cells
      for (int a = 0; a < 3; ++a) {
        const double d = o[a] < 0 ? lo[a] : (o[a] > 0 ? hi[a] : 0.0);
        d2 += d * d;
      }
      if (d2 > 1.0 + 1e-9) continue;  // margin covers rounding of the scaled coordinates
      const std::uint64_t key = pack(c[0] + o[0], c[1] + o[1], c[2] + o[2]);
      for (std::int32_t i = find(key); i >= 0; i = next_[static_cast<std::size_t>(i)]) {
        if ((points_[static_cast<std::size_t>(i)] - p).squaredNorm() < r2) return false;
      }
    }
    return true;
  }

  void insert(const Vec3& p) {
    if (2 * (used_ + 1) > slots_.size()) grow();
    const Vec3 s = (p - origin_) * inv_cell_;
    const auto x = static_cast<std::int64_t>(std::floor(s.x()));
    const auto y = static_cast<std::int64_t>(std::floor(s.y()));
    const auto z = static_cast<std::int64_t>(std::floor(s.z()));
    const auto index = static_cast<std::int32_t>(points_.size());
    points_.push_back(p);
    Slot& slot = probe(pack(x, y, z));
    if (slot.head < 0) {
      slot.key = pack(x, y, z);
      ++used_;
    }
    next_.push_back(slot.head);
    slot.head = index;
  }

 private:
  // A cell key packs the three cell coordinates modulo 2^21. Distinct cells that wrap onto the
  // same key share a list, which costs time but not correctness (distances are checked).
  struct Slot {
    std::uint64_t key = 0;
    std::int32_t head = -1;
  };

  static std::uint64_t pack(std::int64_t x, std::int64_t y, std::int64_t z) {
    constexpr std::uint64_t m = (1ULL << 21) - 1;
    return (static_cast<std::uint64_t>(x) & m) << 42 | (static_cast<std::uint64_t>(y) & m) << 21 |
           (static_cast<std::uint64_t>(z) & m);
  }
  [[nodiscard]] std::int32_t find(std::uint64_t key) const {
    for (std::size_t h = static_cast<std::size_t>(mix64(key)) & mask_;; h = (h + 1) & mask_) {
      const Slot& s = slots_[h];
      if (s.head < 0) return -1;
      if (s.key == key) return s.head;
    }
  }
  Slot& probe(std::uint64_t key) {
    for (std::size_t h = static_cast<std::size_t>(mix64(key)) & mask_;; h = (h + 1) & mask_) {
      Slot& s = slots_[h];
      if (s.head < 0 || s.key == key) return s;
    }
  }
  void grow() {
    std::vector<Slot> old;
    old.swap(slots_);
    slots_.assign(old.size() * 2, Slot{});
    mask_ = slots_.size() - 1;
    for (const Slot& s : old) {
      if (s.head >= 0) probe(s.key) = s;
    }
  }

  Vec3 origin_;
  double inv_cell_;
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t used_ = 0;
  std::vector<Vec3> points_;
  std::vector<std::int32_t> next_;
  std::vector<std::array<int, 3>> offsets_;
};

/// The sampler as it was at 83b0152: every sample in stream order against one hash grid of all
/// accepted points (the grid outgrows the caches as the part grows: the cost this bench shows).
SurfacePoints sequential_pass(const TriangleMesh& mesh, const SamplingOptions& o) {
  using namespace sampling_detail;
  const MonteCarlo mc(mesh);
  const double delta2 = o.delta_max * o.delta_max;
  const auto target = static_cast<std::size_t>(std::ceil(mc.area() / delta2 * (1 - 1e-12)));
  const auto total =
      static_cast<std::size_t>(std::ceil(o.oversampling * mc.area() / delta2 * (1 - 1e-12)));
  const std::size_t chunks = (total + kChunk - 1) / kChunk;
  constexpr std::size_t kPerBatch = 64;  // as the old sampler
  PoissonGrid grid(mesh.bounds().min, o.delta_max);
  std::vector<Sample> buffer(std::min(chunks, kPerBatch) * kChunk);
  SurfacePoints out;
  for (std::size_t first = 0; first < chunks; first += kPerBatch) {
    const std::size_t batch = std::min(kPerBatch, chunks - first);
    for (std::size_t k = 0; k < batch; ++k) {
      const std::size_t c = first + k;
      mc.chunk(o.seed, c, std::min(kChunk, total - c * kChunk), buffer.data() + k * kChunk);
    }
    const std::size_t n = std::min(batch * kChunk, total - first * kChunk);
    for (std::size_t i = 0; i < n; ++i) {
      if (!grid.is_free(buffer[i].p, delta2)) continue;
      grid.insert(buffer[i].p);
      out.positions.push_back(buffer[i].p);
      out.normals.push_back(mesh.triangle_normal(buffer[i].triangle));
      out.triangles.push_back(buffer[i].triangle);
      if (out.size() >= target) return out;
    }
  }
  return out;
}

/// One round of 4-to-1 midpoint subdivision: the same surface in 4x the triangles.
TriangleMesh subdivide(const TriangleMesh& m) {
  TriangleMesh out;
  out.vertices = m.vertices;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
  auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
    const auto key = std::minmax(a, b);
    const auto [it, fresh] = mid.try_emplace({key.first, key.second}, 0);
    if (fresh) {
      it->second = static_cast<std::uint32_t>(out.vertices.size());
      out.vertices.push_back(0.5 * (m.vertices[a] + m.vertices[b]));
    }
    return it->second;
  };
  out.triangles.reserve(4 * m.triangles.size());
  for (const auto& t : m.triangles) {
    const std::uint32_t ab = midpoint(t[0], t[1]), bc = midpoint(t[1], t[2]),
                        ca = midpoint(t[2], t[0]);
    out.triangles.push_back({t[0], ab, ca});
    out.triangles.push_back({ab, t[1], bc});
    out.triangles.push_back({ca, bc, t[2]});
    out.triangles.push_back({ab, bc, ca});
  }
  return out;
}

void write_obj(const std::filesystem::path& path, const TriangleMesh& m) {
  std::ofstream f(path);
  f.precision(17);
  for (const Vec3& v : m.vertices) f << "v " << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  for (const auto& t : m.triangles)
    f << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = std::string(SIGHTLINE_SOURCE_DIR) + "/../shared/models/dragon_100k.obj";
  std::vector<double> sizes = {200, 400, 600, 800};
  int reps = 3;
  double subdivide_at = 0.0;
  std::string write_subdivided;
  std::size_t batch = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--mesh") {
      path = v;
    } else if (a == "--sizes") {
      sizes.clear();
      std::stringstream ss(v);
      for (std::string s; std::getline(ss, s, ',');) sizes.push_back(std::stod(s));
    } else if (a == "--reps") {
      reps = std::max(1, std::atoi(v.c_str()));
    } else if (a == "--subdivide-at") {
      subdivide_at = std::stod(v);
    } else if (a == "--batch") {
      batch = std::strtoull(v.c_str(), nullptr, 10);
    } else if (a == "--write-subdivided") {
      write_subdivided = v;
    } else {
      std::fprintf(stderr, "bench_sampling: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (!std::filesystem::exists(path)) {
    std::fprintf(stderr, "bench_sampling: %s not found\n", path.c_str());
    return 2;
  }
  struct Case {
    double size_mm;
    int subdivisions;
  };
  std::vector<Case> cases;
  for (double s : sizes) cases.push_back({s, 0});
  if (subdivide_at > 0) cases.push_back({subdivide_at, 2});

  for (const Case& c : cases) {
    MeshLoadOptions lo;
    lo.fit_length = c.size_mm * 1e-3;
    TriangleMesh mesh = load_mesh(path, lo).mesh;
    for (int k = 0; k < c.subdivisions; ++k) mesh = subdivide(mesh);
    if (c.subdivisions > 0 && !write_subdivided.empty()) {
      write_obj(write_subdivided, mesh);  // in metres: plan it with --units m
    }
    SamplingOptions o;  // the CLI's defaults: delta 1 mm, 10x oversampling, seed 1
    o.delta_max = 1e-3;
    o.batch_samples = batch;
    const std::string load_before = loadavg();
    std::vector<double> old_cpu, new_cpu, new_wall2;
    SamplingResult fresh;
    bool same = true;
    for (int r = 0; r < reps; ++r) {
      double t = cpu_seconds();
      const SurfacePoints old_points = sequential_pass(mesh, o);
      old_cpu.push_back(cpu_seconds() - t);
      o.threads = 1;
      t = cpu_seconds();
      fresh = sample_surface(mesh, o);
      new_cpu.push_back(cpu_seconds() - t);
      same = same && old_points.positions == fresh.points.positions &&
             old_points.triangles == fresh.points.triangles;
      o.threads = 2;
      t = wall_seconds();
      const SamplingResult two = sample_surface(mesh, o);
      new_wall2.push_back(wall_seconds() - t);
      same = same && two.points.positions == fresh.points.positions;
    }
    const double n = static_cast<double>(fresh.points.size());
    const double oc = median(old_cpu), nc = median(new_cpu), nw = median(new_wall2);
    std::printf(
        "{\"size_mm\": %.0f, \"subdivisions\": %d, \"triangles\": %zu, \"area_mm2\": %.1f, "
        "\"candidates\": %zu, \"points\": %zu, \"reps\": %d, \"same_points\": %s,\n"
        " \"old_cpu_s_1thread\": %.4f, \"new_cpu_s_1thread\": %.4f, \"new_wall_s_2threads\": "
        "%.4f,\n \"old_us_per_point\": %.3f, \"new_us_per_point\": %.3f, "
        "\"new_us_per_point_wall_2threads\": %.3f, \"old_over_new_cpu\": %.3f,\n"
        " \"old_cpu_runs\": [%s], \"new_cpu_runs\": [%s], \"loadavg_before\": \"%s\", "
        "\"loadavg_after\": \"%s\"}\n",
        c.size_mm, c.subdivisions, mesh.num_triangles(), mesh.area() * 1e6,
        fresh.monte_carlo_samples, fresh.points.size(), reps, same ? "true" : "false", oc, nc, nw,
        1e6 * oc / n, 1e6 * nc / n, 1e6 * nw / n, oc / nc,
        [&] {
          std::string s;
          for (double x : old_cpu) s += (s.empty() ? "" : ", ") + std::to_string(x);
          return s;
        }()
            .c_str(),
        [&] {
          std::string s;
          for (double x : new_cpu) s += (s.empty() ? "" : ", ") + std::to_string(x);
          return s;
        }()
            .c_str(),
        load_before.c_str(), loadavg().c_str());
    std::fflush(stdout);
    if (!same) {
      std::fprintf(stderr, "bench_sampling: the old and new passes disagree at %.0f mm\n",
                   c.size_mm);
      return 1;
    }
  }
  return 0;
}
