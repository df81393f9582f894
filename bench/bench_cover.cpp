// Set-cover benchmark (SPEC 12; docs/cover.md). Usage:
//   bench_cover MODELS_OR_MATRICES_DIR [exact_seconds=600] [dump_dir]
// For every mesh in the folder (200 mm, 1 mm, 70 deg, Gocator 3520, seed 1): the sparse planner's
// dense visibility matrix (or, for a folder of .csc files written by dump_dir, the matrices
// themselves), then to eta_vis = 90 %, in one run:
//  - the plain greedy (Algorithm 3);
//  - the planner's set cover with its defaults (budgeted branch-and-bound bound, VNS only while
//    the count is above the bound, swap polish): count, coverage, stop, bound, wall seconds;
//  - the paper's schedule for comparison: the VNS alone with Table III options (no bound,
//    l_max 1000, t_scp 10 s as a cap, 4 instances), as the planner ran before;
//  - the exact branch and bound (exact_seconds; negative: skipped).
// Prints one JSON line per model, then a summary line (medians, counts).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sightline/cover/set_cover.hpp"
#include "sightline/pipeline/plan.hpp"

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

VisibilityMatrix read_matrix(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::uint64_t head[2] = {0, 0};
  in.read(reinterpret_cast<char*>(head), sizeof head);
  std::vector<std::uint64_t> ptr(head[1] + 1);
  in.read(reinterpret_cast<char*>(ptr.data()), std::streamsize(ptr.size() * sizeof(std::uint64_t)));
  std::vector<std::uint32_t> rows(ptr.back());
  in.read(reinterpret_cast<char*>(rows.data()),
          std::streamsize(rows.size() * sizeof(std::uint32_t)));
  if (!in) {
    std::fprintf(stderr, "bench_cover: %s: truncated matrix\n", path.string().c_str());
    std::exit(1);
  }
  return VisibilityMatrix::from_csc(head[0], std::move(ptr), std::move(rows));
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: bench_cover MODELS_OR_MATRICES_DIR [exact_seconds=600] [dump_dir]\n");
    return 2;
  }
  const fs::path dir = argv[1];
  const double exact_seconds = argc > 2 ? std::atof(argv[2]) : 600.0;
  const fs::path dump = argc > 3 ? fs::path(argv[3]) : fs::path();
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string ext = e.path().extension().string();
    if (ext == ".obj" || ext == ".ply" || ext == ".stl" || ext == ".off" || ext == ".csc")
      files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  int optimal_count = 0, proved = 0, proved_by_exact = 0, paper_equal = 0;
  std::vector<double> new_seconds, paper_seconds;
  for (const fs::path& file : files) {
    VisibilityMatrix a;
    if (file.extension() == ".csc") {
      a = read_matrix(file);
    } else {
      PartSettings ps;  // the library's pipeline, evaluation only (coverage 0)
      ps.fit_length = 0.2;
      const Part part = Part::load(file, ps);
      PlanSettings settings;
      settings.coverage = 0;
      a = plan_part(part, settings).views.candidates.visibility;
    }
    if (!dump.empty()) write_matrix(dump / (file.stem().string() + ".csc"), a);

    const double eta = 0.9;
    const GreedyCoverResult greedy = greedy_set_cover(a, a.num_views(), eta);
    SetCoverOptions vo;  // the planner's defaults
    vo.coverage_target = eta;
    vo.seed = 1;
    const SetCoverResult cover = vns_set_cover(a, vo);
    SetCoverOptions po = vo;  // the paper's schedule, as the planner ran it before
    po.bound_nodes = 0;
    po.polish = false;
    po.max_no_improve = 1000;
    const SetCoverResult paper = vns_set_cover(a, po);
    ExactCoverOptions eo;
    eo.coverage_target = eta;
    eo.time_limit = exact_seconds;
    eo.max_entries = 0;
    ExactCoverResult exact;  // exact_seconds < 0: skipped (status "no solution")
    if (exact_seconds >= 0) exact = exact_set_cover(a, eo);
    const bool exact_proved = exact.status == ExactCoverStatus::kOptimal;
    proved_by_exact += exact_proved;
    if (exact_proved && cover.views.size() == exact.views.size()) ++optimal_count;
    if (exact_proved && paper.views.size() == exact.views.size()) ++paper_equal;
    proved += cover.optimal();
    new_seconds.push_back(cover.seconds);
    paper_seconds.push_back(paper.seconds);
    std::printf(
        "{\"model\": \"%s\", \"points\": %zu, \"views\": %zu, \"nnz\": %zu, \"greedy\": %zu, "
        "\"cover\": %zu, \"cover_coverage\": %.5f, \"cover_stop\": \"%s\", \"lower_bound\": %zu, "
        "\"bound\": \"%s\", \"bound_nodes\": %llu, \"bound_seconds\": %.3f, \"vns_ran\": %s, "
        "\"vns_rounds\": %zu, \"polish_swaps\": %zu, \"cover_seconds\": %.3f, "
        "\"paper\": %zu, \"paper_coverage\": %.5f, \"paper_stop\": \"%s\", "
        "\"paper_seconds\": %.2f, \"exact_status\": \"%s\", \"exact\": %zu, "
        "\"exact_lower_bound\": %zu, \"exact_seconds\": %.2f}\n",
        file.stem().string().c_str(), a.num_points(), a.num_views(), a.nnz(), greedy.views.size(),
        cover.views.size(), cover.coverage, to_string(cover.stop), cover.lower_bound,
        to_string(cover.bound), static_cast<unsigned long long>(cover.bound_nodes),
        cover.bound_seconds, cover.vns_ran ? "true" : "false", cover.total_iterations,
        cover.polish_swaps, cover.seconds, paper.views.size(), paper.coverage,
        to_string(paper.stop), paper.seconds, to_string(exact.status), exact.views.size(),
        exact.lower_bound, exact.seconds);
    std::fflush(stdout);
  }
  std::printf(
      "{\"models\": %zu, \"exact_proved\": %d, \"cover_equal_to_proved_optimum\": %d, "
      "\"cover_proved_optimal_itself\": %d, \"paper_equal_to_proved_optimum\": %d, "
      "\"cover_median_seconds\": %.3f, \"paper_median_seconds\": %.3f}\n",
      files.size(), proved_by_exact, optimal_count, proved, paper_equal, median(new_seconds),
      median(paper_seconds));
  return 0;
}
