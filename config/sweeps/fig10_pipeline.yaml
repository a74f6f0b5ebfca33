# The paper's Fig. 10 through the whole pipeline: rendered images, feature extraction, LCM, the two-link
# arm. The target moves as a sine at k w0 (k = 1 .. 12, T0 = 1 s) along X, starting under the camera;
# the multirate feedback repetitive and the single-rate controller are each designed for that harmonic k
# (as mrvs_analyze error-ratio does on the exact linear model). E_R(k) of eq (28) is computed from each
# run's error over [t_s, t_s + k T0], t_s = analysis.settle_time_sec = 2 s, and beside it the exact linear
# model's. collect writes fig10_pipeline.csv and fig10_pipeline.svg.
#   mrvs_sweep run config/sweeps/fig10_pipeline.yaml --out out/sweeps/fig10_pipeline
base: ../paper_fig10.yaml
set:
  # 5 mm: the arm follows the fastest order (12 Hz) well inside its torque limits.
  target: {type: sine, center_m: [0.285148, 0.402098], period_sec: 1.0, amplitude_m: [0.005, 0.0], disc_radius_m: 0.02}
grid:
  controller.type: [multirate_feedback_repetitive, single_rate]
zip:
  target.order: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12]
  controller.harmonics: [[1], [2], [3], [4], [5], [6], [7], [8], [9], [10], [11], [12]]
  duration_sec: [3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14]   # t_s + k T0
analysis: [fig10]
