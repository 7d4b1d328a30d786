# Azure Kinect-class ToF, wide field of view 2x2 binned: 512x512, 120 x 120
# deg, 0.25-2.88 m, 30 Hz. Noise ~0.5 mm + 1.5 mm per metre, flying pixels
# mostly flagged, multipath at concave corners (light bounced off the
# other surface arrives late: up to 4 mm farther). docs/sensors.md.
name: azure_kinect_wfov
width: 512
height: 512
hfov_deg: 120
vfov_deg: 120
min_range: 0.25
max_range: 2.88
rate_hz: 30
depth_scale: 1000
imu_to_camera: [1, 0, 0, 0, 1, 0, 0, 0, 1]
noise:
  sigma0: 0.0005
  sigma1: 0.0015
  wave_amplitude: 0.0005
  wave_period_px: 64
  grazing_cos: 0.1
  far_dropout: 0.05
  flying_threshold: 0.03
  flying_flagged: 0.6
  reflective_saturation: 0.3
  multipath: 0.004
  multipath_px: 4
depth_noise: {preset: azure_kinect}
