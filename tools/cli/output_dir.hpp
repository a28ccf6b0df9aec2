#pragma once
// The output directory of `suma run` and `suma odometry` (docs/decisions.md 74): created; the files
// suma owns there from an earlier run removed at the start (other files are kept), every output
// written as NAME.tmp and renamed to NAME once complete, report.json last. A file that failed leaves
// no NAME (its .tmp is removed), and without report.json nothing in the directory claims a run.
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace suma::cli {

class OutputDir {
 public:
  /// Creates `dir`, checks that it is writable and removes the outputs of an earlier run (the names
  /// of ownedName(), and their .tmp); throws suma::Error naming the path and the system's reason.
  explicit OutputDir(const std::string& dir);
  /// Removes every .tmp not committed (a run that failed or was cut short).
  ~OutputDir();
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;

  const std::filesystem::path& path() const { return dir_; }
  /// Runs write(DIR/NAME.tmp), then renames it to DIR/NAME; on an error the .tmp is removed and the
  /// error (suma::Error) names DIR/NAME.
  void write(const std::string& name, const std::function<void(const std::string&)>& write);
  /// DIR/NAME.tmp, for a file written over the whole run (stats.csv); commit() renames it.
  std::string pending(const std::string& name);
  void commit(const std::string& name);
  /// Moves every file of `staging` (a directory written by another writer) into DIR, then removes it.
  void commitDirectory(const std::filesystem::path& staging, const std::vector<std::string>& names);
  /// The files committed so far, in order.
  const std::vector<std::string>& files() const { return files_; }

  /// Whether `name` is a file `suma run` / `suma odometry` writes (poses, map, stats, report, the
  /// georeferenced outputs, ground_truth_*.txt).
  static bool ownedName(const std::string& name);

 private:
  std::filesystem::path dir_;
  std::vector<std::string> files_, pending_;
};

}  // namespace suma::cli
