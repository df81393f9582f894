// Cycle time of a stop-and-scan tour (SPEC section 14): time parametrisation of joint paths under
// per-axis velocity and acceleration limits (docs/motion.md, "Timing model").
//
// Model (max_acceleration given): a leg is a polyline in joint space (the validated waypoints).
// On segment i (q_i -> q_{i+1}, delta D_i) every axis moves in proportion to D_i: the path
// fraction s in [0, 1] has rate limit R_i = min_j v_j / |D_ij| and acceleration limit
// A_i = min_j a_j / |D_ij|, so all axes start, accelerate, cruise, decelerate and finish
// together and none exceeds its own v_j, a_j. At an intermediate waypoint the motion need not
// stop: with a corner factor lambda_i in [0, 1] it arrives at rate lambda_i R_{i-1} and leaves
// at lambda_i R_i, the corner being cut by a parabolic blend of duration
// tau_i = lambda_i max_j |D_ij R_i - D_{i-1,j} R_{i-1}| / a_j (constant acceleration <= a_j per
// axis, velocities between the two sides'). The corner factors are the largest a forward and a
// backward pass over the path allow: a blend uses at most a quarter of each adjacent segment and
// the rate changes between corners fit the segment's acceleration over the half left. Each
// segment's middle is then the time-optimal trapezoid (triangle) between its end rates. The leg
// starts and ends at rest; if stopping at every waypoint is faster for a leg (it can be, rarely)
// that leg stops at every waypoint. No jerk limit (the robot data gives none).
//
// Without max_acceleration: the lower bound of earlier versions: every segment at the slowest
// axis' full speed, instant acceleration (t = max_j |D_ij| / v_j).
//
// Each leg that ends with a capture adds `capture_time`.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sightline/motion/path_planner.hpp"

namespace sightline::motion {

struct TimingOptions {
  double capture_time = 1.0;    // s per capture (per view), >= 0
  double speed_fraction = 1.0;  // of each axis' max speed (the program's override), in (0, 1]
  // rad/s^2 per axis (same size as the space); empty = instant acceleration (the speed-only
  // lower bound).
  std::vector<double> max_acceleration;
  double acceleration_fraction = 1.0;  // of each max_acceleration, in (0, 1]
  bool blend = true;  // pass intermediate waypoints without stopping (false: stop at each)

