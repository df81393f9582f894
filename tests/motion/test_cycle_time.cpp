// Hand-computed timings (time = max_j |dq_j| / v_j; trapezoid d/v + v/a or 2 sqrt(d/a)).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

// ---------------------------------------------------------------------------------------------
// The acceleration-limited model (docs/motion.md, "Timing model").

namespace {

sm::JointSpace space1(double v) {
  sm::JointSpace s;
  s.lower = {-100};
  s.upper = {100};
  s.max_speed = {v};
  return s;
}

sm::TimingOptions accelerated(std::vector<double> a) {
  sm::TimingOptions o;
  o.max_acceleration = std::move(a);
  return o;
}

// Independent rest-to-rest time of one synchronised straight move: the slowest axis' analytic
// trapezoid in the path fraction (rate and acceleration limits of the fraction).
double rest_to_rest_oracle(const std::vector<double>& a, const std::vector<double>& b,
                           const std::vector<double>& v, const std::vector<double>& acc) {
  double rate = 1e300, ac = 1e300;
  for (std::size_t j = 0; j < a.size(); ++j) {
    const double d = std::abs(b[j] - a[j]);
    if (d == 0) continue;
    rate = std::min(rate, v[j] / d);
    ac = std::min(ac, acc[j] / d);
  }
  if (rate == 1e300) return 0.0;
  // Distance 1: cruise if 1 >= rate^2 / ac.
  return 1.0 >= rate * rate / ac ? 1.0 / rate + rate / ac : 2.0 * std::sqrt(1.0 / ac);
}

struct RandomLeg {
  sm::JointSpace space;
  std::vector<double> acc;
  std::vector<std::vector<double>> waypoints;
};

RandomLeg random_leg(std::mt19937_64& rng, std::size_t axes, std::size_t points) {
  std::uniform_real_distribution<double> speed(0.5, 6.0), accel(1.0, 30.0), step(-1.5, 1.5);
  RandomLeg r;
  r.space.lower.assign(axes, -100);
  r.space.upper.assign(axes, 100);
  for (std::size_t j = 0; j < axes; ++j) {
    r.space.max_speed.push_back(speed(rng));
    r.acc.push_back(accel(rng));
  }
  std::vector<double> q(axes, 0.0);
  r.waypoints.push_back(q);
  for (std::size_t k = 1; k < points; ++k) {
    for (double& x : q) x += step(rng);
    r.waypoints.push_back(q);
  }
  return r;
}

}  // namespace

TEST(CycleTime, OneAxisTrapezoidAndTriangleAreAnalytic) {
  // Trapezoid: d = 3, v = 1, a = 2: 0.5 s up (0.25 rad), 2.5 s cruise, 0.5 s down = 3.5 s.
  {
    const auto leg = sm::time_leg(space1(1.0), {{0.0}, {3.0}}, accelerated({2.0}));
    EXPECT_NEAR(leg.seconds, 3.5, 1e-12);
    EXPECT_NEAR(sm::sample_leg(leg, 0.5).position[0], 0.25, 1e-12);
    EXPECT_NEAR(sm::sample_leg(leg, 0.5).velocity[0], 1.0, 1e-12);
    EXPECT_NEAR(sm::sample_leg(leg, 3.0).position[0], 2.75, 1e-12);
    EXPECT_NEAR(sm::sample_leg(leg, 0.25).acceleration[0], 2.0, 1e-12);
    EXPECT_NEAR(sm::sample_leg(leg, 3.25).acceleration[0], -2.0, 1e-12);
  }
  // Triangle: d = 0.5, v = 1, a = 1 (v^2 / a = 1 > 0.5): t = 2 sqrt(d / a), peak sqrt(a d).
  {
    const auto leg = sm::time_leg(space1(1.0), {{0.0}, {-0.5}}, accelerated({1.0}));
    EXPECT_NEAR(leg.seconds, 2.0 * std::sqrt(0.5), 1e-12);
    const auto mid = sm::sample_leg(leg, std::sqrt(0.5));
    EXPECT_NEAR(mid.position[0], -0.25, 1e-12);
    EXPECT_NEAR(mid.velocity[0], -std::sqrt(0.5), 1e-12);
  }
  // The boundary case d = v^2 / a: both formulas give 2 v / a.
  EXPECT_NEAR(sm::time_leg(space1(2.0), {{0.0}, {1.0}}, accelerated({4.0})).seconds, 1.0, 1e-12);
  // Speed and acceleration fractions scale v and a: d = 3, v = 0.5, a = 1 -> 6 + 0.5 s.
  auto half = accelerated({2.0});
  half.speed_fraction = 0.5;
  half.acceleration_fraction = 0.5;
  EXPECT_NEAR(sm::time_leg(space1(1.0), {{0.0}, {3.0}}, half).seconds, 6.5, 1e-12);
}

