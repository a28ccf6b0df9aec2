# An HDL-64E read through MRPT 2.5.8's decoder (suma driver --velodyne-pcap FILE --velodyne-model
# HDL64 --velodyne-calibration FILE.db.xml): it keeps returns 0-15 of each 32-laser block
# (SCANS_PER_FIRING = 16), lasers 0-15 and 32-47 of 64. For suma sim --pcap's HDL-64E (decision 108)
# those are every other beam over the whole fan (+1.9 .. -24.5 deg): 32 rows over the kitti_hdl64
# field of view. Use: suma odometry --config docs/sensor-hdl64-mrpt.yaml
sensor:
  preset: kitti_hdl64
  height: 32
