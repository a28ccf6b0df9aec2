// suma view: hands over to the suma-view binary (its own executable, so that this one links no
// window system; docs/decisions.md 69). `suma view RUN_DIR` is `suma-view show RUN_DIR`.
#include <cerrno>
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include <unistd.h>

#include "commands.hpp"
#include "run_report.hpp"

namespace suma::cli {

int cmdView(const std::vector<std::string>& args) {
  const std::string bin = viewerBinary().string();
  std::vector<std::string> argv = {bin};
  const bool subcommand = !args.empty() && (args[0] == "show" || args[0] == "render" || args[0] == "live" ||
                                            args[0] == "--help" || args[0] == "-h" || args[0] == "help");
  if (!subcommand) argv.emplace_back("show");
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> cargv;
  for (auto& a : argv) cargv.push_back(a.data());
  cargv.push_back(nullptr);
  execv(bin.c_str(), cargv.data());
  std::cerr << "suma view: cannot run " << bin << ": " << std::strerror(errno)
            << " (build the suma-view target, or set SUMA_VIEW_BIN)\n";
  return 1;
}

}  // namespace suma::cli
