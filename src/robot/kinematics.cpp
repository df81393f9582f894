// OPW forward and inverse kinematics (Brandstoetter et al. 2014). Derivation in docs/kinematics.md.
// The inverse is written with as few transcendental calls as possible: sines and cosines of the
// intermediate angles are formed algebraically from the geometry, atan2 is called only for the
// output angles.
#include "sightline/robot/kinematics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"

namespace sightline {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Law-of-cosines arguments within this of +-1 are clamped (stretched / folded arm), beyond it the
// elbow branch is unreachable.
constexpr double kElbowClampTolerance = 1e-12;
// Analytic solutions closer than this (max-abs, rad) are duplicates.
constexpr double kDuplicateTolerance = 1e-12;
// At most this many turn values per axis are enumerated by solve_ik.
constexpr int kMaxTurnsPerAxis = 8;

std::array<double, 6> deg(std::array<double, 6> d) {
  for (double& x : d) x = deg2rad(x);
  return d;
}

inline double theta_of(const OpwParameters& p, int i, double q) {
  return q * p.signs[i] - p.offsets[i];
}
inline double q_of(const OpwParameters& p, int i, double theta) {
  return wrap_to_pi((theta + p.offsets[i]) * p.signs[i]);
}

}  // namespace

double wrap_to_pi(double x) {
  if (x > -kPi && x <= kPi) return x;
  // The solver's angles are within a turn or two: avoid the slow std::remainder for those.
  if (x > kPi && x <= 3.0 * kPi) return x - kTwoPi;
  if (x <= -kPi && x > -3.0 * kPi) return x + kTwoPi;
  double y = std::remainder(x, kTwoPi);  // [-pi, pi]
  if (y <= -kPi) y += kTwoPi;
  return y;
}

// ---------------------------------------------------------------------------------------------
// Parameters and limits.

std::string OpwParameters::validate() const {
  for (double v : {a1, a2, b, c1, c2, c3, c4}) {
    if (!std::isfinite(v)) return "OPW lengths must be finite";
  }
  if (!(c2 > 0.0)) return "OPW c2 (upper arm) must be > 0";
  if (!(std::hypot(a2, c3) > 0.0)) return "OPW forearm length hypot(a2, c3) must be > 0";
  if (c4 < 0.0) return "OPW c4 (wrist to tool0) must be >= 0";
  for (int i = 0; i < 6; ++i) {
    if (signs[i] != 1 && signs[i] != -1) {
      return "OPW sign of axis " + std::to_string(i + 1) + " must be +1 or -1";
    }
    if (!std::isfinite(offsets[i])) {
      return "OPW offset of axis " + std::to_string(i + 1) + " must be finite";
    }
  }
  return {};
}

OpwParameters OpwParameters::irb6700_235_265() {
  OpwParameters p;
  p.a1 = 0.320;
  p.a2 = -0.200;
  p.b = 0.0;
  p.c1 = 0.780;
  p.c2 = 1.135;
  p.c3 = 1.1825;
  p.c4 = 0.200;
  p.offsets = {0.0, 0.0, -kPi / 2, 0.0, 0.0, 0.0};
  return p;
}

OpwParameters OpwParameters::irb4600_60_205() {
  OpwParameters p;
  p.a1 = 0.175;
  p.a2 = -0.175;
  p.b = 0.0;
  p.c1 = 0.495;
  p.c2 = 0.900;
  p.c3 = 0.960;
  p.c4 = 0.135;
  p.offsets = {0.0, 0.0, -kPi / 2, 0.0, 0.0, 0.0};
  return p;
}

OpwParameters OpwParameters::irb2600_12_165() {
  OpwParameters p;
  p.a1 = 0.150;
  p.a2 = -0.115;
  p.b = 0.0;
  p.c1 = 0.445;
  p.c2 = 0.700;
  p.c3 = 0.795;
  p.c4 = 0.085;
  p.offsets = {0.0, 0.0, -kPi / 2, 0.0, 0.0, 0.0};
  return p;
}

