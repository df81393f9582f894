// Oracles: an exact segment / box intersection test (slab method) against the boxes shrunk by the
// resolution, and validate_path (dense re-check). Boxes are defined analytically.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>
#include <vector>

#include "sightline/core/error.hpp"
#include "sightline/motion/path_planner.hpp"

namespace sm = sightline::motion;

namespace {

struct Box {
  std::vector<double> lo, hi;
  [[nodiscard]] bool contains(std::span<const double> q) const {
    for (std::size_t j = 0; j < q.size(); ++j) {
      if (q[j] < lo[j] || q[j] > hi[j]) return false;
    }
    return true;
  }
  [[nodiscard]] Box shrunk(double m) const {
    Box b = *this;
    for (std::size_t j = 0; j < lo.size(); ++j) {
      b.lo[j] += m;
      b.hi[j] -= m;
    }
    return b;
  }
};

// Exact: does the segment a->b meet the open box? (slab method)
bool segment_hits_box(const std::vector<double>& a, const std::vector<double>& b, const Box& box) {
  double t0 = 0.0, t1 = 1.0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    if (box.lo[j] >= box.hi[j]) return false;
    const double d = b[j] - a[j];
    if (std::abs(d) < 1e-15) {
      if (a[j] <= box.lo[j] || a[j] >= box.hi[j]) return false;
      continue;
    }
    double ta = (box.lo[j] - a[j]) / d, tb = (box.hi[j] - a[j]) / d;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 >= t1) return false;
  }
  return true;
}

sm::JointSpace cube(std::size_t n, double half) {
  sm::JointSpace s;
  s.lower.assign(n, -half);
  s.upper.assign(n, half);
  s.max_speed.assign(n, 1.0);
  return s;
}

sm::StateValidity outside(const std::vector<Box>& boxes) {
  return [boxes](std::span<const double> q) {
    for (const Box& b : boxes) {
      if (b.contains(q)) return false;
    }
    return true;
  };
}

void expect_valid_path(const sm::JointPath& p, const sm::JointSpace& space,
                       const sm::StateValidity& validity, const std::vector<Box>& boxes,
                       const std::vector<double>& start, const std::vector<double>& goal,
                       double resolution) {
  ASSERT_TRUE(p.solved()) << p.failure;
  EXPECT_TRUE(p.failure.empty());
  ASSERT_GE(p.waypoints.size(), 2u);
  EXPECT_EQ(p.waypoints.front(), start);
  EXPECT_EQ(p.waypoints.back(), goal);
  const sm::PathValidation v = sm::validate_path(space, validity, p.waypoints, resolution);
  EXPECT_TRUE(v.valid) << v.problem;
  // Exact test: a segment may clip a box corner between checked states (by less than the
  // resolution, which bounds the longest axis step), so it must miss the box shrunk by it.
  for (std::size_t i = 0; i + 1 < p.waypoints.size(); ++i) {
    for (const Box& b : boxes) {
      EXPECT_FALSE(
          segment_hits_box(p.waypoints[i], p.waypoints[i + 1], b.shrunk(1.01 * resolution)))
          << "segment " << i;
    }
  }
}

}  // namespace

TEST(SegmentHitsBox, OracleSanity) {
  const Box b{{-0.1, -1.0}, {0.1, 0.8}};
  EXPECT_TRUE(segment_hits_box({-0.5, 0}, {0.5, 0}, b));
  EXPECT_FALSE(segment_hits_box({-0.5, 0.9}, {0.5, 0.9}, b));
  EXPECT_FALSE(segment_hits_box({-0.5, 0}, {-0.2, 0.5}, b));
}

TEST(PathPlanner, StraightLineWhenFree) {
  const auto space = cube(2, 1.0);
  const auto validity = outside({Box{{0.6, 0.6}, {0.9, 0.9}}});
  sm::PathPlannerOptions o;
  o.resolution = 0.01;
  const std::vector<double> a{0.0, 0.0}, b{0.5, 0.2};
  const sm::JointPath p = sm::plan_joint_path(space, validity, a, b, o);
  ASSERT_TRUE(p.solved());
  EXPECT_TRUE(p.straight_line);
  ASSERT_EQ(p.waypoints.size(), 2u);
  EXPECT_EQ(p.waypoints[0], a);
  EXPECT_EQ(p.waypoints[1], b);
  // start + goal, then 0.5 / 0.01 = 50 steps -> 51 states on the segment.
  EXPECT_EQ(p.states_checked, 2u + 51u);
}

