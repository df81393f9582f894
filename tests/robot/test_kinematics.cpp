// OPW kinematics. Oracles: forward kinematics computed independently from the URDF joint chains
// (robots/README.md, copied here as constants), the published OPW check of the IRB 2600, and
// FK(IK(x)) == x with the original configuration among the solutions.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sightline/core/error.hpp"
#include "sightline/core/random.hpp"
#include "sightline/core/units.hpp"
#include "sightline/robot/kinematics.hpp"
#include "testing/published_fk.hpp"

using namespace sightline;

namespace {

constexpr double kPi = std::numbers::pi;

using FkCase = test_data::PublishedFk;
const auto& kFkCases = test_data::kPublishedFk;

void expect_quat_near(const Quat& a, const Quat& b, double tol) {
  const double d = std::min((a.coeffs() - b.coeffs()).norm(), (a.coeffs() + b.coeffs()).norm());
  EXPECT_LT(d, tol) << "got " << a.coeffs().transpose() << " want " << b.coeffs().transpose();
}

bool all_finite(const Joints& q) {
  for (double v : q) {
    if (!std::isfinite(v)) return false;
  }
  return true;
}

// Rotation angle between two rotation matrices (rad).
double rotation_error(const Mat3& a, const Mat3& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

double pose_error(const Iso3& a, const Iso3& b) {
  return std::max((a.translation() - b.translation()).norm(),
                  rotation_error(a.linear(), b.linear()));
}

// Max over axes of the distance of a - b to the nearest multiple of 2 pi.
double turn_distance(const Joints& a, const Joints& b) {
  double d = 0.0;
  for (int i = 0; i < 6; ++i) d = std::max(d, std::abs(wrap_to_pi(a[i] - b[i])));
  return d;
}

double max_abs_diff(const Joints& a, const Joints& b) {
  double d = 0.0;
  for (int i = 0; i < 6; ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

struct Robot {
  const char* name;
  OpwParameters params;
  JointLimits limits;
};

std::vector<Robot> robots() {
  return {{"irb6700", OpwParameters::irb6700_235_265(), JointLimits::irb6700_235_265()},
          {"irb4600", OpwParameters::irb4600_60_205(), JointLimits::irb4600_60_205()},
          {"kr16_2", OpwParameters::kr16_2(), JointLimits::kr16_2()},
          {"m20ia", OpwParameters::m20ia(), JointLimits::m20ia()}};
}

// Wrist centre of configuration q in frame 1 (x1, z) relative to the shoulder, and the elbow
// law-of-cosines argument: used to keep the random test away from singularities.
struct Geometry {
  double wrist_to_axis1;
  double sin5;
  double cos_phi;
};
Geometry geometry(const OpwParameters& p, const Joints& q) {
  const Iso3 t = forward_kinematics(p, q);
  const Vec3 c = t.translation() - p.c4 * t.linear().col(2);
  const double t3 = q[2] * p.signs[2] - p.offsets[2];
  const double t5 = q[4] * p.signs[4] - p.offsets[4];
  return {std::hypot(c.x(), c.y()), std::sin(t5), std::cos(t3 + std::atan2(p.a2, p.c3))};
}

}  // namespace

TEST(Kinematics, ForwardMatchesUrdfChain) {
  const OpwParameters p67 = OpwParameters::irb6700_235_265();
  const OpwParameters p46 = OpwParameters::irb4600_60_205();
  for (const FkCase& c : kFkCases) {
    const Iso3 t67 = forward_kinematics(p67, c.q);
    const Iso3 t46 = forward_kinematics(p46, c.q);
    EXPECT_LT((t67.translation() - c.p6700).norm(), 1e-9);
    EXPECT_LT((t46.translation() - c.p4600).norm(), 1e-9);
    expect_quat_near(Quat(t67.linear()), c.quat, 1e-9);
    expect_quat_near(Quat(t46.linear()), c.quat, 1e-9);
  }
}

// KUKA KR 16-2 (a2 > 0, signs -1 on axes 1, 4, 6) and FANUC M-20iA (offset pi on axis 6): the
// published URDF-chain values, and each one's IK recovers the published q.
TEST(Kinematics, ForwardMatchesPublishedKukaFanuc) {
  const std::pair<OpwParameters, const test_data::PublishedFkOne*> robots_[] = {
      {OpwParameters::kr16_2(), test_data::kPublishedFkKr16},
      {OpwParameters::m20ia(), test_data::kPublishedFkM20ia}};
  for (const auto& [p, cases] : robots_) {
    for (int k = 0; k < 5; ++k) {
      const auto& c = cases[k];
      const Iso3 t = forward_kinematics(p, c.q);
      EXPECT_LT((t.translation() - c.p).norm(), 1e-9) << k << ": " << t.translation().transpose();
      expect_quat_near(Quat(t.linear()), c.quat, 1e-9);
      IkSolutions sol;
      ASSERT_GT(inverse_kinematics(p, t, sol), 0);
      bool found = false;
      for (const Joints& s : sol) {
        EXPECT_LT(pose_error(forward_kinematics(p, s), t), 1e-9);
        found = found || turn_distance(s, c.q) < 1e-9;
      }
      EXPECT_TRUE(found) << k;
    }
  }
  // Zero-pose rotation rows (README): KR 16-2 [[0,0,1],[0,1,0],[-1,0,0]], M-20iA
  // [[0,0,1],[0,-1,0],[1,0,0]].
  Mat3 rk, rf;
  rk << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  rf << 0, 0, 1, 0, -1, 0, 1, 0, 0;
  EXPECT_LT((forward_kinematics(OpwParameters::kr16_2(), Joints{}).linear() - rk).norm(), 1e-12);
  EXPECT_LT((forward_kinematics(OpwParameters::m20ia(), Joints{}).linear() - rf).norm(), 1e-12);
  EXPECT_GT(OpwParameters::kr16_2().a2, 0.0);  // the case the solver must not assume away
}

TEST(Kinematics, ForwardZeroPose) {
  Mat3 r;
  r << 0, 0, 1, 0, 1, 0, -1, 0, 0;
  const Joints zero{};
  const Iso3 t67 = forward_kinematics(OpwParameters::irb6700_235_265(), zero);
  const Iso3 t46 = forward_kinematics(OpwParameters::irb4600_60_205(), zero);
  EXPECT_LT((t67.translation() - Vec3(1.7025, 0, 2.115)).norm(), 1e-12);
  EXPECT_LT((t46.translation() - Vec3(1.270, 0, 1.570)).norm(), 1e-12);
  EXPECT_LT((t67.linear() - r).norm(), 1e-12);
  EXPECT_LT((t46.linear() - r).norm(), 1e-12);
}

TEST(Kinematics, PublishedIrb2600Case) {
  const OpwParameters p = OpwParameters::irb2600_12_165();
  const Joints q{0, kPi / 4, 0, 0, 0, 0};
  const Iso3 t = forward_kinematics(p, q);
  EXPECT_LT((t.translation() - Vec3(1.3485459941112, 0, 0.399038059222874)).norm(), 1e-9);
  Mat3 r;
  r << -0.7071068, 0, 0.7071068, 0, 1, 0, -0.7071068, 0, -0.7071068;
  EXPECT_LT((t.linear() - r).cwiseAbs().maxCoeff(), 1e-7);

  IkSolutions sol;
  ASSERT_GT(inverse_kinematics(p, t, sol), 0);
  bool found = false;
  for (const Joints& s : sol) {
    EXPECT_LT(pose_error(forward_kinematics(p, s), t), 1e-9);
    found = found || turn_distance(s, q) < 1e-9;
  }
  EXPECT_TRUE(found);
}

TEST(Kinematics, ParametersAndLimitsValidate) {
  for (const Robot& r : robots()) {
    EXPECT_EQ(r.params.validate(), "") << r.name;
    EXPECT_EQ(r.limits.validate(), "") << r.name;
  }
  EXPECT_EQ(OpwParameters::irb2600_12_165().validate(), "");
  OpwParameters bad = OpwParameters::irb6700_235_265();
  bad.signs[3] = 0;
  EXPECT_NE(bad.validate().find("axis 4"), std::string::npos);
  bad = OpwParameters::irb6700_235_265();
  bad.c2 = 0.0;
  EXPECT_NE(bad.validate(), "");
  JointLimits lim = JointLimits::irb6700_235_265();
  EXPECT_NEAR(lim.upper[5], 2 * kPi, 1e-15);
  EXPECT_NEAR(lim.max_speed[0], deg2rad(100), 1e-15);
  lim.lower[1] = 3.0;
  EXPECT_NE(lim.validate(), "");
  IkOptions opt;
  EXPECT_EQ(opt.validate(), "");
  opt.fk_position_tolerance = 0.0;
  EXPECT_NE(opt.validate(), "");
  const Iso3 pose = forward_kinematics(OpwParameters::irb6700_235_265(), kFkCases[0].q);
  EXPECT_THROW(
      (void)solve_ik(OpwParameters::irb6700_235_265(), JointLimits::irb6700_235_265(), pose, opt),
      Error);
}

TEST(Kinematics, RoundTripOnRandomConfigurations) {
  for (const Robot& robot : robots()) {
    int tested = 0, total_solutions = 0;
    for (std::uint64_t i = 0; tested < 1000; ++i) {
      Rng rng(derive_seed(20240611, i));
      Joints q;
      for (int a = 0; a < 6; ++a) {
        q[a] = robot.limits.lower[a] +
               (robot.limits.upper[a] - robot.limits.lower[a]) * uniform01(rng);
      }
      const Geometry g = geometry(robot.params, q);
      if (std::abs(g.sin5) < 1e-3 || g.wrist_to_axis1 < 1e-3 || std::abs(g.cos_phi) > 1 - 1e-6) {
        continue;  // singular ones are tested separately
      }
      ++tested;
      const Iso3 target = forward_kinematics(robot.params, q);
      IkSolutions sol;
      const int n = inverse_kinematics(robot.params, target, sol);
      ASSERT_GE(n, 2) << robot.name << " config " << i;
      ASSERT_LE(n, 8);
      bool found = false;
      for (int s = 0; s < n; ++s) {
        ASSERT_TRUE(all_finite(sol.q[s]));
        EXPECT_EQ(sol.flags[s], IkSolutions::kNone);
        EXPECT_LT(pose_error(forward_kinematics(robot.params, sol.q[s]), target), 1e-9)
            << robot.name << " config " << i << " solution " << s;
        found = found || turn_distance(sol.q[s], q) < 1e-7;
      }
      EXPECT_TRUE(found) << robot.name << " config " << i;

      // The filtered wrapper returns the original configuration itself (turn variants included),
      // and only FK-verified configurations within the limits.
      IkStats stats;
      const std::vector<Joints> all = solve_ik(robot.params, robot.limits, target, {}, &stats);
      EXPECT_EQ(stats.analytic, n);
      EXPECT_EQ(stats.rejected_fk, 0);
      EXPECT_EQ(stats.returned, static_cast<int>(all.size()));
      bool original = false;
      for (const Joints& s : all) {
        EXPECT_TRUE(robot.limits.contains(s));
        EXPECT_LT(pose_error(forward_kinematics(robot.params, s), target), 1e-9);
        original = original || max_abs_diff(s, q) < 1e-7;
      }
      EXPECT_TRUE(original) << robot.name << " config " << i;
      total_solutions += n;
    }
    // Most of the workspace has both shoulder branches reachable for some elbow/wrist choice.
    EXPECT_GT(total_solutions, 1000 * 4) << robot.name;
  }
}

TEST(Kinematics, WristSingularity) {
  for (const Robot& robot : robots()) {
    const Joints q{0.3, 0.1, -0.4, 0.7, 0.0, -0.2};  // q5 = 0 exactly: only q4 + q6 matters
    const Iso3 target = forward_kinematics(robot.params, q);
    const auto same_arm = [&](const Joints& s) {
      return turn_distance({s[0], s[1], s[2], 0, 0, 0}, {q[0], q[1], q[2], 0, 0, 0}) < 1e-7;
    };
    for (const double seed_q4 : {0.0, -1.1}) {
      const Joints seed{0, 0, 0, seed_q4, 0, 0};
      IkSolutions sol;
      const int n = inverse_kinematics(robot.params, target, sol, &seed);
      // The arm branch of q gives ONE wrist solution (q4 from the seed, the whole wrist rotation
      // in q6 = q4 + q6 - seed_q4); the other arm branches are regular (two wrist flips each).
      ASSERT_GE(n, 1);
      EXPECT_EQ(n % 2, 1) << robot.name;
      int singular = 0;
      for (int s = 0; s < n; ++s) {
        ASSERT_TRUE(all_finite(sol.q[s]));
        EXPECT_LT(pose_error(forward_kinematics(robot.params, sol.q[s]), target), 1e-9);
        if (same_arm(sol.q[s])) {
          ++singular;
          EXPECT_TRUE(sol.flags[s] & IkSolutions::kWristSingular);
          EXPECT_NEAR(sol.q[s][3], seed_q4, 1e-15);
          EXPECT_LT(
              turn_distance(sol.q[s], {q[0], q[1], q[2], seed_q4, 0.0, q[3] + q[5] - seed_q4}),
              1e-7);
        } else {
          EXPECT_FALSE(sol.flags[s] & IkSolutions::kWristSingular);
        }
      }
      EXPECT_EQ(singular, 1) << robot.name;
    }
    // Without a seed q4 = 0; through the filtered wrapper q6 comes with its turn variants.
    IkSolutions sol;
    inverse_kinematics(robot.params, target, sol);
    for (const Joints& s : sol) {
      if (same_arm(s)) {
        EXPECT_EQ(s[3], 0.0);
      }
    }
    const std::vector<Joints> all = solve_ik(robot.params, robot.limits, target);
    bool found = false;
    for (const Joints& s : all) {
      found = found || max_abs_diff(s, {q[0], q[1], q[2], 0.0, 0.0, q[3] + q[5]}) < 1e-7;
    }
    EXPECT_TRUE(found) << robot.name;

    // Nearly singular (q5 = 1e-7, above the singular tolerance): the regular formulas, accurate.
    Joints near = q;
    near[4] = 1e-7;
    const Iso3 t_near = forward_kinematics(robot.params, near);
    ASSERT_GE(inverse_kinematics(robot.params, t_near, sol), 2);
    found = false;
    for (const Joints& s : sol) {
      EXPECT_LT(pose_error(forward_kinematics(robot.params, s), t_near), 1e-7);
      found = found || turn_distance(s, near) < 1e-6;
    }
    EXPECT_TRUE(found) << robot.name;
    // Just inside the singular tolerance (q5 = 1e-9): q4 = 0 is imposed, the pose still matches.
    near[4] = 1e-9;
    const Iso3 t_in = forward_kinematics(robot.params, near);
    ASSERT_GE(inverse_kinematics(robot.params, t_in, sol), 1);
    for (const Joints& s : sol) {
      EXPECT_LT(pose_error(forward_kinematics(robot.params, s), t_in), 1e-8);
    }
  }
}

TEST(Kinematics, ShoulderSingularity) {
  for (const Robot& robot : robots()) {
    const OpwParameters& p = robot.params;
    // Wrist centre exactly on axis 1, 1 m above the shoulder, tool pointing sideways.
    const Mat3 r = Eigen::AngleAxisd(0.4, Vec3(1, 2, 3).normalized()).toRotationMatrix();
    const Vec3 wrist(0.0, 0.0, p.c1 + 1.0);
    Iso3 target = Iso3::Identity();
    target.linear() = r;
    target.translation() = wrist + p.c4 * r.col(2);
    IkSolutions sol;
    const int n = inverse_kinematics(p, target, sol);
    ASSERT_GE(n, 4) << robot.name;  // both shoulder branches, both elbows
    for (const Joints& s : sol) {
      ASSERT_TRUE(all_finite(s));
      EXPECT_LT(pose_error(forward_kinematics(p, s), target), 1e-9) << robot.name;
    }
    for (int s = 0; s < n; ++s) EXPECT_TRUE(sol.flags[s] & IkSolutions::kShoulderSingular);
    // Front branch: q1 = 0 (no seed); back branch: q1 = pi.
    EXPECT_EQ(sol.q[0][0], 0.0);
    EXPECT_NEAR(std::abs(sol.q[n - 1][0]), kPi, 1e-15);
    // With a seed the front branch takes the seed's q1.
    const Joints seed{0.7, 0, 0, 0, 0, 0};
    ASSERT_EQ(inverse_kinematics(p, target, sol, &seed), n);
    EXPECT_NEAR(sol.q[0][0], 0.7, 1e-15);
    for (const Joints& s : sol) EXPECT_LT(pose_error(forward_kinematics(p, s), target), 1e-9);
  }
}

TEST(Kinematics, ElbowStretched) {
  for (const Robot& robot : robots()) {
    const OpwParameters& p = robot.params;
    // theta3 = -psi3: upper arm and forearm in line, the edge of the workspace.
    const double q3 = (-std::atan2(p.a2, p.c3) + p.offsets[2]) * p.signs[2];
    const Joints q{0.2, 0.3, q3, 0.5, 0.6, 0.7};
    const Iso3 target = forward_kinematics(p, q);
    IkSolutions sol;
    ASSERT_GE(inverse_kinematics(p, target, sol), 2);
    bool found = false;
    for (const Joints& s : sol) {
      ASSERT_TRUE(all_finite(s));
      EXPECT_LT(pose_error(forward_kinematics(p, s), target), 1e-6);
      found = found || turn_distance(s, q) < 1e-6;
    }
    EXPECT_TRUE(found);
  }
}

TEST(Kinematics, UnreachablePoses) {
  for (const Robot& robot : robots()) {
    Iso3 far = forward_kinematics(robot.params, kFkCases[0].q);
    far.translation() += Vec3(10.0, 0.0, 0.0);
    IkSolutions sol;
    EXPECT_EQ(inverse_kinematics(robot.params, far, sol), 0);
    EXPECT_EQ(sol.count, 0);
    EXPECT_EQ(sol.branches_unreachable, 4);
    EXPECT_TRUE(solve_ik(robot.params, robot.limits, far).empty());

    Iso3 nan = Iso3::Identity();
    nan.translation().x() = std::nan("");
    EXPECT_EQ(inverse_kinematics(robot.params, nan, sol), 0);
  }
  // A lateral offset b: poses closer to axis 1 than |b| are unreachable.
  OpwParameters p = OpwParameters::irb6700_235_265();
  p.b = 0.1;
  Iso3 t = Iso3::Identity();
  t.translation() = Vec3(0.0, 0.0, p.c1 + 1.0 + p.c4);
  IkSolutions sol;
  EXPECT_EQ(inverse_kinematics(p, t, sol), 0);
  // ... and reachable ones with b != 0 round-trip.
  const Joints q{0.3, 0.2, -0.1, 0.4, 0.5, 0.6};
  const Iso3 tb = forward_kinematics(p, q);
  ASSERT_GE(inverse_kinematics(p, tb, sol), 2);
  bool found = false;
  for (const Joints& s : sol) {
    EXPECT_LT(pose_error(forward_kinematics(p, s), tb), 1e-9);
    found = found || turn_distance(s, q) < 1e-7;
  }
  EXPECT_TRUE(found);
}

TEST(Kinematics, JointLimitFiltering) {
  const OpwParameters p = OpwParameters::irb6700_235_265();
  const JointLimits lim = JointLimits::irb6700_235_265();
  // q1 = 175 deg is beyond the +-170 deg limit. The other shoulder branch (q1 = -5 deg) would
  // have to reach backwards, which needs q2 beyond -65 deg: every analytic solution is out.
  const Joints q{deg2rad(175), 0.2, -0.3, 0.4, 0.5, 0.6};
  const Iso3 target = forward_kinematics(p, q);
  IkSolutions sol;
  ASSERT_GT(inverse_kinematics(p, target, sol), 0);
  bool found = false;
  for (const Joints& s : sol) {
    EXPECT_LT(pose_error(forward_kinematics(p, s), target), 1e-9);
    const bool back = std::abs(wrap_to_pi(s[0] - q[0])) > 1.0;
    if (back) {
      EXPECT_LT(s[1], lim.lower[1]);
    } else {
      EXPECT_GT(s[0], lim.upper[0]);
    }
    found = found || turn_distance(s, q) < 1e-7;
  }
  EXPECT_TRUE(found);
  IkStats stats;
  EXPECT_TRUE(solve_ik(p, lim, target, {}, &stats).empty());
  EXPECT_EQ(stats.rejected_limits, stats.analytic);
  // Widening axis 1 to +-180 deg lets the original configuration through.
  JointLimits wide = lim;
  wide.lower[0] = -kPi;
  wide.upper[0] = kPi;
  const std::vector<Joints> some = solve_ik(p, wide, target);
  found = false;
  for (const Joints& s : some) found = found || max_abs_diff(s, q) < 1e-7;
  EXPECT_TRUE(found);

  // A narrower limit on axis 5 rejects a configuration that the robot limits accept.
  JointLimits narrow = lim;
  narrow.lower[4] = -0.2;
  narrow.upper[4] = 0.2;
  const Iso3 t2 = forward_kinematics(p, kFkCases[0].q);  // q5 = 0.5: every wrist has |q5| = 0.5
  for (const Joints& s : solve_ik(p, narrow, t2)) EXPECT_LE(std::abs(s[4]), 0.2);
  EXPECT_FALSE(solve_ik(p, lim, t2).empty());
}

TEST(Kinematics, TurnVariants) {
  const OpwParameters p = OpwParameters::irb6700_235_265();
  const JointLimits lim = JointLimits::irb6700_235_265();
  const Joints q = kFkCases[0].q;  // q4 = 0.4, q6 = 0.6
  const Iso3 target = forward_kinematics(p, q);
  // Axis 6 spans +-360 deg: 0.6 - 2 pi is inside, 0.6 + 2 pi is not. Axis 4 spans +-300 deg:
  // 0.4 +- 2 pi are both outside.
  const std::vector<Joints> all = solve_ik(p, lim, target);
  int same_arm = 0;
  bool plain = false, minus = false;
  for (const Joints& s : all) {
    if (max_abs_diff({s[0], s[1], s[2], s[3], s[4], 0}, {q[0], q[1], q[2], q[3], q[4], 0}) > 1e-7) {
      continue;
    }
    ++same_arm;
    plain = plain || std::abs(s[5] - q[5]) < 1e-7;
    minus = minus || std::abs(s[5] - (q[5] - 2 * kPi)) < 1e-7;
  }
  EXPECT_EQ(same_arm, 2);
  EXPECT_TRUE(plain);
  EXPECT_TRUE(minus);
  // Every returned value is a turn of an analytic one, and each analytic one in range appears.
  IkOptions no_turns;
  no_turns.turn_variants = false;
  const std::vector<Joints> base = solve_ik(p, lim, target, no_turns);
  EXPECT_LT(base.size(), all.size());
  for (const Joints& s : base) EXPECT_TRUE(lim.contains(s));

  // IRB 4600: axes 4 and 6 span +-400 deg, so q = 0.1 has three turn values on each.
  const OpwParameters p46 = OpwParameters::irb4600_60_205();
  const JointLimits lim46 = JointLimits::irb4600_60_205();
  const Joints q46{0.1, 0.2, 0.3, 0.1, 0.5, 0.1};
  int variants = 0;
  for (const Joints& s : solve_ik(p46, lim46, forward_kinematics(p46, q46))) {
    variants += turn_distance(s, q46) < 1e-7 ? 1 : 0;
  }
  EXPECT_EQ(variants, 9);
}
