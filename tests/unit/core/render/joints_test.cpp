// Joints seen through Embree: rays from far away at points well inside a bent tube near its
// joint (tests/stability/joint_rays.h) must hit a front face before reaching their point in the
// joined modes; the paper's gaps let them through.
#include <gtest/gtest.h>

#include <numbers>

#include "tests/stability/joint_rays.h"
#include "tests/unit/support/test_seed.h"

namespace de {
namespace {

constexpr double kDegree = std::numbers::pi / 180;

TEST(Joints, MiterAndRoundAreWatertightAtEveryBend) {
  std::uint64_t seed = test_seed();
  for (const JointMode mode : {JointMode::miter, JointMode::round}) {
    TubeletSettings s;
    s.joints = mode;
    for (const double bend : {0.0, 20.0, 45.0, 70.0, 90.0, 120.0, 150.0}) {
      for (const double ecc : {1.0, 4.0, 20.0}) {
        const stability::JointCounts c = stability::measure_joint({bend * kDegree, ecc}, s, 6, 400, seed++);
        EXPECT_EQ(c.see_through, 0u) << joint_mode_name(mode) << " bend " << bend << "° ecc " << ecc;
        EXPECT_EQ(c.back_face, 0u) << joint_mode_name(mode) << " bend " << bend << "° ecc " << ecc;
      }
    }
  }
}

// Each of the two tubelets of a joint holds the joint's plane in its own float frame: rays
// lying in it, or nearly, once fell between the two roundings (10–40% of them at a mitre).
TEST(Joints, RaysInAndNearTheJointPlaneDoNotSeeThrough) {
  std::uint64_t seed = test_seed();
  for (const JointMode mode : {JointMode::miter, JointMode::round}) {
    TubeletSettings s;
    s.joints = mode;
    for (const stability::JointAim aim :
         {stability::JointAim::in_plane, stability::JointAim::near_plane, stability::JointAim::binormal}) {
      for (const double bend : {0.0, 10.0, 40.0, 85.0, 120.0}) {
        for (const double ecc : {1.0, 4.0}) {
          const stability::JointCounts c = stability::measure_joint({bend * kDegree, ecc}, s, 4, 300, seed++, aim);
          EXPECT_EQ(c.see_through, 0u) << joint_mode_name(mode) << " " << stability::joint_aim_name(aim) << " bend " << bend
                                       << "° ecc " << ecc;
          EXPECT_EQ(c.back_face, 0u) << joint_mode_name(mode) << " " << stability::joint_aim_name(aim) << " bend " << bend
                                     << "° ecc " << ecc;
        }
      }
    }
  }
}

TEST(Joints, GapJointsLetRaysThroughNearEveryJoint) {
  TubeletSettings s;
  s.joints = JointMode::gap;
  const stability::JointCounts c = stability::measure_joint({30 * kDegree, 1}, s, 6, 400, test_seed());
  // Points within a radius of the joint on a segment shortened by a tenth at both ends: a good
  // part of them lie in the gap.
  EXPECT_GT(c.see_through, c.rays / 20);
}

TEST(Joints, BendsPastTheMiterLimitAreJoinedRound) {
  TubeletSettings s;
  const stability::JointCounts sharp = stability::measure_joint({120 * kDegree, 4}, s, 4, 10, test_seed());
  const stability::JointCounts mild = stability::measure_joint({30 * kDegree, 4}, s, 4, 10, test_seed());
  EXPECT_EQ(sharp.round_joints, 4u);
  EXPECT_EQ(mild.round_joints, 0u);
}

}  // namespace
}  // namespace de
