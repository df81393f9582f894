// Greedy refinement (SPEC 16 lever): the perturbation set is what it says, and refining never
// lowers the greedy curve's first value; the masked simulation it relies on equals the full
// simulation restricted to the mask.
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>

#include "sightline/core/error.hpp"
#include "sightline/cover/set_cover.hpp"
#include "sightline/mesh/shapes.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "sightline/viewpoints/sparse_sampling.hpp"
#include "testing/test_part.hpp"

using namespace sightline;

TEST(Refinement, PerturbationsAreShiftsRollsAndTiltsOfTheView) {
  const ScannerModel scanner = ScannerModel::gocator3520();
  const Pose view = pose_looking_along(Vec3(0.1, 0.2, 0.5), Vec3(0.2, -0.1, -1).normalized(), 0.3);
  RefinementOptions o;  // shift 80 mm, depth 60 mm, rolls 30/-30/60/-60/90, tilt 15 deg
  const auto p = refinement_perturbations(view, scanner, o);
  ASSERT_EQ(p.size(), 4u + 2u + 5u + 4u);
  const Vec3 x = view.rotation().col(0), y = view.rotation().col(1), z = view.z_axis();
  // Shifts along image x, -x, y, -y by 80 mm, same orientation.
  const Vec3 expected_shift[4] = {0.08 * x, -0.08 * x, 0.08 * y, -0.08 * y};
  for (int k = 0; k < 4; ++k) {
    EXPECT_LT((p[k].position - view.position - expected_shift[k]).norm(), 1e-12);
    EXPECT_LT(p[k].orientation.angularDistance(view.orientation), 1e-12);
  }
  // Depth shifts along the optical axis.
  EXPECT_LT((p[4].position - view.position - 0.06 * z).norm(), 1e-12);
  EXPECT_LT((p[5].position - view.position + 0.06 * z).norm(), 1e-12);
  // Rolls: same position and optical axis, rotated by the roll angle.
  const double rolls[5] = {30, -30, 60, -60, 90};
  for (int k = 0; k < 5; ++k) {
    const Pose& r = p[6 + k];
    EXPECT_LT((r.position - view.position).norm(), 1e-12);
    EXPECT_LT((r.z_axis() - z).norm(), 1e-12);
    EXPECT_NEAR(r.orientation.angularDistance(view.orientation), std::abs(rolls[k]) * M_PI / 180,
                1e-9);
  }
  // Tilts: the middle of the depth of field stays put, the axis turns by 15 deg.
  const Vec3 mid = view.apply(Vec3(0, 0, 0.355));
  for (int k = 11; k < 15; ++k) {
    EXPECT_LT((p[k].apply(Vec3(0, 0, 0.355)) - mid).norm(), 1e-12);
    EXPECT_NEAR(std::acos(std::clamp(p[k].z_axis().dot(z), -1.0, 1.0)), 15 * M_PI / 180, 1e-9);
  }
}