OpwParameters OpwParameters::kr16_2() {
  OpwParameters p;
  p.a1 = 0.260;
  p.a2 = 0.035;  // positive: J4 lies 35 mm below the A3 line
  p.b = 0.0;
  p.c1 = 0.675;
  p.c2 = 0.680;
  p.c3 = 0.670;
  p.c4 = 0.158;
  p.offsets = {0.0, -kPi / 2, 0.0, 0.0, 0.0, 0.0};
  p.signs = {-1, 1, 1, -1, 1, -1};
  return p;
}

OpwParameters OpwParameters::m20ia() {
  OpwParameters p;
  p.a1 = 0.150;
  p.a2 = -0.250;
  p.b = 0.0;
  p.c1 = 0.525;
  p.c2 = 0.790;
  p.c3 = 0.835;
  p.c4 = 0.100;
  p.offsets = {0.0, 0.0, -kPi / 2, 0.0, 0.0, kPi};
  p.signs = {1, 1, -1, -1, -1, -1};
  return p;
}

std::string JointLimits::validate() const {
  const auto axis = [](int i) { return "joint limits of axis " + std::to_string(i + 1); };
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(lower[i]) || !std::isfinite(upper[i])) return axis(i) + " must be finite";
    if (lower[i] > upper[i]) return axis(i) + ": lower > upper";
    if (!(max_speed[i] > 0.0) || !std::isfinite(max_speed[i])) {
      return axis(i) + ": max speed must be finite and > 0";
    }
  }
  return {};
}

bool JointLimits::contains(const Joints& q) const {
  for (int i = 0; i < 6; ++i) {
    if (!(q[i] >= lower[i] && q[i] <= upper[i])) return false;
  }
  return true;
}

JointLimits JointLimits::irb6700_235_265() {
  JointLimits l;
  l.lower = deg({-170, -65, -180, -300, -130, -360});
  l.upper = deg({170, 85, 70, 300, 130, 360});
  l.max_speed = deg({100, 90, 90, 170, 120, 190});
  return l;
}

JointLimits JointLimits::irb4600_60_205() {
  JointLimits l;
  l.lower = deg({-180, -90, -180, -400, -125, -400});
  l.upper = deg({180, 150, 75, 400, 120, 400});
  l.max_speed = deg({175, 175, 175, 250, 250, 360});
  return l;
}

JointLimits JointLimits::kr16_2() {
  JointLimits l;
  l.lower = deg({-185, -155, -130, -350, -130, -350});
  l.upper = deg({185, 35, 154, 350, 130, 350});
  l.max_speed = deg({156, 156, 156, 330, 330, 615});
  return l;
}

JointLimits JointLimits::m20ia() {
  JointLimits l;
  l.lower = deg({-170, -100, -185, -200, -140, -270});
  l.upper = deg({170, 160, 273.12, 200, 140, 270});
  l.max_speed = deg({195, 175, 180, 360, 360, 550});
  return l;
}

