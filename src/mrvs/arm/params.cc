#include "mrvs/arm/params.h"

namespace mrvs::arm {

bool ArmParams::IsValid(ParamError* error) const {
  if (!CheckPositive(error, "link_lengths_m", link_lengths_m) || !CheckPositive(error, "masses_kg", masses_kg) ||
      !CheckNonNegative(error, "com_m", com_m))
    return false;
  if (com_m[0] > link_lengths_m[0] || com_m[1] > link_lengths_m[1])
    return Broken(error, "com_m", FormatPair(com_m), "must lie on the links (0 <= com_m <= link_lengths_m)");
  return CheckNonNegative(error, "inertias_kgm2", inertias_kgm2) &&
         CheckNonNegative(error, "rotor_inertias_kgm2", rotor_inertias_kgm2) &&
         CheckNonNegative(error, "payload_kg", payload_kg) &&
         CheckNonNegative(error, "viscous_friction_nms", viscous_friction_nms) &&
         CheckNonNegative(error, "coulomb_friction_nm", coulomb_friction_nm) &&
         CheckPositive(error, "coulomb_smoothing_rad_per_sec", coulomb_smoothing_rad_per_sec) &&
         CheckRange(error, "nominal_inertia_scale", nominal_inertia_scale, 0.1, 10.0) &&
         CheckPositive(error, "dob_cutoff_rad_per_sec", dob_cutoff_rad_per_sec) &&
         CheckPositive(error, "workspace_kp", workspace_kp) && CheckPositive(error, "workspace_kd", workspace_kd) &&
         CheckPositive(error, "torque_limit_nm", torque_limit_nm) &&
         CheckRange(error, "min_manipulability", min_manipulability, 0.0, 1.0) &&
         CheckRange(error, "integrator_substeps", integrator_substeps, 1, kMaxIntegratorSubsteps);
}

}  // namespace mrvs::arm
