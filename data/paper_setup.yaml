# The simulation setup of the paper (Sec. 4), as the config/paper_*.yaml scenarios reproduce it.
output_period_sec: 0.04        # Ty, camera
input_period_sec: 0.01         # Tu, position command: N = 4
plant_order: 2                 # eq (26): M = N / n = 2 rejection points per frame
workspace_kp: 900.0            # Fig. 6, Kp = diag(900, 900)
workspace_kd: 60.0             # Fig. 6, Kd = diag(60, 60)
base_period_sec: 1.0           # T0 of the target motion
harmonics: [1, 3, 5]           # the modelled orders (plus the constant)
switch_time_sec: 0.5           # t0 of the feedforward switch (Fig. 9a)
error_ratio_settle_time_sec: 2.0   # t_s of eq (28), Fig. 10
