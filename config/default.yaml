# The demo: the multirate feedforward repetitive controller (paper Sec. 3.2) tracking a target that moves
# on a circle of radius 0.1 m once per second, seen by a 25 Hz camera, with the arm's position command
# changing every 10 ms. Every key is described in docs/SCENARIO.md.
name: default
seed: 1
duration_sec: 10.0

plant:            # eq (26), per workspace axis
  kp: 900.0
  kd: 60.0
  model: sampled_inner_loop     # the exact model of the arm's 1 ms digital loop (docs/ARM.md); eq (26) is its continuous limit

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
  width_px: 640                 # 1.25 mm per pixel at depth_m; the paper_fig9_* scenarios use 960 x 720 and
  height_px: 480                # f = 1600 px, because the feedforward latch keeps the image's measurement noise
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
