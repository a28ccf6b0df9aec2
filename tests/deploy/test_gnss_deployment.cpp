// Online GNSS factors across the deployment (decision 104): `suma up` runs graph, odometry and a
// lossless driver over udpm in a private network namespace on a simulated drive with GNSS (150 scans
// at 12 m/s, 1.5 m noise, 5 % multipath: georef.online_factors_and_no_gnss_factors' drive). The
// fixes travel inside the edge stream to `suma graph`, which bends the trajectory as `suma run` does
// in process; the odometry's georef.json says online, and its residual against the fixes and its
// poses are `suma run`'s within what the processes' timing allows: the odometry applies the graph's
// corrections when they arrive, `suma run` at the next scan (measured: poses within 1.8-3.8 mm,
// residual RMS within 0.01 mm). The same with `--graph local` (the odometry's in-process link:
// measured 2.3-3.9 mm; the fixes cross as gnss_t, microsecond times and accuracies from a variance).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>
#include <sched.h>

#include "netns.hpp"
#include "suma/io/trajectory_io.hpp"
#include "test_data.hpp"

namespace {

namespace fs = std::filesystem;

const char* kUrl = "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304";
// The drive's odometry is good, so by default no prior would enter (decision 110): the priors are
// forced in, at the edges' sigma, in every graph compared here, to carry them through the deployment.
const char* kSigma = " --gnss-odometry-sigma 0.02";
const char* kSigmaYaml = " --gnss-odometry-sigma, \"0.02\"";

int run(const std::string& cmd, const fs::path& log) {
  return std::system((cmd + " > " + log.string() + " 2>&1").c_str());
}

/// A number after `"key": ` in a JSON text (the first occurrence), NaN when missing.
double jsonNumber(const std::string& json, const std::string& key) {
  const std::string k = "\"" + key + "\": ";
  const auto at = json.find(k);
  return at == std::string::npos ? NAN : std::atof(json.c_str() + at + k.size());
}

/// A private network namespace, the simulated drive and `suma run` on it (online GNSS factors, its
/// default); false (with the reason in `why`) where the namespace is refused.
bool prepare(const fs::path& work, std::string& why) {
  if (::unshare(CLONE_NEWNET) != 0 ||
      std::system("ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo") !=
          0) {
    why = "a private network namespace with loopback multicast is not available here";
    return false;
  }
  fs::remove_all(work);
  fs::create_directories(work);
  const std::string bin = SUMA_BIN;
  EXPECT_EQ(run(bin + " sim --out " + (work / "sim").string() +
                    " --scans 150 --speed 12 --gnss-noise 1.5 --gnss-bias 0 --gnss-outliers 0.05",
                work / "sim.log"),
            0);
  EXPECT_EQ(run(bin + " run " + (work / "sim" / "sequences" / "00").string() + " --out " +
                    (work / "run").string() + kSigma,
                work / "run.log"),
            0)
      << suma::test::readWholeFile(work / "run.log");
  return true;
}

double maxPoseDistance(const fs::path& a_file, const fs::path& b_file) {
  const auto a = suma::io::readKittiPoses(a_file.string());
  const auto b = suma::io::readKittiPoses(b_file.string());
  EXPECT_EQ(a.size(), b.size());
  double worst = 0.0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    worst = std::max(worst, (a[i].T_world_sensor.translation() - b[i].T_world_sensor.translation()).norm());
  return worst;
}

}  // namespace

