// Tour tests. Oracles: brute force over permutations x configuration choices, Held-Karp (itself
// checked against brute force), analytic move times, and an independent recomputation of costs.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>
#include <vector>

#include "sightline/core/error.hpp"
#include "sightline/core/random.hpp"
#include "sightline/tour/tour.hpp"

namespace sightline {
namespace {

// Independent cost of a move: max_j |a_j - b_j| / omega_j, written out.
double move_time(const Eigen::VectorXd& a, const Eigen::VectorXd& b, const Eigen::VectorXd& w) {
  double m = 0.0;
  for (Eigen::Index j = 0; j < a.size(); ++j) m = std::max(m, std::abs(a[j] - b[j]) / w[j]);
  return m;
}

using Oracle = std::function<double(const Eigen::VectorXd&, const Eigen::VectorXd&)>;

struct Instance {
  TourProblem problem;
  Eigen::VectorXd omega;
  Oracle oracle;  // independent cost of a move (the problem's cost, written out in the test)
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
  in.oracle = [w = in.omega](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return move_time(a, b, w);
  };
  return in;
}

// The same instance with an asymmetric cost: moving up axis 0 costs extra (a -> b and b -> a
// differ by 0.7 |b_0 - a_0|, so reversing a stretch of the tour changes its inner legs).
Instance asymmetric_instance(std::size_t targets, std::size_t max_configs, std::uint64_t seed) {
  Instance in = random_instance(targets, max_configs, seed);
  in.oracle = [w = in.omega](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    return move_time(a, b, w) + 0.7 * std::max(0.0, b[0] - a[0]);
  };
  in.problem.cost = in.oracle;
  return in;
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
  const Eigen::VectorXd* prev = p.start.size() ? &p.start : &p.home;  // the open path's start
  for (std::size_t i = 0; i <= n && i < tour.leg_costs.size(); ++i) {
    const Eigen::VectorXd* cur =
        i < n ? &p.targets[tour.order[i]][tour.configuration[tour.order[i]]] : &p.home;
    const double leg = in.oracle(*prev, *cur);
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
      const Eigen::VectorXd* prev = p.start.size() ? &p.start : &p.home;
      for (std::size_t t : perm) {
        c += in.oracle(*prev, p.targets[t][cfg[t]]);
        prev = &p.targets[t][cfg[t]];
      }
      c += in.oracle(*prev, p.home);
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

TEST(Tour, HeldKarpAndVnsOnAsymmetricCosts) {
  // Held-Karp against brute force, then the VNS (2-opt included) against Held-Karp, with a
  // cost that differs between a -> b and b -> a.
  for (std::uint64_t s = 0; s < 16; ++s) {
    const auto in = asymmetric_instance(1 + s % 6, 1 + s % 3, derive_seed(6, s));
    EXPECT_NEAR(check_tour(in, held_karp_tour(in.problem)), brute_force(in), 1e-9) << s;
  }
  int optimal = 0;
  const int count = 60;
  for (int s = 0; s < count; ++s) {
    const std::size_t n = 2 + static_cast<std::size_t>(s) % 9;            // 2..10 targets
    const std::size_t configs = 1 + static_cast<std::size_t>(s * 5) % 6;  // 1..6
    const auto in = asymmetric_instance(n, configs, derive_seed(8, static_cast<std::uint64_t>(s)));
    const Tour hk = held_karp_tour(in.problem);
    check_tour(in, hk);
    const TourResult vns = vns_tour(in.problem, budget_options(static_cast<std::uint64_t>(s)));
    const double cost = check_tour(in, vns.tour);
    EXPECT_GE(cost, hk.cost - 1e-9) << s;
    if (cost <= hk.cost + 1e-9) ++optimal;
  }
  EXPECT_GE(optimal, 57) << optimal << " of " << count;
  std::printf("VNS optimal on %d of %d asymmetric instances\n", optimal, count);
}

// The open path start -> targets -> home (the gaps of a scan, from where the robot stopped):
// every solver against brute force over all orders and configurations of that path, with
// symmetric and asymmetric costs.
TEST(Tour, OpenPathFromAStartEqualsBruteForce) {
  for (std::uint64_t s = 0; s < 24; ++s) {
    auto in = s % 2 ? asymmetric_instance(1 + s % 6, 1 + s % 3, derive_seed(21, s))
                    : random_instance(1 + s % 6, 1 + s % 3, derive_seed(21, s));
    const double closed = brute_force(in);
    Rng rng(derive_seed(22, s));
    in.problem.start.resize(in.problem.home.size());
    for (Eigen::Index j = 0; j < in.problem.start.size(); ++j)
      in.problem.start[j] = -3.0 + 6.0 * uniform01(rng);
    const double open = brute_force(in);
    EXPECT_GT(std::abs(open - closed), 1e-6) << s;  // the start matters on these instances
    const Tour hk = held_karp_tour(in.problem);
    EXPECT_NEAR(check_tour(in, hk), open, 1e-9) << s;
    // The first leg leaves the start: its cost is the move from there.
    const auto& first = in.problem.targets[hk.order[0]][hk.configuration[hk.order[0]]];
    EXPECT_DOUBLE_EQ(hk.leg_costs.front(), in.oracle(in.problem.start, first)) << s;
    // The search (no exact shortcut), the baseline and the local search on the same path.
    TourOptions o = budget_options(s);
    o.exact_targets = 0;
    EXPECT_NEAR(check_tour(in, vns_tour(in.problem, o).tour), open, 1e-9) << s;
    o.exact_targets = 10;
    EXPECT_NEAR(check_tour(in, vns_tour(in.problem, o).tour), open, 1e-9) << s;
    const Tour nn = nearest_neighbour_tour(in.problem);
    EXPECT_GE(check_tour(in, nn), open - 1e-9) << s;
    EXPECT_GE(check_tour(in, improve_tour(in.problem, nn)), open - 1e-9) << s;
    EXPECT_NEAR(check_tour(in, optimize_configurations(in.problem, hk.order)), open, 1e-9) << s;
  }
  TourProblem bad = random_instance(3, 2, 5).problem;
  bad.start = Eigen::VectorXd::Zero(2);
  EXPECT_NE(bad.validate().find("start configuration has 2 axes"), std::string::npos);
  bad.start = Eigen::VectorXd::Constant(6, std::nan(""));
  EXPECT_NE(bad.validate().find("start configuration has a non-finite"), std::string::npos);
}

// A tour as its visited (target, configuration) stops, home implied at both ends.
using Stops = std::vector<std::pair<std::size_t, std::size_t>>;

Stops stops_of(const Tour& tour) {
  Stops s;
  for (std::size_t t : tour.order) s.emplace_back(t, tour.configuration[t]);
  return s;
}

// Closed cost of the stops, recomputed with the instance's oracle.
double stops_cost(const Instance& in, const Stops& stops) {
  const auto& p = in.problem;
  double c = 0.0;
  const Eigen::VectorXd* prev = &p.home;
  for (const auto& [t, k] : stops) {
    c += in.oracle(*prev, p.targets[t][k]);
    prev = &p.targets[t][k];
  }
  return c + in.oracle(*prev, p.home);
}

Tour random_tour(const Instance& in, std::uint64_t seed) {
  Rng rng(seed);
  const std::size_t n = in.problem.targets.size();
  std::vector<std::size_t> order(n), configuration(n);
  std::iota(order.begin(), order.end(), 0);
  for (std::size_t i = n; i > 1; --i) std::swap(order[i - 1], order[uniform_index(rng, i)]);
  for (std::size_t t = 0; t < n; ++t)
    configuration[t] = uniform_index(rng, in.problem.targets[t].size());
  return make_tour(in.problem, order, configuration);
}

// Largest saving of one reversal of stops[i..j] (configurations kept), by full recosting.
double best_reversal_saving(const Instance& in, const Stops& stops) {
  const double base = stops_cost(in, stops);
  double best = 0.0;
  for (std::size_t i = 0; i < stops.size(); ++i)
    for (std::size_t j = i + 1; j < stops.size(); ++j) {
      Stops s = stops;
      std::reverse(s.begin() + static_cast<std::ptrdiff_t>(i),
                   s.begin() + static_cast<std::ptrdiff_t>(j) + 1);
      best = std::max(best, base - stops_cost(in, s));
    }
  return best;
}

// Largest saving of one or-opt move: 1..max_segment consecutive stops moved to another place,
// forward or reversed; a single stop may take any configuration of its target.
double best_or_opt_saving(const Instance& in, const Stops& stops, std::size_t max_segment) {
  const double base = stops_cost(in, stops);
  double best = 0.0;
  for (std::size_t len = 1; len <= max_segment; ++len)
    for (std::size_t i = 0; i + len <= stops.size(); ++i) {
      Stops rest = stops;
      rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(i),
                 rest.begin() + static_cast<std::ptrdiff_t>(i + len));
      const Stops segment(stops.begin() + static_cast<std::ptrdiff_t>(i),
                          stops.begin() + static_cast<std::ptrdiff_t>(i + len));
      std::vector<Stops> variants{segment, Stops(segment.rbegin(), segment.rend())};
      if (len == 1)
        for (std::size_t k = 0; k < in.problem.targets[segment[0].first].size(); ++k)
          variants.push_back({{segment[0].first, k}});
      for (const Stops& v : variants)
        for (std::size_t at = 0; at <= rest.size(); ++at) {
          Stops s = rest;
          s.insert(s.begin() + static_cast<std::ptrdiff_t>(at), v.begin(), v.end());
          best = std::max(best, base - stops_cost(in, s));
        }
    }
  return best;
}

TEST(LocalSearch, NeverWorseAndLocallyOptimal) {
  // From random tours, symmetric and asymmetric costs: 2-opt alone, or-opt alone and the
  // default mix never make a tour costlier, keep it valid, and stop where no move of theirs
  // (checked by brute force with full recosting) saves anything.
  LocalSearchOptions two_opt_only, or_opt_only, both;
  two_opt_only.max_segment = 0;
  two_opt_only.optimize_configurations = false;
  or_opt_only.two_opt = false;
  or_opt_only.optimize_configurations = false;
  for (std::uint64_t s = 0; s < 24; ++s) {
    const std::size_t n = 3 + (s % 4) * 8;  // 3, 11, 19, 27 targets
    const std::size_t configs = 1 + s % 5;
    const auto in = s % 2 ? asymmetric_instance(n, configs, derive_seed(9, s))
                          : random_instance(n, configs, derive_seed(9, s));
    const Tour start = random_tour(in, derive_seed(10, s));
    const double before = check_tour(in, start);

    const Tour a = improve_tour(in.problem, start, two_opt_only);
    const double cost_a = check_tour(in, a);
    EXPECT_LE(cost_a, before + 1e-9) << s;
    EXPECT_EQ(a.configuration, start.configuration) << s;
    EXPECT_LE(best_reversal_saving(in, stops_of(a)), 1e-9) << s;
    if (n > 3) {
      EXPECT_LT(cost_a, before - 1e-9) << s;  // random tours are far from optimal
    }

    const Tour b = improve_tour(in.problem, start, or_opt_only);
    const double cost_b = check_tour(in, b);
    EXPECT_LE(cost_b, before + 1e-9) << s;
    EXPECT_LE(best_or_opt_saving(in, stops_of(b), 3), 1e-9) << s;
    if (n > 3) {
      EXPECT_LT(cost_b, before - 1e-9) << s;
    }

    const Tour c = improve_tour(in.problem, start, both);
    const double cost_c = check_tour(in, c);
    EXPECT_LE(cost_c, before + 1e-9) << s;
    EXPECT_LE(best_reversal_saving(in, stops_of(c)), 1e-9) << s;
    EXPECT_LE(best_or_opt_saving(in, stops_of(c), 3), 1e-9) << s;
    EXPECT_GE(optimize_configurations(in.problem, c.order).cost, cost_c - 1e-9) << s;
    // A second call finds nothing more.
    EXPECT_NEAR(improve_tour(in.problem, c, both).cost, cost_c, 1e-12) << s;
  }
}

// 16 points on the ellipse (cos a, sin(a) / 2), a = 2 pi k / 16: home at k = 0 and one target
// (one configuration) at each k = 1..15, target k - 1. The start visits k = 1, 2, 3, then 12,
// 11, ..., 4 backwards, then 13, 14, 15: the tour crosses itself twice, and no or-opt move
// (segments of up to 3, either way round, anywhere) helps; reversing the stretch 12..4 does.
// Cost: the chord length, times `clockwise` for a move turning clockwise around the centre.
Instance crossed_ellipse(double clockwise, Tour& start) {
  Instance in;
  in.oracle = [clockwise](const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
    const double turn = a[0] * b[1] - a[1] * b[0];  // > 0: counterclockwise
    return (b - a).norm() * (turn < 0 ? clockwise : 1.0);
  };
  in.problem.cost = in.oracle;
  const auto point = [](int k) {
    return Eigen::Vector2d(std::cos(2 * M_PI * k / 16), 0.5 * std::sin(2 * M_PI * k / 16));
  };
  in.problem.home = point(0);
  for (int k = 1; k < 16; ++k) in.problem.targets.push_back({point(k)});
  std::vector<std::size_t> order{0, 1, 2};
  for (std::size_t t = 11; t >= 3; --t) order.push_back(t);
  for (std::size_t t = 12; t < 15; ++t) order.push_back(t);
  start = make_tour(in.problem, order, std::vector<std::size_t>(15, 0));
  return in;
}

TEST(LocalSearch, ReversalUncrossesAnEllipse) {
  std::vector<std::size_t> ccw(15);  // the optimum: round the ellipse counterclockwise
  std::iota(ccw.begin(), ccw.end(), 0);
  LocalSearchOptions two_opt_only, or_opt_only;
  two_opt_only.max_segment = 0;
  or_opt_only.two_opt = false;
  Tour start;
  const Instance in = crossed_ellipse(1.0, start);
  const double optimum = held_karp_tour(in.problem, 15).cost;
  EXPECT_NEAR(make_tour(in.problem, ccw, std::vector<std::size_t>(15, 0)).cost, optimum, 1e-9);
  EXPECT_GT(check_tour(in, start), optimum + 1.0);
  // Only a reversal helps: or-opt alone leaves the tour as it is, 2-opt alone uncrosses it.
  EXPECT_LE(best_or_opt_saving(in, stops_of(start), 3), 1e-9);
  EXPECT_EQ(improve_tour(in.problem, start, or_opt_only).order, start.order);
  for (const auto& o : {two_opt_only, LocalSearchOptions{}}) {
    const Tour a = improve_tour(in.problem, start, o);
    EXPECT_NEAR(check_tour(in, a), optimum, 1e-9);
  }

  // Clockwise moves cost 3x: the reversal now also turns the inner legs the cheap way round,
  // which only an exact (asymmetric) 2-opt delta sees.
  const Instance asym = crossed_ellipse(3.0, start);
  const double asym_optimum = held_karp_tour(asym.problem, 15).cost;
  EXPECT_NEAR(asym_optimum, optimum, 1e-9);  // the same tour, all moves counterclockwise
  const Tour a = improve_tour(asym.problem, start, two_opt_only);
  EXPECT_LE(best_reversal_saving(asym, stops_of(a)), 1e-9);
  const Tour d = improve_tour(asym.problem, start);
  EXPECT_NEAR(check_tour(asym, d), asym_optimum, 1e-9);
  EXPECT_EQ(d.order, ccw);
  EXPECT_NEAR(vns_tour(asym.problem, budget_options(3)).tour.cost, asym_optimum, 1e-9);
}

TEST(LocalSearch, TrivialToursAndValidation) {
  const auto in = random_instance(2, 3, 21);
  const Tour start = random_tour(in, 1);
  const Tour t = improve_tour(in.problem, start);
  EXPECT_NEAR(check_tour(in, t), held_karp_tour(in.problem).cost, 1e-9);
  const auto one = random_instance(1, 4, 22);
  EXPECT_NEAR(check_tour(one, improve_tour(one.problem, random_tour(one, 2))),
              held_karp_tour(one.problem).cost, 1e-12);
  TourProblem none = in.problem;
  none.targets.clear();
  EXPECT_DOUBLE_EQ(improve_tour(none, make_tour(none, {}, {})).cost, 0.0);
  LocalSearchOptions bad;
  bad.max_segment = -1;
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_THROW((void)improve_tour(in.problem, start, bad), Error);
  Tour broken = start;
  broken.order = {0, 0};
  EXPECT_THROW((void)improve_tour(in.problem, broken), Error);
}

TEST(Tour, PaperModeIsValid) {
  // The paper's scheme alone: fixed gap 2, no local search (configuration DP kept).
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
