// Set-cover benchmark (issue "Fewest views and fastest tour", SPEC 12). Usage:
//   bench_cover MODELS_DIR [exact_seconds=600] [dump_dir]
// For every mesh in MODELS_DIR (200 mm, 1 mm, 70 deg, Gocator 3520, seed 1): the sparse planner's
// dense visibility matrix, then to eta_vis = 90 %: the plain greedy (Algorithm 3), the VNS with
// the Table III options (t_scp 10 s, g 2, k 4, 4 instances) and the exact program
// (exact_set_cover, `exact_seconds` per model; negative: skipped). Prints one JSON line per model.
// Target: the VNS has the optimum's view count on at least 9 of 11 models and is never more than
// one above it. With dump_dir, each matrix is also written there as <model>.csc (see write_matrix).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sightline/cover/set_cover.hpp"
#include "sightline/mesh/mesh_io.hpp"
#include "sightline/planner/view_planner.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "sightline/sampling/surface_points.hpp"

using namespace sightline;
namespace fs = std::filesystem;

namespace {

// Little-endian: u64 num_points, u64 num_views, u64 col_ptr[num_views + 1], u32 rows[nnz].
void write_matrix(const fs::path& path, const VisibilityMatrix& a) {
  std::ofstream out(path, std::ios::binary);
  const std::uint64_t head[2] = {a.num_points(), a.num_views()};
  out.write(reinterpret_cast<const char*>(head), sizeof head);
  out.write(reinterpret_cast<const char*>(a.col_ptr().data()),
            std::streamsize(a.col_ptr().size() * sizeof(std::uint64_t)));
  out.write(reinterpret_cast<const char*>(a.row_indices().data()),
            std::streamsize(a.row_indices().size() * sizeof(std::uint32_t)));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_cover MODELS_DIR [exact_seconds=600] [dump_dir]\n");
    return 2;
  }
  const fs::path dir = argv[1];
  const double exact_seconds = argc > 2 ? std::atof(argv[2]) : 600.0;
  const fs::path dump = argc > 3 ? fs::path(argv[3]) : fs::path();
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".obj" || ext == ".ply" || ext == ".stl" || ext == ".off") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  const ScannerModel scanner = ScannerModel::gocator3520();
  int equal = 0, within_one = 0;
  for (const fs::path& file : files) {
    MeshLoadOptions mo;
    mo.fit_length = 0.2;
    const MeshLoadResult loaded = load_mesh(file, mo);
    const auto caster = make_embree_caster(loaded.mesh);
    SamplingOptions so;
    so.seed = 1;
    const SamplingResult sampled = sample_surface(loaded.mesh, so);
    const SimulationScene scene(sampled.points, *caster);
    ViewPlannerOptions po;
    const ViewPlan plan = plan_views(loaded.mesh, scene, scanner, po);
    const VisibilityMatrix& a = plan.candidates.visibility;
    if (!dump.empty()) write_matrix(dump / (file.stem().string() + ".csc"), a);

    const double eta = 0.9;
    const GreedyCoverResult greedy = greedy_set_cover(a, a.num_views(), eta);
    SetCoverOptions vo;
    vo.coverage_target = eta;
    vo.seed = 1;
    const SetCoverResult vns = vns_set_cover(a, vo);
    ExactCoverOptions eo;
    eo.coverage_target = eta;
    eo.time_limit = exact_seconds;
    eo.max_entries = 0;
    ExactCoverResult exact;  // exact_seconds < 0: skipped (status "no solution")
    if (exact_seconds >= 0) exact = exact_set_cover(a, eo);
    const bool proved = exact.status == ExactCoverStatus::kOptimal;
    if (proved && vns.views.size() == exact.views.size()) ++equal;
    if (vns.views.size() <= exact.lower_bound + 1) ++within_one;
    std::printf(
        "{\"model\": \"%s\", \"points\": %zu, \"views\": %zu, \"nnz\": %zu, "
        "\"greedy\": %zu, \"vns\": %zu, \"vns_coverage\": %.5f, \"vns_seconds\": %.2f, "
        "\"exact_status\": \"%s\", \"exact\": %zu, \"exact_lower_bound\": %zu, "
        "\"exact_coverage\": %.5f, \"merged_rows\": %zu, \"exact_seconds\": %.2f}\n",
        file.stem().string().c_str(), a.num_points(), a.num_views(), a.nnz(), greedy.views.size(),
        vns.views.size(), vns.coverage, vns.seconds, to_string(exact.status), exact.views.size(),
        exact.lower_bound, exact.coverage, exact.merged_rows, exact.seconds);
    std::fflush(stdout);
  }
  std::printf("{\"models\": %zu, \"vns_equal_to_proved_optimum\": %d, \"vns_within_one\": %d}\n",
              files.size(), equal, within_one);
  return 0;
}
