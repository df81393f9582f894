// Analytic forward and inverse kinematics of ortho-parallel 6-axis arms with a spherical wrist:
// the OPW method (Brandstoetter, Angerer, Hofbaur, "An analytical solution of the inverse
// kinematics problem of industrial serial manipulators with an ortho-parallel basis and a
// spherical wrist", 2014), with the parameter and joint conventions of ROS-Industrial's
// opw_kinematics. See docs/kinematics.md.
//
// Conventions. Units: metres, radians. Poses are base_link -> tool0 (tool0: z out of the flange,
// ROS-Industrial). The OPW model angle of axis i is theta_i = q_i * signs[i] - offsets[i], where q
// is the robot's joint value (the URDF joint value; for ABB arms also the controller's axis value).
//
// Singularities (all solutions stay NaN-free):
// - Wrist (theta5 = 0 or +-pi, |sin theta5| < kWristSingularTolerance): only theta4 + theta6
//   (theta4 - theta6 at +-pi) is defined. The solver sets q4 to the seed's q4 (0 without a seed),
//   puts the rest of the rotation into q6 and reports ONE wrist solution per arm branch (the two
//   wrist flips coincide), flagged kWristSingular.
// - Shoulder (wrist centre on axis 1, within kShoulderSingularTolerance): theta1 is undefined; the
//   solver takes q1 from the seed (0 without a seed) for the front branch and that value + pi
//   for the back branch, keeping both branches; flagged kShoulderSingular.
// - Elbow (arm stretched or folded, the law-of-cosines argument is +-1 within 1e-12): the two elbow
//   branches coincide and are both reported; beyond that the branch is unreachable and dropped.
// Out-of-reach poses give 0 solutions.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sightline/core/geometry.hpp"

namespace sightline {

/// Joint values q1..q6 (rad), as the robot controller (and the URDF) counts them.
using Joints = std::array<double, 6>;

/// The seven OPW lengths (m) plus the joint conventions (theta_i = q_i * signs[i] - offsets[i]).
struct OpwParameters {
  double a1 = 0.0;                  // m, shoulder offset along x (axis 1 to axis 2)
  double a2 = 0.0;                  // m, elbow offset (axis 3 to the forearm line), signed
  double b = 0.0;                   // m, lateral offset along y
  double c1 = 0.0;                  // m, base height (base_link to axis 2)
  double c2 = 0.0;                  // m, upper arm (axis 2 to axis 3), > 0
  double c3 = 0.0;                  // m, forearm (axis 3 to the wrist centre)
  double c4 = 0.0;                  // m, wrist centre to tool0
  std::array<double, 6> offsets{};  // rad
  std::array<int, 6> signs{1, 1, 1, 1, 1, 1};  // +1 or -1

  /// The problem in words, empty if fine (finite lengths, c2 > 0, forearm length > 0, c4 >= 0,
  /// signs +-1, finite offsets).
  [[nodiscard]] std::string validate() const;

  /// ABB IRB 6700-235/2.65, IRB 4600-60/2.05 (robots/README.md) and IRB 2600-12/1.65 (the
  /// published OPW check); KUKA KR 16-2 (a2 > 0: the J4 axis lies below the A3 line) and FANUC
  /// M-20iA (data/robots/README.md). No sign of a2 is assumed anywhere.
  static OpwParameters irb6700_235_265();
  static OpwParameters irb4600_60_205();
  static OpwParameters irb2600_12_165();
  static OpwParameters kr16_2();
  static OpwParameters m20ia();
};

/// Joint position limits and maximum speeds.
struct JointLimits {
  std::array<double, 6> lower{};      // rad
  std::array<double, 6> upper{};      // rad
  std::array<double, 6> max_speed{};  // rad/s, > 0

  /// The problem in words, empty if fine (finite, lower <= upper, speeds > 0).
  [[nodiscard]] std::string validate() const;
  /// lower[i] <= q[i] <= upper[i] for every axis (inclusive, no slack).
  [[nodiscard]] bool contains(const Joints& q) const;