  /// The problem in words, empty if fine (axes = the space's dimension, for max_acceleration).
  [[nodiscard]] std::string validate(std::size_t axes) const;
  /// True when accelerations are modelled.
  [[nodiscard]] bool accelerated() const { return !max_acceleration.empty(); }
};

/// One segment of a timed leg, in its path fraction s in [0, 1] (rates in 1/s).
struct SegmentProfile {
  double rate_max = 0.0;    // R: min_j v_j / |D_j| (inf for a zero-length segment)
  double accel_max = 0.0;   // A: min_j a_j / |D_j| (inf without an acceleration model)
  double rate_start = 0.0;  // rate at the start (inside the blend at the start waypoint)
  double rate_end = 0.0;    // rate at the end
  double rate_peak = 0.0;   // highest rate of the middle trapezoid
  double head = 0.0;        // fraction run at rate_start within the start blend
  double tail = 0.0;        // fraction run at rate_end within the end blend
  double t_head = 0.0, t_up = 0.0, t_cruise = 0.0, t_down = 0.0, t_tail = 0.0;  // s
  double seconds = 0.0;  // sum of the five phases (corner time to corner time)
};

/// A timed leg.
struct LegProfile {
  std::vector<std::vector<double>> waypoints;
  std::vector<SegmentProfile> segments;  // waypoints.size() - 1
  std::vector<double> waypoint_times;    // s from the leg start; for a blended waypoint the
                                         // time the straight sides would reach the corner
  std::vector<double> corner_factor;     // lambda per waypoint: 0 = stops there (both ends: 0)
  std::vector<double> blend_seconds;     // tau per waypoint (0 where it stops)
  bool accelerated = true;               // false: the speed-only model
  bool blended = false;                  // some intermediate waypoint is passed without stopping
  bool blend_rejected = false;           // blending was allowed but stopping at each was not slower
  double seconds = 0.0;                  // motion time of the leg
  double stop_seconds = 0.0;             // the same leg stopping at every waypoint (same limits)
};

/// The state of a timed leg at time t.
struct JointSample {
  double time = 0.0;
  std::vector<double> position;      // rad
  std::vector<double> velocity;      // rad/s
  std::vector<double> acceleration;  // rad/s^2 (0 for the speed-only model)
  std::size_t segment = 0;           // the segment (or, in a blend, the one being entered)
  bool in_blend = false;
};

/// Times one leg (>= 1 waypoint) under the model. Throws sightline::Error on a wrong axis count
/// or invalid options.
[[nodiscard]] LegProfile time_leg(const JointSpace& space,
                                  const std::vector<std::vector<double>>& waypoints,
                                  const TimingOptions& options = {});

/// The leg's state at time t (clamped to [0, seconds]).
[[nodiscard]] JointSample sample_leg(const LegProfile& leg, double t);

/// Samples every `dt` seconds from 0, plus the leg's end (dt > 0).
[[nodiscard]] std::vector<JointSample> sample_leg_uniform(const LegProfile& leg, double dt);

/// Axis-space distance (max_j |q_j - waypoint_j|) from the corner at which the blend of waypoint
/// w begins and ends (0 where the leg stops); the larger of the two sides.
[[nodiscard]] double blend_reach(const LegProfile& leg, std::size_t w);

/// Whether every blend of the leg (the only motion off its polyline) is valid: each is checked
/// at states no axis moves more than `resolution` apart (endpoints included), the step derived
/// from the fastest axis speed. True for a leg without blends.
[[nodiscard]] bool blends_valid(const JointSpace& space, const TimingOptions& options,
                                const LegProfile& leg, const StateValidity& validity,
                                double resolution);

struct LegTime {
  std::vector<double> segment_seconds;  // one per segment: waypoint_times differences
  double motion_seconds = 0.0;          // sum of segment_seconds
  double capture_seconds = 0.0;         // capture_time if the leg ends with a capture, else 0
  double total_seconds = 0.0;           // motion + capture
  double lower_bound_seconds = 0.0;     // motion under the speed-only model (full speed, no
                                        // acceleration): what earlier versions reported
  double stop_seconds = 0.0;            // motion stopping at every waypoint (same limits)
  LegProfile profile;
};

struct CycleTime {
  std::vector<LegTime> legs;
  double motion_seconds = 0.0;
  double capture_seconds = 0.0;
  double total_seconds = 0.0;
  double lower_bound_seconds = 0.0;  // speed-only motion + captures
  double stop_seconds = 0.0;         // stop-at-every-waypoint motion + captures
  std::size_t captures = 0;
  std::size_t blended_waypoints = 0;  // intermediate waypoints passed without stopping
};

/// Time of one synchronized rest-to-rest straight move a->b under the model (0 for a == b):
/// max_j |D_j| / v_j without accelerations, else the trapezoid (triangle) in the path fraction:
/// 1 / R + R / A if R^2 <= A, else 2 / sqrt(A). This is the tour's cost between configurations.
[[nodiscard]] double segment_time(const JointSpace& space, const std::vector<double>& a,
                                  const std::vector<double>& b, const TimingOptions& options = {});

/// Times each leg (a list of waypoints: the path to the next view) and adds a capture after each
/// leg for which capture_at_end is true (empty capture_at_end = every leg ends with a capture).
/// `stop_legs[l]` true times leg l stopping at every waypoint (e.g. its blends collide; empty =
/// none). Throws sightline::Error on a wrong axis count, invalid options or flag counts.
[[nodiscard]] CycleTime estimate_cycle_time(
    const JointSpace& space, const std::vector<std::vector<std::vector<double>>>& legs,
    const TimingOptions& options = {}, const std::vector<bool>& capture_at_end = {},
    const std::vector<bool>& stop_legs = {});

/// One line naming the model and its parameters (for plan.json and reports).
[[nodiscard]] std::string describe(const TimingOptions& options);

}  // namespace sightline::motion
