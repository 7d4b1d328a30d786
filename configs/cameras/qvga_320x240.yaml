# 320x240 with the CamBoard Nano's field of view and noise: for scale tests.
name: qvga_320x240
width: 320
height: 240
hfov_deg: 90
vfov_deg: 68
min_range: 0.05
max_range: 1.0
rate_hz: 30
depth_scale: 5000
imu_to_camera: [0, -1, 0, 0, 0, -1, 1, 0, 0]
noise:
  std_at_30cm: 0.005
  std_at_90cm: 0.008
  wave_amplitude: 0.0015
  wave_period_px: 80
