# Kinect v1 / Xtion-class structured light: 640x480, 57.8 x 45 deg, 0.4 m
# (near mode) to 4 m, 30 Hz. Depth from the disparity of a projected dot
# pattern: noise 1.425e-3 z^2 (Khoshelham and Elberink 2012), disparity in
# 1/8-pixel steps (depth steps of ~2.5 mm at 1 m), no depth where the
# projector (7.5 cm to the side) is hidden, shiny surfaces without depth,
# silhouettes fattened by the correlation window. docs/sensors.md.
name: kinect_v1
width: 640
height: 480
hfov_deg: 57.8
vfov_deg: 45
min_range: 0.4
max_range: 4.0
rate_hz: 30
depth_scale: 5000
imu_to_camera: [1, 0, 0, 0, 1, 0, 0, 0, 1]
noise:
  sigma0: 0.0005
  sigma2: 0.001425
  wave_amplitude: 0
  grazing_cos: 0.1
  far_dropout: 0.05
  flying_threshold: 0.03
  flying_flagged: 0.9
  reflective_saturation: 0.6
  baseline: 0.075
  shadow: true
  disparity_step_px: 0.125
  edge_bleed_px: 2
depth_noise: {preset: kinect_v1}
