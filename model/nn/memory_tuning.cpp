#include "model/nn/memory_tuning.h"

#include <cstdlib>  // defines __GLIBC__ (through features.h) on glibc; without a libc header it is unset

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace n3dmm {

void tuneAllocatorForTensors() {
#if defined(__GLIBC__)
  // 32 MB is glibc's ceiling for the mmap threshold on 64-bit; larger blocks (datasets) stay mapped.
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
#endif
}

}  // namespace n3dmm
