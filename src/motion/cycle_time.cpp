// Time parametrisation of joint paths (the model of cycle_time.hpp; docs/motion.md).
#include "sightline/motion/cycle_time.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "sightline/core/error.hpp"

namespace sightline::motion {

std::string TimingOptions::validate(std::size_t axes) const {
  if (!(capture_time >= 0.0) || !std::isfinite(capture_time)) return "capture_time must be >= 0 s";
  if (!(speed_fraction > 0.0 && speed_fraction <= 1.0)) return "speed_fraction must be in (0, 1]";
  if (!(acceleration_fraction > 0.0 && acceleration_fraction <= 1.0))
    return "acceleration_fraction must be in (0, 1]";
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

constexpr double kInf = std::numeric_limits<double>::infinity();

void check(const JointSpace& space, const TimingOptions& options) {
  if (auto p = space.validate(); !p.empty()) throw Error("cycle time: " + p);
  if (auto p = options.validate(space.dimension()); !p.empty()) throw Error("cycle time: " + p);
}

void check_size(const JointSpace& space, const std::vector<double>& q) {
  if (q.size() != space.dimension()) {
    throw Error("cycle time: a waypoint has " + std::to_string(q.size()) +
                " axes, the joint space " + std::to_string(space.dimension()));
  }
}

double speed(const JointSpace& s, const TimingOptions& o, std::size_t j) {
  return o.speed_fraction * s.max_speed[j];
}
double accel(const TimingOptions& o, std::size_t j) {
  return o.accelerated() ? o.acceleration_fraction * o.max_acceleration[j] : kInf;
}

// R and A of the straight move a -> b in its path fraction (inf, inf for a == b).
void fraction_limits(const JointSpace& space, const TimingOptions& o, const std::vector<double>& a,
                     const std::vector<double>& b, double& rate, double& acc) {
  rate = acc = kInf;
  for (std::size_t j = 0; j < a.size(); ++j) {
    const double d = std::abs(b[j] - a[j]);
    if (d == 0.0) continue;
    rate = std::min(rate, speed(space, o, j) / d);
    acc = std::min(acc, accel(o, j) / d);
  }
}

// Rest-to-rest time of fraction 1 with rate limit R and acceleration limit A.
double rest_to_rest(double rate, double acc) {
  if (std::isinf(rate)) return 0.0;
  if (std::isinf(acc)) return 1.0 / rate;
  return rate * rate <= acc ? 1.0 / rate + rate / acc : 2.0 / std::sqrt(acc);
}

// The middle trapezoid of a segment between rates rs and re over fraction f (fills the phases).
void middle(SegmentProfile& s, double f) {
  const double rs = s.rate_start, re = s.rate_end, a = s.accel_max;
  double vp = std::min(s.rate_max, std::sqrt(std::max(0.0, (2.0 * a * f + rs * rs + re * re) / 2)));
  vp = std::max({vp, rs, re});
  s.rate_peak = vp;
  s.t_up = (vp - rs) / a;
  s.t_down = (vp - re) / a;
  const double up = (vp * vp - rs * rs) / (2 * a), down = (vp * vp - re * re) / (2 * a);
  const double cruise = std::max(0.0, f - up - down);
  s.t_cruise = vp > 0.0 ? cruise / vp : 0.0;
}

// Times the leg with the corner factors x_i = lambda_i^2 given (x.front() = x.back() = 0).
void build(LegProfile& leg, const std::vector<double>& x, const std::vector<double>& corner_t,
           const std::vector<double>& rates, const std::vector<double>& accs) {
  const std::size_t n = leg.segments.size();
  leg.corner_factor.assign(n + 1, 0.0);
  leg.blend_seconds.assign(n + 1, 0.0);
  for (std::size_t i = 0; i <= n; ++i) {
    leg.corner_factor[i] = std::sqrt(x[i]);
    leg.blend_seconds[i] = leg.corner_factor[i] * corner_t[i];
  }
  leg.seconds = 0.0;
  leg.blended = false;
  leg.waypoint_times.assign(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    SegmentProfile& s = leg.segments[i];
    s = SegmentProfile{};
    s.rate_max = rates[i];
    s.accel_max = accs[i];
    if (!std::isinf(s.rate_max)) {
      s.rate_start = leg.corner_factor[i] * s.rate_max;
      s.rate_end = leg.corner_factor[i + 1] * s.rate_max;
      s.t_head = leg.blend_seconds[i] / 2;
      s.t_tail = leg.blend_seconds[i + 1] / 2;
      s.head = s.rate_start * s.t_head;
      s.tail = s.rate_end * s.t_tail;
      middle(s, 1.0 - s.head - s.tail);
      s.seconds = s.t_head + s.t_up + s.t_cruise + s.t_down + s.t_tail;
    }
    leg.waypoint_times[i + 1] = leg.waypoint_times[i] + s.seconds;
  }
  leg.seconds = leg.waypoint_times[n];
  for (std::size_t i = 1; i < n; ++i) leg.blended = leg.blended || x[i] > 0.0;
}

}  // namespace

LegProfile time_leg(const JointSpace& space, const std::vector<std::vector<double>>& waypoints,
                    const TimingOptions& options) {
  check(space, options);
  if (waypoints.empty()) throw Error("cycle time: a leg needs at least one waypoint");
  for (const auto& q : waypoints) check_size(space, q);
  LegProfile leg;
  leg.waypoints = waypoints;
  leg.accelerated = options.accelerated();
  const std::size_t n = waypoints.size() - 1;
  leg.segments.resize(n);
  std::vector<double> rates(n), accs(n);
  for (std::size_t i = 0; i < n; ++i) {
    fraction_limits(space, options, waypoints[i], waypoints[i + 1], rates[i], accs[i]);
    leg.stop_seconds += rest_to_rest(rates[i], accs[i]);
  }
  if (!leg.accelerated) {  // speed-only: constant full rate per segment
    leg.corner_factor.assign(n + 1, 0.0);
    leg.blend_seconds.assign(n + 1, 0.0);
    leg.waypoint_times.assign(n + 1, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
      SegmentProfile& s = leg.segments[i];
      s.rate_max = s.rate_start = s.rate_end = s.rate_peak = rates[i];
      s.accel_max = kInf;
      s.seconds = s.t_cruise = std::isinf(rates[i]) ? 0.0 : 1.0 / rates[i];
      leg.waypoint_times[i + 1] = leg.waypoint_times[i] + s.seconds;
    }
    leg.seconds = leg.stop_seconds = leg.waypoint_times[n];
    return leg;
  }

  // Corner constants: T_i (blend time at full corner factor) and the bound on x_i = lambda_i^2.
  std::vector<double> corner_t(n + 1, 0.0), xmax(n + 1, 0.0);
  for (std::size_t i = 1; i < n && options.blend; ++i) {
    if (std::isinf(rates[i - 1]) || std::isinf(rates[i])) continue;  // a zero-length side: stop
    double t = 0.0;
    for (std::size_t j = 0; j < space.dimension(); ++j) {
      const double vin = (waypoints[i][j] - waypoints[i - 1][j]) * rates[i - 1];
      const double vout = (waypoints[i + 1][j] - waypoints[i][j]) * rates[i];
      t = std::max(t, std::abs(vout - vin) / accel(options, j));
    }
    corner_t[i] = t;
    xmax[i] =
        t > 0.0 ? std::min({1.0, 1.0 / (2 * rates[i - 1] * t), 1.0 / (2 * rates[i] * t)}) : 1.0;
  }
  // Forward and backward passes: |x_{i+1} - x_i| <= A_i / R_i^2 across segment i (the rate
  // change fits the acceleration over half the segment).
  std::vector<double> x(n + 1, 0.0);
  const auto k = [&](std::size_t i) {
    return std::isinf(rates[i]) ? 0.0 : accs[i] / (rates[i] * rates[i]);
  };
  for (std::size_t i = 1; i < n; ++i) x[i] = std::min(xmax[i], x[i - 1] + k(i - 1));
  for (std::size_t i = n - 1; i >= 1 && n >= 2; --i) x[i] = std::min(x[i], x[i + 1] + k(i));
  build(leg, x, corner_t, rates, accs);
  if (leg.blended && leg.seconds > leg.stop_seconds) {  // stopping at each is faster: stop
    build(leg, std::vector<double>(n + 1, 0.0), corner_t, rates, accs);
    leg.blend_rejected = true;
  }
  return leg;
}

JointSample sample_leg(const LegProfile& leg, double t) {
  JointSample out;
  const std::size_t n = leg.segments.size(), dim = leg.waypoints.front().size();
  t = std::clamp(t, 0.0, leg.seconds);
  out.time = t;
  out.position = leg.waypoints.front();
  out.velocity.assign(dim, 0.0);
  out.acceleration.assign(dim, 0.0);
  if (n == 0) return out;
  // In a blend?
  for (std::size_t w = 1; w < n; ++w) {
    const double tau = leg.blend_seconds[w];
    if (!(tau > 0.0) || std::abs(t - leg.waypoint_times[w]) >= tau / 2) continue;
    const double u = t - (leg.waypoint_times[w] - tau / 2);
    const double rin = leg.segments[w - 1].rate_end, rout = leg.segments[w].rate_start;
    for (std::size_t j = 0; j < dim; ++j) {
      const double vin = (leg.waypoints[w][j] - leg.waypoints[w - 1][j]) * rin;
      const double vout = (leg.waypoints[w + 1][j] - leg.waypoints[w][j]) * rout;
      out.position[j] =
          leg.waypoints[w][j] - vin * tau / 2 + vin * u + (vout - vin) * u * u / (2 * tau);
      out.velocity[j] = vin + (vout - vin) * u / tau;
      out.acceleration[j] = (vout - vin) / tau;
    }
    out.segment = w;
    out.in_blend = true;
    return out;
  }
  const auto it = std::upper_bound(leg.waypoint_times.begin(), leg.waypoint_times.end(), t);
  std::size_t i = it == leg.waypoint_times.begin()
                      ? 0
                      : std::size_t(std::distance(leg.waypoint_times.begin(), it)) - 1;
  i = std::min(i, n - 1);
  const SegmentProfile& s = leg.segments[i];
  double u = t - leg.waypoint_times[i], f = 0.0, rate = 0.0, acc = 0.0;
  if (!leg.accelerated) {
    f = std::isinf(s.rate_max) ? 1.0 : std::min(1.0, s.rate_max * u);
    rate = std::isinf(s.rate_max) ? 0.0 : s.rate_max;
  } else if (std::isinf(s.rate_max)) {
    f = 1.0;
  } else {
    const double a = s.accel_max, rs = s.rate_start, vp = s.rate_peak;
    const double up_end = s.t_head + s.t_up, cruise_end = up_end + s.t_cruise,
                 down_end = cruise_end + s.t_down;
    const double f_up = s.head + (vp * vp - rs * rs) / (2 * a);
    const double f_cruise = f_up + vp * s.t_cruise;
    if (u < s.t_head) {
      f = rs * u;
      rate = rs;
    } else if (u < up_end) {
      const double v = u - s.t_head;
      f = s.head + rs * v + a * v * v / 2;
      rate = rs + a * v;
      acc = a;
    } else if (u < cruise_end) {
      f = f_up + vp * (u - up_end);
      rate = vp;
    } else if (u < down_end) {
      const double v = u - cruise_end;
      f = f_cruise + vp * v - a * v * v / 2;
      rate = vp - a * v;
      acc = -a;
    } else {
      f = 1.0 - s.tail + s.rate_end * (u - down_end);
      rate = s.rate_end;
    }
    f = std::clamp(f, 0.0, 1.0);
  }
  for (std::size_t j = 0; j < dim; ++j) {
    const double d = leg.waypoints[i + 1][j] - leg.waypoints[i][j];
    out.position[j] = leg.waypoints[i][j] + d * f;
    out.velocity[j] = d * rate;
    out.acceleration[j] = d * acc;
  }
  out.segment = i;
  return out;
}

std::vector<JointSample> sample_leg_uniform(const LegProfile& leg, double dt) {
  if (!(dt > 0.0) || !std::isfinite(dt)) throw Error("cycle time: sample step must be > 0 s");
  std::vector<JointSample> out;
  const auto steps = static_cast<std::size_t>(std::floor(leg.seconds / dt));
  for (std::size_t k = 0; k <= steps; ++k) out.push_back(sample_leg(leg, double(k) * dt));
  if (out.back().time < leg.seconds) out.push_back(sample_leg(leg, leg.seconds));
  return out;
}

double blend_reach(const LegProfile& leg, std::size_t w) {
  if (w == 0 || w + 1 >= leg.waypoints.size() || !(leg.blend_seconds[w] > 0.0)) return 0.0;
  const double tau = leg.blend_seconds[w];
  double reach = 0.0;
  for (std::size_t j = 0; j < leg.waypoints[w].size(); ++j) {
    const double din = leg.waypoints[w][j] - leg.waypoints[w - 1][j];
    const double dout = leg.waypoints[w + 1][j] - leg.waypoints[w][j];
    reach = std::max({reach, std::abs(din) * leg.segments[w - 1].rate_end * tau / 2,
                      std::abs(dout) * leg.segments[w].rate_start * tau / 2});
  }
  return reach;
}

bool blends_valid(const JointSpace& space, const TimingOptions& options, const LegProfile& leg,
                  const StateValidity& validity, double resolution) {
  if (!(resolution > 0.0)) throw Error("cycle time: resolution must be > 0");
  double fastest = 0.0;
  for (std::size_t j = 0; j < space.dimension(); ++j)
    fastest = std::max(fastest, speed(space, options, j));
  const double dt = resolution / fastest;
  for (std::size_t w = 1; w + 1 < leg.waypoints.size(); ++w) {
    const double tau = leg.blend_seconds[w];
    if (!(tau > 0.0)) continue;
    const double t0 = leg.waypoint_times[w] - tau / 2;
    const auto steps = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(tau / dt)));
    for (std::size_t i = 0; i <= steps; ++i) {
      if (!validity(sample_leg(leg, t0 + tau * double(i) / double(steps)).position)) return false;
    }
  }
  return true;
}

