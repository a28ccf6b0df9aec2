// suma-view: the viewer of suma runs, its own binary so that `suma` links no window system
// (docs/decisions.md 69). `suma view ...` runs it; `suma run` runs `suma-view render` at its end.
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include "../cli/args.hpp"
#include "suma/core/errors.hpp"
#include "suma/viewer/live_feed.hpp"
#include "suma/viewer/picture.hpp"
#include "suma/viewer/run_data.hpp"
#include "suma/viewer/window.hpp"

namespace {

const char* kUsage = R"(usage: suma-view <command> [options]   (also: suma view ...)

commands:
  render RUN_DIR   the perspective picture of a finished run, offscreen (EGL; no display needed):
                   map coloured by height, trajectory (red; status marks: yellow degenerate, orange
                   frame-to-frame, magenta lost), ground truth (green), confirmed loops (blue),
                   rejected candidates (orange)
      --out PNG          default RUN_DIR/map_view.png
      --camera-json F    the camera used (default: beside the PNG, <name>.json)
      --size WxH         default 1280x720
      --azimuth DEG      default -60 (0 looks along -x, 90 along -y)
      --elevation DEG    default 35
      --colour MODE      height (default), normal, age
      --map FILE         ply (map.ply, map frame, poses_kitti.txt) or las (map.las in UTM, with
                         poses_utm_tum.txt: a georeferenced run); default map.ply where the run has one

  show RUN_DIR     the run in an MRPT window (needs a display; under no X server: xvfb-run -a):
                   the same colours, an overlay with scans, loops, lost scans and the keys
      --replay           grow the trajectory scan by scan (at --replay-hz, default 20)
      --keys KEYS        press these keys, one every 10 frames (scripted demos and tests)
      --close-after S    close after S seconds
      --max-points N     map points drawn (every k-th surfel; default 600000: llvmpipe draws
                         about that many at a few frames per second)
      --size WxH         default 1280x800
      --map FILE         ply or las, as for render

  live             a deployment over LCM, as it runs (docs/deployment.md): the odometry's poses,
                   the optimiser's corrections, the odometry's status and its decimated map stream
                   (SUMA_MAP_POINTS: the newest 600,000 points drawn); it only listens
      --lcm URL          default LCM's (udpm://239.255.76.67:7667?ttl=0); a recorded log:
                         file:///path/log?speed=0 (replayed as fast as it reads)
      --run RUN_DIR      a finished run's map under the live trajectory (optional)
      --keys, --close-after, --size   as for show
    keys:
)";

std::atomic<bool> g_stop{false};
void onSignal(int) { g_stop.store(true); }
void logLine(const std::string& line) {
  std::cout << "suma-view: " << line << "\n";
  std::cout.flush();
}

void parseSize(const std::string& size, int& w, int& h) {
  if (std::sscanf(size.c_str(), "%dx%d", &w, &h) != 2 || w < 16 || h < 16 || w > 8192 || h > 8192)
    throw suma::cli::UsageError("option --size expects WxH (16..8192), got '" + size + "'");
}

void usage() { std::cout << kUsage << suma::viewer::keyHelp(); }

suma::viewer::MapFile mapFile(const suma::cli::Args& args) {
  const std::string m = args.value("--map", "auto");
  if (m == "ply") return suma::viewer::MapFile::Ply;
  if (m == "las") return suma::viewer::MapFile::Las;
  if (m != "auto") throw suma::cli::UsageError("option --map expects ply or las");
  return suma::viewer::MapFile::Auto;
}

int cmdShow(const std::vector<std::string>& argv) {
  using namespace suma;
  cli::Args args(argv, {"--keys", "--close-after", "--size", "--replay-hz", "--max-points", "--map"},
                 {"--help", "--replay"});
  if (args.flag("--help")) {
    usage();
    return 0;
  }
  if (args.positionals().size() != 1) throw cli::UsageError("show expects one RUN_DIR");
  viewer::WindowOptions o;
  parseSize(args.value("--size", "1280x800"), o.width, o.height);
  o.keys = args.value("--keys", "");
  o.close_after_s = args.doubleValue("--close-after", 0.0);
  o.replay = args.flag("--replay");
  o.replay_hz = args.doubleValue("--replay-hz", 20.0);
  const int max_points = args.intValue("--max-points", 600000);
  if (max_points < 1000) throw cli::UsageError("option --max-points expects at least 1000");
  const viewer::RunData run =
      viewer::loadRun(args.positionals()[0], static_cast<std::size_t>(max_points), mapFile(args));
  std::signal(SIGTERM, onSignal);
  std::signal(SIGINT, onSignal);
  const viewer::WindowResult r = viewer::runWindow(run, o, g_stop, logLine);
  std::cout << "suma-view show: " << r.frames << " frames drawn, " << r.keys << " keys, closed (" << r.reason
            << ")\n";
  // MRPT 2.5's wx thread can still deliver a window event to the destroyed window while the
  // library's exit handlers wait for it (a use after free seen under Xvfb): the window is closed
  // and every output written, so leave without the exit handlers (docs/decisions.md 71).
  std::cout.flush();
  std::fflush(nullptr);
  std::_Exit(0);
}

