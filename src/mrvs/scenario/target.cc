#include "mrvs/scenario/target.h"

#include <cmath>

namespace mrvs::scenario {

Eigen::Vector2d TargetTrajectory::Position(double t) const {
  const double w = 2.0 * M_PI / p_.period_sec;
  Eigen::Vector2d p(p_.center_m[0], p_.center_m[1]);
  switch (p_.type) {
    case TargetType::kCircle:
      p += p_.radius_m * Eigen::Vector2d(std::cos(w * t + p_.phase_rad), std::sin(w * t + p_.phase_rad));
      break;
    case TargetType::kSine:
      for (int a = 0; a < 2; ++a) p[a] += p_.amplitude_m[a] * std::sin(p_.order * w * t + p_.sine_phase_rad[a]);
      break;
    case TargetType::kHarmonics:
      for (const auto& h : p_.terms)
        for (int a = 0; a < 2; ++a) p[a] += h.amplitude_m[a] * std::sin(h.k * w * t + h.phase_rad[a]);
      break;
  }
  return p;
}

Eigen::Vector2d TargetTrajectory::Velocity(double t) const {
  const double w = 2.0 * M_PI / p_.period_sec;
  Eigen::Vector2d v = Eigen::Vector2d::Zero();
  switch (p_.type) {
    case TargetType::kCircle:
      v = p_.radius_m * w * Eigen::Vector2d(-std::sin(w * t + p_.phase_rad), std::cos(w * t + p_.phase_rad));
      break;
    case TargetType::kSine:
      for (int a = 0; a < 2; ++a)
        v[a] = p_.amplitude_m[a] * p_.order * w * std::cos(p_.order * w * t + p_.sine_phase_rad[a]);
      break;
    case TargetType::kHarmonics:
      for (const auto& h : p_.terms)
        for (int a = 0; a < 2; ++a) v[a] += h.amplitude_m[a] * h.k * w * std::cos(h.k * w * t + h.phase_rad[a]);
      break;
  }
  return v;
}

}  // namespace mrvs::scenario
