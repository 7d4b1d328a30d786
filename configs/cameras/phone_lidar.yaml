# Phone / tablet LiDAR (ARKit-class scene depth): 256x192, 64 x 50 deg,
# 0.2-5 m, 60 Hz. A sparse time-of-flight grid upsampled to the image and
# smoothed: the raw noise (10 mm + 40 mm per metre) averaged over 5x5 pixels
# gives the preset's ~2 mm + 8 mm per metre, and silhouettes blur into
# ramps of mixed depth. docs/sensors.md.
name: phone_lidar
width: 256
height: 192
hfov_deg: 64
vfov_deg: 50
min_range: 0.2
max_range: 5.0
rate_hz: 60
depth_scale: 1000
imu_to_camera: [1, 0, 0, 0, 1, 0, 0, 0, 1]
noise:
  sigma0: 0.01
  sigma1: 0.04
  wave_amplitude: 0
  grazing_cos: 0.05
  far_dropout: 0.02
  flying_threshold: 0.03
  flying_flagged: 0.0
  reflective_saturation: 0.1
  smoothing_px: 2
depth_noise: {preset: phone_lidar}