TEST(CycleTime, AxesFinishTogetherWithinTheirLimits) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const std::size_t points = 2 + std::size_t(trial % 5);
    const RandomLeg r = random_leg(rng, 6, points);
    const auto leg = sm::time_leg(r.space, r.waypoints, accelerated(r.acc));
    ASSERT_GT(leg.seconds, 0.0);
    const double dt = 1e-4;
    const auto samples = sm::sample_leg_uniform(leg, dt);
    ASSERT_GE(samples.size(), 3u);
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const auto& s = samples[k];
      for (std::size_t j = 0; j < 6; ++j) {
        ASSERT_LE(std::abs(s.velocity[j]), r.space.max_speed[j] * (1 + 1e-9) + 1e-12)
            << "trial " << trial << " axis " << j << " t " << s.time;
        ASSERT_LE(std::abs(s.acceleration[j]), r.acc[j] * (1 + 1e-9) + 1e-12)
            << "trial " << trial << " axis " << j << " t " << s.time;
        if (k == 0) continue;
        // The positions are the integral of the velocities (trapezoid rule, error <= a dt^2 / 8
        // per step); velocities change by at most a_j dt (no jump, even at a blended corner).
        const auto& p = samples[k - 1];
        const double h = s.time - p.time;
        EXPECT_NEAR(s.position[j] - p.position[j], 0.5 * (s.velocity[j] + p.velocity[j]) * h,
                    r.acc[j] * h * h / 4 + 1e-12);
        EXPECT_LE(std::abs(s.velocity[j] - p.velocity[j]), r.acc[j] * h * (1 + 1e-6) + 1e-12);
      }
    }
    // Starts and ends at rest on the first and last waypoints; where the leg stops, it is on
    // the waypoint at its time.
    for (std::size_t j = 0; j < 6; ++j) {
      EXPECT_EQ(samples.front().velocity[j], 0.0);
      EXPECT_NEAR(samples.back().velocity[j], 0.0, 1e-12);
      EXPECT_NEAR(samples.back().position[j], r.waypoints.back()[j], 1e-9);
    }
    for (std::size_t w = 0; w < r.waypoints.size(); ++w) {
      if (leg.corner_factor[w] > 0) continue;
      const auto s = sm::sample_leg(leg, leg.waypoint_times[w]);
      for (std::size_t j = 0; j < 6; ++j) EXPECT_NEAR(s.position[j], r.waypoints[w][j], 1e-9);
    }
  }
}

TEST(CycleTime, ASingleMoveEndsOnEveryAxisAtOnce) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const RandomLeg r = random_leg(rng, 6, 2);
    const auto leg = sm::time_leg(r.space, r.waypoints, accelerated(r.acc));
    EXPECT_NEAR(leg.seconds,
                rest_to_rest_oracle(r.waypoints[0], r.waypoints[1], r.space.max_speed, r.acc),
                1e-9);
    // Every moving axis is still short of its goal (and moving) just before the end, and each
    // covers the same fraction of its distance at any time.
    const auto before = sm::sample_leg(leg, leg.seconds * 0.999);
    const auto mid = sm::sample_leg(leg, leg.seconds * 0.37);
    const double f0 =
        (mid.position[0] - r.waypoints[0][0]) / (r.waypoints[1][0] - r.waypoints[0][0]);
    for (std::size_t j = 0; j < 6; ++j) {
      const double d = r.waypoints[1][j] - r.waypoints[0][j];
      EXPECT_GT(std::abs(r.waypoints[1][j] - before.position[j]), 1e-9 * std::abs(d));
      EXPECT_GT(before.velocity[j] * d, 0.0);
      EXPECT_NEAR((mid.position[j] - r.waypoints[0][j]) / d, f0, 1e-9);
    }
  }
}

TEST(CycleTime, BlendingIsNeverSlowerThanStoppingAtEachWaypoint) {
  std::mt19937_64 rng(3);
  int faster = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const RandomLeg r = random_leg(rng, 6, 3 + std::size_t(trial % 6));
    const auto opts = accelerated(r.acc);
    const auto leg = sm::time_leg(r.space, r.waypoints, opts);
    double stops = 0.0;  // the oracle: rest-to-rest per segment, summed
    for (std::size_t i = 0; i + 1 < r.waypoints.size(); ++i)
      stops += rest_to_rest_oracle(r.waypoints[i], r.waypoints[i + 1], r.space.max_speed, r.acc);
    EXPECT_NEAR(leg.stop_seconds, stops, 1e-9);
    EXPECT_LE(leg.seconds, stops + 1e-9) << trial;
    auto no_blend = opts;
    no_blend.blend = false;
    EXPECT_NEAR(sm::time_leg(r.space, r.waypoints, no_blend).seconds, stops, 1e-9);
    // And never faster than the speed-only lower bound.
    sm::TimingOptions speed_only;
    EXPECT_GE(leg.seconds, sm::time_leg(r.space, r.waypoints, speed_only).seconds - 1e-9);
    if (leg.seconds < stops - 1e-6) ++faster;
  }
  EXPECT_GT(faster, 150);  // blending pays on most random polylines
}