TEST(PathPlanner, Wall2D) {
  const auto space = cube(2, 1.0);
  const std::vector<Box> boxes{{{-0.1, -1.0}, {0.1, 0.8}}};
  const auto validity = outside(boxes);
  const std::vector<double> a{-0.5, -0.5}, b{0.5, -0.5};
  sm::PathPlannerOptions o;
  o.time_limit = 2.0;
  o.seed = 7;
  const sm::JointPath p = sm::plan_joint_path(space, validity, a, b, o);
  EXPECT_FALSE(p.straight_line);
  expect_valid_path(p, space, validity, boxes, a, b, o.resolution);
  // The only way round is over the top of the wall (y > 0.8).
  double top = -1.0;
  for (const auto& w : p.waypoints) top = std::max(top, w[1]);
  EXPECT_GT(top, 0.8);
  EXPECT_GT(p.states_checked, 0u);
}

TEST(PathPlanner, Boxes6D) {
  const auto space = cube(6, 3.14159);
  std::vector<Box> boxes;
  boxes.push_back(Box{std::vector<double>(6, -0.5), std::vector<double>(6, 0.5)});
  boxes.push_back(Box{{0.6, -2.0, -2.0, -2.0, -2.0, -2.0}, {0.9, 2.0, 2.0, 2.0, 2.0, 2.0}});
  const auto validity = outside(boxes);
  const std::vector<double> a(6, -1.0), b(6, 1.2);
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    sm::PathPlannerOptions o;
    o.seed = seed;
    o.time_limit = 3.0;
    const sm::JointPath p = sm::plan_joint_path(space, validity, a, b, o);
    EXPECT_FALSE(p.straight_line);
    expect_valid_path(p, space, validity, boxes, a, b, o.resolution);
  }
}

TEST(PathPlanner, SameSeedSamePathWithoutSimplification) {
  const auto space = cube(2, 1.0);
  const std::vector<Box> boxes{{{-0.1, -1.0}, {0.1, 0.8}}};
  const auto validity = outside(boxes);
  const std::vector<double> a{-0.5, -0.5}, b{0.5, -0.5};
  sm::PathPlannerOptions o;
  o.simplify = false;
  o.seed = 11;
  const auto p1 = sm::plan_joint_path(space, validity, a, b, o);
  const auto p2 = sm::plan_joint_path(space, validity, a, b, o);
  ASSERT_TRUE(p1.solved() && p2.solved());
  EXPECT_EQ(p1.waypoints, p2.waypoints);
}

// The path depends only on the query and the seed: simplification included, whatever other
// OMPL planning ran before it in the process (OMPL's RNGs are seeded per call, not process-wide)
// and with another thread planning at the same time.
TEST(PathPlanner, SameSeedSamePathWhateverRanBefore) {
  const auto space = cube(2, 1.0);
  const std::vector<Box> boxes{{{-0.1, -1.0}, {0.1, 0.8}}};
  const auto validity = outside(boxes);
  const std::vector<double> a{-0.5, -0.5}, b{0.5, -0.5};
  sm::PathPlannerOptions o;
  o.seed = 21;
  const auto p1 = sm::plan_joint_path(space, validity, a, b, o);
  sm::PathPlannerOptions other = o;
  for (std::uint64_t seed : {5u, 6u, 7u}) {  // creates and draws from many OMPL RNGs
    other.seed = seed;
    (void)sm::plan_joint_path(space, validity, b, a, other);
  }
  sm::JointPath p2, p3;
  std::thread t([&] { p3 = sm::plan_joint_path(space, validity, a, b, o); });
  p2 = sm::plan_joint_path(space, validity, a, b, o);
  t.join();
  ASSERT_TRUE(p1.solved() && p2.solved() && p3.solved());
  EXPECT_FALSE(p1.time_capped);
  EXPECT_EQ(p1.waypoints, p2.waypoints);
  EXPECT_EQ(p1.waypoints, p3.waypoints);
  EXPECT_EQ(p1.iterations, p2.iterations);
  // Another seed explores differently (not a constant path).
  other.seed = 22;
  const auto q = sm::plan_joint_path(space, validity, a, b, other);
  ASSERT_TRUE(q.solved());
  expect_valid_path(q, space, validity, boxes, a, b, o.resolution);
}

TEST(PathPlanner, GoalInsideObstacle) {
  const auto space = cube(2, 1.0);
  const auto validity = outside({Box{{0.4, -0.2}, {0.6, 0.2}}});
  const std::vector<double> a{-0.5, 0.0}, b{0.5, 0.0};
  const auto p = sm::plan_joint_path(space, validity, a, b);
  EXPECT_FALSE(p.solved());
  EXPECT_TRUE(p.waypoints.empty());
  EXPECT_NE(p.failure.find("goal"), std::string::npos) << p.failure;
  EXPECT_EQ(p.status, sm::PathStatus::kGoalInvalid);
}

