// suma bench: commands that print performance figures (docs/benchmarks.md). Correctness first:
// each benchmark checks its first result against the CPU reference before timing.
#include <algorithm>
#include <chrono>
#include <cstring>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "args.hpp"
#include "bench_graph.hpp"
#include "bench_render.hpp"
#include "bench_rows.hpp"
#include "commands.hpp"
#include "gpu_options.hpp"
#include "scan_input.hpp"
#include "suma/config/sensor_yaml.hpp"
#include "suma/core/errors.hpp"
#include "suma/eval/statistics.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/ipc/graph_codec.hpp"
#include "suma/ipc/scan_codec.hpp"
#include "suma/preprocess/compare.hpp"
#include "suma/preprocess/preprocess_cpu.hpp"
#include "suma/preprocess/preprocessor.hpp"

namespace suma::cli {

namespace {

const char* kHelp = R"(usage: suma bench preprocess INPUT [options]
       suma bench graph [options]
       suma bench lcm SOURCE [--max-scans N] [--repeat N]
       suma bench render INPUT [--max-scans N] [--repeat N] [--config FILE]

Times paper step 2 (projection, vertex map, normal map) per scan on the GPU: per-pass GPU time from
timestamp queries and the wall time of upload + dispatch + wait. INPUT as for 'suma preprocess'.
Scans are read before timing; the first scan is checked against the CPU reference first.

  --sensor S       sensor preset or YAML file (default kitti_hdl64)
  --repeat N       passes over the scans (default 3)
  --warmup N       untimed runs first (default 3; the first dispatch compiles the shaders)
  --max-scans N    use at most N scans of INPUT (default all)
  --device D       Vulkan device (default lavapipe, or SUMA_VK_DEVICE)
  --validation     enable the validation layer (slows everything; for debugging)

'graph' optimises a synthetic pose graph: a drive on a grid of city blocks (1 m per pose, noisy
odometry with sigma 2 cm / 1 mrad, loops with 5 cm / 2 mrad at revisits), from the chained odometry,
and prints time (factorisation apart), cost, error against the truth and the BLAS in use.

  --poses N        poses (default 10000)
  --loops N        true loop edges (default 500)
  --outliers N     false loop edges added (default 0)
  --seed N         random seed (default 1)
  --kernel K       loop kernel: dcs, cauchy or none (default dcs)
  --phi X          DCS phi (default 20); --cauchy X: Cauchy width (default 1)
  --anneal X       kernel annealing factor per step (default 10; 1: off)
  --iterations N   LM iteration limit (default 20)
  --verbose        one line per iteration

'lcm' times the deployment's scan messages per scan of SOURCE (what `suma driver` reads): Scan ->
scan_t -> bytes (what the driver does) and bytes -> scan_t -> Scan (what the odometry does), after
checking that the first scan comes back bit-identical; and the message size.

'render' builds the map of INPUT's first scans (--max-scans, default 300; odometry and mapping as
'suma run --no-loops', settings by --config), then renders it at the last pose --repeat times
(default 20) as tracking does (model view: active stable surfels as discs, paper step 3a) and as the
map update does (index map: points, step 5a), interleaved, and prints each render's GPU time and the
surfel slots it covered. The same map each time: what compares two builds of a pass, which the
per-scan figures of 'suma run' (the machine wanders by 30 %) cannot. The first model view is checked
against the CPU reference.
)";

void printRow(const std::string& name, const std::vector<double>& v) {
  std::ostringstream max;
  max << "max " << std::fixed << std::setprecision(3) << std::setw(8) << eval::quantile(v, 1.0);
  printQuantileRow(name, v, max.str());
}

