#include "model/nn/cpu_parallel.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <atomic>
#include <cstdint>
#include <set>
#include <vector>

namespace n3dmm {
namespace {

// Fails when the library is compiled without OpenMP: ATen's parallel_for is a header template that then
// silently runs every chunk on the calling thread, and the network loses its second core.
TEST(CpuParallel, ChunksRunOnSeveralThreadsAndCoverTheRangeOnce) {
  const int previous = at::get_num_threads();
  at::set_num_threads(2);
  std::vector<std::atomic<int>> visits(1000);
  std::vector<int> threadOfChunk(1000, -1);
  parallelChunks(1000, 1, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      visits[static_cast<size_t>(i)] += 1;
      threadOfChunk[static_cast<size_t>(i)] = at::get_thread_num();
    }
  });
  at::set_num_threads(previous);
  for (size_t i = 0; i < visits.size(); ++i) ASSERT_EQ(visits[i].load(), 1) << "index " << i;
  EXPECT_EQ(std::set<int>(threadOfChunk.begin(), threadOfChunk.end()).size(), 2u);
}

TEST(CpuParallel, WorkersSeeTheCallersGradAndInferenceMode) {
  const int previous = at::get_num_threads();
  at::set_num_threads(2);
  std::vector<int> gradMode(2, -1), inferenceMode(2, -1);
  {
    c10::InferenceMode inference;
    parallelChunks(2, 1, [&](int64_t begin, int64_t end) {
      for (int64_t i = begin; i < end; ++i) {
        gradMode[static_cast<size_t>(i)] = torch::GradMode::is_enabled();
        inferenceMode[static_cast<size_t>(i)] = c10::InferenceMode::is_enabled();
      }
    });
  }
  at::set_num_threads(previous);
  EXPECT_EQ(gradMode, (std::vector<int>{0, 0}));
  EXPECT_EQ(inferenceMode, (std::vector<int>{1, 1}));
}

TEST(CpuParallel, ThreadScratchKeepsItsMemoryAndGrows) {
  float* first = threadScratch<float>(7, 100);
  first[99] = 4.0f;
  EXPECT_EQ(threadScratch<float>(7, 50), first);
  double* grown = threadScratch<double>(7, 1000);
  grown[999] = 1.0;
  EXPECT_NE(threadScratch<float>(8, 10), reinterpret_cast<float*>(grown));
}

}  // namespace
}  // namespace n3dmm
