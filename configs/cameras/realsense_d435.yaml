# RealSense D435-class active stereo at 424x240: 87 x 58 deg, 0.16-3 m,
# 30 Hz, baseline 50 mm. Depth noise from 0.08 px of subpixel disparity noise
# (sigma = z^2 0.08 / (fx B): 1.8 mm at 0.5 m, 7 mm at 1 m), 1/32-px
# disparity steps, no depth where the right imager is hidden, the foreground
# fattened by the matching window, streaks of mixed depth at silhouettes,
# shiny surfaces without depth. docs/sensors.md.
name: realsense_d435
width: 424
height: 240
hfov_deg: 87
vfov_deg: 58
min_range: 0.16
max_range: 3.0
rate_hz: 30
depth_scale: 1000
imu_to_camera: [1, 0, 0, 0, 1, 0, 0, 0, 1]
noise:
  sigma0: 0.0005
  sigma2: 0.0072
  wave_amplitude: 0
  grazing_cos: 0.1
  far_dropout: 0.05
  flying_threshold: 0.02
  flying_flagged: 0.2
  reflective_saturation: 0.5
  baseline: 0.05
  shadow: true
  disparity_step_px: 0.03125
  edge_bleed_px: 2
  streak_rate: 0.05
  streak_length_px: 10
depth_noise: {baseline: 0.05, disparity_std_px: 0.08}