int cmdRender(const std::vector<std::string>& argv) {
  using namespace suma;
  cli::Args args(argv, {"--out", "--camera-json", "--size", "--azimuth", "--elevation", "--colour", "--map"},
                 {"--help"});
  if (args.flag("--help")) {
    usage();
    return 0;
  }
  if (args.positionals().size() != 1) throw cli::UsageError("render expects one RUN_DIR");
  const std::filesystem::path dir = args.positionals()[0];
  viewer::PictureOptions o;
  parseSize(args.value("--size", "1280x720"), o.width, o.height);
  const std::string colour = args.value("--colour", "height");
  if (colour == "normal")
    o.scene.colouring = viewer::MapColouring::Normal;
  else if (colour == "age")
    o.scene.colouring = viewer::MapColouring::Age;
  else if (colour != "height")
    throw cli::UsageError("option --colour expects height, normal or age");
  const viewer::RunData run = viewer::loadRun(dir, 2'000'000, mapFile(args));
  viewer::ViewCamera cam =
      viewer::fitCamera(run.trajectory, static_cast<double>(o.width) / o.height, 15.0,
                        args.doubleValue("--azimuth", -60.0), args.doubleValue("--elevation", 35.0));
  o.camera = cam;
  const std::filesystem::path png = args.value("--out", (dir / "map_view.png").string());
  std::filesystem::path json = png;
  json.replace_extension(".json");
  json = args.value("--camera-json", json.string());
  const viewer::Picture pic = viewer::renderPicture(run, o, png);
  viewer::writeCameraJson(json, pic);
  std::cout << "suma-view render: " << png.string() << " (" << pic.width << "x" << pic.height << ", "
            << run.map.xyz.size() << " of " << run.map.total << " surfels of " << run.map_file << ", "
            << run.trajectory.size() << " poses, frame " << run.frame << "), camera in " << json.string()
            << "\n";
  return 0;
}

}  // namespace

int cmdLive(const std::vector<std::string>& argv) {
  using namespace suma;
  cli::Args args(argv, {"--lcm", "--run", "--keys", "--close-after", "--size"}, {"--help"});
  if (args.flag("--help")) {
    usage();
    return 0;
  }
  if (!args.positionals().empty()) throw cli::UsageError("live takes no positional arguments");
  viewer::WindowOptions o;
  parseSize(args.value("--size", "1280x800"), o.width, o.height);
  o.keys = args.value("--keys", "");
  o.close_after_s = args.doubleValue("--close-after", 0.0);
  viewer::RunData run;
  if (const auto dir = args.value("--run")) {
    run = viewer::loadRun(*dir, 600000);
  } else {
    run.dir = "live";
  }
  viewer::LiveFeed feed(args.value("--lcm", ""));
  o.live = &feed;
  std::signal(SIGTERM, onSignal);
  std::signal(SIGINT, onSignal);
  const viewer::WindowResult r = viewer::runWindow(run, o, g_stop, logLine);
  const viewer::LiveState st = feed.state();
  std::cout << "suma-view live: " << r.frames << " frames drawn, " << st.poses << " poses, " << st.corrections
            << " corrections (revision " << st.revision << "), " << st.map_messages << " map messages ("
            << st.map_points.size() << " points), " << st.loops.size() << " loop edges, " << st.statuses
            << " status messages, " << st.bad_messages << " bad messages, " << r.keys << " keys, closed ("
            << r.reason << ")\n";
  std::cout.flush();
  std::fflush(nullptr);
  std::_Exit(0);  // as in show (decision 71)
}

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    usage();
    return args.empty() ? 2 : 0;
  }
  const std::string command = args[0];
  args.erase(args.begin());
  try {
    if (command == "render") return cmdRender(args);
    if (command == "show") return cmdShow(args);
    if (command == "live") return cmdLive(args);
    std::cerr << "suma-view: unknown command '" << command << "'\n" << kUsage;
    return 2;
  } catch (const suma::cli::UsageError& e) {
    std::cerr << "suma-view " << command << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "suma-view " << command << ": error: " << e.what() << "\n";
    return 1;
  }
}
