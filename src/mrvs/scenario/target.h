#pragma once
// The target's trajectory p_WO(t) and its velocity, from TargetParams (see scenario.h for the formulas).
#include <Eigen/Core>

#include "mrvs/scenario/scenario.h"

namespace mrvs::scenario {

class TargetTrajectory {
 public:
  explicit TargetTrajectory(const TargetParams& params) : p_(params) {}
  Eigen::Vector2d Position(double t_sec) const;  // p_WO(t) [m]
  Eigen::Vector2d Velocity(double t_sec) const;  // d/dt p_WO [m/s]
  const TargetParams& params() const { return p_; }

 private:
  TargetParams p_;
};

}  // namespace mrvs::scenario
