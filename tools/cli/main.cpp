// suma: surfel-based LiDAR SLAM on Vulkan compute. This main only dispatches to subcommands.
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include "args.hpp"
#include "commands.hpp"
#include "suma/core/errors.hpp"
#include "suma/core/version.hpp"

namespace {

const char* kUsage = R"(usage: suma <command> [options]

Surfel-based LiDAR SLAM (Behley & Stachniss, RSS 2018) on Vulkan compute.

commands:
  info         version, Vulkan devices and driver, library versions
  run          odometry, mapping and loop closure over a dataset: poses, map, stats
  preprocess   project one scan into vertex / normal maps on the GPU (paper step 2)
  bench        benchmarks that print figures (bench preprocess DIR, bench graph)
  convert      KITTI raw / odometry -> MRPT rawlog
  eval         trajectory errors against ground truth (KITTI metric, ATE, drift)
  sim          procedural-city LiDAR simulator: a KITTI sequence with ground truth and GNSS
  driver       the driver shim of a deployment over LCM: a source's scans and GNSS fixes (rate or lossless)
  odometry     the odometry process of a deployment over LCM: the pipeline over the driver's scans
  graph        the pose-graph optimiser process of a deployment over LCM (journal, acks, corrections)
  up           starts a deployment from a YAML file: prefixed output, restarts with back-off, ordered stop
  export       georeferenced outputs of a finished run: map.las (UTM), GeoJSON, KML, georef.json
  view         the viewer (suma-view): a finished run in a window, its offscreen picture

Run 'suma <command> --help' for the options of a command.

environment:
  SUMA_VK_DEVICE      Vulkan device: lavapipe (default), auto, an index, or part of a name
  SUMA_VK_VALIDATION  1 enables the Khronos validation layer
)";

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << kUsage;
    return args.empty() ? 2 : 0;
  }
  if (args[0] == "--version") {
    std::cout << "suma " << suma::version() << "\n";
    return 0;
  }
  const std::string command = args[0];
  args.erase(args.begin());
  try {
    if (command == "info") return suma::cli::cmdInfo(args);
    if (command == "run") return suma::cli::cmdRun(args);
    if (command == "preprocess") return suma::cli::cmdPreprocess(args);
    if (command == "bench") return suma::cli::cmdBench(args);
    if (command == "convert") return suma::cli::cmdConvert(args);
    if (command == "eval") return suma::cli::cmdEval(args);
    if (command == "sim") return suma::cli::cmdSim(args);
    if (command == "graph") return suma::cli::cmdGraph(args);
    if (command == "driver") return suma::cli::cmdDriver(args);
    if (command == "odometry") return suma::cli::cmdOdometry(args);
    if (command == "up") return suma::cli::cmdUp(args);
    if (command == "export") return suma::cli::cmdExport(args);
    if (command == "view") return suma::cli::cmdView(args);
    std::cerr << "suma: unknown command '" << command << "'\n\n" << kUsage;
    return 2;
  } catch (const suma::cli::UsageError& e) {
    std::cerr << "suma " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const suma::Error& e) {
    std::cerr << "suma " << command << ": error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "suma " << command << ": unexpected error: " << e.what() << "\n";
    return 1;
  }
}