  /// From the URDFs (which cite ABB's product specifications), robots/README.md.
  static JointLimits irb6700_235_265();
  static JointLimits irb4600_60_205();
  /// From the URDFs (KUKA "Spez KR 16" datasheet; FANUC B-82874EN/06), data/robots/README.md.
  static JointLimits kr16_2();
  static JointLimits m20ia();
};

/// base_link -> tool0 for joint values q.
[[nodiscard]] Iso3 forward_kinematics(const OpwParameters& p, const Joints& q);

/// Fixed-capacity result of the analytic core (no allocation).
struct IkSolutions {
  enum Flag : std::uint8_t { kNone = 0, kWristSingular = 1, kShoulderSingular = 2 };

  std::array<Joints, 8> q{};            // the first `count` are valid, each q_i in (-pi, pi]
  std::array<std::uint8_t, 8> flags{};  // Flag bits per solution
  int count = 0;                        // 0..8
  int branches_unreachable = 0;         // arm branches (of 4) dropped as out of reach

  [[nodiscard]] const Joints* begin() const { return q.data(); }
  [[nodiscard]] const Joints* end() const { return q.data() + count; }
};

/// Tolerances that decide the singular cases (dimensionless / m); see the header comment.
inline constexpr double kWristSingularTolerance = 1e-8;      // |sin theta5|
inline constexpr double kShoulderSingularTolerance = 1e-12;  // m, wrist centre to axis 1

/// All analytic solutions (up to 8: 2 shoulder x 2 elbow x 2 wrist) for base_T_tool0, written to
/// `out`; returns out.count. Order: [shoulder front/back][elbow +phi/-phi][wrist flip 0/1].
/// Unreachable branches are dropped (no NaN). `seed` (optional) only decides the free joint at a
/// singularity. Not filtered by joint limits, not verified by FK (see solve_ik).
int inverse_kinematics(const OpwParameters& p, const Iso3& base_T_tool0, IkSolutions& out,
                       const Joints* seed = nullptr);

struct IkOptions {
  double fk_position_tolerance = 1e-6;  // m, |FK(q).translation - target.translation|
  double fk_rotation_tolerance = 1e-6;  // rad, angle of FK(q).rotation^-1 * target.rotation
  bool turn_variants = true;            // add q_i +- 2 k pi wherever the limits allow
  std::optional<Joints> seed;           // free joint values at singularities (see above)

  /// The problem in words, empty if fine (tolerances finite and > 0).
  [[nodiscard]] std::string validate() const;
};

/// Counters of one solve_ik call.
struct IkStats {
  int analytic = 0;         // solutions of the analytic core
  int duplicates = 0;       // analytic solutions equal to an earlier one (elbow singularity)
  int rejected_fk = 0;      // analytic solutions whose FK missed the target
  int rejected_limits = 0;  // FK-verified solutions with no turn variant inside the limits
  int returned = 0;         // joint vectors returned (turn variants included)
};

/// The analytic solutions, verified by FK (options' tolerances), expanded by their +-2 pi turn
/// variants on every axis whose range allows them, and filtered by the joint limits. Order: that
/// of the analytic core, each solution's variants in lexicographic order of (k1..k6). Throws
/// sightline::Error if the options or limits are invalid.
[[nodiscard]] std::vector<Joints> solve_ik(const OpwParameters& p, const JointLimits& limits,
                                           const Iso3& base_T_tool0, const IkOptions& options = {},
                                           IkStats* stats = nullptr);

/// Whether FK(q) matches target within the tolerances (position m, rotation rad).
[[nodiscard]] bool fk_matches(const OpwParameters& p, const Joints& q, const Iso3& target,
                              double position_tolerance, double rotation_tolerance);

/// x wrapped to (-pi, pi].
[[nodiscard]] double wrap_to_pi(double x);

}  // namespace sightline