int benchPreprocess(const Args& args) {
  if (args.positionals().size() != 2) throw UsageError("expected: suma bench preprocess INPUT");
  const SensorGeometry geometry = config::resolveSensor(args.value("--sensor", "kitti_hdl64"));
  const ScanInput input(args.positionals()[1], geometry);
  const int repeat = args.intValue("--repeat", 3);
  const int warmup = args.intValue("--warmup", 3);
  const int max_scans = args.intValue("--max-scans", static_cast<int>(input.size()));
  if (repeat < 1 || warmup < 0 || max_scans < 1) throw UsageError("--repeat and --max-scans must be >= 1");
  std::vector<Scan> scans;
  std::size_t points = 0;
  for (std::size_t i = 0; i < input.size() && scans.size() < static_cast<std::size_t>(max_scans); ++i) {
    scans.push_back(input.read(i));
    points += scans.back().points.size();
  }

  gpu::Context ctx(gpuOptions(args));
  preprocess::Preprocessor pre(ctx, geometry);
  pre.run(scans.front());
  const auto agreement =
      preprocess::compareImages(pre.download(), preprocess::preprocessCpu(scans.front(), geometry));
  if (agreement.indexAgreement() < 0.999) {
    std::cerr << "GPU result differs from the CPU reference: " << agreement.summary() << "\n";
    return 1;
  }
  for (int i = 0; i < warmup; ++i) pre.run(scans[static_cast<std::size_t>(i) % scans.size()]);

  std::vector<std::pair<std::string, std::vector<double>>> gpu;  // in recording order
  std::vector<double> gpu_total, wall;
  for (int r = 0; r < repeat; ++r) {
    for (const Scan& s : scans) {
      preprocess::PreprocessTiming t;
      pre.run(s, &t);
      double sum = 0.0;
      if (gpu.empty()) {
        for (const auto& scope : t.gpu_ms) gpu.push_back({scope.first, {}});
      }
      for (std::size_t k = 0; k < t.gpu_ms.size() && k < gpu.size(); ++k) {
        gpu[k].second.push_back(t.gpu_ms[k].second);
        sum += t.gpu_ms[k].second;
      }
      gpu_total.push_back(sum);
      wall.push_back(t.wall_ms);
    }
  }
  std::cout << "bench preprocess\n"
            << "  input        " << input.describe() << ", " << scans.size() << " scans used, "
            << points / scans.size() << " points per scan on average\n"
            << "  sensor       " << geometry.name << " " << geometry.width << " x " << geometry.height << "\n"
            << "  device       " << ctx.info().name << " (" << ctx.info().driver_name << ", "
            << ctx.info().driver_info << ")\n"
            << "  runs         " << wall.size() << " timed (" << repeat << " x " << scans.size() << "), "
            << warmup << " warm-up\n"
            << "  check        first scan vs CPU reference: " << std::fixed << std::setprecision(3)
            << 100.0 * agreement.indexAgreement() << " % same winner per pixel\n"
            << "GPU time per pass (timestamp queries):\n";
  for (const auto& [name, v] : gpu) printRow(name, v);
  printRow("gpu total", gpu_total);
  std::cout << "wall time per scan (upload + record + submit + wait):\n";
  printRow("wall", wall);
  return ctx.validationMessageCount() == 0 ? 0 : 1;
}

int benchLcm(const Args& args) {
  if (args.positionals().size() != 2) throw UsageError("expected: suma bench lcm SOURCE");
  const auto source = io::openSource(args.positionals()[1]);
  const int max_scans = args.intValue("--max-scans", -1);
  const std::size_t n = max_scans < 0 ? source->size() : std::min<std::size_t>(source->size(), max_scans);
  const int repeat = args.intValue("--repeat", 3);
  if (n == 0 || repeat < 1) throw UsageError("nothing to time");
  std::vector<Scan> scans;
  for (std::size_t i = 0; i < n; ++i) scans.push_back(source->read(i));
  std::vector<double> enc, dec, mib;
  for (int r = 0; r < repeat; ++r) {
    for (std::size_t i = 0; i < n; ++i) {
      using Clock = std::chrono::steady_clock;
      const auto t0 = Clock::now();
      const scan_t m = ipc::toMessage(scans[i], static_cast<std::int64_t>(i), "velodyne");
      std::vector<std::uint8_t> bytes(static_cast<std::size_t>(m.getEncodedSize()));
      m.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
      const auto t1 = Clock::now();
      const auto back = ipc::decode<scan_t>(bytes.data(), bytes.size());
      if (!back) throw Error("bench lcm: scan " + std::to_string(i) + " does not decode");
      const Scan s = ipc::fromMessage(*back);
      const auto t2 = Clock::now();
      if (r == 0 && i == 0 &&
          (s.points.size() != scans[0].points.size() ||
           std::memcmp(s.points.data(), scans[0].points.data(), s.points.size() * sizeof(Point)) != 0)) {
        throw Error("bench lcm: the first scan does not come back bit-identical");
      }
      enc.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
      dec.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
      if (r == 0) mib.push_back(static_cast<double>(bytes.size()) / (1024.0 * 1024.0));
    }
  }
  std::cout << "bench lcm: " << source->describe() << ", " << n << " scans x " << repeat
            << "; the first scan round-trips bit-identical\n";
  printRow("encode", enc);
  printRow("decode", dec);
  std::cout << "  message      median " << std::fixed << std::setprecision(3) << eval::quantile(mib, 0.5)
            << " MiB   max " << eval::quantile(mib, 1.0) << " MiB\n";
  return 0;
}

}  // namespace

int cmdBench(const std::vector<std::string>& argv) {
  Args args(argv,
            {"--sensor", "--config", "--repeat", "--warmup", "--max-scans", "--device", "--poses", "--loops",
             "--outliers", "--seed", "--kernel", "--phi", "--cauchy", "--anneal", "--iterations"},
            {"--validation", "--help", "--verbose"});
  if (args.flag("--help") || args.positionals().empty()) {
    std::cout << kHelp;
    return args.flag("--help") ? 0 : 2;
  }
  if (args.positionals()[0] == "preprocess") return benchPreprocess(args);
  if (args.positionals()[0] == "graph") return benchGraph(args);
  if (args.positionals()[0] == "lcm") return benchLcm(args);
  if (args.positionals()[0] == "render") return benchRender(args);
  throw UsageError("unknown benchmark '" + args.positionals()[0] +
                   "' (known: preprocess, graph, lcm, render)");
}

}  // namespace suma::cli
