# Velodyne HDL-64E as mounted in KITTI (900 x 64, +3 .. -25 deg)
sensor:
  name: kitti_hdl64
  width: 900
  height: 64
  fov_up_deg: 3.0
  fov_down_deg: -25.0
  min_range_m: 2.0
  max_range_m: 75.0
