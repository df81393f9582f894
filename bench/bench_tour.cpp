// Tour benchmark (issue "Fewest views and fastest tour", SPEC 13). Usage:
//   bench_tour [small_instances=200] [long_instances=3] [long_runs=5] [long_seconds=30]
//              [default_seeds=1]
// 1. Random clustered instances of 2..12 targets with 1..8 configurations each (12 axes, the
//    abb-dual axis speeds): the VNS (Table III: t 10 s, g 2, k 4; stopped by l_max) against the
//    Held-Karp optimum. Target: equal on at least 95 %.
// 2. Long instances of 50..100 targets: the default VNS (10 s) against the best of `long_runs`
//    runs of `long_seconds` each (seeds 1000+). Target: within 2 % (the issue asks for 20 runs of
//    60 s; pass those as arguments for the full protocol). With default_seeds > 1 the default
//    VNS also runs with seeds 2..default_seeds: the spread of its gap over seeds. Prints JSON.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "sightline/core/random.hpp"
#include "sightline/tour/tour.hpp"

using namespace sightline;

namespace {

TourProblem random_problem(std::uint64_t seed, std::size_t targets, int max_configs) {
  Rng rng(seed);
  const int axes = 12;
  Eigen::VectorXd omega(axes);
  const double deg = 3.14159265358979 / 180;
  const double speeds[12] = {100, 90, 90, 170, 120, 190, 175, 175, 175, 250, 250, 360};
  for (int j = 0; j < axes; ++j) omega[j] = speeds[j] * deg;
  TourProblem p;
  p.home = Eigen::VectorXd::Zero(axes);
  p.cost = axis_time_cost(omega);
  for (std::size_t t = 0; t < targets; ++t) {
    const int n = 1 + int(uniform_index(rng, std::uint64_t(max_configs)));
    std::vector<Eigen::VectorXd> cluster;
    for (int c = 0; c < n; ++c) {
      Eigen::VectorXd q(axes);
      for (int j = 0; j < axes; ++j) q[j] = (uniform01(rng) * 2 - 1) * 2.5;
      cluster.push_back(q);
    }
    p.targets.push_back(std::move(cluster));
  }
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  const int small = argc > 1 ? std::atoi(argv[1]) : 200;
  const int long_instances = argc > 2 ? std::atoi(argv[2]) : 3;
  const int long_runs = argc > 3 ? std::atoi(argv[3]) : 5;
  const double long_seconds = argc > 4 ? std::atof(argv[4]) : 30.0;
  const int default_seeds = std::max(1, argc > 5 ? std::atoi(argv[5]) : 1);

  int equal = 0;
  double worst_gap = 0, vns_seconds = 0, hk_seconds = 0;
  for (int i = 0; i < small; ++i) {
    Rng pick(derive_seed(7, std::uint64_t(i)));
    const std::size_t n = 2 + uniform_index(pick, 11);  // 2..12 targets
    const TourProblem p = random_problem(derive_seed(11, std::uint64_t(i)), n, 8);
    TourOptions o;
    o.seed = std::uint64_t(i);
    const TourResult v = vns_tour(p, o);
    vns_seconds += v.seconds;
    const auto t0 = std::chrono::steady_clock::now();
    const Tour h = held_karp_tour(p, 12);
    hk_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double gap = (v.tour.cost - h.cost) / h.cost;
    if (gap <= 1e-9) ++equal;
    worst_gap = std::max(worst_gap, gap);
  }
  std::printf(
      "{\"small\": {\"instances\": %d, \"equal_to_held_karp\": %d, \"fraction\": %.4f, "
      "\"worst_gap\": %.5f, \"vns_seconds_mean\": %.4f, \"held_karp_seconds_mean\": %.4f},\n",
      small, equal, small ? double(equal) / small : 0.0, worst_gap,
      small ? vns_seconds / small : 0.0, small ? hk_seconds / small : 0.0);
  std::printf(" \"long\": [");
  for (int i = 0; i < long_instances; ++i) {
    const std::size_t n = 50 + std::size_t(i) * 50 / std::max(1, long_instances - 1);
    const TourProblem p =
        random_problem(derive_seed(13, std::uint64_t(i)), std::min<std::size_t>(n, 100), 8);
    std::vector<TourResult> defaults;
    for (int sd = 1; sd <= default_seeds; ++sd) {
      TourOptions def;
      def.seed = std::uint64_t(sd);
      defaults.push_back(vns_tour(p, def));
    }
    const TourResult& d = defaults.front();
    const Tour nn = nearest_neighbour_tour(p);
    double best = 1e300;
    for (int r = 0; r < long_runs; ++r) {
      TourOptions lo;
      lo.seed = 1000 + std::uint64_t(r);
      lo.time_limit = long_seconds;
      lo.max_no_improve = 0;
      lo.max_iterations = std::numeric_limits<std::size_t>::max();  // the time runs it
      best = std::min(best, vns_tour(p, lo).tour.cost);
    }
    double gap_sum = 0, gap_worst = 0, seconds_sum = 0;
    int within = 0;
    for (const TourResult& r : defaults) {
      const double g = (r.tour.cost - best) / best;
      gap_sum += g;
      gap_worst = std::max(gap_worst, g);
      within += g <= 0.02;
      seconds_sum += r.seconds;
    }
    const double seeds = double(defaults.size());
    std::string costs;
    for (const TourResult& r : defaults) {
      costs += (costs.empty() ? "" : ", ") + std::to_string(r.tour.cost);
    }
    std::printf(
        "%s{\"targets\": %zu, \"default_cost\": %.4f, \"default_seconds\": %.2f, "
        "\"best_long_cost\": %.4f, \"gap\": %.5f, \"nearest_neighbour_cost\": %.4f, "
        "\"default_seeds\": %d, \"mean_gap\": %.5f, \"worst_gap\": %.5f, "
        "\"within_2_percent\": %d, \"mean_default_seconds\": %.2f, \"default_costs\": [%s]}",
        i ? ", " : "", p.targets.size(), d.tour.cost, d.seconds, best, (d.tour.cost - best) / best,
        nn.cost, default_seeds, gap_sum / seeds, gap_worst, within, seconds_sum / seeds,
        costs.c_str());
    std::fflush(stdout);
  }
  std::printf("]}\n");
  return 0;
}