double segment_time(const JointSpace& space, const std::vector<double>& a,
                    const std::vector<double>& b, const TimingOptions& options) {
  check(space, options);
  check_size(space, a);
  check_size(space, b);
  double rate = 0.0, acc = 0.0;
  fraction_limits(space, options, a, b, rate, acc);
  return rest_to_rest(rate, acc);
}

CycleTime estimate_cycle_time(const JointSpace& space,
                              const std::vector<std::vector<std::vector<double>>>& legs,
                              const TimingOptions& options, const std::vector<bool>& capture_at_end,
                              const std::vector<bool>& stop_legs) {
  check(space, options);
  if (!stop_legs.empty() && stop_legs.size() != legs.size()) {
    throw Error("cycle time: stop_legs has " + std::to_string(stop_legs.size()) + " flags for " +
                std::to_string(legs.size()) + " legs");
  }
  TimingOptions stopping = options;
  stopping.blend = false;
  if (!capture_at_end.empty() && capture_at_end.size() != legs.size()) {
    throw Error("cycle time: capture_at_end has " + std::to_string(capture_at_end.size()) +
                " flags for " + std::to_string(legs.size()) + " legs");
  }
  TimingOptions speed_only = options;
  speed_only.max_acceleration.clear();
  CycleTime c;
  c.legs.reserve(legs.size());
  for (std::size_t l = 0; l < legs.size(); ++l) {
    LegTime leg;
    const bool stop = !stop_legs.empty() && stop_legs[l];
    leg.profile = time_leg(space, legs[l], stop ? stopping : options);
    for (std::size_t i = 0; i + 1 < leg.profile.waypoint_times.size(); ++i)
      leg.segment_seconds.push_back(leg.profile.waypoint_times[i + 1] -
                                    leg.profile.waypoint_times[i]);
    leg.motion_seconds = leg.profile.seconds;
    leg.stop_seconds = leg.profile.stop_seconds;
    leg.lower_bound_seconds =
        options.accelerated() ? time_leg(space, legs[l], speed_only).seconds : leg.motion_seconds;
    for (double f : leg.profile.corner_factor) c.blended_waypoints += f > 0.0 ? 1 : 0;
    if (capture_at_end.empty() || capture_at_end[l]) {
      leg.capture_seconds = options.capture_time;
      ++c.captures;
    }
    leg.total_seconds = leg.motion_seconds + leg.capture_seconds;
    c.motion_seconds += leg.motion_seconds;
    c.capture_seconds += leg.capture_seconds;
    c.lower_bound_seconds += leg.lower_bound_seconds;
    c.stop_seconds += leg.stop_seconds;
    c.legs.push_back(std::move(leg));
  }
  c.total_seconds = c.motion_seconds + c.capture_seconds;
  c.lower_bound_seconds += c.capture_seconds;
  c.stop_seconds += c.capture_seconds;
  return c;
}

std::string describe(const TimingOptions& o) {
  char buf[384];
  if (!o.accelerated()) {
    std::snprintf(buf, sizeof buf,
                  "speed only (lower bound): every segment at %.0f %% of the slowest axis' "
                  "speed, instant acceleration",
                  100 * o.speed_fraction);
    return buf;
  }
  std::snprintf(buf, sizeof buf,
                "synchronised trapezoidal profiles per segment at %.0f %% speed and %.0f %% "
                "acceleration of each axis, %s; rest to rest per leg; no jerk limit",
                100 * o.speed_fraction, 100 * o.acceleration_fraction,
                o.blend ? "intermediate waypoints blended (parabolic blends, corner factors by a "
                          "forward and a backward pass)"
                        : "stopping at every waypoint");
  return buf;
}

}  // namespace sightline::motion
