# Image noise against the steady-state error, for the three controllers of the paper (single rate,
# multirate feedback repetitive, multirate feedforward repetitive with switching), 5 seeds each: where
# does the multirate advantage end?
#   mrvs_sweep run config/sweeps/noise.yaml --out out/sweeps/noise
base: ../default.yaml
set:
  duration_sec: 4.0
grid:
  camera.noise_stddev: [0, 1, 2, 4, 8, 16]
  controller.type: [single_rate, multirate_feedback_repetitive, multirate_feedforward_repetitive]
repeats:
  seeds: [1, 2, 3, 4, 5]