TEST(GnssDeployment, GraphProcessBendsTheDriveAsSumaRunOnline) {
  const fs::path work = fs::temp_directory_path() / ("suma_gnss_deployment_" + std::to_string(::getpid()));
  std::string why;
  if (!prepare(work, why)) {
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why;
  }
  ASSERT_FALSE(::testing::Test::HasFailure());
  const std::string bin = SUMA_BIN;
  const std::string seq = (work / "sim" / "sequences" / "00").string();
  {
    std::ofstream y(work / "deploy.yaml");
    y << "lcm: \"" << kUrl << "\"\nrestart: {max_restarts: 3, backoff_initial_s: 0.5, backoff_max_s: 2}\n"
      << "processes:\n"
      << "  - {name: graph, args: [graph, --journal, " << (work / "g.jnl").string() << "," << kSigmaYaml
      << "], daemon: true}\n"
      << "  - {name: odometry, args: [odometry, --out, " << (work / "o").string()
      << ", --lossless, --graph-timeout, 60], restart: false}\n"
      << "  - {name: driver, args: [driver, " << seq << ", --lossless], restart: false}\n";
  }
  ASSERT_EQ(run(bin + " up " + (work / "deploy.yaml").string(), work / "up.log"), 0)
      << suma::test::readWholeFile(work / "up.log");
  const std::string up = suma::test::readWholeFile(work / "up.log");

  const std::string geo_run = suma::test::readWholeFile(work / "run" / "georef.json");
  const std::string geo_dep = suma::test::readWholeFile(work / "o" / "georef.json");
  ASSERT_FALSE(geo_dep.empty()) << up;
  EXPECT_NE(geo_run.find("\"online\": true"), std::string::npos) << geo_run;
  EXPECT_NE(geo_dep.find("\"online\": true"), std::string::npos) << geo_dep;
  EXPECT_NE(geo_dep.find("online GNSS factors in the graph process: 146 fixes forwarded"), std::string::npos)
      << geo_dep;
  // The graph process used them: its stop line (suma graph) names priors and updates.
  EXPECT_NE(up.find("online GNSS factors: "), std::string::npos) << up;
  EXPECT_EQ(up.find("unanswered by the graph process"), std::string::npos) << up;
  const double rms_run = jsonNumber(geo_run, "residual_horizontal_rms_m"),
               rms_dep = jsonNumber(geo_dep, "residual_horizontal_rms_m");
  std::printf("online GNSS factors: horizontal residual RMS suma run %.5f m, deployment %.5f m\n", rms_run,
              rms_dep);
  EXPECT_NEAR(rms_dep, rms_run, 0.02);
  const double worst = maxPoseDistance(work / "run" / "poses_kitti.txt", work / "o" / "poses_kitti.txt");
  std::printf("poses: deployment vs suma run at most %.4f m apart\n", worst);
  EXPECT_LT(worst, 0.05);
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}

TEST(GnssDeployment, LocalGraphTakesTheFixesAsSumaRunOnline) {
  const fs::path work = fs::temp_directory_path() / ("suma_gnss_local_" + std::to_string(::getpid()));
  std::string why;
  if (!prepare(work, why)) {
    if (suma::test::inCi()) FAIL() << why << "; CI=true, so this is a failure";
    GTEST_SKIP() << why;
  }
  ASSERT_FALSE(::testing::Test::HasFailure());
  const std::string bin = SUMA_BIN;
  const std::string seq = (work / "sim" / "sequences" / "00").string();
  // --graph local: the same fixes to the odometry's in-process link (no graph process).
  {
    std::ofstream y(work / "local.yaml");
    y << "lcm: \"" << kUrl << "\"\nprocesses:\n"
      << "  - {name: odometry, args: [odometry, --out, " << (work / "l").string()
      << ", --lossless, --graph, local," << kSigmaYaml << "], restart: false}\n"
      << "  - {name: driver, args: [driver, " << seq << ", --lossless], restart: false}\n";
  }
  ASSERT_EQ(run(bin + " up " + (work / "local.yaml").string(), work / "up.log"), 0)
      << suma::test::readWholeFile(work / "up.log");
  const std::string geo_run = suma::test::readWholeFile(work / "run" / "georef.json");
  const std::string geo_local = suma::test::readWholeFile(work / "l" / "georef.json");
  EXPECT_NE(geo_local.find("\"online\": true"), std::string::npos) << geo_local;
  EXPECT_NE(geo_local.find("fixes as position priors in the pose graph"), std::string::npos) << geo_local;
  EXPECT_NEAR(jsonNumber(geo_local, "residual_horizontal_rms_m"),
              jsonNumber(geo_run, "residual_horizontal_rms_m"), 0.02);
  const double worst = maxPoseDistance(work / "run" / "poses_kitti.txt", work / "l" / "poses_kitti.txt");
  std::printf("poses: --graph local vs suma run at most %.4f m apart\n", worst);
  EXPECT_LT(worst, 0.05);
  if (!::testing::Test::HasFailure()) fs::remove_all(work);
}