TEST(PathPlanner, OutOfBoundsGoal) {
  const auto space = cube(2, 1.0);
  const auto validity = outside({});
  const std::vector<double> a{0.0, 0.0}, b{1.5, 0.0};
  const auto p = sm::plan_joint_path(space, validity, a, b);
  EXPECT_FALSE(p.solved());
  EXPECT_NE(p.failure.find("limits"), std::string::npos) << p.failure;
  EXPECT_TRUE(p.status == sm::PathStatus::kStartOutOfLimits ||
              p.status == sm::PathStatus::kGoalOutOfLimits);
}

// A closed square ring around the start: valid inside |q| < 0.2 or outside |q| > 0.3.
bool outside_ring(std::span<const double> q) {
  const double m = std::max(std::abs(q[0]), std::abs(q[1]));
  return m < 0.2 || m > 0.3;
}

TEST(PathPlanner, EnclosedStartStopsOnItsIterationBudget) {
  const auto space = cube(2, 1.0);
  const std::vector<double> a{0.0, 0.0}, b{0.7, 0.7};
  sm::PathPlannerOptions o;
  o.max_iterations = 3000;
  o.time_limit = 60.0;  // the cap must not be what stops it
  const auto p = sm::plan_joint_path(space, outside_ring, a, b, o);
  EXPECT_FALSE(p.solved());
  EXPECT_FALSE(p.time_capped);
  EXPECT_EQ(p.iterations, 3000u);
  EXPECT_NE(p.failure.find("3000 iterations"), std::string::npos) << p.failure;
  EXPECT_EQ(p.status, sm::PathStatus::kNoPath);
}

TEST(PathPlanner, EnclosedStartStopsOnTheSafetyCap) {
  const auto space = cube(2, 1.0);
  const std::vector<double> a{0.0, 0.0}, b{0.7, 0.7};
  sm::PathPlannerOptions o;
  o.max_iterations = std::numeric_limits<std::size_t>::max();
  o.time_limit = 0.3;
  const auto p = sm::plan_joint_path(space, outside_ring, a, b, o);
  EXPECT_FALSE(p.solved());
  EXPECT_TRUE(p.time_capped);
  EXPECT_NE(p.failure.find("safety cap"), std::string::npos) << p.failure;
  EXPECT_EQ(p.status, sm::PathStatus::kTimeCapped);
  EXPECT_LT(p.planning_seconds, 0.3 + 1.0);
}

TEST(PathPlanner, RejectsMalformedInput) {
  const auto space = cube(2, 1.0);
  const auto validity = outside({});
  const std::vector<double> a{0.0, 0.0}, b{0.5};
  EXPECT_THROW((void)sm::plan_joint_path(space, validity, a, b), sightline::Error);
  sm::PathPlannerOptions o;
  o.resolution = 0.0;
  EXPECT_FALSE(o.validate().empty());
  EXPECT_THROW((void)sm::plan_joint_path(space, validity, a, a, o), sightline::Error);
  sm::JointSpace bad = space;
  bad.max_speed[1] = 0.0;
  EXPECT_FALSE(bad.validate().empty());
}

TEST(ValidatePath, FindsTheBadSegment) {
  const auto space = cube(2, 1.0);
  const auto validity = outside({Box{{-0.1, -1.0}, {0.1, 0.8}}});
  const std::vector<std::vector<double>> path{{-0.5, 0.9}, {-0.5, -0.5}, {0.5, -0.5}};
  const auto v = sm::validate_path(space, validity, path, 0.01);
  EXPECT_FALSE(v.valid);
  EXPECT_EQ(v.first_invalid_segment, 1u);
  // A wall thinner than the resolution is missed by design: 0.004 wide, steps of 0.01 that
  // straddle it. Dense checking at 0.001 finds it.
  const auto thin = outside({Box{{0.0005, -1.0}, {0.0045, 1.0}}});
  const std::vector<std::vector<double>> cross{{-0.5, 0.0}, {0.5, 0.0}};
  EXPECT_TRUE(sm::validate_path(space, thin, cross, 0.01).valid);
  EXPECT_FALSE(sm::validate_path(space, thin, cross, 0.001).valid);
  EXPECT_FALSE(sm::validate_path(space, validity, {}, 0.01).valid);
}
