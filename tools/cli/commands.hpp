#pragma once
#include <string>
#include <vector>

namespace suma::cli {

// Each subcommand: arguments after its name; returns the process exit code.
int cmdInfo(const std::vector<std::string>& args);
int cmdPreprocess(const std::vector<std::string>& args);
int cmdBench(const std::vector<std::string>& args);
int cmdConvert(const std::vector<std::string>& args);
int cmdEval(const std::vector<std::string>& args);
int cmdRun(const std::vector<std::string>& args);
int cmdSim(const std::vector<std::string>& args);
int cmdGraph(const std::vector<std::string>& args);
int cmdDriver(const std::vector<std::string>& args);
int cmdOdometry(const std::vector<std::string>& args);
int cmdUp(const std::vector<std::string>& args);
int cmdExport(const std::vector<std::string>& args);
/// suma view: runs the suma-view binary (the viewer lives outside this one: decision 69).
int cmdView(const std::vector<std::string>& args);

}  // namespace suma::cli
