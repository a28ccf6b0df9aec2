#include "output_dir.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <system_error>

#include <unistd.h>

#include <fcntl.h>

#include "suma/core/errors.hpp"

namespace suma::cli {

namespace fs = std::filesystem;

namespace {

constexpr const char* kOwned[] = {"poses_kitti.txt",
                                  "poses_kitti_cam0.txt",
                                  "poses_tum.txt",
                                  "map.ply",
                                  "map_top.png",
                                  "stats.csv",
                                  "timing.svg",
                                  "report.json",
                                  "gnss_fixes.csv",
                                  "georef.json",
                                  "map.las",
                                  "map_enu.ply",
                                  "trajectory.geojson",
                                  "trajectory.kml",
                                  "poses_utm_tum.txt",
                                  "poses_enu_tum.txt",
                                  "gnss_residuals.csv",
                                  "poses_gnss_tum.txt",
                                  "map_view.png",
                                  "map_view.json",
                                  "map_view.log",
                                  "trajectory.svg",
                                  "trajectory_error.svg",
                                  "report.html"};
constexpr const char* kTmp = ".tmp";

bool endsWith(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

void removeOrThrow(const fs::path& p, const char* why) {
  std::error_code ec;
  fs::remove_all(p, ec);
  if (ec) throw Error("cannot remove '" + p.string() + "' (" + ec.message() + ") " + why);
}

}  // namespace

bool OutputDir::ownedName(const std::string& name) {
  if (std::find_if(std::begin(kOwned), std::end(kOwned), [&](const char* o) { return name == o; }) !=
      std::end(kOwned))
    return true;
  return name.rfind("ground_truth_", 0) == 0 && endsWith(name, ".txt");
}

OutputDir::OutputDir(const std::string& dir) : dir_(dir) {
  std::error_code ec;
  fs::create_directories(dir_, ec);
  if (ec) throw Error("cannot create the output directory '" + dir + "' (" + ec.message() + ")");
  if (!fs::is_directory(dir_)) throw Error("the output '" + dir + "' is not a directory");
  // Writable? A file made and removed now says so before any scan is processed.
  const fs::path probe = dir_ / ".suma-write-check.tmp";
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw Error("cannot write in the output directory '" + dir + "' (" + std::strerror(errno) +
                "): choose a writable --out");
  }
  ::close(fd);
  ::unlink(probe.c_str());
  // An earlier run's outputs go, so that the directory never mixes two runs (decision 74).
  for (const auto& entry : fs::directory_iterator(dir_, ec)) {
    std::string name = entry.path().filename().string();
    const bool tmp = endsWith(name, kTmp);
    if (tmp) name.erase(name.size() - std::strlen(kTmp));
    if (ownedName(name) || (tmp && name == "georef"))
      removeOrThrow(entry.path(), "(an earlier run's output)");
  }
  if (ec) throw Error("cannot list the output directory '" + dir + "' (" + ec.message() + ")");
}

OutputDir::~OutputDir() {
  for (const std::string& name : pending_) {
    std::error_code ec;
    fs::remove_all(dir_ / (name + kTmp), ec);  // best effort: the error that ended the run is the news
  }
}

std::string OutputDir::pending(const std::string& name) {
  if (std::find(pending_.begin(), pending_.end(), name) == pending_.end()) pending_.push_back(name);
  return (dir_ / (name + kTmp)).string();
}

void OutputDir::commit(const std::string& name) {
  const fs::path tmp = dir_ / (name + kTmp), final_path = dir_ / name;
  std::error_code ec;
  fs::rename(tmp, final_path, ec);
  if (ec) throw Error("cannot write '" + final_path.string() + "' (renaming its .tmp: " + ec.message() + ")");
  pending_.erase(std::remove(pending_.begin(), pending_.end(), name), pending_.end());
  files_.push_back(name);
}

void OutputDir::write(const std::string& name, const std::function<void(const std::string&)>& write) {
  const std::string tmp = pending(name);
  try {
    write(tmp);
  } catch (const std::exception& e) {
    std::error_code ec;
    fs::remove(tmp, ec);
    pending_.erase(std::remove(pending_.begin(), pending_.end(), name), pending_.end());
    throw Error("cannot write '" + (dir_ / name).string() + "': " + e.what());
  }
  commit(name);
}

void OutputDir::commitDirectory(const fs::path& staging, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    std::error_code ec;
    fs::rename(staging / name, dir_ / name, ec);
    if (ec) throw Error("cannot write '" + (dir_ / name).string() + "' (" + ec.message() + ")");
    files_.push_back(name);
  }
  std::error_code ec;
  fs::remove_all(staging, ec);
}

}  // namespace suma::cli
