#include "sightline/motion/cycle_time.hpp"

#include <algorithm>
#include <cmath>

#include "sightline/core/error.hpp"

namespace sightline::motion {

std::string TimingOptions::validate(std::size_t axes) const {
  if (!(capture_time >= 0.0) || !std::isfinite(capture_time)) return "capture_time must be >= 0 s";
  if (!(speed_fraction > 0.0 && speed_fraction <= 1.0)) return "speed_fraction must be in (0, 1]";
  if (!max_acceleration.empty()) {
    if (max_acceleration.size() != axes) {
      return "max_acceleration has " + std::to_string(max_acceleration.size()) + " values for " +
             std::to_string(axes) + " axes";
    }
    for (double a : max_acceleration) {
      if (!(a > 0.0) || !std::isfinite(a)) return "max_acceleration values must be > 0";
    }
  }
  return {};
}

namespace {

void check(const JointSpace& space, const TimingOptions& options) {
  if (auto p = space.validate(); !p.empty()) throw Error("cycle time: " + p);
  if (auto p = options.validate(space.dimension()); !p.empty()) throw Error("cycle time: " + p);
}

double segment_time_unchecked(const JointSpace& space, const std::vector<double>& a,
                              const std::vector<double>& b, const TimingOptions& options) {
  if (a.size() != space.dimension() || b.size() != space.dimension()) {
    throw Error("cycle time: a waypoint has " +
                std::to_string(a.size() == space.dimension() ? b.size() : a.size()) +
                " axes, the joint space " + std::to_string(space.dimension()));
  }
  double t = 0.0;
  for (std::size_t j = 0; j < a.size(); ++j) {
    const double d = std::abs(b[j] - a[j]);
    const double v = options.speed_fraction * space.max_speed[j];
    double tj = d / v;
    if (!options.max_acceleration.empty()) {
      const double acc = options.max_acceleration[j];
      tj = d >= v * v / acc ? d / v + v / acc : 2.0 * std::sqrt(d / acc);
    }
    t = std::max(t, tj);
  }
  return t;
}

}  // namespace

double segment_time(const JointSpace& space, const std::vector<double>& a,
                    const std::vector<double>& b, const TimingOptions& options) {
  check(space, options);
  return segment_time_unchecked(space, a, b, options);
}

CycleTime estimate_cycle_time(const JointSpace& space,
                              const std::vector<std::vector<std::vector<double>>>& legs,
                              const TimingOptions& options,
                              const std::vector<bool>& capture_at_end) {
  check(space, options);
  if (!capture_at_end.empty() && capture_at_end.size() != legs.size()) {
    throw Error("cycle time: capture_at_end has " + std::to_string(capture_at_end.size()) +
                " flags for " + std::to_string(legs.size()) + " legs");
  }
  CycleTime c;
  c.legs.reserve(legs.size());
  for (std::size_t l = 0; l < legs.size(); ++l) {
    LegTime leg;
    for (std::size_t i = 0; i + 1 < legs[l].size(); ++i) {
      leg.segment_seconds.push_back(
          segment_time_unchecked(space, legs[l][i], legs[l][i + 1], options));
      leg.motion_seconds += leg.segment_seconds.back();
    }
    if (capture_at_end.empty() || capture_at_end[l]) {
      leg.capture_seconds = options.capture_time;
      ++c.captures;
    }
    leg.total_seconds = leg.motion_seconds + leg.capture_seconds;
    c.motion_seconds += leg.motion_seconds;
    c.capture_seconds += leg.capture_seconds;
    c.legs.push_back(std::move(leg));
  }
  c.total_seconds = c.motion_seconds + c.capture_seconds;
  return c;
}

}  // namespace sightline::motion
