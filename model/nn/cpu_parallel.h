#pragma once
// How the network's CPU kernels run: torch's intra-op threads, per-thread scratch, single-threaded BLAS.
#include <ATen/Parallel.h>
#include <ATen/ThreadLocalState.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace n3dmm {

// The grain for items of about `workPerItem` scalar operations each: every thread gets at least ~64K
// operations, so small layers (the coarse levels) run on the calling thread instead of paying a
// parallel region's wake-up and barrier, which costs more than their work (and much more when other
// processes compete for the cores).
inline int64_t grainForWork(int64_t workPerItem) {
  constexpr int64_t kMinimumWorkPerThread = 65536;
  return workPerItem >= kMinimumWorkPerThread ? 1 : kMinimumWorkPerThread / std::max<int64_t>(1, workPerItem);
}

// Runs f(begin, end) over chunks of [0, count) on torch's intra-op threads (on the calling thread when
// count <= grain). The workers take the caller's
// thread-local state (grad and inference mode, dispatch keys), so torch calls inside behave as in the caller.
template <typename F>
void parallelChunks(int64_t count, int64_t grain, const F& f) {
  const at::ThreadLocalState state;
  at::parallel_for(0, count, grain, [&](int64_t begin, int64_t end) {
    const at::ThreadLocalStateGuard guard(state);
    f(begin, end);
  });
}

// Calls f(std::integral_constant<int64_t, C>) with C = channels for the network's usual widths and C = 0
// (read the width at run time) otherwise: the per-vertex row loops then compile to fixed vector moves
// instead of a library call per row.
template <typename F>
void withChannelCount(int64_t channels, const F& f) {
  switch (channels) {
    case 3:
      return f(std::integral_constant<int64_t, 3>());
    case 16:
      return f(std::integral_constant<int64_t, 16>());
    case 32:
      return f(std::integral_constant<int64_t, 32>());
    case 64:
      return f(std::integral_constant<int64_t, 64>());
    case 128:
      return f(std::integral_constant<int64_t, 128>());
    default:
      return f(std::integral_constant<int64_t, 0>());
  }
}

// Memory owned by the calling thread that outlives the call: the kernels' per-block buffers never reach
// the allocator (fresh pages cost more than the arithmetic on them). Slots are independent buffers.
template <typename T>
T* threadScratch(size_t slot, size_t count) {
  thread_local std::vector<std::vector<double>> buffers;
  if (buffers.size() <= slot) buffers.resize(slot + 1);
  std::vector<double>& buffer = buffers[slot];
  const size_t doubles = (count * sizeof(T) + sizeof(double) - 1) / sizeof(double);
  if (buffer.size() < doubles) buffer.resize(doubles);
  return reinterpret_cast<T*>(buffer.data());
}

// Sets the calling thread's torch (OpenMP) thread count to `requested`, or to every core for 0, and returns
// it. Torch's own default is half the cores on x86 (it assumes two hardware threads per core), which on a
// 2-core machine without them leaves one core idle; and the setting is per thread, so each thread that
// runs the networks (the explorer's, a trainer's) sets its own.
int useThreadsOnThisThread(int requested);

// The calling thread's torch thread count set for a scope (useThreadsOnThisThread), then restored.
class ScopedThreadCount {
 public:
  explicit ScopedThreadCount(int requested) : previous_(at::get_num_threads()) { useThreadsOnThisThread(requested); }
  ~ScopedThreadCount() { useThreadsOnThisThread(previous_); }
  ScopedThreadCount(const ScopedThreadCount&) = delete;
  ScopedThreadCount& operator=(const ScopedThreadCount&) = delete;

 private:
  int previous_;
};

// Makes OpenBLAS (when it is the BLAS torch uses) run every call on the calling thread. The kernels
// parallelise over samples and vertex blocks themselves; BLAS threads inside those loops would fight
// them for the cores. Idempotent and cheap after the first call.
void useSingleThreadedBlas();

// The kernels OpenBLAS runs ("Haswell", "SkylakeX", ...: its own choice for the CPU, or OPENBLAS_CORETYPE's),
// or "" when torch's BLAS is another.
std::string openBlasCoreName();

// The hand-written kernels' inner loops are compiled twice: for baseline x86-64 (SSE2, which the package
// targets so that it runs on any x86-64 machine) and for AVX2 with FMA (8-wide fused multiply-adds). They
// run the AVX2 build on CPUs that have both, unless N3DMM_KERNELS=baseline is set.
enum class KernelInstructions { baseline, avx2 };
KernelInstructions kernelInstructions();
bool cpuHasAvx2AndFma();
// For benchmarks and tests of both builds; throws std::invalid_argument for AVX2 on a CPU without it.
void setKernelInstructions(KernelInstructions instructions);
std::string kernelInstructionsName(KernelInstructions instructions);  // "baseline (SSE2)", "AVX2 + FMA"

#if defined(__x86_64__)
#define N3DMM_AVX2_TARGET [[gnu::target("avx2,fma")]]
#else
#define N3DMM_AVX2_TARGET
#endif

// Calls Kernel::run(args...) in the build kernelInstructions() selects. Kernel::run must be
// [[gnu::always_inline]], so that each caller's instruction set compiles its body.
template <typename Kernel, typename... Args>
N3DMM_AVX2_TARGET void runAvx2Build(const Args&... args) {
  Kernel::run(args...);
}
template <typename Kernel, typename... Args>
void runBaselineBuild(const Args&... args) {
  Kernel::run(args...);
}
template <typename Kernel, typename... Args>
void runKernel(const Args&... args) {
  if (kernelInstructions() == KernelInstructions::avx2) {
    runAvx2Build<Kernel>(args...);
  } else {
    runBaselineBuild<Kernel>(args...);
  }
}

}  // namespace n3dmm
