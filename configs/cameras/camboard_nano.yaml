# CamBoard-Nano-like ToF camera (the paper's sensor): 160x120, ~90 x 68 deg,
# 5-100 cm, 60 Hz, with an MPU-6050-like accelerometer/gyro on its back.
name: camboard_nano
width: 160
height: 120
hfov_deg: 90
vfov_deg: 68
min_range: 0.05
max_range: 1.0
rate_hz: 60
depth_scale: 5000
# IMU mounted on the back: IMU x = optical axis, y = camera left, z = camera up.
imu_to_camera: [0, -1, 0,
                0, 0, -1,
                1, 0, 0]
noise:                     # after the paper's Figs. 8 and 9
  std_at_30cm: 0.005       # Gaussian std, m
  std_at_90cm: 0.008
  wave_amplitude: 0.0015   # wave-like correlated error, m
  wave_period_px: 40
  wave_drift: 0.2          # rad per frame
  grazing_cos: 0.15
  far_dropout: 0.15
  flying_threshold: 0.03
  flying_flagged: 0.7
  reflective_saturation: 0.25
imu:
  accel_noise_std: 0.02    # m/s^2
  accel_bias_std: 0.05
  gyro_noise_std: 0.002    # rad/s
  gyro_bias_std: 0.001