TEST(CycleTime, CollinearWaypointsArePassedAtFullSpeed) {
  // A 10 rad straight move split at 3 and 7 (each piece >= v^2 / a): the split leg takes the
  // analytic time of the unsplit move, L / v + v / a = 5 + 0.5 s.
  const auto s = space1(2.0);
  const auto o = accelerated({4.0});
  const auto leg = sm::time_leg(s, {{0.0}, {3.0}, {7.0}, {10.0}}, o);
  EXPECT_NEAR(leg.seconds, 5.5, 1e-12);
  EXPECT_NEAR(sm::time_leg(s, {{0.0}, {10.0}}, o).seconds, 5.5, 1e-12);
  EXPECT_NEAR(leg.corner_factor[1], 1.0, 1e-12);
  EXPECT_NEAR(sm::sample_leg(leg, leg.waypoint_times[1]).velocity[0], 2.0, 1e-12);
  // Stopping at each: three rest-to-rest moves, 3 + 2 + 3 rad at v 2, a 4.
  EXPECT_NEAR(leg.stop_seconds, (1.5 + 0.5) + (2.0 + 0.5) + (1.5 + 0.5), 1e-12);
}

TEST(CycleTime, CycleReportsTheLowerBoundAndTheStopTime) {
  const auto s = space2();
  const std::vector<std::vector<std::vector<double>>> legs{{{0, 0}, {1, 0}, {1, 4}},
                                                           {{1, 4}, {0, 0}}};
  auto o = accelerated({2.0, 2.0});
  o.capture_time = 0.5;
  const auto c = sm::estimate_cycle_time(s, legs, o, {true, false});
  // Lower bound: 1 + 2 s, then max(1 / 1, 4 / 2) = 2 s; one capture.
  EXPECT_NEAR(c.lower_bound_seconds, 5.0 + 0.5, 1e-12);
  EXPECT_NEAR(c.legs[1].motion_seconds,
              rest_to_rest_oracle({1, 4}, {0, 0}, s.max_speed, o.max_acceleration), 1e-12);
  EXPECT_LE(c.total_seconds, c.stop_seconds + 1e-12);
  EXPECT_GE(c.total_seconds, c.lower_bound_seconds);
  EXPECT_NEAR(c.total_seconds, c.motion_seconds + 0.5, 1e-12);
  double sum = 0;
  for (double t : c.legs[0].segment_seconds) sum += t;
  EXPECT_NEAR(sum, c.legs[0].motion_seconds, 1e-12);
  EXPECT_FALSE(sm::describe(o).empty());
}

// An L-shaped path round the corner of a box: the blend cuts the corner, into the box; the
// check finds it (and the same leg stopping at its waypoint stays on the valid polyline).
TEST(CycleTime, BlendsAreCheckedAgainstTheValidity) {
  sm::JointSpace s;
  s.lower = {-10, -10};
  s.upper = {10, 10};
  s.max_speed = {1.0, 1.0};
  auto o = accelerated({1.0, 1.0});
  // (0,0) -> (2,0) -> (2,2): the corner is at (2,0); the box [1.5, 1.99] x [0.01, 0.5] lies
  // inside the corner, off the polyline (which is valid at any resolution).
  const std::vector<std::vector<double>> path{{0, 0}, {2, 0}, {2, 2}};
  const sm::StateValidity valid = [](std::span<const double> q) {
    return !(q[0] > 1.5 && q[0] < 1.99 && q[1] > 0.01 && q[1] < 0.5);
  };
  const auto leg = sm::time_leg(s, path, o);
  ASSERT_GT(leg.blend_seconds[1], 0.0);
  // The blend's deepest point, |V_out - V_in| tau / 8 per axis from the corner, is in the box.
  const auto mid = sm::sample_leg(leg, leg.waypoint_times[1]);
  EXPECT_FALSE(valid(mid.position)) << mid.position[0] << " " << mid.position[1];
  EXPECT_FALSE(sm::blends_valid(s, o, leg, valid, 0.01));
  EXPECT_TRUE(sm::blends_valid(
      s, o, leg, [](std::span<const double>) { return true; }, 0.01));
  // A leg flagged to stop (its blend collides) is timed stopping at its waypoint: 3 + 3 s.
  const auto c = sm::estimate_cycle_time(s, {path, path}, o, {}, {true, false});
  EXPECT_NEAR(c.legs[0].motion_seconds, 6.0, 1e-12);
  EXPECT_NEAR(c.legs[1].motion_seconds, 5.0, 1e-12);  // blended: 2.5 s per segment
  EXPECT_EQ(c.blended_waypoints, 1u);
  o.blend = false;
  EXPECT_TRUE(sm::blends_valid(s, o, sm::time_leg(s, path, o), valid, 0.01));
}
