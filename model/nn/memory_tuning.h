#pragma once
// Allocator settings for LibTorch's large per-step temporaries.

namespace n3dmm {

// With glibc's defaults, tensors of a few MB are mapped fresh from the kernel on every allocation and
// returned on free, so each training step pays a page fault per 4 KB touched, which can cost more than the
// arithmetic. This keeps blocks up to 32 MB on the heap and the heap from being trimmed, so the same memory
// is reused step after step. Process-wide and idempotent; call once before training (a no-op elsewhere
// than glibc).
void tuneAllocatorForTensors();

}  // namespace n3dmm