TEST(Refinement, MaskedSimulationIsTheFullOneRestricted) {
  const test_data::Part tp = test_data::make_part(shapes::cup(0.06, 0.12, 0.004, 32), 0.0015);
  const SurfacePoints& pts = tp.points;
  const SimulationScene scene(pts, *tp.caster);
  const ScannerModel scanner = ScannerModel::gocator3520();
  std::vector<Pose> views = {
      pose_looking_along(Vec3(0, 0, 0.475), Vec3(0, 0, -1)),
      pose_looking_along(Vec3(0.3, 0, 0.25), Vec3(-1, 0, -0.5).normalized())};
  std::vector<std::uint8_t> mask(pts.size());
  for (std::size_t i = 0; i < mask.size(); ++i) mask[i] = (i % 3) == 0;
  SimulationOptions full, masked;
  masked.point_mask = mask;
  const auto a = simulate_views(scene, scanner, views, full);
  const auto b = simulate_views(scene, scanner, views, masked);
  for (std::size_t j = 0; j < views.size(); ++j) {
    std::vector<std::uint32_t> expected;
    for (auto r : a.visibility.column(j))
      if (mask[r]) expected.push_back(r);
    const auto col = b.visibility.column(j);
    EXPECT_EQ(std::vector<std::uint32_t>(col.begin(), col.end()), expected);
    EXPECT_GT(expected.size(), 0u);
  }
  EXPECT_LT(b.rays_cast, a.rays_cast);
  // A prepared subset is the same mask: the same columns, rays and best view.
  const PointSubset subset(scene, mask);
  SimulationOptions prepared;
  prepared.subset = &subset;
  const auto c = simulate_views(scene, scanner, views, prepared);
  EXPECT_TRUE(c.visibility == b.visibility);
  EXPECT_EQ(c.rays_cast, b.rays_cast);
  const BestView bm = best_view(scene, scanner, views, masked);
  const BestView bp = best_view(scene, scanner, views, prepared);
  EXPECT_EQ(bm.index, bp.index);
  EXPECT_EQ(bm.column, bp.column);
  EXPECT_EQ(bm.rays_cast, bp.rays_cast);
  // Masked tables are prepared in pieces of cells on several threads: the same on any number.
  ASSERT_GT(pts.size(), 25000u);  // about 16 points per cell: more than one piece of 1024 cells
  for (int threads : {1, 4}) {
    const PointSubset threaded(scene, mask, threads);
    SimulationOptions t;
    t.subset = &threaded;
    t.threads = threads;
    EXPECT_TRUE(simulate_views(scene, scanner, views, t).visibility == b.visibility) << threads;
    SimulationOptions tm = masked;
    tm.threads = threads;
    const auto d = simulate_views(scene, scanner, views, tm);
    EXPECT_TRUE(d.visibility == b.visibility) << threads;
    EXPECT_EQ(d.rays_cast, b.rays_cast) << threads;
  }
  // Misuse: a mask and a subset at once, a subset of another scene, a mask of the wrong size.
  prepared.point_mask = mask;
  EXPECT_THROW(simulate_views(scene, scanner, views, prepared), Error);
  const SimulationScene other(pts, *tp.caster);
  SimulationOptions foreign;
  foreign.subset = &subset;
  EXPECT_THROW(simulate_views(other, scanner, views, foreign), Error);
  EXPECT_THROW(best_view(other, scanner, views, foreign), Error);
  std::vector<std::uint8_t> wrong(pts.size() + 1, 1);
  EXPECT_THROW(PointSubset(scene, wrong), Error);
  masked.point_mask = wrong;
  EXPECT_THROW(simulate_views(scene, scanner, views, masked), Error);
}

TEST(Refinement, NeverLowersTheBestSingleViewAndOnlyAddsColumns) {
  const test_data::Part tp =
      test_data::make_part(shapes::box_with_cavity(Vec3(0.16, 0.12, 0.1), 0.05, 0.07), 0.003);
  const SurfacePoints& pts = tp.points;
  const SimulationScene scene(pts, *tp.caster);
  const ScannerModel scanner = ScannerModel::gocator3520();
  SparseSamplingOptions sso;
  SparseSamplingResult r = sparse_iterative_sampling(scene, scanner, MeasurementSpec{}, sso);
  ViewCandidates c = r.candidates;
  const auto before = evaluate_greedy(c.visibility, 20);
  RefinementOptions ro;
  const RefinementStats st = refine_greedy(scene, scanner, MeasurementSpec{}, c, ro);
  const auto after = evaluate_greedy(c.visibility, 20);
  EXPECT_GE(after.curve[0], before.curve[0]);
  EXPECT_GE(c.views.size(), r.candidates.views.size());
  EXPECT_EQ(c.views.size(), c.visibility.num_views());
  for (std::size_t j = 0; j < r.candidates.views.size(); ++j) {
    const auto x = c.visibility.column(j), y = r.candidates.visibility.column(j);
    ASSERT_TRUE(std::equal(x.begin(), x.end(), y.begin(), y.end()));
  }
  EXPECT_GT(st.steps, 0);
  EXPECT_EQ(c.visibility.validate(), "");
}

