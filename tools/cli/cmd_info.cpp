// suma info: what this build is and which Vulkan device it would run on.
#include <iostream>

#include "args.hpp"
#include "commands.hpp"
#include "gpu_options.hpp"
#include "suma/core/version.hpp"
#include "suma/geo/version.hpp"
#include "suma/gpu/context.hpp"
#include "suma/graph/version.hpp"
#include "suma/io/kitti_bin.hpp"
#include "suma/ipc/scan_codec.hpp"
#include "suma/shaders/registry.hpp"

namespace suma::cli {

namespace {
const char* kHelp = R"(usage: suma info [--device D] [--validation]

Prints the suma version, the Vulkan device suma selects and its driver, every Vulkan device of the
machine (with the reason it is unusable, where it is), and the versions of the libraries linked.

  --device D     lavapipe (default), auto, an index from the device list, or part of a name
                 (default from SUMA_VK_DEVICE)
  --validation   enable the Khronos validation layer (default from SUMA_VK_VALIDATION)
)";
}  // namespace

int cmdInfo(const std::vector<std::string>& argv) {
  Args args(argv, {"--device"}, {"--validation", "--help"});
  if (args.flag("--help")) {
    std::cout << kHelp;
    return 0;
  }
  if (!args.positionals().empty()) throw UsageError("unexpected argument '" + args.positionals()[0] + "'");
  const gpu::ContextOptions opts = gpuOptions(args);

  std::cout << "suma " << version() << "\n\n";
  const gpu::Context ctx(opts);
  const gpu::DeviceInfo& d = ctx.info();
  std::cout << "Vulkan device (selected by '" << opts.device << "'):\n"
            << "  name:        " << d.name << "\n"
            << "  type:        " << d.type << "\n"
            << "  driver:      " << d.driver_name << " (" << d.driver_info << ")\n"
            << "  api version: " << d.api_version << "\n"
            << "  validation:  " << (ctx.validationEnabled() ? "on" : "off") << "\n\n";
  std::cout << "All Vulkan devices:\n";
  for (const gpu::DeviceInfo& x : gpu::Context::listDevices()) {
    std::cout << "  [" << x.index << "] " << x.name << " (" << x.type << ", " << x.driver_name << ")"
              << (x.suitable ? "" : "  unusable: " + x.unsuitable_reason) << "\n";
  }
  std::cout << "\nLibraries:\n"
            << "  Vulkan loader   " << gpu::loaderVersion() << "\n"
            << "  Eigen           " << eigenVersion() << "\n"
            << "  MRPT            " << io::mrptVersion() << "\n"
            << "  LCM             " << ipc::lcmVersion() << "\n"
            << "  CHOLMOD         " << graph::cholmodVersion() << "\n"
            << "  GeographicLib   " << geo::geographiclibVersion() << "\n"
            << "\nEmbedded compute shaders: " << shaders::names().size() << "\n";
  for (const std::string& n : shaders::names()) std::cout << "  " << n << "\n";
  return ctx.validationMessageCount() == 0 ? 0 : 1;
}

}  // namespace suma::cli
