#include "model/nn/cpu_parallel.h"

#include <dlfcn.h>
#include <omp.h>

#include <algorithm>
#include <mutex>
#include <thread>

namespace n3dmm {

int useThreadsOnThisThread(int requested) {
  const int threads =
      requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  // Torch sets a thread's OpenMP team size lazily, on its first parallel call: trigger that first, so that
  // the setting below sticks.
  at::get_num_threads();
  omp_set_num_threads(threads);
  return at::get_num_threads();
}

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
