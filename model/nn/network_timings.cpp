#include "model/nn/network_timings.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <vector>

#include "model/nn/cpu_parallel.h"
#include "model/nn/memory_tuning.h"

namespace n3dmm {
namespace {

using Clock = std::chrono::steady_clock;

// Runs f a few times to warm caches and the allocator, then repeatedly for about `seconds` (at least 5
// times); the median resists the odd slow run when other processes share the cores.
template <typename F>
double medianMs(double seconds, const F& f) {
  for (int i = 0; i < 3; ++i) f();
  std::vector<double> runs;
  const Clock::time_point start = Clock::now();
  while (runs.size() < 5 ||
         (std::chrono::duration<double>(Clock::now() - start).count() < seconds && runs.size() < 10000)) {
    const Clock::time_point before = Clock::now();
    f();
    runs.push_back(std::chrono::duration<double, std::milli>(Clock::now() - before).count());
  }
  std::nth_element(runs.begin(), runs.begin() + static_cast<std::ptrdiff_t>(runs.size() / 2), runs.end());
  return runs[runs.size() / 2];
}

}  // namespace

NetworkTimings measureNetworkTimings(SpiralAutoencoder& network, const NetworkTimingOptions& options) {
  if (options.threads < 1 || options.batchSize < 1 || !(options.secondsPerFigure >= 0)) {
    throw std::invalid_argument("network timings: threads and batch size must be >= 1");
  }
  tuneAllocatorForTensors();
  const int64_t latent = network->architecture().latentSize, vertices = network->vertexCount();
  const bool wasTraining = network->is_training();
  NetworkTimings timings;
  timings.threads = options.threads;
  {
    c10::InferenceMode inference;
    network->eval();
    const torch::Tensor one = torch::randn({1, latent});
    const torch::Tensor batch = torch::randn({options.batchSize, latent});
    {
      const ScopedThreadCount single(1);
      timings.decodeOneMs = medianMs(options.secondsPerFigure, [&] { network->decode(one); });
    }
    const ScopedThreadCount threads(options.threads);
    timings.decodeOneThreadedMs = medianMs(options.secondsPerFigure, [&] { network->decode(one); });
    timings.decodeBatchMsPerMesh = medianMs(options.secondsPerFigure, [&] { network->decode(batch); }) /
                                   static_cast<double>(options.batchSize);
  }
  std::vector<torch::Tensor> saved;
  {
    torch::NoGradGuard noGrad;
    for (const torch::Tensor& parameter : network->parameters()) saved.push_back(parameter.detach().clone());
  }
  {
    const ScopedThreadCount threads(options.threads);
    network->train();
    torch::optim::Adam optimiser(network->parameters(), torch::optim::AdamOptions(1e-4));
    const torch::Tensor input = torch::randn({options.batchSize, vertices, 3});
    timings.trainStepMs = medianMs(options.secondsPerFigure, [&] {
      // As the trainer steps: in groups of samples, their gradients summed (sampleGroups).
      optimiser.zero_grad();
      for (const auto& [begin, end] : sampleGroups(0, options.batchSize, network->samplesPerGroup())) {
        const torch::Tensor group = input.slice(0, begin, end);
        const double share = static_cast<double>(end - begin) / static_cast<double>(options.batchSize);
        (torch::l1_loss(network->forward(group), group) * share).backward();
      }
      optimiser.step();
    });
  }
  {
    torch::NoGradGuard noGrad;
    const std::vector<torch::Tensor> parameters = network->parameters();
    for (size_t i = 0; i < parameters.size(); ++i) parameters[i].copy_(saved[i]);
    for (torch::Tensor parameter : parameters) parameter.mutable_grad() = torch::Tensor();
  }
  network->train(wasTraining);
  return timings;
}

}  // namespace n3dmm
