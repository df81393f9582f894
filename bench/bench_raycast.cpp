// Ray throughput of the Embree caster (SPEC 5): the product's batched occluded() (Morton-sorted
// rtcOccluded16 packets) against a plain loop of rtcOccluded1 over the same rays, plus the other
// strategies for reference. Workload as the simulation issues it: one origin per batch, many
// targets on the surface.
//
//   bench_raycast [model.obj] [--reps N] [--points N] [--views N]
//
// Default model: ../shared/models/dragon_100k.obj relative to the source tree (not shipped with
// the project). The mesh is scaled so that its longest bounding-box side is 200 mm, centred at
// the origin. Prints one JSON object with median rays/s per strategy and thread count.
#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "raycast/embree_baseline.hpp"
#include "sightline/core/parallel.hpp"
#include "sightline/core/random.hpp"
#include "sightline/raycast/ray_caster.hpp"

namespace {

using namespace sightline;
using raycast_detail::EmbreeStrategy;

// Minimal OBJ reader ('v' and 'f' records; polygons fanned; "i/j/k" and negative indices).
TriangleMesh read_obj(const std::string& path) {
  std::ifstream in(path);
  if (!in) {
    std::cerr << path << ": cannot open\n";
    std::exit(2);
  }
  TriangleMesh mesh;
  std::string line;
  std::vector<std::int64_t> face;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.size() < 2) continue;
    std::istringstream ss(line.substr(2));
    if (line[0] == 'v' && line[1] == ' ') {
      Vec3 p;
      ss >> p.x() >> p.y() >> p.z();
      mesh.vertices.push_back(p);
    } else if (line[0] == 'f' && line[1] == ' ') {
      face.clear();
      std::string token;
      while (ss >> token) {
        std::int64_t i = std::stoll(token.substr(0, token.find('/')));
        face.push_back(i < 0 ? static_cast<std::int64_t>(mesh.vertices.size()) + i : i - 1);
      }
      for (std::size_t k = 1; k + 1 < face.size(); ++k) {
        mesh.triangles.push_back({static_cast<std::uint32_t>(face[0]),
                                  static_cast<std::uint32_t>(face[k]),
                                  static_cast<std::uint32_t>(face[k + 1])});
      }
    }
  }
  if (std::string problem = mesh.validate(); !problem.empty()) {
    std::cerr << path << ": " << problem << "\n";
    std::exit(2);
  }
  return mesh;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  std::string path = std::string(SIGHTLINE_SOURCE_DIR) + "/../shared/models/dragon_100k.obj";
  int reps = 7;
  std::size_t num_points = 40000;
  std::size_t num_views = 100;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--reps" && i + 1 < argc) {
      reps = std::atoi(argv[++i]);
    } else if (a == "--points" && i + 1 < argc) {
      num_points = static_cast<std::size_t>(std::atoll(argv[++i]));
    } else if (a == "--views" && i + 1 < argc) {
      num_views = static_cast<std::size_t>(std::atoll(argv[++i]));
    } else {
      path = a;
    }
  }

  TriangleMesh mesh = read_obj(path);
  {
    const BoundingBox box = mesh.bounds();
    const double scale = 0.2 / box.size().maxCoeff();
    mesh.transform(scale, -scale * box.center());
  }

  // Targets: barycentres of a random subset of triangles, in random order (as sampled points come).
  Rng rng(derive_seed(2026, 1));
  std::vector<std::size_t> tri_ids(mesh.num_triangles());
  for (std::size_t t = 0; t < tri_ids.size(); ++t) tri_ids[t] = t;
  portable_shuffle(tri_ids.begin(), tri_ids.end(), rng);
  num_points = std::min(num_points, tri_ids.size());
  std::vector<Vec3> targets(num_points);
  for (std::size_t i = 0; i < num_points; ++i) {
    const std::size_t t = tri_ids[i];
    targets[i] = (mesh.corner(t, 0) + mesh.corner(t, 1) + mesh.corner(t, 2)) / 3.0;
  }
  // Viewpoints: random directions at 361 mm from the part centre (the middle of the Gocator DOF).
  std::vector<Vec3> origins(num_views);
  for (Vec3& o : origins) {
    Vec3 d;
    do {
      d = Vec3(2 * uniform01(rng) - 1, 2 * uniform01(rng) - 1, 2 * uniform01(rng) - 1);
    } while (d.norm() < 1e-3 || d.norm() > 1.0);
    o = 0.361 * d.normalized();
  }

  struct Variant {
    const char* name;
    EmbreeStrategy strategy;
  };
  const std::array<Variant, 5> variants = {
      {{"batched_sorted_packet16", EmbreeStrategy::kPacket16Sorted},
       {"packet16_unsorted", EmbreeStrategy::kPacket16},
       {"stream_1M", EmbreeStrategy::kStream1M},
       {"plain_rtcOccluded1", EmbreeStrategy::kSingle},
       {"direction_sorted_packet16", EmbreeStrategy::kPacket16DirSorted}}};

  const auto t_build0 = std::chrono::steady_clock::now();
  std::vector<std::unique_ptr<RayCaster>> casters;
  for (const Variant& v : variants) {
    casters.push_back(raycast_detail::make_embree_caster(mesh, {}, v.strategy));
  }
  const double build_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_build0).count() /
      static_cast<double>(variants.size());

  // Reference flags from the plain loop; every strategy must reproduce them (nearly: float
  // rounding may differ at edges between kernels).
  std::vector<std::uint8_t> reference(num_views * num_points);
  for (std::size_t v = 0; v < num_views; ++v) {
    casters[3]->occluded(origins[v], targets,
                         std::span<std::uint8_t>(reference.data() + v * num_points, num_points));
  }
  std::size_t hidden_total = 0;
  for (std::uint8_t h : reference) hidden_total += h;

  const double rays = static_cast<double>(num_views * num_points);
  std::ostringstream json;
  json << "{\n  \"model\": \"" << path << "\",\n  \"triangles\": " << mesh.num_triangles()
       << ",\n  \"targets_per_batch\": " << num_points << ",\n  \"batches\": " << num_views
       << ",\n  \"rays_per_run\": " << static_cast<std::size_t>(rays)
       << ",\n  \"hidden_fraction\": " << static_cast<double>(hidden_total) / rays
       << ",\n  \"scene_build_seconds\": " << build_seconds << ",\n  \"repetitions\": " << reps
       << ",\n  \"results\": [";
  bool first = true;
  // Strategies are interleaved within each repetition, so that a change of machine load affects
  // them alike; rays per CPU-second (process CPU time) is reported beside the wall-clock rate.
  for (int threads : {1, 2}) {
    const std::size_t nv = variants.size();
    std::vector<std::vector<double>> wall_rate(nv), cpu_rate(nv);
    std::vector<std::size_t> mismatches(nv, 0);
    std::vector<std::uint8_t> hidden(num_views * num_points);
    for (int r = 0; r < reps; ++r) {
      for (std::size_t k = 0; k < nv; ++k) {
        const std::clock_t c0 = std::clock();
        const auto t0 = std::chrono::steady_clock::now();
        parallel_for(num_views, threads, [&](std::size_t begin, std::size_t end) {
          for (std::size_t v = begin; v < end; ++v) {
            casters[k]->occluded(
                origins[v], targets,
                std::span<std::uint8_t>(hidden.data() + v * num_points, num_points));
          }
        });
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
        wall_rate[k].push_back(rays / s);
        cpu_rate[k].push_back(rays / std::max(cpu, 1e-9));
        if (r == 0) {
          for (std::size_t i = 0; i < hidden.size(); ++i)
            mismatches[k] += hidden[i] != reference[i];
        }
      }
    }
    for (std::size_t k = 0; k < nv; ++k) {
      json << (first ? "\n" : ",\n") << "    {\"strategy\": \"" << variants[k].name
           << "\", \"threads\": " << threads
           << ", \"median_rays_per_second\": " << median(wall_rate[k])
           << ", \"min\": " << *std::min_element(wall_rate[k].begin(), wall_rate[k].end())
           << ", \"max\": " << *std::max_element(wall_rate[k].begin(), wall_rate[k].end())
           << ", \"median_rays_per_cpu_second\": " << median(cpu_rate[k])
           << ", \"mismatches_vs_plain\": " << mismatches[k] << "}";
      first = false;
    }
    json << ",\n    {\"threads\": " << threads
         << ", \"ratio_batched_over_plain\": " << median(wall_rate[0]) / median(wall_rate[3])
         << ", \"ratio_per_cpu_second\": " << median(cpu_rate[0]) / median(cpu_rate[3])
         << ", \"ratio_direction_sorted_over_plain\": "
         << median(wall_rate[4]) / median(wall_rate[3]) << "}";
  }
  json << "\n  ]\n}\n";
  std::cout << json.str();
  return 0;
}
