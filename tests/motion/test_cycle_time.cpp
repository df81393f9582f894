// Hand-computed timings (time = max_j |dq_j| / v_j; trapezoid d/v + v/a or 2 sqrt(d/a)).
#include <gtest/gtest.h>

#include <cmath>

#include "sightline/core/error.hpp"
#include "sightline/motion/cycle_time.hpp"

namespace sm = sightline::motion;

namespace {
sm::JointSpace space2() {
  sm::JointSpace s;
  s.lower = {-10, -10};
  s.upper = {10, 10};
  s.max_speed = {1.0, 2.0};
  return s;
}
}  // namespace

TEST(CycleTime, SegmentMaxSpeed) {
  const auto s = space2();
  // axis 1: 0.5 / 1 = 0.5 s; axis 2: 1.5 / 2 = 0.75 s -> 0.75 s.
  EXPECT_DOUBLE_EQ(sm::segment_time(s, {0, 0}, {0.5, 1.5}), 0.75);
  EXPECT_DOUBLE_EQ(sm::segment_time(s, {0, 0}, {-2.0, 1.0}), 2.0);
  EXPECT_DOUBLE_EQ(sm::segment_time(s, {1, 1}, {1, 1}), 0.0);
  sm::TimingOptions half;
  half.speed_fraction = 0.5;
  EXPECT_DOUBLE_EQ(sm::segment_time(s, {0, 0}, {0.5, 1.5}, half), 1.5);
}

TEST(CycleTime, SegmentTrapezoid) {
  const auto s = space2();
  sm::TimingOptions o;
  o.max_acceleration = {1.0, 1.0};
  // Triangles: axis 1 2 sqrt(0.5), axis 2 2 sqrt(1.5) (v^2/a = 4 > 1.5).
  EXPECT_NEAR(sm::segment_time(s, {0, 0}, {0.5, 1.5}, o), 2.0 * std::sqrt(1.5), 1e-12);
  // Cruise: axis 1 d = 3, v = 1, a = 2: 0.5 s up (0.25), 2.5 s cruise, 0.5 s down -> 3.5 s.
  o.max_acceleration = {2.0, 100.0};
  EXPECT_NEAR(sm::segment_time(s, {0, 0}, {3.0, 0.0}, o), 3.5, 1e-12);
}

TEST(CycleTime, LegsAndCaptures) {
  const auto s = space2();
  const std::vector<std::vector<std::vector<double>>> legs{
      {{0, 0}, {1, 0}, {1, 4}},  // 1 s + 2 s
      {{1, 4}, {0, 4}},          // 1 s
      {{0, 4}, {0, 0}}};         // 2 s, back home: no capture
  sm::TimingOptions o;
  o.capture_time = 1.5;
  const auto c = sm::estimate_cycle_time(s, legs, o, {true, true, false});
  ASSERT_EQ(c.legs.size(), 3u);
  ASSERT_EQ(c.legs[0].segment_seconds.size(), 2u);
  EXPECT_DOUBLE_EQ(c.legs[0].segment_seconds[0], 1.0);
  EXPECT_DOUBLE_EQ(c.legs[0].segment_seconds[1], 2.0);
  EXPECT_DOUBLE_EQ(c.legs[0].total_seconds, 4.5);
  EXPECT_DOUBLE_EQ(c.legs[1].total_seconds, 2.5);
  EXPECT_DOUBLE_EQ(c.legs[2].capture_seconds, 0.0);
  EXPECT_DOUBLE_EQ(c.legs[2].total_seconds, 2.0);
  EXPECT_EQ(c.captures, 2u);
  EXPECT_DOUBLE_EQ(c.motion_seconds, 6.0);
  EXPECT_DOUBLE_EQ(c.capture_seconds, 3.0);
  EXPECT_DOUBLE_EQ(c.total_seconds, 9.0);
  // Default: a capture after every leg, 1 s each.
  EXPECT_DOUBLE_EQ(sm::estimate_cycle_time(s, legs).total_seconds, 9.0);
}

TEST(CycleTime, RejectsBadInput) {
  const auto s = space2();
  EXPECT_THROW((void)sm::segment_time(s, {0, 0}, {0, 0, 0}), sightline::Error);
  sm::TimingOptions o;
  o.max_acceleration = {1.0};
  EXPECT_FALSE(o.validate(2).empty());
  EXPECT_THROW((void)sm::segment_time(s, {0, 0}, {1, 0}, o), sightline::Error);
  EXPECT_THROW((void)sm::estimate_cycle_time(s, {{{0, 0}}}, {}, {true, false}), sightline::Error);
}
