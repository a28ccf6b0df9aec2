#include "suma/deploy/supervisor.hpp"

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include <fcntl.h>
#include <poll.h>
#include <yaml-cpp/yaml.h>

#include "suma/core/errors.hpp"

namespace suma::deploy {

namespace {

using Clock = std::chrono::steady_clock;

template <class T>
T get(const YAML::Node& n, const char* key, T fallback, const std::string& path) {
  if (!n[key]) return fallback;
  try {
    return n[key].as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError(path + ": '" + key + "' has the wrong type");
  }
}

}  // namespace

DeploymentSpec loadDeployment(const std::string& path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open deployment file");
  } catch (const YAML::Exception& e) {
    throw ConfigError(path + ": YAML syntax error: " + e.what());
  }
  DeploymentSpec s;
  s.lcm_url = get<std::string>(root, "lcm", "", path);
  s.stop_timeout_s = get<double>(root, "stop_timeout_s", s.stop_timeout_s, path);
  if (const YAML::Node r = root["restart"]) {
    s.max_restarts = get<int>(r, "max_restarts", s.max_restarts, path);
    s.backoff_initial_s = get<double>(r, "backoff_initial_s", s.backoff_initial_s, path);
    s.backoff_max_s = get<double>(r, "backoff_max_s", s.backoff_max_s, path);
  }
  if (s.max_restarts < 0 || !(s.backoff_initial_s > 0) || s.backoff_max_s < s.backoff_initial_s ||
      !(s.stop_timeout_s > 0)) {
    throw ConfigError(path + ": restart / stop_timeout_s values out of range");
  }
  const YAML::Node procs = root["processes"];
  if (!procs || !procs.IsSequence() || procs.size() == 0)
    throw ConfigError(path + ": 'processes' must be a list");
  for (const YAML::Node& p : procs) {
    ProcessSpec ps;
    ps.name = get<std::string>(p, "name", "", path);
    if (ps.name.empty()) throw ConfigError(path + ": a process without a 'name'");
    for (const ProcessSpec& other : s.processes) {
      if (other.name == ps.name) throw ConfigError(path + ": process name '" + ps.name + "' twice");
    }
    ps.args = get<std::vector<std::string>>(p, "args", {}, path);
    if (ps.args.empty()) throw ConfigError(path + ": process '" + ps.name + "' has no 'args'");
    ps.restart = get<bool>(p, "restart", true, path);
    ps.daemon = get<bool>(p, "daemon", false, path);
    s.processes.push_back(std::move(ps));
  }
  return s;
}

Supervisor::Supervisor(DeploymentSpec spec, std::string program, std::function<void(const std::string&)> out)
    : spec_(std::move(spec)), program_(std::move(program)), out_(std::move(out)) {
  for (const ProcessSpec& p : spec_.processes) {
    Child c;
    c.spec = p;
    c.state.name = p.name;
    c.backoff_s = spec_.backoff_initial_s;
    children_.push_back(std::move(c));
  }
}

Supervisor::~Supervisor() {
  for (Child& c : children_) {
    if (c.state.pid > 0) {
      ::kill(c.state.pid, SIGKILL);
      ::waitpid(c.state.pid, nullptr, 0);
    }
    if (c.fd >= 0) ::close(c.fd);
  }
}

void Supervisor::say(const std::string& line) {
  if (out_) out_("[up] " + line);
}

