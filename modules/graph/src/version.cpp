#include "suma/graph/version.hpp"

#include <climits>
#include <cstdlib>
#include <cstring>

#include <dlfcn.h>

#include <cholmod.h>

std::string suma::graph::cholmodVersion() {
  int v[3] = {0, 0, 0};
  cholmod_version(v);
  return std::to_string(v[0]) + "." + std::to_string(v[1]) + "." + std::to_string(v[2]);
}

namespace {

// A function symbol of the process (nullptr when absent). dlsym returns an object pointer; copying
// its bits is the portable way to a function pointer.
template <typename Fn>
Fn findFunction(const char* name) {
  void* sym = dlsym(RTLD_DEFAULT, name);
  Fn fn = nullptr;
  if (sym != nullptr) std::memcpy(&fn, &sym, sizeof fn);
  return fn;
}

// The file (symlinks resolved) that defines the function `name` the process resolves, or "".
std::string definingFile(const char* name) {
  void* sym = dlsym(RTLD_DEFAULT, name);
  Dl_info info{};
  if (sym == nullptr || dladdr(sym, &info) == 0 || info.dli_fname == nullptr) return "";
  char resolved[PATH_MAX];
  return realpath(info.dli_fname, resolved) != nullptr ? std::string(resolved) : std::string(info.dli_fname);
}

}  // namespace

std::string suma::graph::blasDescription() {
  // libcholmod is a dependency of whoever links this module, and it needs libblas: loaded at start.
  std::string out = definingFile("dgemm_");
  if (out.empty()) return "unknown (no dgemm_ in the process)";
  using ConfigFn = char* (*)();
  using ThreadsFn = int (*)();
  if (const ConfigFn config = findFunction<ConfigFn>("openblas_get_config")) {
    out += " (";
    out += config();
    if (const ThreadsFn threads = findFunction<ThreadsFn>("openblas_get_num_threads")) {
      out += ", " + std::to_string(threads()) + " threads";
    }
    out += ")";
  } else if (dlsym(RTLD_DEFAULT, "mkl_get_max_threads") != nullptr) {
    out += " (Intel MKL)";
  } else if (dlsym(RTLD_DEFAULT, "bli_info_get_version_str") != nullptr) {
    out += " (BLIS)";
  }
  const std::string lapack = definingFile("dpotrf_");  // the supernodal diagonal blocks
  if (!lapack.empty() && lapack != definingFile("dgemm_")) out += "; LAPACK " + lapack;
  return out;
}
