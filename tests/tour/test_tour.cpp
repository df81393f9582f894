// Tour tests. Oracles: brute force over permutations x configuration choices, Held-Karp (itself
// checked against brute force), analytic move times, and an independent recomputation of costs.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "sightline/core/error.hpp"
#include "sightline/core/random.hpp"
#include "sightline/tour/tour.hpp"

namespace sightline {
namespace {

struct Instance {
  TourProblem problem;
  Eigen::VectorXd omega;
};

Instance random_instance(std::size_t targets, std::size_t max_configs, std::uint64_t seed,
                         int axes = 6) {
  Rng rng(seed);
  Instance in;
  in.omega.resize(axes);
  for (int j = 0; j < axes; ++j) in.omega[j] = 0.5 + 1.5 * uniform01(rng);
  const auto random_config = [&] {
    Eigen::VectorXd q(axes);
    for (int j = 0; j < axes; ++j) q[j] = -3.0 + 6.0 * uniform01(rng);
    return q;
  };
  in.problem.home = random_config();
  in.problem.targets.resize(targets);
  for (auto& cluster : in.problem.targets) {
    const std::size_t nc = 1 + uniform_index(rng, max_configs);
    for (std::size_t c = 0; c < nc; ++c) cluster.push_back(random_config());
  }
  in.problem.cost = axis_time_cost(in.omega);
  return in;
}

// Independent cost of a move: max_j |a_j - b_j| / omega_j, written out.
double move_time(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& w) {
  double m = 0.0;
  for (Eigen::Index j = 0; j < a.size(); ++j) m = std::max(m, std::abs(a[j] - b[j]) / w[j]);
  return m;
}

// Checks the tour visits every target once with a valid configuration and that its cost and
// legs match an independent recomputation. Returns the recomputed cost.
double check_tour(const Instance& in, const Tour& tour) {
  const auto& p = in.problem;
  const std::size_t n = p.targets.size();
  EXPECT_EQ(tour.order.size(), n);
  EXPECT_EQ(tour.configuration.size(), n);
  std::vector<std::size_t> sorted = tour.order;
  std::sort(sorted.begin(), sorted.end());
  for (std::size_t i = 0; i < sorted.size(); ++i) EXPECT_EQ(sorted[i], i);
  for (std::size_t t = 0; t < tour.configuration.size() && t < n; ++t)
    EXPECT_LT(tour.configuration[t], p.targets[t].size());
  EXPECT_EQ(tour.leg_costs.size(), n + 1);
  double total = 0.0;
  const Eigen::VectorXd* prev = &p.home;
  for (std::size_t i = 0; i <= n && i < tour.leg_costs.size(); ++i) {
    const Eigen::VectorXd* cur =
        i < n ? &p.targets[tour.order[i]][tour.configuration[tour.order[i]]] : &p.home;
    const double leg = move_time(*prev, *cur, in.omega);
    EXPECT_NEAR(tour.leg_costs[i], leg, 1e-12);
    total += leg;
    prev = cur;
  }
  EXPECT_NEAR(tour.cost, total, 1e-9);
  return total;
}

double brute_force(const Instance& in) {
  const auto& p = in.problem;
  const std::size_t n = p.targets.size();
  std::vector<std::size_t> perm(n);
  std::iota(perm.begin(), perm.end(), 0);
  double best = std::numeric_limits<double>::infinity();
  do {
    std::vector<std::size_t> cfg(n, 0);  // odometer over configuration choices
    while (true) {
      double c = 0.0;
      const Eigen::VectorXd* prev = &p.home;
      for (std::size_t t : perm) {
        c += move_time(*prev, p.targets[t][cfg[t]], in.omega);
        prev = &p.targets[t][cfg[t]];
      }
      c += move_time(*prev, p.home, in.omega);
      best = std::min(best, c);
      std::size_t d = 0;
      while (d < n && ++cfg[d] == p.targets[d].size()) cfg[d++] = 0;
      if (d == n) break;
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return best;
}

TourOptions budget_options(std::uint64_t seed) {
  TourOptions o;
  o.time_limit = 0.0;
  o.max_iterations = 2000;
  o.max_no_improve = 500;
  o.instances = 2;
  o.seed = seed;
  o.threads = 1;
  return o;
}

TEST(MoveCost, AxisAndPoseTimes) {
  const auto axis = axis_time_cost(Eigen::Vector3d(1.0, 2.0, 0.5));
  EXPECT_DOUBLE_EQ(axis(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1.0, -3.0, 0.25)), 1.5);
  EXPECT_THROW((void)axis_time_cost(Eigen::Vector2d(1.0, 0.0)), Error);

  const auto pose = pose_time_cost(0.5, M_PI / 4);
  const Eigen::VectorXd a = pose_vector(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  const Eigen::VectorXd b =
      pose_vector(Eigen::Vector3d(0.6, 0.8, 0.0),  // 1 m: 2 s
                  Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 4, Eigen::Vector3d::UnitZ())));
  EXPECT_NEAR(pose(a, b), 2.0, 1e-12);  // rotation 45 deg at 45 deg/s = 1 s < 2 s
  const Eigen::VectorXd c = pose_vector(
      Eigen::Vector3d::Zero(),
      Eigen::Quaterniond(Eigen::AngleAxisd(3.0, Eigen::Vector3d(1, 1, 0).normalized())));
  EXPECT_NEAR(pose(a, c), 3.0 / (M_PI / 4), 1e-9);
  Eigen::VectorXd c_neg = c;  // -q is the same rotation
  c_neg.tail<4>() *= -1.0;
  EXPECT_NEAR(pose(a, c_neg), 3.0 / (M_PI / 4), 1e-9);
  EXPECT_THROW((void)pose_time_cost(0.0, 1.0), Error);
}

TEST(Tour, HeldKarpEqualsBruteForce) {
  for (std::uint64_t s = 0; s < 40; ++s) {
    const std::size_t n = 1 + s % 6, configs = 1 + s % 3;
    if (n == 6 && configs == 3 && s > 20) continue;  // keep the runtime short: one such case
    const auto in = random_instance(n, configs, derive_seed(1, s));
    const Tour hk = held_karp_tour(in.problem);
    const double cost = check_tour(in, hk);
    EXPECT_NEAR(cost, brute_force(in), 1e-9) << "instance " << s;
  }
}

TEST(Tour, ConfigurationDpIsExactForItsOrder) {
  for (std::uint64_t s = 0; s < 20; ++s) {
    const auto in = random_instance(5, 4, derive_seed(2, s));
    std::vector<std::size_t> order{3, 1, 4, 0, 2};
    const Tour t = optimize_configurations(in.problem, order);
    EXPECT_EQ(t.order, order);
    const double cost = check_tour(in, t);
    // Brute force over configuration choices for this order.
    double best = std::numeric_limits<double>::infinity();
    std::vector<std::size_t> cfg(5, 0);
    while (true) {
      best = std::min(best, make_tour(in.problem, order, cfg).cost);
      std::size_t d = 0;
      while (d < 5 && ++cfg[d] == in.problem.targets[d].size()) cfg[d++] = 0;
      if (d == 5) break;
    }
    EXPECT_NEAR(cost, best, 1e-9);
  }
}

TEST(Tour, VnsReachesHeldKarpOptimum) {
  int optimal = 0;
  const int count = 100;
  for (int s = 0; s < count; ++s) {
    const std::size_t n = 2 + static_cast<std::size_t>(s) % 9;            // 2..10 targets
    const std::size_t configs = 1 + static_cast<std::size_t>(s * 7) % 8;  // 1..8
    const auto in = random_instance(n, configs, derive_seed(3, static_cast<std::uint64_t>(s)));
    const Tour hk = held_karp_tour(in.problem);
    const TourResult vns = vns_tour(in.problem, budget_options(static_cast<std::uint64_t>(s)));
    const double cost = check_tour(in, vns.tour);
    EXPECT_GE(cost, hk.cost - 1e-9) << s;
    if (cost <= hk.cost + 1e-9) ++optimal;
    EXPECT_NE(vns.stop, TourStop::kTimeLimit);
  }
  EXPECT_GE(optimal, 95) << optimal << " of " << count;
  std::printf("VNS optimal on %d of %d instances\n", optimal, count);
}

TEST(Tour, PaperModeIsValid) {
  // The paper's scheme alone: fixed gap 2, no relocation search (configuration DP kept).
  int optimal = 0;
  for (int s = 0; s < 30; ++s) {
    const auto in = random_instance(2 + static_cast<std::size_t>(s) % 7, 1 + s % 4,
                                    derive_seed(5, static_cast<std::uint64_t>(s)));
    auto o = budget_options(static_cast<std::uint64_t>(s));
    o.local_search = false;
    o.max_gap = o.gap;
    const auto r = vns_tour(in.problem, o);
    const double cost = check_tour(in, r.tour);
    const double opt = held_karp_tour(in.problem).cost;
    EXPECT_GE(cost, opt - 1e-9);
    optimal += cost <= opt + 1e-9;
  }
  std::printf("paper mode optimal on %d of 30 instances\n", optimal);
}

TEST(Tour, NearestNeighbourIsValidAndNotBelowOptimum) {
  for (std::uint64_t s = 0; s < 20; ++s) {
    const auto in = random_instance(3 + s % 8, 1 + s % 5, derive_seed(4, s));
    const Tour nn = nearest_neighbour_tour(in.problem);
    const double cost = check_tour(in, nn);
    EXPECT_GE(cost, held_karp_tour(in.problem).cost - 1e-9);
    // Its first move is the cheapest move out of home.
    double first = std::numeric_limits<double>::infinity();
    for (const auto& cluster : in.problem.targets)
      for (const auto& q : cluster)
        first = std::min(first, move_time(in.problem.home, q, in.omega));
    EXPECT_NEAR(nn.leg_costs.front(), first, 1e-12);
  }
}

TEST(Tour, DeterministicAcrossThreadCounts) {
  const auto in = random_instance(30, 6, 77);
  auto o = budget_options(9);
  o.instances = 4;
  o.max_iterations = 300;
  o.max_no_improve = 0;
  o.threads = 1;
  const auto r1 = vns_tour(in.problem, o);
  o.threads = 2;
  const auto r2 = vns_tour(in.problem, o);
  EXPECT_EQ(r1.tour.order, r2.tour.order);
  EXPECT_EQ(r1.tour.configuration, r2.tour.configuration);
  EXPECT_EQ(r1.tour.cost, r2.tour.cost);
  EXPECT_EQ(r1.best_instance, r2.best_instance);
  EXPECT_EQ(r1.stop, TourStop::kIterationLimit);
  EXPECT_EQ(r1.total_iterations, 4u * 300u);
  check_tour(in, r1.tour);
  // Better than the nearest-neighbour baseline on a 30-target instance.
  EXPECT_LE(r1.tour.cost, nearest_neighbour_tour(in.problem).cost + 1e-9);
}

TEST(Tour, TaskSpacePoseTargets) {
  // Targets on a circle, one pose each, plus a far decoy configuration: the optimum walks the
  // circle (Held-Karp is the oracle, itself checked against brute force above).
  TourProblem p;
  p.cost = pose_time_cost(0.25, 1.0);
  p.home = pose_vector(Eigen::Vector3d(1, 0, 0), Eigen::Quaterniond::Identity());
  for (int i = 1; i < 8; ++i) {
    const double a = 2 * M_PI * i / 8;
    std::vector<Eigen::VectorXd> cluster;
    cluster.push_back(pose_vector(Eigen::Vector3d(5, 5, 5), Eigen::Quaterniond::Identity()));
    cluster.push_back(
        pose_vector(Eigen::Vector3d(std::cos(a), std::sin(a), 0), Eigen::Quaterniond::Identity()));
    p.targets.push_back(cluster);
  }
  // Shuffle the targets' indices so the optimum is not the index order.
  std::swap(p.targets[0], p.targets[4]);
  std::swap(p.targets[2], p.targets[5]);
  const Tour hk = held_karp_tour(p);
  const double chord = 2 * std::sin(M_PI / 8);
  EXPECT_NEAR(hk.cost, 8 * chord / 0.25, 1e-9);
  const auto vns = vns_tour(p, budget_options(5));
  EXPECT_NEAR(vns.tour.cost, hk.cost, 1e-9);
  for (std::size_t t = 0; t < p.targets.size(); ++t) EXPECT_EQ(vns.tour.configuration[t], 1u);
}

TEST(Tour, FromRowsTrivialCasesAndValidation) {
  Eigen::MatrixXd rows(3, 2);
  rows << 1, 0, 0, 1, 2, 2;
  const std::vector<std::size_t> cluster{1, 0, 1};
  const auto p = TourProblem::from_rows(rows, cluster, 2, Eigen::Vector2d(0, 0),
                                        axis_time_cost(Eigen::Vector2d(1, 1)));
  ASSERT_EQ(p.targets.size(), 2u);
  EXPECT_EQ(p.targets[0].size(), 1u);
  EXPECT_EQ(p.targets[1].size(), 2u);
  EXPECT_EQ(p.targets[1][1], Eigen::Vector2d(2, 2));
  EXPECT_TRUE(p.validate().empty());
  const auto r = vns_tour(p, budget_options(0));
  EXPECT_NEAR(r.tour.cost, 3.0, 1e-12);  // home -> (0,1) -> (1,0) -> home = 1 + 1 + 1
  EXPECT_EQ(r.tour.configuration[1], 0u);

  TourProblem single = p;
  single.targets.resize(1);
  const auto one = vns_tour(single, budget_options(0));
  EXPECT_EQ(one.stop, TourStop::kTrivial);
  EXPECT_NEAR(one.tour.cost, 2.0, 1e-12);
  TourProblem none = p;
  none.targets.clear();
  const auto zero = vns_tour(none, budget_options(0));
  EXPECT_EQ(zero.tour.leg_costs.size(), 1u);
  EXPECT_DOUBLE_EQ(zero.tour.cost, 0.0);

  TourProblem bad = p;
  bad.targets[0].clear();
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_THROW((void)vns_tour(bad, budget_options(0)), Error);
  bad = p;
  bad.targets[1][0] = Eigen::Vector3d(1, 2, 3);
  EXPECT_FALSE(bad.validate().empty());
  const std::vector<std::size_t> wrong{0, 5, 1};
  EXPECT_THROW((void)TourProblem::from_rows(rows, wrong, 2, Eigen::Vector2d(0, 0),
                                            axis_time_cost(Eigen::Vector2d(1, 1))),
               Error);
  TourOptions o;
  EXPECT_TRUE(o.validate().empty());
  o.gap = 0;
  EXPECT_FALSE(o.validate().empty());
  EXPECT_THROW((void)make_tour(p, {0, 0}, {0, 0}), Error);
  const auto big = random_instance(15, 1, 1);
  EXPECT_THROW((void)held_karp_tour(big.problem), Error);
}

}  // namespace
}  // namespace sightline
