# The measurement delay Td from 0 to Ty (40 ms). The controllers decide the slots that start before a
# measurement arrives from a prediction (docs/CONTROL.md, section 5), so for a target inside the
# disturbance model the steady state with delay equals the one without: the steady-state error of the
# compensated controllers should stay flat across Td.
#   mrvs_sweep run config/sweeps/delay.yaml --out out/sweeps/delay
base: ../default.yaml
set:
  duration_sec: 4.0
grid:
  timing.measurement_delay_sec: [0.0, 0.005, 0.01, 0.015, 0.02, 0.025, 0.03, 0.035, 0.04]
  controller.type: [single_rate, multirate_feedback_repetitive, multirate_feedforward_repetitive]
