// CAD input's cost (issue 15 target): tessellating and planning a 200 mm STEP part of a few
// hundred faces costs at most 20 % more than planning its mesh exported to STL at the same
// resolution. The part is generated here by OpenCASCADE (a drilled plate, 6 + 2 x rows x cols
// faces); its tessellation at the default chordal / angular deviation is written as binary STL
// (millimetres); then STEP and STL are each loaded and planned with the default settings (1 mm,
// the Gocator), in pairs alternating the order, in the same run. Prints (and writes, given a
// path) JSON: medians per side, the ratio, the machine load before and after.
// Usage: bench_cad [OUT.json] [PAIRS (default 5)]
#include <fmt/core.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sightline/cad/cad.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/pipeline/plan.hpp"

using namespace sightline;
namespace fs = std::filesystem;

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

std::string loadavg() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

std::string commit() {
  std::string out;
  if (FILE* p =
          popen(("git -C " + std::string(SIGHTLINE_SOURCE_DIR) + " rev-parse --short HEAD").c_str(),
                "r")) {
    char buf[64] = {};
    if (fgets(buf, sizeof buf, p)) out = buf;
    pclose(p);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out;
}

// Binary STL in millimetres, facet normals from the winding.
void write_stl(const fs::path& path, const TriangleMesh& mesh) {
  io::write_file_atomically(
      path,
      [&](std::ostream& out) {
        char header[80] = {};
        std::snprintf(header, sizeof header, "sightline bench_cad tessellation, mm");
        out.write(header, 80);
        const auto n = static_cast<std::uint32_t>(mesh.num_triangles());
        out.write(reinterpret_cast<const char*>(&n), 4);
        for (std::size_t t = 0; t < mesh.num_triangles(); ++t) {
          float f[12];
          const Vec3 nrm = mesh.triangle_normal(t);
          for (int k = 0; k < 3; ++k) f[k] = static_cast<float>(nrm[k]);
          for (int c = 0; c < 3; ++c)
            for (int k = 0; k < 3; ++k)
              f[3 + 3 * c + k] = static_cast<float>(1e3 * mesh.corner(t, c)[k]);
          out.write(reinterpret_cast<const char*>(f), sizeof f);
          const std::uint16_t attr = 0;
          out.write(reinterpret_cast<const char*>(&attr), 2);
        }
      },
      true);
}

struct Side {
  std::vector<double> total, prepare, plan;
  std::size_t points = 0, triangles = 0, views = 0;
  double coverage = 0;
};

void run(const fs::path& file, const PartSettings& ps, const PlanSettings& pl, Side& s) {
  const auto t0 = std::chrono::steady_clock::now();
  const Part part = Part::load(file, ps);
  const auto t1 = std::chrono::steady_clock::now();
  const PartPlan plan = plan_part(part, pl);
  const auto t2 = std::chrono::steady_clock::now();
  s.prepare.push_back(std::chrono::duration<double>(t1 - t0).count());
  s.plan.push_back(std::chrono::duration<double>(t2 - t1).count());
  s.total.push_back(std::chrono::duration<double>(t2 - t0).count());
  s.points = part.points().size();
  s.triangles = part.mesh().num_triangles();
  s.views = plan.selection ? plan.selection->cover.views.size() : 0;
  s.coverage = plan.selection ? plan.selection->cover.coverage : 0;
}

std::string side_json(const Side& s) {
  return fmt::format(
      "{{\"median_total_s\": {:.4f}, \"median_prepare_s\": {:.4f}, \"median_plan_s\": {:.4f}, "
      "\"points\": {}, \"triangles\": {}, \"views\": {}, \"coverage\": {:.4f}, \"totals_s\": "
      "[{}]}}",
      median(s.total), median(s.prepare), median(s.plan), s.points, s.triangles, s.views,
      s.coverage, [&] {
        std::string t;
        for (double x : s.total) t += (t.empty() ? "" : ", ") + fmt::format("{:.4f}", x);
        return t;
      }());
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out_path = argc > 1 ? argv[1] : "";
  const int pairs = argc > 2 ? std::max(1, std::atoi(argv[2])) : 5;
  const fs::path dir = fs::temp_directory_path() / "sightline_bench_cad";
  fs::create_directories(dir);
  const fs::path step = dir / "drilled_plate.step";
  const fs::path stl = dir / "drilled_plate.stl";
  // 200 x 150 x 20 mm, 12 x 16 blind holes of 6 mm diameter, 12 mm deep: 390 faces.
  cad::DrilledPlate plate;
  plate.size = Vec3(0.2, 0.15, 0.02);
  plate.rows = 12;
  plate.cols = 16;
  plate.hole_radius = 0.003;
  plate.hole_depth = 0.012;
  cad::write_solid(plate, step, cad::CadFormat::kStep);

  const PartSettings ps;  // the defaults: 1 mm, 70 deg, the Gocator; chordal delta / 10
  const PlanSettings pl;
  const PartMesh tess = read_part_mesh(step, ps);
  write_stl(stl, tess.loaded.mesh);
  const std::string load_before = loadavg();
  Side a, b;  // a: STEP (tessellating included), b: STL of the same tessellation
  for (int k = 0; k < pairs; ++k) {
    if (k % 2 == 0) {
      run(step, ps, pl, a);
      run(stl, ps, pl, b);
    } else {
      run(stl, ps, pl, b);
      run(step, ps, pl, a);
    }
    std::fprintf(stderr, "pair %d: step %.3f s, stl %.3f s\n", k, a.total.back(), b.total.back());
  }
  const std::string load_after = loadavg();
  const double ratio = median(a.total) / median(b.total);
  const std::string json = fmt::format(
      "{{\n \"benchmark\": \"bench_cad\",\n \"commit\": \"{}\",\n \"part\": \"drilled plate 200 x "
      "150 x 20 mm, {} x {} blind holes\",\n \"faces\": {},\n \"chordal_mm\": {:.4g},\n "
      "\"angular_deg\": {:.4g},\n \"tessellation_s\": {:.4f},\n \"pairs\": {},\n \"step\": {},\n "
      "\"stl\": {},\n \"ratio_step_over_stl\": {:.4f},\n \"target\": \"<= 1.20\",\n "
      "\"loadavg_before\": \"{}\",\n \"loadavg_after\": \"{}\"\n}}\n",
      commit(), plate.rows, plate.cols, tess.faces.size(), ps.chordal_deviation() * 1e3,
      ps.angular * 57.29577951308232, tess.cad.read_seconds + tess.cad.tessellation_seconds, pairs,
      side_json(a), side_json(b), ratio, load_before, load_after);
  std::fputs(json.c_str(), stdout);
  if (!out_path.empty()) io::write_text_atomically(out_path, json);
  return 0;
}
