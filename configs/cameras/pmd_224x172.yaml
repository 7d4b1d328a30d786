# A pmd-flexx-like ToF camera: 224x172, 62 x 45 deg, 10 cm - 4 m, 45 Hz.
name: pmd_224x172
width: 224
height: 172
hfov_deg: 62
vfov_deg: 45
min_range: 0.1
max_range: 4.0
rate_hz: 45
depth_scale: 5000
imu_to_camera: [1, 0, 0, 0, 1, 0, 0, 0, 1]
noise:
  std_at_30cm: 0.004
  std_at_90cm: 0.007
  wave_amplitude: 0.001
  wave_period_px: 56
imu:
  accel_noise_std: 0.02
  accel_bias_std: 0.05
