# Velodyne HDL-64E as mounted in KITTI (900 x 64, +3.205 .. -24.795 deg: the paper's +3 .. -25 raised
# with the beams by the KITTI elevation correction's 0.205 deg, decision 118)
sensor:
  name: kitti_hdl64
  width: 900
  height: 64
  fov_up_deg: 3.205
  fov_down_deg: -24.795
  min_range_m: 2.0
  max_range_m: 75.0
