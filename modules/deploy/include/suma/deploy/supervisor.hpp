#pragma once
// The launcher of a deployment on one host (`suma up deploy.yaml` is a thin main over it), in the
// spirit of LCM's procman deputy: starts the processes in the file's order, each in its own process
// group (a terminal's Ctrl-C reaches only the supervisor, which then stops them in order), prefixes
// every line they print with "[name] ", restarts a crashed one (non-zero exit or a signal) after a
// back-off that doubles from backoff_initial_s up to backoff_max_s, at most max_restarts times
// (counted), and stops them all in reverse order (SIGTERM, then SIGKILL after stop_timeout_s) on
// request or when every process that is not a daemon has ended. A process that exits 0 is done and
// not restarted.
//
// deploy.yaml:
//   lcm: "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=4194304"  # given to each as --lcm URL
//   restart: {max_restarts: 5, backoff_initial_s: 0.5, backoff_max_s: 8}
//   stop_timeout_s: 60
//   processes:                 # started in this order, stopped in the reverse one
//     - name: graph
//       args: [graph, --journal, run/graph.jnl]   # a suma subcommand and its options
//       daemon: true           # runs until the others are done (default false)
//     - name: odometry
//       args: [odometry, --out, run/odometry, --lossless, --no-loops]
//     - name: driver
//       args: [driver, data/2011_09_26_drive_0048_sync, --lossless]
//       restart: false         # default true
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include <sys/types.h>

namespace suma::deploy {

struct ProcessSpec {
  std::string name;
  std::vector<std::string> args;  ///< after the program: the subcommand first
  bool restart = true;            ///< after a crash
  bool daemon = false;            ///< the deployment does not wait for it to end
};

struct DeploymentSpec {
  std::string lcm_url;  ///< inserted as `--lcm URL` after each subcommand where non-empty
  std::vector<ProcessSpec> processes;
  int max_restarts = 5;  ///< per process
  double backoff_initial_s = 0.5;
  double backoff_max_s = 8.0;
  double stop_timeout_s = 60.0;
};

/// Reads deploy.yaml (format above). Throws ConfigError naming the file and the key.
DeploymentSpec loadDeployment(const std::string& path);

struct ProcessState {
  std::string name;
  pid_t pid = -1;  ///< -1: not running
  int starts = 0;
  int restarts = 0;
  int last_status = 0;   ///< exit code, or -signal
  bool done = false;     ///< exited 0 (or stopped by the supervisor)
  bool gave_up = false;  ///< crashed more than max_restarts times
};

class Supervisor {
 public:
  /// `program`: the binary the processes run (suma itself); `out`: every output line, prefixed.
  Supervisor(DeploymentSpec spec, std::string program, std::function<void(const std::string&)> out);
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  /// Runs the deployment until it ends or stop_requested() returns true; 0 when every process that
  /// is not a daemon exited 0 without giving up, 1 otherwise.
  int run(const std::function<bool()>& stop_requested);
  std::vector<ProcessState> states() const;

 private:
  struct Child {
    ProcessSpec spec;
    ProcessState state;
    int fd = -1;  // read end of its stdout + stderr
    std::string partial;
    std::chrono::steady_clock::time_point restart_at{};
    bool restart_pending = false;
    double backoff_s = 0.0;
  };
  void start(Child& c);
  void pump(int timeout_ms);
  void reap();
  void stopAll();
  void say(const std::string& line);

  DeploymentSpec spec_;
  std::string program_;
  std::function<void(const std::string&)> out_;
  std::vector<Child> children_;
  bool stopping_ = false;
};

}  // namespace suma::deploy