void Supervisor::start(Child& c) {
  std::vector<std::string> args{program_};
  args.push_back(c.spec.args[0]);
  if (!spec_.lcm_url.empty()) {
    args.emplace_back("--lcm");
    args.push_back(spec_.lcm_url);
  }
  args.insert(args.end(), c.spec.args.begin() + 1, c.spec.args.end());
  int fds[2];
  if (::pipe(fds) != 0) throw Error(std::string("up: pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw Error(std::string("up: fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::setpgid(0, 0);  // its own group: the terminal's Ctrl-C goes to the supervisor only
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    ::close(fds[0]);
    ::close(fds[1]);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(program_.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  if (c.fd >= 0) ::close(c.fd);
  c.fd = fds[0];
  ::fcntl(c.fd, F_SETFL, ::fcntl(c.fd, F_GETFL) | O_NONBLOCK);
  c.partial.clear();
  c.state.pid = pid;
  ++c.state.starts;
  say("started " + c.spec.name + " (pid " + std::to_string(pid) + ")");
}

void Supervisor::pump(int timeout_ms) {
  std::vector<pollfd> p;
  std::vector<Child*> who;
  for (Child& c : children_) {
    if (c.fd >= 0) {
      p.push_back({c.fd, POLLIN, 0});
      who.push_back(&c);
    }
  }
  if (p.empty()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
    return;
  }
  if (::poll(p.data(), p.size(), timeout_ms) <= 0) return;
  char buf[4096];
  for (std::size_t i = 0; i < p.size(); ++i) {
    if ((p[i].revents & (POLLIN | POLLHUP)) == 0) continue;
    Child& c = *who[i];
    for (;;) {
      const ssize_t n = ::read(c.fd, buf, sizeof(buf));
      if (n <= 0) {
        if (n == 0 || (errno != EAGAIN && errno != EINTR)) {  // the child closed its end
          if (!c.partial.empty() && out_) out_("[" + c.spec.name + "] " + c.partial);
          c.partial.clear();
          ::close(c.fd);
          c.fd = -1;
        }
        break;
      }
      c.partial.append(buf, static_cast<std::size_t>(n));
      std::size_t nl;
      while ((nl = c.partial.find('\n')) != std::string::npos) {
        std::string line = c.partial.substr(0, nl);
        if (!line.empty() && line.back() == '\r') line.pop_back();
        const std::size_t cr = line.rfind('\r');  // progress bars: the last state of the line
        if (cr != std::string::npos) line = line.substr(cr + 1);
        if (out_) out_("[" + c.spec.name + "] " + line);
        c.partial.erase(0, nl + 1);
      }
    }
  }
}

void Supervisor::reap() {
  for (Child& c : children_) {
    if (c.state.pid <= 0) continue;
    int status = 0;
    if (::waitpid(c.state.pid, &status, WNOHANG) != c.state.pid) continue;
    c.state.pid = -1;
    const bool clean = WIFEXITED(status) && WEXITSTATUS(status) == 0;
    c.state.last_status = WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
    const std::string how = WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                              : "was killed by signal " + std::to_string(WTERMSIG(status));
    if (clean || stopping_) {
      c.state.done = true;
      say(c.spec.name + " " + how);
      continue;
    }
    if (!c.spec.restart || c.state.restarts >= spec_.max_restarts) {
      c.state.gave_up = true;
      say(c.spec.name + " " + how + "; not restarted (" + std::to_string(c.state.restarts) + " restarts)");
      continue;
    }
    c.restart_pending = true;
    c.restart_at = Clock::now() +
                   std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(c.backoff_s));
    say(c.spec.name + " " + how + "; restart " + std::to_string(c.state.restarts + 1) + " in " +
        std::to_string(c.backoff_s).substr(0, 4) + " s");
    c.backoff_s = std::min(2.0 * c.backoff_s, spec_.backoff_max_s);
  }
}

void Supervisor::stopAll() {
  stopping_ = true;
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) {
    Child& c = *it;
    c.restart_pending = false;
    if (c.state.pid <= 0) continue;
    say("stopping " + c.spec.name + " (SIGTERM)");
    ::kill(c.state.pid, SIGTERM);
    const auto until = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                          std::chrono::duration<double>(spec_.stop_timeout_s));
    while (c.state.pid > 0 && Clock::now() < until) {
      pump(50);
      reap();
    }
    if (c.state.pid > 0) {
      say(c.spec.name + " did not stop in " + std::to_string(spec_.stop_timeout_s) + " s: SIGKILL");
      ::kill(c.state.pid, SIGKILL);
      while (c.state.pid > 0) {
        pump(50);
        reap();
      }
    }
  }
  for (int k = 0; k < 5; ++k) pump(10);  // what they printed last
}

int Supervisor::run(const std::function<bool()>& stop_requested) {
  for (Child& c : children_) start(c);
  for (;;) {
    pump(50);
    reap();
    if (stop_requested && stop_requested()) {
      say("stop requested");
      break;
    }
    bool all_ended = true;
    for (Child& c : children_) {
      if (c.restart_pending && Clock::now() >= c.restart_at) {
        c.restart_pending = false;
        ++c.state.restarts;
        start(c);
      }
      if (!c.spec.daemon && !c.state.done && !c.state.gave_up) all_ended = false;
    }
    if (all_ended) {
      say("every process that is not a daemon has ended");
      break;
    }
  }
  stopAll();
  int rc = 0;
  for (const Child& c : children_) {
    if (c.state.gave_up || (!c.spec.daemon && c.state.last_status != 0)) rc = 1;
  }
  return rc;
}

std::vector<ProcessState> Supervisor::states() const {
  std::vector<ProcessState> s;
  for (const Child& c : children_) s.push_back(c.state);
  return s;
}

}  // namespace suma::deploy
