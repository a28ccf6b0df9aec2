// suma preprocess: paper step 2 on one scan, with an optional check against the CPU reference.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <iostream>

#include "args.hpp"
#include "commands.hpp"
#include "gpu_options.hpp"
#include "scan_input.hpp"
#include "suma/config/sensor_yaml.hpp"
#include "suma/core/png.hpp"
#include "suma/preprocess/compare.hpp"
#include "suma/preprocess/preprocess_cpu.hpp"
#include "suma/preprocess/preprocessor.hpp"

namespace suma::cli {

namespace {

const char* kHelp = R"(usage: suma preprocess INPUT [options]

Projects one scan into the sensor's spherical image on the GPU (paper step 2): vertex map, normal
map, index map. INPUT is a KITTI .bin file, a directory of them, a KITTI raw drive directory
(velodyne_points/data), a KITTI odometry sequence directory (velodyne/), or synthetic:courtyard.

  --sensor S     preset (kitti_hdl64, vlp16, vlp32c, os1_64, os1_128) or a YAML file
                 (default kitti_hdl64)
  --frame N      which scan of INPUT (default 0)
  --check        compare with the CPU reference; exit 1 if they disagree beyond tolerance
  --png PREFIX   write PREFIX_range.png (grey, near is bright) and PREFIX_normals.png
  --device D     Vulkan device (default lavapipe, or SUMA_VK_DEVICE)
  --validation   enable the Khronos validation layer; exit 1 on any message
)";

void writeImages(const RangeImage& img, const SensorGeometry& g, const std::string& prefix) {
  std::vector<std::uint8_t> grey(img.vertices.size()), rgb(3 * img.vertices.size());
  for (std::size_t i = 0; i < img.vertices.size(); ++i) {
    const float r = img.vertices[i].w();
    grey[i] =
        r > 0.0f
            ? static_cast<std::uint8_t>(
                  255.0 - 235.0 * std::clamp((r - g.min_range_m) / (g.max_range_m - g.min_range_m), 0.0, 1.0))
            : 0;
    for (int c = 0; c < 3; ++c) {
      rgb[3 * i + c] = img.normals[i].w() > 0.0f
                           ? static_cast<std::uint8_t>(std::lround(127.5f * (img.normals[i][c] + 1.0f)))
                           : 0;
    }
  }
  writePng(prefix + "_range.png", img.width, img.height, 1, grey);
  writePng(prefix + "_normals.png", img.width, img.height, 3, rgb);
  std::cout << "wrote " << prefix << "_range.png and " << prefix << "_normals.png\n";
}

}  // namespace

int cmdPreprocess(const std::vector<std::string>& argv) {
  Args args(argv, {"--sensor", "--frame", "--png", "--device"}, {"--check", "--validation", "--help"});
  if (args.flag("--help")) {
    std::cout << kHelp;
    return 0;
  }
  if (args.positionals().size() != 1) throw UsageError("expected one INPUT (see --help)");
  const SensorGeometry geometry = config::resolveSensor(args.value("--sensor", "kitti_hdl64"));
  const ScanInput input(args.positionals()[0], geometry);
  const int frame = args.intValue("--frame", 0);
  if (frame < 0 || static_cast<std::size_t>(frame) >= input.size()) {
    throw UsageError("--frame " + std::to_string(frame) + " outside 0.." + std::to_string(input.size() - 1));
  }
  const Scan scan = input.read(static_cast<std::size_t>(frame));

  gpu::Context ctx(gpuOptions(args));
  preprocess::Preprocessor pre(ctx, geometry);
  preprocess::PreprocessTiming timing;
  pre.run(scan, &timing);
  const RangeImage img = pre.download();

  std::cout << "input:   " << input.describe() << ", frame " << frame << ", " << scan.points.size()
            << " points\n"
            << "device:  " << ctx.info().name << "\n"
            << "image:   " << geometry.name << " " << geometry.width << " x " << geometry.height << ", "
            << img.validVertices() << " valid pixels (" << std::fixed << std::setprecision(1)
            << 100.0 * static_cast<double>(img.validVertices()) / static_cast<double>(img.vertices.size())
            << " %), " << img.validNormals() << " valid normals\n"
            << std::setprecision(3) << "GPU:    ";
  for (const auto& [name, ms] : timing.gpu_ms) std::cout << " " << name << " " << ms << " ms";
  std::cout << "\nwall:    " << timing.wall_ms << " ms (upload, dispatch, wait)\n";
  if (auto prefix = args.value("--png")) writeImages(img, geometry, *prefix);

  int rc = 0;
  if (args.flag("--check")) {
    const preprocess::ImageAgreement a =
        preprocess::compareImages(img, preprocess::preprocessCpu(scan, geometry));
    std::cout << std::defaultfloat << "check:   " << a.summary() << "\n";
    const bool ok =
        a.indexAgreement() >= 0.999 && a.max_vertex_error_m == 0.0f && a.max_normal_angle_deg < 0.1f;
    std::cout << "check:   " << (ok ? "GPU matches the CPU reference" : "GPU DIFFERS from the CPU reference")
              << "\n";
    rc = ok ? 0 : 1;
  }
  if (ctx.validationMessageCount() > 0) {
    std::cerr << "validation layer reported " << ctx.validationMessageCount() << " message(s)\n";
    rc = 1;
  }
  return rc;
}

}  // namespace suma::cli
