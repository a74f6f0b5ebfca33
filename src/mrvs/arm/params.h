#pragma once
// Parameters of the two-link planar direct-drive arm (paper Fig. 5), its joint disturbance observer and
// its workspace position controller (Fig. 6). Defaults describe a realistic table-top direct-drive arm.
// The arm moves in the horizontal world plane (gravity along the optical axis does no work). The model
// and the controller are described in docs/ARM.md.
#include <array>

#include "mrvs/common/param_error.h"

namespace mrvs::arm {

struct ArmParams {
  std::array<double, 2> link_lengths_m = {0.4, 0.3};
  std::array<double, 2> masses_kg = {5.0, 3.0};
  std::array<double, 2> com_m = {0.2, 0.15};                 // centre of mass along each link from its joint
  std::array<double, 2> inertias_kgm2 = {0.0667, 0.0225};    // link inertia about its centre of mass
  std::array<double, 2> rotor_inertias_kgm2 = {0.05, 0.02};  // direct-drive motor rotors
  double payload_kg = 0.0;                                   // point mass at the end effector (the camera)
  std::array<double, 2> viscous_friction_nms = {0.0, 0.0};
  std::array<double, 2> coulomb_friction_nm = {0.0, 0.0};
  /// Coulomb friction is F tanh(qd / this): a smooth sign, so the fixed-step integrator stays accurate.
  double coulomb_smoothing_rad_per_sec = 0.01;
  std::array<double, 2> initial_joint_rad = {0.3, 1.6};
  /// The nominal model used by the DOB and the workspace controller is the true inertia times this
  /// factor per joint (1 = exact; 0.8 = the model underestimates by 20 %). The nominal model never
  /// contains the payload or the friction: those are disturbances for the observer.
  double nominal_inertia_scale = 1.0;
  bool dob_enabled = true;
  double dob_cutoff_rad_per_sec = 300.0;
  std::array<double, 2> workspace_kp = {900.0, 900.0};  // Kp of Fig. 6 [1/s^2]
  std::array<double, 2> workspace_kd = {60.0, 60.0};    // Kd of Fig. 6 [1/s]
  std::array<double, 2> torque_limit_nm = {100.0, 50.0};
  /// Smallest |det J| / (l1 l2) allowed at the initial pose and during the run.
  double min_manipulability = 0.05;
  /// Classical Runge-Kutta (RK4) steps per arm period, the torque held over all of them.
  int integrator_substeps = 1;

  /// The most RK4 steps per period: the integrator_substeps asked for, and those friction needs
  /// (arm/simulator.h, CheckArmDesign).
  static constexpr int kMaxIntegratorSubsteps = 1000;

  /// Each field in its range: lengths, masses, gains, torque limits, the smoothing and the DOB cutoff
  /// positive; centres of mass on the links; inertias, payload and friction non-negative;
  /// nominal_inertia_scale in [0.1, 10]; min_manipulability in [0, 1]; integrator_substeps in
  /// [1, kMaxIntegratorSubsteps]. Whether the digital loop they make is sound is CheckArmDesign's question.
  bool IsValid(ParamError* error) const;
};

}  // namespace mrvs::arm
