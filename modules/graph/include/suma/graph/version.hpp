#pragma once
#include <string>

namespace suma::graph {
/// "3.0.14": the CHOLMOD library found at run time (cholmod_version()).
std::string cholmodVersion();

/// The BLAS that CHOLMOD's supernodal factorisation calls, found at run time: the file that defines
/// the `dgemm_` the process resolves (dlsym(RTLD_DEFAULT) + dladdr, symlinks resolved, so Debian's
/// libblas.so.3 alternative shows its target), plus OpenBLAS's own configuration string and thread
/// count when that library is OpenBLAS (openblas_get_config / openblas_get_num_threads).
/// E.g. "/usr/lib/x86_64-linux-gnu/openblas-pthread/libblas.so.3 (OpenBLAS 0.3.21 ..., 2 threads)".
std::string blasDescription();
}  // namespace suma::graph
