width: 160
height: 120
fx: 80.00000000000001
fy: 88.9536581107644
cx: 79.5
cy: 59.5
depth_scale: 5000
min_range: 0.05
max_range: 1
rate_hz: 60
imu_to_camera: [0, -1, 0, 0, 0, -1, 1, 0, 0]
depth_noise: {sigma0: 0.0035, sigma1: 0.005, sigma2: 0}
