# Velodyne VLP-32C, 0.2 deg azimuth at 10 Hz
sensor:
  name: vlp32c
  width: 1800
  height: 32
  fov_up_deg: 15.5
  fov_down_deg: -25.5
  min_range_m: 0.5
  max_range_m: 75.0
