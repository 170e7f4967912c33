#include "model/nn/cpu_parallel.h"

#include <dlfcn.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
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

std::string openBlasCoreName() {
  using CoreName = char* (*)();
  auto coreName = reinterpret_cast<CoreName>(dlsym(RTLD_DEFAULT, "openblas_get_corename"));
  const char* name = coreName ? coreName() : nullptr;
  return name ? name : "";
}

bool cpuHasAvx2AndFma() {
#if defined(__x86_64__)
  static const bool supported = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return supported;
#else
  return false;
#endif
}

namespace {

KernelInstructions initialKernelInstructions() {
  const char* requested = std::getenv("N3DMM_KERNELS");
  const bool baselineAsked = requested && std::string(requested) == "baseline";
  return cpuHasAvx2AndFma() && !baselineAsked ? KernelInstructions::avx2 : KernelInstructions::baseline;
}

std::atomic<KernelInstructions>& selectedKernelInstructions() {
  static std::atomic<KernelInstructions> selected{initialKernelInstructions()};
  return selected;
}

}  // namespace

KernelInstructions kernelInstructions() { return selectedKernelInstructions().load(std::memory_order_relaxed); }

void setKernelInstructions(KernelInstructions instructions) {
  if (instructions == KernelInstructions::avx2 && !cpuHasAvx2AndFma()) {
    throw std::invalid_argument("the AVX2 kernels need a CPU with AVX2 and FMA, which this one lacks");
  }
  selectedKernelInstructions().store(instructions);
}

std::string kernelInstructionsName(KernelInstructions instructions) {
  return instructions == KernelInstructions::avx2 ? "AVX2 + FMA" : "baseline (SSE2)";
}

}  // namespace n3dmm