std::string IkOptions::validate() const {
  if (!(fk_position_tolerance > 0.0) || !std::isfinite(fk_position_tolerance)) {
    return "IK fk_position_tolerance must be finite and > 0";
  }
  if (!(fk_rotation_tolerance > 0.0) || !std::isfinite(fk_rotation_tolerance)) {
    return "IK fk_rotation_tolerance must be finite and > 0";
  }
  if (seed) {
    for (double v : *seed) {
      if (!std::isfinite(v)) return "IK seed must be finite";
    }
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
// Forward kinematics.

Iso3 forward_kinematics(const OpwParameters& p, const Joints& q) {
  double s[6], c[6];
  for (int i = 0; i < 6; ++i) {
    const double t = theta_of(p, i, q[i]);
    s[i] = std::sin(t);
    c[i] = std::cos(t);
  }
  const double s23 = s[1] * c[2] + c[1] * s[2];
  const double c23 = c[1] * c[2] - s[1] * s[2];
  // Wrist centre in the frame of axis 1, then in the base.
  const double cx1 = p.a1 + p.c2 * s[1] + p.c3 * s23 + p.a2 * c23;
  const double cz = p.c1 + p.c2 * c[1] + p.c3 * c23 - p.a2 * s23;
  const double cx = cx1 * c[0] - p.b * s[0];
  const double cy = cx1 * s[0] + p.b * c[0];
  // R_0c = Rz(t1) Ry(t23), R_ce = Rz(t4) Ry(t5) Rz(t6).
  Mat3 r0c;
  r0c << c[0] * c23, -s[0], c[0] * s23,  //
      s[0] * c23, c[0], s[0] * s23,      //
      -s23, 0.0, c23;
  Mat3 rce;
  rce << c[3] * c[4] * c[5] - s[3] * s[5], -c[3] * c[4] * s[5] - s[3] * c[5], c[3] * s[4],  //
      s[3] * c[4] * c[5] + c[3] * s[5], -s[3] * c[4] * s[5] + c[3] * c[5], s[3] * s[4],     //
      -s[4] * c[5], s[4] * s[5], c[4];
  Iso3 t = Iso3::Identity();
  t.linear() = r0c * rce;
  t.translation() = Vec3(cx, cy, cz) + p.c4 * t.linear().col(2);
  return t;
}

bool fk_matches(const OpwParameters& p, const Joints& q, const Iso3& target,
                double position_tolerance, double rotation_tolerance) {
  const Iso3 t = forward_kinematics(p, q);
  if (!((t.translation() - target.translation()).norm() <= position_tolerance)) return false;
  if (rotation_tolerance >= kPi) return true;
  // ||Ra - Rb||_F = 2 sqrt(2) sin(angle / 2) for rotations a, b.
  const double max_frobenius = 2.0 * std::sqrt(2.0) * std::sin(0.5 * rotation_tolerance);
  return (t.linear() - target.linear()).norm() <= max_frobenius;
}

// ---------------------------------------------------------------------------------------------
// Inverse kinematics.

int inverse_kinematics(const OpwParameters& p, const Iso3& base_T_tool0, IkSolutions& out,
                       const Joints* seed) {
  out.count = 0;
  out.branches_unreachable = 0;
  const Mat3& r = base_T_tool0.linear();
  const Vec3 c = base_T_tool0.translation() - p.c4 * r.col(2);  // wrist centre
  if (!c.allFinite() || !r.allFinite()) {
    out.branches_unreachable = 4;
    return 0;
  }
  const double cx = c.x(), cy = c.y(), cz = c.z();
  const double rho2 = cx * cx + cy * cy;
  const double rho = std::sqrt(rho2);
  // Distance of the wrist centre to axis 1 must be at least |b|.
  if (rho < std::abs(p.b) - kShoulderSingularTolerance) {
    out.branches_unreachable = 4;
    return 0;
  }
  const double rp = std::sqrt(std::max(0.0, rho2 - p.b * p.b));  // |x of the wrist in frame 1|

  // Shoulder branches: the wrist centre at (+rp, b) (front) or (-rp, b) (back) in frame 1.
  double cos1[2], sin1[2], th1[2];
  std::uint8_t shoulder_flag = IkSolutions::kNone;
  if (rho < kShoulderSingularTolerance) {
    // Wrist centre on axis 1: theta1 is free.
    shoulder_flag = IkSolutions::kShoulderSingular;
    th1[0] = seed ? theta_of(p, 0, (*seed)[0]) : theta_of(p, 0, 0.0);
    th1[1] = th1[0] + kPi;
    for (int i = 0; i < 2; ++i) {
      sin1[i] = std::sin(th1[i]);
      cos1[i] = std::cos(th1[i]);
    }
  } else {
    // Rz(theta1) maps (x1, b) onto (cx, cy), both of length rho.
    const double inv = 1.0 / rho2;
    for (int i = 0; i < 2; ++i) {
      const double x1 = i == 0 ? rp : -rp;
      cos1[i] = (x1 * cx + p.b * cy) * inv;
      sin1[i] = (x1 * cy - p.b * cx) * inv;
    }
    th1[0] = std::atan2(sin1[0], cos1[0]);
    // Without a lateral offset the back branch is the front one turned by pi.
    th1[1] = p.b == 0.0 ? wrap_to_pi(th1[0] + kPi) : std::atan2(sin1[1], cos1[1]);
  }

  const double k2 = p.a2 * p.a2 + p.c3 * p.c3;
  const double k = std::sqrt(k2);
  const double cos_psi3 = p.c3 / k, sin_psi3 = p.a2 / k;  // psi3 = atan2(a2, c3)
  const double psi3 = p.c3 > 0.0 ? std::atan(p.a2 / p.c3) : std::atan2(p.a2, p.c3);
  const double theta4_free = seed ? theta_of(p, 3, (*seed)[3]) : theta_of(p, 3, 0.0);
  const double s4f = std::sin(theta4_free), c4f = std::cos(theta4_free);

  for (int sh = 0; sh < 2; ++sh) {
    const double nx = (sh == 0 ? rp : -rp) - p.a1;
    const double nz = cz - p.c1;
    const double s2 = nx * nx + nz * nz;
    double cos_phi = (s2 - p.c2 * p.c2 - k2) / (2.0 * p.c2 * k);  // phi = theta3 + psi3
    if (std::abs(cos_phi) > 1.0 + kElbowClampTolerance || !(s2 > 0.0)) {
      out.branches_unreachable += 2;
      continue;
    }
    cos_phi = std::clamp(cos_phi, -1.0, 1.0);
    const double sin_phi_abs = std::sqrt(1.0 - cos_phi * cos_phi);
    const double phi_abs = std::acos(cos_phi);
    // Rows of A = Rz(-theta1) R.
    const Eigen::RowVector3d r0 = r.row(0), r1 = r.row(1), r2 = r.row(2);
    const Eigen::RowVector3d a0 = cos1[sh] * r0 + sin1[sh] * r1;
    const Eigen::RowVector3d a1 = -sin1[sh] * r0 + cos1[sh] * r1;

    for (int el = 0; el < 2; ++el) {
      const double sin_phi = el == 0 ? sin_phi_abs : -sin_phi_abs;
      const double theta3 = (el == 0 ? phi_abs : -phi_abs) - psi3;
      // theta2 = atan2(nx, nz) - atan2(k sin phi, c2 + k cos phi).
      const double dc = p.c2 + k * cos_phi, ds = k * sin_phi;
      const double y2 = nx * dc - nz * ds, x2 = nz * dc + nx * ds;
      const double n2 = std::sqrt(x2 * x2 + y2 * y2);
      if (!(n2 > 0.0)) {
        out.branches_unreachable += 1;
        continue;
      }
      const double theta2 = std::atan2(y2, x2);
      const double c2 = x2 / n2, s2n = y2 / n2;
      const double c3 = cos_phi * cos_psi3 + sin_phi * sin_psi3;  // cos(phi - psi3)
      const double s3 = sin_phi * cos_psi3 - cos_phi * sin_psi3;
      const double c23 = c2 * c3 - s2n * s3, s23 = s2n * c3 + c2 * s3;
      // M = R_ce = Ry(-theta23) Rz(-theta1) R.
      const Eigen::RowVector3d m0 = c23 * a0 - s23 * r2;
      const Eigen::RowVector3d& m1 = a1;
      const Eigen::RowVector3d m2 = s23 * a0 + c23 * r2;
      const double s5 = std::sqrt(m0(2) * m0(2) + m1(2) * m1(2));
      const double theta5 = std::atan2(s5, m2(2));

      Joints base;
      base[0] = q_of(p, 0, th1[sh]);
      base[1] = q_of(p, 1, theta2);
      base[2] = q_of(p, 2, theta3);
      if (s5 < kWristSingularTolerance) {
        // theta4 is free: take it from the seed, theta6 from Ry(-t5) Rz(-t4) M = Rz(t6).
        const double c5 = std::cos(theta5), sn5 = std::sin(theta5);
        const double b00 = c4f * m0(0) + s4f * m1(0);
        const double b10 = -s4f * m0(0) + c4f * m1(0);
        const double n00 = c5 * b00 - sn5 * m2(0);
        Joints& q = out.q[out.count];
        q = base;
        q[3] = q_of(p, 3, theta4_free);
        q[4] = q_of(p, 4, theta5);
        q[5] = q_of(p, 5, std::atan2(b10, n00));
        out.flags[out.count] = IkSolutions::kWristSingular | shoulder_flag;
        ++out.count;
        continue;
      }
      const double theta4 = std::atan2(m1(2), m0(2));
      const double theta6 = std::atan2(m2(1), -m2(0));
      for (int wr = 0; wr < 2; ++wr) {
        Joints& q = out.q[out.count];
        q = base;
        q[3] = q_of(p, 3, wr == 0 ? theta4 : theta4 + kPi);
        q[4] = q_of(p, 4, wr == 0 ? theta5 : -theta5);
        q[5] = q_of(p, 5, wr == 0 ? theta6 : theta6 - kPi);
        out.flags[out.count] = shoulder_flag;
        ++out.count;
      }
    }
  }
  return out.count;
}

std::vector<Joints> solve_ik(const OpwParameters& p, const JointLimits& limits,
                             const Iso3& base_T_tool0, const IkOptions& options, IkStats* stats) {
  if (std::string e = options.validate(); !e.empty()) throw Error(e);
  if (std::string e = limits.validate(); !e.empty()) throw Error(e);
  IkStats st;
  IkSolutions sol;
  inverse_kinematics(p, base_T_tool0, sol, options.seed ? &*options.seed : nullptr);
  st.analytic = sol.count;
  std::vector<Joints> result;
  result.reserve(static_cast<std::size_t>(2 * sol.count));
  for (int i = 0; i < sol.count; ++i) {
    const Joints& q = sol.q[i];
    bool duplicate = false;
    for (int j = 0; j < i && !duplicate; ++j) {
      double d = 0.0;
      for (int a = 0; a < 6; ++a) d = std::max(d, std::abs(q[a] - sol.q[j][a]));
      duplicate = d < kDuplicateTolerance;
    }
    if (duplicate) {
      ++st.duplicates;
      continue;
    }
    if (!fk_matches(p, q, base_T_tool0, options.fk_position_tolerance,
                    options.fk_rotation_tolerance)) {
      ++st.rejected_fk;
      continue;
    }
    // Turn values per axis inside the limits.
    std::array<std::array<double, kMaxTurnsPerAxis>, 6> values;
    std::array<int, 6> n{};
    bool empty = false;
    for (int a = 0; a < 6 && !empty; ++a) {
      if (options.turn_variants) {
        const double kmin = std::ceil((limits.lower[a] - q[a]) / kTwoPi);
        const double kmax = std::floor((limits.upper[a] - q[a]) / kTwoPi);
        // kmin - 1 .. kmax + 1 guards against rounding in the divisions; the test is exact.
        for (double kk = kmin - 1.0; kk <= kmax + 1.0 && n[a] < kMaxTurnsPerAxis; kk += 1.0) {
          const double v = q[a] + kk * kTwoPi;
          if (v >= limits.lower[a] && v <= limits.upper[a]) values[a][n[a]++] = v;
        }
      } else if (q[a] >= limits.lower[a] && q[a] <= limits.upper[a]) {
        values[a][n[a]++] = q[a];
      }
      empty = n[a] == 0;
    }
    if (empty) {
      ++st.rejected_limits;
      continue;
    }
    std::array<int, 6> idx{};
    for (;;) {
      Joints v;
      for (int a = 0; a < 6; ++a) v[a] = values[a][idx[a]];
      result.push_back(v);
      int a = 5;
      while (a >= 0 && ++idx[a] == n[a]) idx[a--] = 0;
      if (a < 0) break;
    }
  }
  st.returned = static_cast<int>(result.size());
  if (stats) *stats = st;
  return result;
}

}  // namespace sightline
