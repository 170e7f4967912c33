#include "model/nn/cpu_parallel.h"

#include <dlfcn.h>

#include <mutex>

namespace n3dmm {

void useSingleThreadedBlas() {
  static std::once_flag once;
  std::call_once(once, [] {
    // Looked up at run time: torch loads OpenBLAS through the system's libblas alternative, which may be
    // another BLAS without this entry point (those are single-threaded or follow torch's thread count).
    using SetThreads = void (*)(int);
    if (void* symbol = dlsym(RTLD_DEFAULT, "openblas_set_num_threads"))
      reinterpret_cast<SetThreads>(symbol)(1);
  });
}

}  // namespace n3dmm
