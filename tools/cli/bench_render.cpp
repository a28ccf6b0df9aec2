// suma bench render INPUT: builds the map of INPUT's first scans with the pipeline (odometry and
// mapping as `suma run` without loop closure), then renders it again and again at the last pose,
// both as tracking does (the model view: active, stable surfels as discs, paper step 3a) and as the
// map update does (the index map: active surfels as points, step 5a), and prints the GPU time of
// each and how many surfels it covered. The same map every time: an A/B comparison of two builds
// that `suma run`'s per-scan figures, which wander with the machine by 30 %, cannot make.
// Correctness first: the first model view is checked against the CPU reference (renderCpu).
#include "bench_render.hpp"

#include <iomanip>
#include <iostream>
#include <string>

#include "bench_rows.hpp"
#include "gpu_options.hpp"
#include "sensor_choice.hpp"
#include "suma/config/pipeline_yaml.hpp"
#include "suma/core/errors.hpp"
#include "suma/eval/statistics.hpp"
#include "suma/gpu/commands.hpp"
#include "suma/gpu/timer.hpp"
#include "suma/io/scan_source.hpp"
#include "suma/mapping/mapping_cpu.hpp"
#include "suma/mapping/render_passes.hpp"
#include "suma/pipeline/suma_pipeline.hpp"
#include "suma/preprocess/compare.hpp"

namespace suma::cli {

int benchRender(const Args& args) {
  if (args.positionals().size() != 2) throw UsageError("expected: suma bench render INPUT");
  const auto source = io::openSource(args.positionals()[1]);
  pipeline::PipelineConfig config;
  config.sensor = chooseSensor(args, source.get(), "suma bench render");
  if (auto c = args.value("--config")) config::loadPipelineYaml(*c, config);
  config.loops.enabled = false;  // the map only
  const int repeat = args.intValue("--repeat", 20);
  const int max_scans = args.intValue("--max-scans", 300);
  if (repeat < 1 || max_scans < 1) throw UsageError("--repeat and --max-scans must be >= 1");
  const std::size_t n = std::min<std::size_t>(source->size(), static_cast<std::size_t>(max_scans));
  if (n < 2) {
    throw UsageError("bench render needs at least 2 scans: " + args.positionals()[1] + " has " +
                     std::to_string(source->size()) + ", --max-scans " + std::to_string(max_scans));
  }

  gpu::Context ctx(gpuOptions(args));
  pipeline::SumaPipeline suma(ctx, config);
  for (std::size_t i = 0; i < n; ++i) suma.process(source->read(i));
  const mapping::SurfelMap& map = suma.map();
  const std::uint32_t last = suma.scansProcessed() - 1;

  // The views of scan `last` as the next scan's tracking and this scan's update draw them.
  mapping::RenderRequest model;
  model.T_world_view = map.pose(last);
  model.active_since = mapping::activeSince(config.map, last);
  if (config.map.track_stable_only) model.min_stability = static_cast<float>(config.map.stability_stable);
  mapping::RenderRequest index = model;
  index.min_stability = -1e30f;
  index.points_only = true;

  const SensorGeometry geometry = mapping::modelGeometry(config.sensor, config.map.model_max_range_m);
  mapping::ModelRenderer renderer(ctx);
  mapping::ModelView view(ctx, geometry, "bench view");
  gpu::CommandBuffer cmd(ctx);
  gpu::GpuTimer timer(ctx, 4);
  auto render = [&](const mapping::RenderRequest& req) {
    return gpu::submitTimed(cmd, timer, "render", [&] { renderer.record(cmd, map, req, view); });
  };
  render(model);
  const auto gpu_view = view.download();
  const auto cpu_view = mapping::renderCpu(map.surfels().downloadVector<mapping::GpuSurfel>(map.size()),
                                           map.poses(), model, geometry, map.config().max_splat_px);
  const auto agreement = preprocess::compareImages(gpu_view, cpu_view);
  // As RenderMatchesCpuReference: nearly coplanar discs may tie within rounding at a pixel.
  if (agreement.indexAgreement() < 0.97 || agreement.max_vertex_error_m > 1e-3f) {
    std::cerr << "suma bench render: the model view differs from the CPU reference: " << agreement.summary()
              << "\n";
    return 1;
  }
  const std::uint32_t model_slots = view.blockList().slots(map.size());
  render(index);
  const std::uint32_t index_slots = view.blockList().slots(map.size());

  std::vector<double> model_ms, index_ms;
  for (int r = 0; r < repeat; ++r) {  // interleaved, so that a slower moment of the machine hits both
    model_ms.push_back(render(model));
    index_ms.push_back(render(index));
  }
  std::size_t drawn = 0;
  for (const auto& v : gpu_view.vertices) drawn += v.w() > 0.0f;
  std::cout << "bench render\n"
            << "  input        " << source->describe() << ", map of the first " << n
            << " scans: " << map.size() << " slots, " << map.liveOnGpu() << " live surfels on the GPU\n"
            << "  view         " << geometry.width << " x " << geometry.height << " at scan " << last
            << ", active since scan " << model.active_since << "; " << drawn << " model pixels\n"
            << "  device       " << ctx.info().name << " (" << ctx.info().driver_name << ", "
            << ctx.info().driver_info << ")\n"
            << "  check        model view vs CPU reference: " << std::fixed << std::setprecision(3)
            << 100.0 * agreement.indexAgreement() << " % same winner per pixel\n"
            << "GPU time per render (timestamp queries, " << repeat << " of each, interleaved):\n";
  printQuantileRow("model view", model_ms, "slots " + std::to_string(model_slots));
  printQuantileRow("index map", index_ms, "slots " + std::to_string(index_slots));
  return ctx.validationMessageCount() == 0 ? 0 : 1;
}

}  // namespace suma::cli
