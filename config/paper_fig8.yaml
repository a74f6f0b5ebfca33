# Paper Fig. 8: sensitivity S and complementary sensitivity T at the sampling instants of the feedback
# repetitive, the feedforward repetitive (its loop is C2's) and the single-rate repetitive designs, for the
# paper's visual servo (Ty = 40 ms, Tu = 10 ms, harmonics 1, 3, 5 of T0 = 1 s and the constant).
# Run: mrvs_analyze frequency-response --config config/paper_fig8.yaml. Every key is described in
# docs/SCENARIO.md.
name: paper_fig8
seed: 1
duration_sec: 10.0

plant:            # eq (26), per workspace axis
  kp: 900.0
  kd: 60.0
  model: continuous

timing:
  output_period_sec: 0.04       # Ty, camera frame
  input_period_sec: 0.01        # Tu, position command (N = 4, M = N / 2 = 2)
  arm_period_sec: 0.001         # arm servo
  measurement_delay_sec: 0.0    # Td

controller:
  type: multirate_feedforward_repetitive
  harmonics: [1, 3, 5]
  include_constant: true
  base_period_sec: 1.0          # T0
  switch_time_sec: 0.5          # t0
  regulator_poles_rad_per_sec: [-15.0]
  observer_poles_rad_per_sec: [-20.0]
  estimator_poles_rad_per_sec: [-80.0]   # Gopinath estimator option only; the default Kalman estimator has none (docs/CONTROL.md)

arm:
  link_lengths_m: [0.4, 0.3]
  masses_kg: [5.0, 3.0]
  com_m: [0.2, 0.15]
  inertias_kgm2: [0.0667, 0.0225]
  initial_joint_rad: [0.3, 1.6]
  dob_cutoff_rad_per_sec: 300.0
  workspace_kp: [900.0, 900.0]
  workspace_kd: [60.0, 60.0]

camera:
  width_px: 640
  height_px: 480
  focal_px: 800.0
  principal_point_px: [320.0, 240.0]
  depth_m: 1.0
  noise_stddev: 0.0

feature:
  backend: opencv

target:
  type: circle
  center_m: [0.185148, 0.402098]  # the camera starts on the target: p_WC(0) = FK(initial_joint_rad) = center + (radius, 0)
  radius_m: 0.1
  period_sec: 1.0
  disc_radius_m: 0.02

output:
  video: true

analysis:
  frequency_points: 400         # log-spaced up to the Nyquist frequency 1 / (2 Ty) = 12.5 Hz
  min_frequency_hz: 0.05