namespace sightline {
namespace {

// A box with a cavity at 3 mm and its sparse candidates, for the refinement's option tests.
class CavityBoxRefinement : public ::testing::Test {
 protected:
  const test_data::Part tp =
      test_data::make_part(shapes::box_with_cavity(Vec3(0.16, 0.12, 0.1), 0.05, 0.07), 0.003);
  const SimulationScene scene{tp.points, *tp.caster};
  const ScannerModel scanner = ScannerModel::gocator3520();
  const SparseSamplingResult r =
      sparse_iterative_sampling(scene, scanner, MeasurementSpec{}, SparseSamplingOptions{});
};

TEST_F(CavityBoxRefinement, SampleCapScoresAtMostThatManyPoints) {
  // The scored points are a seeded random sample: sample_fraction of them, or max_scored when
  // that is fewer (binomial counts: within 5 standard deviations).
  const double m = double(tp.points.size());
  ASSERT_GT(m, 2000);
  auto scored = [&](std::size_t cap) {
    ViewCandidates c = r.candidates;
    RefinementOptions ro;
    ro.steps = 1;
    ro.max_scored = cap;
    return double(refine_greedy(scene, scanner, MeasurementSpec{}, c, ro).scored);
  };
  const auto near = [](double got, double n, double p) {
    return std::abs(got - n * p) <= 5 * std::sqrt(n * p * (1 - p));
  };
  EXPECT_TRUE(near(scored(0), m, 0.25)) << scored(0);
  EXPECT_TRUE(near(scored(std::size_t(m)), m, 0.25));  // above 0.25 m: no effect
  const std::size_t cap = std::size_t(m / 10);
  EXPECT_TRUE(near(scored(cap), m, double(cap) / m)) << scored(cap) << " of cap " << cap;
}

TEST_F(CavityBoxRefinement, RaceOfZeroRoundsIsOneClimbAndAFullRaceKeepsTheBestClimb) {
  auto refine = [&](int starts, int race_rounds) {
    ViewCandidates c = r.candidates;
    RefinementOptions ro;
    ro.steps = 1;
    ro.sample_fraction = 1;  // gains on every uncovered point: the race compares true coverage
    ro.starts = starts;
    ro.race_rounds = race_rounds;
    const RefinementStats st = refine_greedy(scene, scanner, MeasurementSpec{}, c, ro);
    EXPECT_EQ(st.steps, 1);
    EXPECT_EQ(c.visibility.validate(), "");
    std::size_t best = 0;  // the step's view is the best single column now
    for (std::size_t j = 0; j < c.views.size(); ++j) {
      best = std::max(best, c.visibility.column(j).size());
    }
    return std::pair(c.views.size(), best);
  };
  const auto one = refine(1, 2);
  // Nobody moves in a race of zero rounds: the leader is the best column, climbing alone.
  EXPECT_EQ(refine(4, 0), one);
  // A race long enough for every climb to finish keeps the best end point, the lone climb's too.
  const auto full = refine(4, 1000);
  EXPECT_GE(full.second, one.second);
  std::size_t start_best = 0;
  for (std::size_t j = 0; j < r.candidates.views.size(); ++j) {
    start_best = std::max(start_best, r.candidates.visibility.column(j).size());
  }
  EXPECT_GE(one.second, start_best);
}

TEST_F(CavityBoxRefinement, RefinedColumnsAreFullSimulationsOfTheirPoses) {
  // The poses a climb moves to reuse their measured scored points and simulate only the rest:
  // each appended column must be exactly what a full simulation of its pose measures.
  ViewCandidates c = r.candidates;
  RefinementOptions ro;
  ro.steps = 4;
  refine_greedy(scene, scanner, MeasurementSpec{}, c, ro);
  const std::size_t first = r.candidates.views.size();
  ASSERT_GT(c.views.size(), first) << "no climb moved: the test checks nothing";
  const std::span<const Pose> added(c.views.data() + first, c.views.size() - first);
  SimulationOptions so;
  const SimulationResult full = simulate_views(scene, scanner, added, so);
  for (std::size_t j = 0; j < added.size(); ++j) {
    const auto x = c.visibility.column(first + j), y = full.visibility.column(j);
    ASSERT_TRUE(std::equal(x.begin(), x.end(), y.begin(), y.end())) << "column " << first + j;
  }
}

TEST_F(CavityBoxRefinement, SameCandidatesAndStatisticsOnAnyThreadCount) {
  // The race's starts climb side by side, each on a share of the threads: the candidates and
  // every count (rays and views cast, bounded, improved) must be those of one thread.
  auto refine = [&](int threads) {
    ViewCandidates c = r.candidates;
    RefinementOptions ro;
    ro.steps = 5;
    ro.threads = threads;
    const RefinementStats st = refine_greedy(scene, scanner, MeasurementSpec{}, c, ro);
    return std::pair(std::move(c), st);
  };
  const auto [one, st1] = refine(1);
  ASSERT_GT(one.views.size(), r.candidates.views.size()) << "no climb moved";
  for (int threads : {2, 3, 8}) {
    SCOPED_TRACE(threads);
    const auto [many, st] = refine(threads);
    EXPECT_TRUE(many.visibility == one.visibility);
    ASSERT_EQ(many.views.size(), one.views.size());
    for (std::size_t j = 0; j < one.views.size(); ++j) {
      EXPECT_EQ(many.views[j].position, one.views[j].position) << j;
      EXPECT_EQ(many.views[j].orientation.coeffs(), one.views[j].orientation.coeffs()) << j;
    }
    EXPECT_EQ(st.rays_cast, st1.rays_cast);
    EXPECT_EQ(st.views_simulated, st1.views_simulated);
    EXPECT_EQ(st.views_bounded, st1.views_bounded);
    EXPECT_EQ(st.improved, st1.improved);
    EXPECT_EQ(st.steps, st1.steps);
  }
}

TEST_F(CavityBoxRefinement, RaceIsTheSameAsClimbingEveryStartOnItsOwnGain) {
  // The race's last rounds ask for more than the better ranked starts' gains; a plain race (every
  // round asks only for more than its own climb's gain, every start compared at the end) must end
  // with the same leaders, hence the same poses. Reference: the plain refinement, written out here,
  // on every point (sample 1), several steps, for several race shapes.
  int rivals_led = 0;
  for (const auto& [starts, race_rounds] : {std::pair(4, 2), std::pair(8, 1), std::pair(6, 3)}) {
    SCOPED_TRACE(testing::Message() << starts << " starts, " << race_rounds << " rounds");
    RefinementOptions ro;
    ro.steps = 6;
    ro.sample_fraction = 1;
    ro.starts = starts;
    ro.race_rounds = race_rounds;
    ViewCandidates got = r.candidates;
    refine_greedy(scene, scanner, MeasurementSpec{}, got, ro);

    ViewCandidates want = r.candidates;
    const std::size_t m = tp.points.size();
    std::vector<std::uint8_t> covered(m, 0), uncovered(m, 1);
    SimulationOptions masked;
    masked.point_mask = uncovered;
    const auto gain = [&](std::size_t j) {
      std::size_t g = 0;
      for (std::uint32_t i : want.visibility.column(j)) g += covered[i] ? 0 : 1;
      return g;
    };
    struct Climb {
      Pose pose;
      std::size_t gain = 0;
      RefinementOptions scale;
      std::vector<Pose> moves;
      int rounds = 0, shrinks = 0;
    };
    const auto round = [&](Climb& k) {
      ++k.rounds;
      const auto p = refinement_perturbations(k.pose, scanner, k.scale);
      const BestView b = best_view(scene, scanner, p, masked, k.gain);
      if (!b.index) {
        ++k.shrinks;
        k.scale.shift *= ro.climb_scale;
        k.scale.depth_shift *= ro.climb_scale;
        k.scale.tilt_deg *= ro.climb_scale;
        for (double& roll : k.scale.rolls_deg) roll *= ro.climb_scale;
        return;
      }
      k.gain = b.visible;
      k.pose = p[*b.index];
      k.moves.push_back(k.pose);
    };
    const auto done = [&](const Climb& k) {
      return k.rounds > ro.climb_rounds || k.shrinks > ro.climb_shrinks;
    };
    for (int step = 0; step < ro.steps; ++step) {
      std::vector<std::size_t> order(want.views.size());
      std::iota(order.begin(), order.end(), 0);
      std::stable_sort(order.begin(), order.end(),
                       [&](std::size_t x, std::size_t y) { return gain(x) > gain(y); });
      if (gain(order[0]) == 0) break;
      for (std::size_t i = 0; i < m; ++i) uncovered[i] = covered[i] ? 0 : 1;
      std::vector<Climb> race;
      for (int s = 0; s < starts && gain(order[s]) > 0; ++s) {
        Climb k{want.views[order[s]], gain(order[s]), ro, {}};
        for (int q = 0; q < race_rounds && !done(k); ++q) round(k);
        race.push_back(std::move(k));
      }
      std::size_t lead = 0;
      for (std::size_t s = 1; s < race.size(); ++s)
        lead = race[s].gain > race[lead].gain ? s : lead;
      rivals_led += lead > 0 ? 1 : 0;
      while (!done(race[lead])) round(race[lead]);
      const std::vector<Pose>& moves = race[lead].moves;
      std::size_t chosen = order[0], chosen_gain = gain(order[0]);
      if (!moves.empty()) {
        SimulationOptions all;
        want.visibility.append_columns(simulate_views(scene, scanner, moves, all).visibility);
        want.views.insert(want.views.end(), moves.begin(), moves.end());
        for (std::size_t j = want.views.size() - moves.size(); j < want.views.size(); ++j) {
          if (gain(j) > chosen_gain) chosen = j, chosen_gain = gain(j);
        }
      }
      for (std::uint32_t i : want.visibility.column(chosen)) covered[i] = 1;
    }
    ASSERT_EQ(got.views.size(), want.views.size());
    for (std::size_t j = 0; j < want.views.size(); ++j) {
      EXPECT_EQ((got.views[j].position - want.views[j].position).norm(), 0.0) << j;
      EXPECT_EQ(got.views[j].orientation.angularDistance(want.views[j].orientation), 0.0) << j;
      const auto x = got.visibility.column(j), y = want.visibility.column(j);
      EXPECT_TRUE(std::equal(x.begin(), x.end(), y.begin(), y.end())) << j;
    }
  }
  EXPECT_GT(rivals_led, 0) << "the first start always led: the race's threshold is untested";
}

}  // namespace
}  // namespace sightline
