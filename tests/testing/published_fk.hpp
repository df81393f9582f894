// Published oracle values shared by the robot tests: forward kinematics computed independently
// from the URDF joint chains (../shared/robots/README.md, "Independent forward-kinematics
// values", base_link -> tool0), copied here as constants.
#pragma once

#include "sightline/robot/kinematics.hpp"

namespace sightline::test_data {

struct PublishedFk {
  Joints q;
  Vec3 p6700, p4600;
  Quat quat;  // same for both robots (same axis layout); Eigen's constructor takes (w, x, y, z)
};

inline const PublishedFk kPublishedFk[] = {
    {{0.1, 0.2, 0.3, 0.4, 0.5, 0.6},
     {1.778131156810, 0.215935104424, 1.339319670178},
     {1.346282960185, 0.160409515413, 0.961273447989},
     Quat(0.211028318172, 0.368777489968, 0.876431648514, 0.226578413148)},
    {{-0.5, 0.4, -0.9, 1.2, -0.7, 2.0},
     {1.535858489363, -0.975881966608, 2.682150511775},
     {1.154265604707, -0.722944262421, 2.014938983461},
     Quat(0.349916762660, 0.282215224346, -0.366854041327, 0.814451311448)},
    {{1.0, -0.3, 0.2, -2.5, 1.1, -1.5},
     {0.747428849262, 0.966620220323, 2.332501200545},
     {0.545819507800, 0.716797428590, 1.726788444192},
     Quat(0.144743179295, 0.342292407803, 0.070603220133, 0.925689205357)},
};

}  // namespace sightline::test_data
