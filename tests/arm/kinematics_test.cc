// Kinematics against independent computations: central finite differences for J and J', the forward map
// for the inverse, and the scenario's documented initial camera position.
#include "mrvs/arm/kinematics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "mrvs/common/error.h"
#include "mrvs/common/format.h"

namespace mrvs::arm {
namespace {

// A fixed spread of poses over both elbow branches, away from the singular q2 = 0, pi.
const double kPoses[][2] = {{0.3, 1.6}, {-1.2, 0.4}, {2.5, -2.0}, {0.0, 2.9}, {-3.0, -0.7}, {1.1, 1.0}};

TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  const ArmParams p;
  // Central differences with step 1e-6: truncation ~ d^2 |p'''| / 6 ~ 1e-13 m, round-off ~ 1e-16 / 1e-6
  // = 1e-10 m/rad; 1e-8 leaves margin.
  const double d = 1e-6;
  for (const auto& pose : kPoses) {
    const Eigen::Vector2d q(pose[0], pose[1]);
    const Eigen::Matrix2d J = Jacobian(p, q);
    for (int j = 0; j < 2; ++j) {
      Eigen::Vector2d dq = Eigen::Vector2d::Zero();
      dq(j) = d;
      const Eigen::Vector2d col = (ForwardKinematics(p, q + dq) - ForwardKinematics(p, q - dq)) / (2 * d);
      EXPECT_NEAR((J.col(j) - col).norm(), 0.0, 1e-8) << "q = " << q.transpose() << ", column " << j;
    }
    // det J = l1 l2 sin q2 (the manipulability measure the loader and the simulator use).
    EXPECT_NEAR(J.determinant(), 0.4 * 0.3 * std::sin(q(1)), 1e-15);
    EXPECT_NEAR(Manipulability(q), std::fabs(J.determinant()) / (0.4 * 0.3), 1e-14);
  }
}

TEST(Kinematics, JacobianDotMatchesFiniteDifferenceAlongTheMotion) {
  const ArmParams p;
  const double d = 1e-6;  // same error budget as above, times |q'| ~ 3
  for (const auto& pose : kPoses) {
    const Eigen::Vector2d q(pose[0], pose[1]);
    const Eigen::Vector2d qd(1.3, -2.1);
    const Eigen::Matrix2d fd = (Jacobian(p, q + d * qd) - Jacobian(p, q - d * qd)) / (2 * d);
    EXPECT_NEAR((JacobianDot(p, q, qd) - fd).norm(), 0.0, 3e-8);
  }
}

TEST(Kinematics, InverseUndoesForwardOnTheInitialElbowBranch) {
  ArmParams p;
  for (double elbow : {1.0, -1.0}) {
    p.initial_joint_rad = {0.3, elbow * 1.6};
    for (const auto& pose : kPoses) {
      if ((pose[1] > 0) != (elbow > 0)) continue;
      const Eigen::Vector2d q(pose[0], pose[1]);
      const Eigen::Vector2d q_ik = InverseKinematics(p, ForwardKinematics(p, q));
      // acos near |cos q2| ~ 1 loses digits as sqrt(eps); the poses stay 0.24 rad from the singular
      // ones, where the loss is ~1e-15 / sin(0.24): 1e-12 is safe.
      EXPECT_NEAR(q_ik(1), q(1), 1e-12);
      EXPECT_NEAR(std::remainder(q_ik(0) - q(0), 2 * M_PI), 0.0, 1e-12);
    }
  }
}

TEST(Kinematics, ForwardAtPosesKnownByHand) {
  const ArmParams p;  // l1 = 0.4, l2 = 0.3
  // Straight along X; elbow at a right angle pointing up then back; folded. Exact up to cos(pi/2) ~ 6e-17.
  EXPECT_NEAR((ForwardKinematics(p, Eigen::Vector2d(0, 0)) - Eigen::Vector2d(0.7, 0)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((ForwardKinematics(p, Eigen::Vector2d(M_PI / 2, -M_PI / 2)) - Eigen::Vector2d(0.3, 0.4)).norm(), 0.0,
              1e-15);
  EXPECT_NEAR((ForwardKinematics(p, Eigen::Vector2d(0, M_PI)) - Eigen::Vector2d(0.1, 0)).norm(), 0.0, 1e-15);
}

std::string IkError(const Eigen::Vector2d& p_WC) {
  try {
    InverseKinematics(ArmParams{}, p_WC);
  } catch (const UserError& e) {
    return e.what();
  }
  return "";
}

TEST(Kinematics, InverseRejectsPointsOutOfReach) {
  const std::string lo = FormatDouble(0.4 - 0.3);  // |l1 - l2| as the double it is
  EXPECT_EQ(IkError({0.8, 0.0}), "p_WC = (0.8, 0) m is out of the arm's reach: |p_WC| = 0.8 m, reach is [" + lo +
                                     ", 0.7] m (link_lengths_m)");
  EXPECT_EQ(IkError({0.0, 0.05}), "p_WC = (0, 0.05) m is out of the arm's reach: |p_WC| = 0.05 m, reach is [" + lo +
                                      ", 0.7] m (link_lengths_m)");
  // The boundary itself is reachable (straight arm).
  EXPECT_EQ(IkError({0.7, 0.0}), "");
}

}  // namespace
}  // namespace mrvs::arm
