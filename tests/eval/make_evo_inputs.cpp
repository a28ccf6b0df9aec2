// make_evo_inputs POSES OUT_DIR: from a KITTI ground-truth pose file, writes (with suma's TUM writer)
// OUT_DIR/gt.tum and two drifting estimates for the evo cross-check (evo_crosscheck.py):
//   est.tum         relative motions with a yaw bias, a 0.5 % scale error and noise, the whole
//                   estimate in another world frame, 3 ms late, every 7th pose missing;
//   est_scaled.tum  the same, with all positions scaled by 0.8 (for Sim(3) alignment);
//   est_kitti.txt   the drifting estimate, every pose, as a KITTI file (for the devkit-style check);
//   gt_kitti.txt    the ground truth as suma reads it (re-orthonormalised), as a KITTI file.
#include <cstdio>
#include <random>
#include <string>

#include "suma/core/errors.hpp"
#include "suma/io/trajectory_io.hpp"

namespace {

suma::Trajectory drifting(const suma::Trajectory& gt) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  suma::Trajectory est = gt;
  Eigen::Isometry3d frame = Eigen::Isometry3d::Identity();
  frame.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(0.1, 0.2, 1.0).normalized()).toRotationMatrix();
  frame.translation() = Eigen::Vector3d(25.0, -10.0, 2.0);
  Eigen::Isometry3d pose = frame * gt.front().T_world_sensor;
  est.front().T_world_sensor = pose;
  for (std::size_t i = 1; i < gt.size(); ++i) {
    Eigen::Isometry3d step = gt[i - 1].T_world_sensor.inverse() * gt[i].T_world_sensor;
    step.translation() *= 1.005;
    step.translation() += 0.01 * Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    step.linear() =
        (Eigen::AngleAxisd(2e-5 + 1e-4 * noise(rng), Eigen::Vector3d::UnitY()) * step.linear()).eval();
    pose = pose * step;
    est[i].T_world_sensor = pose;
  }
  return est;
}

suma::Trajectory thinnedAndLate(const suma::Trajectory& t) {
  suma::Trajectory out;
  for (std::size_t i = 0; i < t.size(); ++i) {
    if (i % 7 == 6) continue;
    suma::StampedPose p = t[i];
    p.timestamp_s += 0.003;
    out.push_back(p);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: make_evo_inputs KITTI_POSES OUT_DIR\n");
    return 2;
  }
  try {
    const std::string dir = argv[2];
    suma::Trajectory gt = suma::io::readKittiPoses(argv[1]);
    for (std::size_t i = 0; i < gt.size(); ++i) gt[i].timestamp_s = 0.1 * static_cast<double>(i);
    const suma::Trajectory full = drifting(gt);
    const suma::Trajectory est = thinnedAndLate(full);
    suma::Trajectory scaled = est;
    for (auto& p : scaled) p.T_world_sensor.translation() *= 0.8;
    suma::io::writeTumTrajectory(dir + "/gt.tum", gt);
    suma::io::writeTumTrajectory(dir + "/est.tum", est);
    suma::io::writeTumTrajectory(dir + "/est_scaled.tum", scaled);
    suma::io::writeKittiPoses(dir + "/est_kitti.txt", full);
    suma::io::writeKittiPoses(dir + "/gt_kitti.txt", gt);
    std::printf("wrote %s/{gt,est,est_scaled}.tum, {est,gt}_kitti.txt (%zu and %zu poses)\n", dir.c_str(),
                gt.size(), est.size());
  } catch (const suma::Error& e) {
    std::fprintf(stderr, "make_evo_inputs: %s\n", e.what());
    return 1;
  }
  return 0;
}
