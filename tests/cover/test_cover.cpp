// Set cover tests. Oracles: a naive O(n^2) greedy, brute-force enumeration of all column
// subsets, and a hand-computed greedy curve.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <cstdio>
#include <vector>

#include "sightline/core/error.hpp"
#include "sightline/core/random.hpp"
#include "sightline/cover/set_cover.hpp"

namespace sightline {
namespace {

// Each entry is 1 with probability `density`; with `cover_all`, each point no column sees is
// then given one random column.
VisibilityMatrix random_matrix(std::size_t points, std::size_t views, double density,
                               std::uint64_t seed, bool cover_all = false) {
  Rng rng(seed);
  std::vector<std::uint8_t> dense(points * views);
  for (auto& d : dense) d = uniform01(rng) < density ? 1 : 0;
  for (std::size_t i = 0; cover_all && i < points; ++i) {
    bool seen = false;
    for (std::size_t j = 0; j < views; ++j) seen = seen || dense[j * points + i] != 0;
    if (!seen) dense[uniform_index(rng, views) * points + i] = 1;
  }
  return VisibilityMatrix::from_dense(points, views, dense);
}

// Naive greedy: recompute every gain at each step; ties to the lowest index.
std::vector<std::size_t> naive_greedy(const VisibilityMatrix& a, std::size_t max_views) {
  std::vector<std::uint8_t> covered(a.num_points(), 0);
  std::vector<std::size_t> out;
  while (out.size() < max_views) {
    std::size_t best = 0, best_gain = 0;
    for (std::size_t j = 0; j < a.num_views(); ++j) {
      std::size_t g = 0;
      for (auto r : a.column(j)) g += covered[r] == 0;
      if (g > best_gain) best_gain = g, best = j;
    }
    if (best_gain == 0) break;
    for (auto r : a.column(best)) covered[r] = 1;
    out.push_back(best);
  }
  return out;
}

std::size_t covered_by_mask(const VisibilityMatrix& a, std::uint32_t mask) {
  std::vector<std::uint8_t> seen(a.num_points(), 0);
  std::size_t n = 0;
  for (std::size_t j = 0; j < a.num_views(); ++j)
    if (mask >> j & 1u) {
      for (auto r : a.column(j)) n += seen[r] == 0, seen[r] = 1;
    }
  return n;
}

struct BruteForce {
  bool feasible = false;
  int min_views = -1;
  std::size_t best_covered_at_min = 0;  // most points covered by a minimum-size solution
};

BruteForce brute_force(const VisibilityMatrix& a, std::size_t required) {
  BruteForce b;
  const std::uint32_t n = static_cast<std::uint32_t>(a.num_views());
  for (std::uint32_t mask = 0; mask < (1u << n); ++mask) {
    const int k = std::popcount(mask);
    if (b.feasible && k > b.min_views) continue;
    const std::size_t c = covered_by_mask(a, mask);
    if (c < required) continue;
    if (!b.feasible || k < b.min_views) {
      b.feasible = true;
      b.min_views = k;
      b.best_covered_at_min = c;
    } else {
      b.best_covered_at_min = std::max(b.best_covered_at_min, c);
    }
  }
  return b;
}

std::size_t covered_by(const VisibilityMatrix& a, const std::vector<std::size_t>& views) {
  std::vector<std::uint8_t> seen(a.num_points(), 0);
  std::size_t n = 0;
  for (auto j : views)
    for (auto r : a.column(j)) n += seen[r] == 0, seen[r] = 1;
  return n;
}

TEST(RequiredPoints, RoundsUpWithTolerance) {
  EXPECT_EQ(required_points(0.9, 30), 27u);
  EXPECT_EQ(required_points(0.9, 31), 28u);  // 27.9 -> 28
  EXPECT_EQ(required_points(1.0, 7), 7u);
  EXPECT_EQ(required_points(0.5, 0), 0u);
  EXPECT_EQ(required_points(0.7, 10), 7u);
}

TEST(GreedySetCover, MatchesNaiveGreedy) {
  for (std::uint64_t s = 0; s < 60; ++s) {
    const std::size_t views = 5 + s % 40, points = 20 + (s * 37) % 300;
    const double density = 0.02 + 0.05 * static_cast<double>(s % 7);
    const auto a = random_matrix(points, views, density, derive_seed(11, s));
    const auto expect = naive_greedy(a, 1000);
    const auto got = greedy_set_cover(a);
    ASSERT_EQ(got.views, expect) << "instance " << s;
    ASSERT_EQ(got.curve.size(), got.views.size());
    std::vector<std::size_t> prefix;
    for (std::size_t k = 0; k < got.views.size(); ++k) {
      prefix.push_back(got.views[k]);
      EXPECT_DOUBLE_EQ(got.curve[k],
                       static_cast<double>(covered_by(a, prefix)) / static_cast<double>(points));
    }
    EXPECT_EQ(got.covered_points, covered_by(a, got.views));
    // max_views truncates the same sequence.
    const auto three = greedy_set_cover(a, 3);
    EXPECT_EQ(three.views, naive_greedy(a, 3));
  }
}

TEST(GreedySetCover, StopsAtCoverageTarget) {
  const auto a = random_matrix(200, 30, 0.1, 5);
  const auto full = greedy_set_cover(a);
  const auto part = greedy_set_cover(a, 1000, 0.6);
  const std::size_t need = required_points(0.6, 200);
  ASSERT_GE(part.covered_points, need);
  ASSERT_LE(part.views.size(), full.views.size());
  // It is the shortest prefix of the full greedy reaching the target.
  EXPECT_TRUE(std::equal(part.views.begin(), part.views.end(), full.views.begin()));
  ASSERT_GE(part.views.size(), 2u);
  EXPECT_LT(part.curve[part.views.size() - 2] * 200.0, static_cast<double>(need));
}

TEST(EvaluateGreedy, HandComputedCase) {
  // 10 points; c0={0..4}, c1={4,5,6}, c2={0,1,7}, c3={8}; point 9 never covered.
  // Greedy: c0 (5 new), c1 (2), c2 (1, tie with c3 -> lower index), c3 (1), then stops.
  std::vector<std::uint8_t> dense(40, 0);
  const auto set = [&](std::size_t col, std::initializer_list<int> rows) {
    for (int r : rows) dense[col * 10 + static_cast<std::size_t>(r)] = 1;
  };
  set(0, {0, 1, 2, 3, 4});
  set(1, {4, 5, 6});
  set(2, {0, 1, 7});
  set(3, {8});
  const auto a = VisibilityMatrix::from_dense(10, 4, dense);
  EXPECT_EQ(greedy_set_cover(a).views, (std::vector<std::size_t>{0, 1, 2, 3}));
  const auto e = evaluate_greedy(a, 20);
  ASSERT_EQ(e.curve.size(), 20u);
  EXPECT_DOUBLE_EQ(e.curve[0], 0.5);
  EXPECT_DOUBLE_EQ(e.curve[1], 0.7);
  EXPECT_DOUBLE_EQ(e.curve[2], 0.8);
  EXPECT_DOUBLE_EQ(e.curve[3], 0.9);
  EXPECT_DOUBLE_EQ(e.curve[19], 0.9);
  EXPECT_DOUBLE_EQ(e.c2, 0.7);
  EXPECT_DOUBLE_EQ(e.c4, 0.9);
  EXPECT_DOUBLE_EQ(e.c6, 0.9);
  EXPECT_NEAR(e.auc, (0.5 + 0.7 + 0.8 + 17 * 0.9) / 20.0, 1e-12);
  const auto e3 = evaluate_greedy(a, 3);  // C_4, C_6 still reported
  EXPECT_EQ(e3.curve.size(), 3u);
  EXPECT_DOUBLE_EQ(e3.c6, 0.9);
  EXPECT_NEAR(e3.auc, 2.0 / 3.0, 1e-12);
  EXPECT_THROW((void)evaluate_greedy(a, 0), Error);
  const auto empty = evaluate_greedy(VisibilityMatrix(5), 20);
  EXPECT_DOUBLE_EQ(empty.auc, 0.0);
}

SetCoverOptions budget_options(double target, std::uint64_t seed) {
  SetCoverOptions o;
  o.coverage_target = target;
  o.time_limit = 0.0;
  o.max_iterations = 3000;
  o.max_no_improve = 600;
  o.instances = 2;
  o.seed = seed;
  o.threads = 1;
  return o;
}

// Both exact methods against brute force: the optimum, its bound and, with maximize_coverage,
// the best-covering optimum.
void check_exact(const VisibilityMatrix& a, ExactCoverOptions eo, const BruteForce& bf,
                 std::size_t need, std::uint64_t s) {
  SCOPED_TRACE(to_string(eo.method));
  const auto r = exact_set_cover(a, eo);
  EXPECT_EQ(r.method, eo.method);
  if (!bf.feasible) {
    EXPECT_EQ(r.status, ExactCoverStatus::kInfeasible) << s;
    return;
  }
  ASSERT_EQ(r.status, ExactCoverStatus::kOptimal) << s;
  EXPECT_EQ(static_cast<int>(r.views.size()), bf.min_views) << s;
  EXPECT_EQ(r.lower_bound, r.views.size());
  EXPECT_GE(covered_by(a, r.views), need) << s;
  EXPECT_EQ(r.covered_points, covered_by(a, r.views));
  eo.maximize_coverage = true;
  const auto best = exact_set_cover(a, eo);
  ASSERT_EQ(best.status, ExactCoverStatus::kOptimal) << s;
  EXPECT_EQ(static_cast<int>(best.views.size()), bf.min_views) << s;
  EXPECT_EQ(best.covered_points, bf.best_covered_at_min) << s;
}

TEST(SetCover, ExactAndVnsAgainstBruteForce) {
  int feasible = 0, vns_optimal = 0, infeasible = 0, min_views_seen = 0;
  for (std::uint64_t s = 0; s < 50; ++s) {
    const double density = 0.10 + 0.05 * static_cast<double>(s % 6);
    const double target = std::vector<double>{0.8, 0.9, 0.95, 1.0}[s % 4];
    const auto a = random_matrix(30, 12, density, derive_seed(99, s), s % 5 != 0);
    const std::size_t need = required_points(target, 30);
    const BruteForce bf = brute_force(a, need);

    for (const ExactCoverMethod method :
         {ExactCoverMethod::kBranchAndBound, ExactCoverMethod::kIntegerProgram}) {
      ExactCoverOptions eo;
      eo.coverage_target = target;
      eo.method = method;
      check_exact(a, eo, bf, need, s);
    }
    auto vo = budget_options(target, s);
    const auto vns = vns_set_cover(a, vo);
    if (!bf.feasible) {
      ++infeasible;
      EXPECT_EQ(vns.stop, CoverStop::kInfeasible) << s;
      EXPECT_FALSE(vns.feasible());
      EXPECT_FALSE(vns.target_met);
      EXPECT_LT(vns.best_achievable, target);
      // Falling back: the fewest views covering every coverable point (brute force at the
      // coverable count), target_met false.
      const std::size_t coverable = covered_by_mask(a, (1u << a.num_views()) - 1);
      const BruteForce all = brute_force(a, coverable);
      vo.fall_back_to_achievable = true;
      const auto fb = vns_set_cover(a, vo);
      EXPECT_TRUE(fb.feasible()) << s;
      EXPECT_FALSE(fb.target_met) << s;
      EXPECT_EQ(fb.covered_points, coverable) << s;
      EXPECT_DOUBLE_EQ(fb.target, fb.best_achievable);
      EXPECT_GE(static_cast<int>(fb.views.size()), all.min_views) << s;
      if (fb.optimal()) EXPECT_EQ(static_cast<int>(fb.views.size()), all.min_views) << s;
      continue;
    }
    ++feasible;
    ASSERT_TRUE(vns.feasible()) << s;
    EXPECT_GE(static_cast<int>(vns.views.size()), bf.min_views) << s;
    EXPECT_GE(covered_by(a, vns.views), need) << s;
    EXPECT_EQ(vns.covered_points, covered_by(a, vns.views));
    EXPECT_DOUBLE_EQ(vns.coverage, static_cast<double>(vns.covered_points) / 30.0);
    if (static_cast<int>(vns.views.size()) == bf.min_views) ++vns_optimal;
    min_views_seen = std::max(min_views_seen, bf.min_views);
  }
  EXPECT_GE(feasible, 40);  // the instance mix must exercise the feasible case
  EXPECT_GE(infeasible, 1);
  EXPECT_GE(min_views_seen, 4);  // and instances that are not trivially small
  EXPECT_GE(vns_optimal * 10, feasible * 9) << vns_optimal << " of " << feasible;
  std::printf("feasible %d infeasible %d vns optimal %d largest optimum %d\n", feasible, infeasible,
              vns_optimal, min_views_seen);
}

// The planner's set cover with its defaults (budgeted bound, VNS while above it): on instances
// small enough for brute force the bound always closes, so the count is the optimum, reported as
// proved, with the bound equal to it.
TEST(SetCover, DefaultsProveTheOptimumOnSmallInstances) {
  int feasible = 0, greedy_above = 0;
  for (std::uint64_t s = 0; s < 50; ++s) {
    const double density = 0.10 + 0.05 * static_cast<double>(s % 6);
    const double target = std::vector<double>{0.8, 0.9, 0.95, 1.0}[s % 4];
    const auto a = random_matrix(30, 12, density, derive_seed(99, s), s % 5 != 0);
    const std::size_t need = required_points(target, 30);
    const BruteForce bf = brute_force(a, need);
    if (!bf.feasible) continue;
    ++feasible;
    SetCoverOptions o;
    o.coverage_target = target;
    o.seed = s;
    o.threads = 1;
    const auto r = vns_set_cover(a, o);
    ASSERT_TRUE(r.feasible()) << s;
    EXPECT_EQ(static_cast<int>(r.views.size()), bf.min_views) << s;
    EXPECT_TRUE(r.optimal()) << s;
    EXPECT_EQ(r.stop, CoverStop::kOptimal) << s;
    EXPECT_EQ(static_cast<int>(r.lower_bound), bf.min_views) << s;
    EXPECT_GE(covered_by(a, r.views), need) << s;
    EXPECT_EQ(r.covered_points, covered_by(a, r.views)) << s;
    EXPECT_LE(r.covered_points, bf.best_covered_at_min) << s;
    EXPECT_FALSE(r.time_capped);
    greedy_above += static_cast<int>(r.greedy_views) > bf.min_views;
  }
  EXPECT_GE(feasible, 40);
  EXPECT_GE(greedy_above, 1);  // the mix has instances where the plain greedy is not optimal
}

// The textbook case where the greedy is not optimal: two rows of 7 points (the optimum, 2 views)
// against columns of 8, 4 and 2 points across both rows, which the greedy takes (3 views).
TEST(SetCover, GreedyTrapStillSolvedToTheOptimum) {
  const std::size_t m = 14;
  std::vector<std::vector<std::uint32_t>> cols = {{0, 1, 2, 3, 4, 5, 6},      // top row
                                                  {7, 8, 9, 10, 11, 12, 13},  // bottom row
                                                  {0, 1, 2, 3, 7, 8, 9, 10},  // 8 across
                                                  {4, 5, 11, 12},             // 4 across
                                                  {6, 13}};                   // 2 across
  std::vector<std::uint8_t> dense(m * cols.size(), 0);
  for (std::size_t j = 0; j < cols.size(); ++j)
    for (std::uint32_t r : cols[j]) dense[j * m + r] = 1;
  const auto a = VisibilityMatrix::from_dense(m, cols.size(), dense);
  EXPECT_EQ(greedy_set_cover(a).views, (std::vector<std::size_t>{2, 3, 4}));
  SetCoverOptions o;
  o.coverage_target = 1.0;
  const auto r = vns_set_cover(a, o);
  std::vector<std::size_t> views = r.views;
  std::sort(views.begin(), views.end());
  EXPECT_EQ(views, (std::vector<std::size_t>{0, 1}));
  EXPECT_EQ(r.greedy_views, 3u);
  EXPECT_EQ(r.lower_bound, 2u);
  EXPECT_TRUE(r.optimal());
  EXPECT_EQ(r.stop, CoverStop::kOptimal);
  // The bound here comes from the search: the two largest columns (8 + 7) could reach 14.
  EXPECT_EQ(r.bound, CoverBound::kTrivial);
  EXPECT_FALSE(r.vns_ran);  // the branch and bound found the 2 and proved it: no VNS needed
}

// With a bound budget too small to prove anything, the result (including the exhausted bound)
// is the same for 1 and 2 threads: each root branch counts its own nodes.
TEST(SetCover, ExhaustedBoundIsDeterministic) {
  const auto a = random_matrix(400, 60, 0.05, 77, true);
  SetCoverOptions o;
  o.coverage_target = 0.95;
  o.bound_nodes = 200;
  o.seed = 3;
  o.threads = 1;
  const auto r1 = vns_set_cover(a, o);
  o.threads = 2;
  const auto r2 = vns_set_cover(a, o);
  ASSERT_TRUE(r1.feasible());
  EXPECT_TRUE(r1.bound_exhausted);
  EXPECT_FALSE(r1.optimal());
  EXPECT_TRUE(r1.vns_ran);
  EXPECT_NE(r1.stop, CoverStop::kOptimal);
  EXPECT_EQ(r1.views, r2.views);
  EXPECT_EQ(r1.lower_bound, r2.lower_bound);
  EXPECT_EQ(r1.bound_nodes, r2.bound_nodes);
  EXPECT_EQ(r1.total_iterations, r2.total_iterations);
  EXPECT_EQ(r1.polish_swaps, r2.polish_swaps);
  EXPECT_FALSE(r1.time_capped || r2.time_capped);
  // The exact solver confirms the reported bound is a true bound.
  ExactCoverOptions eo;
  eo.coverage_target = 0.95;
  eo.time_limit = 1;  // a valid bound and solution whether or not it finishes
  const auto exact = exact_set_cover(a, eo);
  EXPECT_LE(r1.lower_bound, exact.views.size());
  EXPECT_GE(r1.views.size(), exact.lower_bound);
}

// Swaps at a fixed count never lose coverage and end at a swap-local optimum (checked by trying
// every single swap by brute force).
TEST(SetCover, PolishEndsAtASwapLocalOptimum) {
  for (std::uint64_t s = 0; s < 20; ++s) {
    const auto a = random_matrix(80, 15, 0.15, derive_seed(31, s));
    std::vector<std::size_t> views = naive_greedy(a, 3);
    const std::size_t before = covered_by(a, views);
    (void)polish_cover(a, views);
    const std::size_t after = covered_by(a, views);
    EXPECT_GE(after, before) << s;
    EXPECT_EQ(views.size(), std::min<std::size_t>(3, views.size())) << s;
    for (std::size_t i = 0; i < views.size(); ++i)
      for (std::size_t c = 0; c < a.num_views(); ++c) {
        if (std::find(views.begin(), views.end(), c) != views.end()) continue;
        std::vector<std::size_t> other = views;
        other[i] = c;
        EXPECT_LE(covered_by(a, other), after) << s << " swap " << i << " -> " << c;
      }
  }
}

// A safety cap that binds is reported (the result is then machine-dependent).
TEST(SetCover, BindingSafetyCapIsReported) {
  const auto a = random_matrix(20000, 300, 0.01, 5, true);
  SetCoverOptions o;
  o.coverage_target = 0.99;
  o.max_no_improve = 100000;
  o.time_limit = 0.05;
  const auto r = vns_set_cover(a, o);
  ASSERT_TRUE(r.feasible());
  EXPECT_TRUE(r.time_capped);
  EXPECT_GE(r.covered_points, r.required);
  EXPECT_LT(r.seconds, 5.0);
}

TEST(SetCover, MergesIdenticalRows) {
  // Points 0..5 all seen by exactly {0, 1}; points 6..9 by {2}; point 10 by nothing.
  std::vector<std::uint8_t> dense(11 * 3, 0);
  for (int r = 0; r < 6; ++r) dense[0 * 11 + r] = dense[1 * 11 + r] = 1;
  for (int r = 6; r < 10; ++r) dense[2 * 11 + r] = 1;
  const auto a = VisibilityMatrix::from_dense(11, 3, dense);
  ExactCoverOptions eo;
  eo.method = ExactCoverMethod::kIntegerProgram;
  eo.coverage_target = 0.5;  // 6 points: one of c0, c1
  const auto r = exact_set_cover(a, eo);
  ASSERT_EQ(r.status, ExactCoverStatus::kOptimal);
  EXPECT_EQ(r.merged_rows, 2u);
  EXPECT_EQ(r.views.size(), 1u);
  EXPECT_NE(r.views[0], 2u);
  eo.coverage_target = 10.0 / 11.0;
  EXPECT_EQ(exact_set_cover(a, eo).views.size(), 2u);
  eo.coverage_target = 1.0;
  EXPECT_EQ(exact_set_cover(a, eo).status, ExactCoverStatus::kInfeasible);
}

TEST(SetCover, InfeasibleTargetReported) {
  const auto a = random_matrix(100, 20, 0.05, 3);
  const double total = static_cast<double>(covered_by(a, naive_greedy(a, 1000))) / 100.0;
  ASSERT_LT(total, 1.0);
  auto o = budget_options(1.0, 1);
  const auto r = vns_set_cover(a, o);
  EXPECT_EQ(r.stop, CoverStop::kInfeasible);
  EXPECT_DOUBLE_EQ(r.best_achievable, total);
  EXPECT_DOUBLE_EQ(r.coverage, total);  // the greedy cover of everything coverable
  EXPECT_EQ(r.total_iterations, 0u);
}

TEST(SetCover, TargetMetOnLargerInstances) {
  for (std::uint64_t s = 0; s < 5; ++s) {
    const auto a = random_matrix(2000, 150, 0.02, derive_seed(7, s));
    auto o = budget_options(0.9, s);
    o.max_iterations = 200;
    const auto r = vns_set_cover(a, o);
    ASSERT_TRUE(r.feasible());
    EXPECT_GE(r.covered_points, required_points(0.9, 2000));
    EXPECT_EQ(r.covered_points, covered_by(a, r.views));
    // Never worse than the plain greedy to the same target.
    EXPECT_LE(r.views.size(), greedy_set_cover(a, 1000, 0.9).views.size());
  }
}

TEST(SetCover, DeterministicAcrossThreadCounts) {
  const auto a = random_matrix(3000, 200, 0.015, 42);
  auto o = budget_options(0.9, 1234);
  o.instances = 4;
  o.max_iterations = 150;
  o.max_no_improve = 0;
  o.threads = 1;
  const auto r1 = vns_set_cover(a, o);
  o.threads = 2;
  const auto r2 = vns_set_cover(a, o);
  EXPECT_EQ(r1.views, r2.views);
  EXPECT_EQ(r1.best_instance, r2.best_instance);
  EXPECT_EQ(r1.total_iterations, r2.total_iterations);
  EXPECT_EQ(r1.stop, CoverStop::kIterationLimit);
  o.seed = 4321;  // another seed explores differently (not necessarily a different answer)
  const auto r3 = vns_set_cover(a, o);
  EXPECT_GE(r3.covered_points, required_points(0.9, 3000));
}

TEST(SetCover, TrivialAndOptionChecks) {
  const auto a = random_matrix(50, 10, 0.3, 8);
  SetCoverOptions o;
  EXPECT_TRUE(o.validate().empty());
  o.coverage_target = 0.0;
  EXPECT_FALSE(o.validate().empty());
  EXPECT_THROW((void)vns_set_cover(a, o), Error);
  o = SetCoverOptions{};
  o.candidates = 0;
  EXPECT_FALSE(o.validate().empty());
  o = SetCoverOptions{};
  o.time_limit = 0.0;
  o.max_no_improve = 0;
  EXPECT_FALSE(o.validate().empty());
  ExactCoverOptions eo;
  eo.time_limit = -1.0;
  EXPECT_FALSE(eo.validate().empty());
  EXPECT_THROW((void)exact_set_cover(a, eo), Error);

  // A column covering everything: one view, proved optimal at once.
  std::vector<std::uint8_t> dense(5 * 3, 0);
  for (int r = 0; r < 5; ++r) dense[5 + r] = 1;
  dense[0] = 1;
  const auto one = VisibilityMatrix::from_dense(5, 3, dense);
  const auto r = vns_set_cover(one, budget_options(1.0, 0));
  EXPECT_EQ(r.views, (std::vector<std::size_t>{1}));
  EXPECT_EQ(r.stop, CoverStop::kOptimal);
}

TEST(ExactCover, BranchAndBoundAgreesWithTheIntegerProgram) {
  // Larger than brute force allows (40 columns), small enough for CBC: the same optimum.
  int improved_on_greedy = 0;
  for (std::uint64_t s = 0; s < 12; ++s) {
    const auto a = random_matrix(150, 40, 0.08 + 0.02 * double(s % 4), derive_seed(5, s), true);
    ExactCoverOptions eo;
    eo.coverage_target = s % 2 ? 0.9 : 0.8;
    const auto bb = exact_set_cover(a, eo);
    eo.method = ExactCoverMethod::kIntegerProgram;
    const auto ip = exact_set_cover(a, eo);
    ASSERT_EQ(bb.status, ExactCoverStatus::kOptimal) << s;
    ASSERT_EQ(ip.status, ExactCoverStatus::kOptimal) << s;
    EXPECT_EQ(bb.views.size(), ip.views.size()) << s;
    EXPECT_GE(bb.covered_points, required_points(eo.coverage_target, 150)) << s;
    EXPECT_EQ(bb.covered_points, covered_by(a, bb.views));
    improved_on_greedy +=
        bb.views.size() < greedy_set_cover(a, 40, eo.coverage_target).views.size();
  }
  EXPECT_GE(improved_on_greedy, 1);  // the search must do more than confirm the greedy
}

TEST(ExactCover, BranchAndBoundDropsDominatedColumns) {
  // c1 is a subset of c0; c3 equals c2 (the later of equal columns is dropped).
  std::vector<std::uint8_t> dense(10 * 4, 0);
  for (int r = 0; r < 5; ++r) dense[0 * 10 + r] = 1;
  for (int r = 0; r < 3; ++r) dense[1 * 10 + r] = 1;
  for (int r = 5; r < 9; ++r) dense[2 * 10 + r] = dense[3 * 10 + r] = 1;
  const auto a = VisibilityMatrix::from_dense(10, 4, dense);
  ExactCoverOptions eo;
  eo.coverage_target = 0.9;
  const auto r = exact_set_cover(a, eo);
  ASSERT_EQ(r.status, ExactCoverStatus::kOptimal);
  EXPECT_EQ(r.dominated_columns, 2u);
  EXPECT_EQ(r.views, (std::vector<std::size_t>{0, 2}));
}

TEST(ExactCover, BranchAndBoundSameForAnyThreadCount) {
  // Dense columns, as on real plans: an optimum of a handful of views.
  const auto a = random_matrix(400, 60, 0.25, 77, true);
  ExactCoverOptions eo;
  eo.coverage_target = 0.9;
  eo.maximize_coverage = true;
  eo.time_limit = 0;  // no time limit: the result must not depend on scheduling
  eo.threads = 1;
  const auto r1 = exact_set_cover(a, eo);
  eo.threads = 2;
  const auto r2 = exact_set_cover(a, eo);
  ASSERT_EQ(r1.status, ExactCoverStatus::kOptimal);
  EXPECT_EQ(r1.views, r2.views);
  EXPECT_EQ(r1.covered_points, r2.covered_points);
}

TEST(ExactCover, BranchAndBoundStopsOnTimeWithAValidBound) {
  // About 40 views are needed: far too deep to refute in 0.2 s.
  const auto a = random_matrix(2000, 150, 0.02, 9, true);
  ExactCoverOptions eo;
  eo.coverage_target = 0.95;
  eo.time_limit = 0.2;
  const auto r = exact_set_cover(a, eo);
  EXPECT_EQ(r.status, ExactCoverStatus::kTimeLimit);
  EXPECT_GE(r.covered_points, required_points(0.95, 2000));
  EXPECT_LT(r.lower_bound, r.views.size());
  EXPECT_GE(r.lower_bound, 1u);
  EXPECT_LE(r.views.size(), greedy_set_cover(a, 150, 0.95).views.size());
  EXPECT_LT(r.seconds, 20.0);  // stopped, not searched to the end (a loose functional check)
}

TEST(SetCover, BranchAndBoundReadsTheClockEveryNodeOnLargeProblems) {
  // 600 columns x 128 words: a node costs ~77 k popcounts, so the clock is read at every node.
  // Reading it every 1024 nodes (as before) let the 800 mm dragon's 10 s cap run for 552 s; here
  // it would search at least 1024 nodes past a 1 ms budget before noticing.
  const auto a = random_matrix(8192, 600, 0.03, 21, true);
  SetCoverOptions o;
  o.coverage_target = 0.9;
  o.time_limit = 1e-6;  // the branch and bound gets its 1 ms floor
  const auto r = vns_set_cover(a, o);
  EXPECT_TRUE(r.time_capped);
  EXPECT_FALSE(r.bound_exhausted);
  EXPECT_LT(r.bound_nodes, 1024u);
  EXPECT_GE(r.covered_points, required_points(0.9, 8192));
}

}  // namespace
}  // namespace sightline

TEST(ExactCover, RefusesProgramsAboveTheSizeGuard) {
  // 40 views, each covering its own block of 5 of 200 points: 40 covering entries once the
  // identical points of a block are merged; 90 % needs
  // 36 views (no single view is a trivial optimum).
  std::vector<std::uint8_t> dense(200 * 40, 0);
  for (std::size_t j = 0; j < 40; ++j)
    for (std::size_t i = 5 * j; i < 5 * j + 5; ++i) dense[j * 200 + i] = 1;
  const auto a = sightline::VisibilityMatrix::from_dense(200, 40, dense);
  sightline::ExactCoverOptions o;
  o.method = sightline::ExactCoverMethod::kIntegerProgram;
  o.coverage_target = 0.9;
  o.max_entries = 10;
  const auto r = sightline::exact_set_cover(a, o);
  EXPECT_EQ(r.status, sightline::ExactCoverStatus::kTooLarge);
  EXPECT_TRUE(r.views.empty());
  o.max_entries = 0;  // no guard: solved
  const auto s = sightline::exact_set_cover(a, o);
  EXPECT_EQ(s.status, sightline::ExactCoverStatus::kOptimal);
  EXPECT_EQ(s.views.size(), 36u);
}
