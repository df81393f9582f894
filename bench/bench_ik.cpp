// Throughput of the OPW inverse kinematics on one core: the analytic core (up to 8 solutions, no
// allocation) and the filtered wrapper solve_ik (FK check, turn variants, joint limits), over a
// seeded list of 10k reachable poses (FK of random configurations within the joint limits).
// items_per_second in the output = solves per second.
#include <benchmark/benchmark.h>

#include <vector>

#include "sightline/core/random.hpp"
#include "sightline/robot/kinematics.hpp"

namespace {

using namespace sightline;

struct Robot {
  OpwParameters params;
  JointLimits limits;
};

Robot robot(int index) {
  return index == 0 ? Robot{OpwParameters::irb6700_235_265(), JointLimits::irb6700_235_265()}
                    : Robot{OpwParameters::irb4600_60_205(), JointLimits::irb4600_60_205()};
}

std::vector<Iso3> reachable_poses(const Robot& r, int n) {
  std::vector<Iso3> poses;
  poses.reserve(n);
  for (int i = 0; i < n; ++i) {
    Rng rng(derive_seed(7, static_cast<std::uint64_t>(i)));
    Joints q;
    for (int a = 0; a < 6; ++a) {
      q[a] = r.limits.lower[a] + (r.limits.upper[a] - r.limits.lower[a]) * uniform01(rng);
    }
    poses.push_back(forward_kinematics(r.params, q));
  }
  return poses;
}

constexpr int kPoses = 10000;

void BM_InverseKinematicsCore(benchmark::State& state) {
  const Robot r = robot(static_cast<int>(state.range(0)));
  const std::vector<Iso3> poses = reachable_poses(r, kPoses);
  IkSolutions sol;
  std::size_t i = 0;
  long solutions = 0;
  for (auto _ : state) {
    solutions += inverse_kinematics(r.params, poses[i], sol);
    benchmark::DoNotOptimize(sol);
    if (++i == poses.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["solutions_per_pose"] =
      static_cast<double>(solutions) / static_cast<double>(state.iterations());
}

void BM_SolveIkFiltered(benchmark::State& state) {
  const Robot r = robot(static_cast<int>(state.range(0)));
  const std::vector<Iso3> poses = reachable_poses(r, kPoses);
  const IkOptions options;
  std::size_t i = 0;
  long solutions = 0;
  for (auto _ : state) {
    std::vector<Joints> s = solve_ik(r.params, r.limits, poses[i], options);
    solutions += static_cast<long>(s.size());
    benchmark::DoNotOptimize(s);
    if (++i == poses.size()) i = 0;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["solutions_per_pose"] =
      static_cast<double>(solutions) / static_cast<double>(state.iterations());
}

void BM_ForwardKinematics(benchmark::State& state) {
  const Robot r = robot(static_cast<int>(state.range(0)));
  Joints q{0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  for (auto _ : state) {
    q[0] += 1e-9;
    Iso3 t = forward_kinematics(r.params, q);
    benchmark::DoNotOptimize(t);
  }
  state.SetItemsProcessed(state.iterations());
}

// Argument: 0 = IRB 6700-235/2.65, 1 = IRB 4600-60/2.05.
BENCHMARK(BM_InverseKinematicsCore)->Arg(0)->Arg(1);
BENCHMARK(BM_SolveIkFiltered)->Arg(0)->Arg(1);
BENCHMARK(BM_ForwardKinematics)->Arg(0)->Arg(1);

}  // namespace

BENCHMARK_MAIN();
