// Estimated cycle time of a stop-and-scan tour (SPEC section 14).
//
// Timing model: every path segment (waypoint to waypoint) is a synchronized joint move: all axes
// start and stop together, and the segment lasts as long as its slowest axis needs. Without an
// acceleration model, axis j needs |dq_j| / (speed_fraction * max_speed_j). With the trapezoidal
// model (max_acceleration given) each axis starts and ends the segment at rest: it needs
// d / v + v / a when d >= v^2 / a (cruise phase), else 2 sqrt(d / a) (triangle). Zone blending at
// intermediate waypoints is not modelled, so the estimate is conservative. Each view adds a fixed
// capture time.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sightline/motion/path_planner.hpp"

namespace sightline::motion {

struct TimingOptions {
  double capture_time = 1.0;    // s per capture (per view), >= 0
  double speed_fraction = 1.0;  // of each axis' max speed, in (0, 1]
  // rad/s^2 per axis (same size as the space) for the trapezoidal model; empty = instant
  // acceleration (pure max-speed model).
  std::vector<double> max_acceleration;

  /// The problem in words, empty if fine (axes = the space's dimension, for max_acceleration).
  [[nodiscard]] std::string validate(std::size_t axes) const;
};

struct LegTime {
  std::vector<double> segment_seconds;  // one per segment (waypoints.size() - 1)
  double motion_seconds = 0.0;          // sum of segment_seconds
  double capture_seconds = 0.0;         // capture_time if the leg ends with a capture, else 0
  double total_seconds = 0.0;           // motion + capture
};

struct CycleTime {
  std::vector<LegTime> legs;
  double motion_seconds = 0.0;
  double capture_seconds = 0.0;
  double total_seconds = 0.0;
  std::size_t captures = 0;
};

/// Time of one synchronized move a->b under the model above (0 for a == b).
[[nodiscard]] double segment_time(const JointSpace& space, const std::vector<double>& a,
                                  const std::vector<double>& b, const TimingOptions& options = {});

/// Times each leg (a list of waypoints: the path to the next view) and adds a capture after each
/// leg for which capture_at_end is true (empty capture_at_end = every leg ends with a capture).
/// Throws sightline::Error on a wrong axis count, invalid options or capture_at_end size.
[[nodiscard]] CycleTime estimate_cycle_time(
    const JointSpace& space, const std::vector<std::vector<std::vector<double>>>& legs,
    const TimingOptions& options = {}, const std::vector<bool>& capture_at_end = {});

}  // namespace sightline::motion
