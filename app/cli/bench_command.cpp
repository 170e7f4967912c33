#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "app/cli/distributed_run.h"
#include "model/data/synthetic_heads.h"
#include "model/geometry/mesh_hierarchy.h"
#include "model/geometry/subdivision.h"
#include "model/nn/cpu_parallel.h"
#include "model/nn/matrix_product.h"
#include "model/nn/mesh_operators.h"
#include "model/nn/network_timings.h"
#include "model/inference/morphable_model.h"

namespace n3dmm::cli {
namespace {

const std::vector<OptionSpec> kBenchOptions = joinedOptions({
    {"model", "M.n3dmm", "model to time (default: a fresh network on the default template)", ""},
    {"arch", "NAME", "without --model: preset of the fresh network (simple, large, dilated)", "simple"},
    {"latent", "D", "without --model: latent size", "16"},
    {"subdivide", "K", "without --model: midpoint-subdivide the default template K times first (4x the vertices "
                       "each), for high-resolution figures", "0"},
    {"threads", "N", "threads for batch decoding and the training step (0: all cores)", "0"},
    {"batch", "B", "batch size of the training step and the batch decode", "16"},
}, distributedOptionSpecs(), {});

// Started as several ranks (torchrun, srun, RANK/WORLD_SIZE): the cost of the one exchange of a
// data-parallel training step, the all-reduce of the network's gradients, median of many.
int benchAllReduce(const SpiralAutoencoder& network, const DistributedRun& distributed) {
  constexpr int kRepeats = 200;
  std::vector<torch::Tensor> parameters;
  int64_t floats = 0;
  for (const torch::Tensor& parameter : network->parameters()) {
    torch::Tensor copy = parameter.detach().clone().requires_grad_(true);
    copy.mutable_grad() = torch::ones_like(copy);
    parameters.push_back(copy);
    floats += copy.numel();
  }
  DataParallel parallel(distributed.group.get());
  std::vector<double> values{1.0};  // the loss travels with the gradients (the stop flag too)
  std::vector<double> milliseconds;
  for (int repeat = 0; repeat < kRepeats; ++repeat) {
    const auto start = std::chrono::steady_clock::now();
    parallel.sumGradients(parameters, values, /*stopRequested=*/false, "the benchmark's all-reduce");
    milliseconds.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(milliseconds.begin(), milliseconds.end());
  const int ranks = distributed.launch.worldSize;
  std::printf("measure                              ranks     time\n");
  std::printf("all-reduce of the gradients          %5d   %8.3f ms  (%lld floats, %.0f KB sent per rank)\n", ranks,
              milliseconds[kRepeats / 2], static_cast<long long>(floats + 2),
              static_cast<double>(distributed.group->allReducedBytes()) / kRepeats / 1024.0);
  return 0;
}

}  // namespace

int runBench(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "bench",
                       "Times decoding one mesh (on one thread and on --threads), decoding a batch and one training\n"
                       "step (L1, Adam) of a spiral autoencoder, and prints a table. Started as several ranks\n"
                       "(torchrun, srun, RANK/WORLD_SIZE), times the all-reduce of the network's gradients instead.\n"
                       "The first line names the build of the kernels in use (AVX2 + FMA on CPUs that have both,\n"
                       "baseline (SSE2) otherwise or with N3DMM_KERNELS=baseline in the environment) and the\n"
                       "kernels OpenBLAS runs (its choice for the CPU, or the one OPENBLAS_CORETYPE names).",
                       kBenchOptions)) {
    return 0;
  }
  const Arguments arguments("bench", kBenchOptions, words);
  const DistributedRun distributed = joinDistributedRun(arguments);
  const int requestedThreads = static_cast<int>(arguments.integer("threads", 0, 256));
  NetworkTimingOptions options;
  options.threads = requestedThreads > 0 ? requestedThreads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  options.batchSize = arguments.integer("batch", 1, 4096);

  std::string description;
  NetworkTimings timings;
  double hierarchyMs = -1;  // a fresh network's: building its template's hierarchy
  const auto subdivisions = arguments.integer("subdivide", 0, 4);
  if (arguments.has("model")) {
    if (subdivisions > 0) {
      throw UsageError("n3dmm bench: --subdivide refines the default template of a fresh network; drop --model");
    }
    MorphableModel model = MorphableModel::load(arguments.requiredText("model"));
    if (distributed.group) return benchAllReduce(model.network(), distributed);
    description = arguments.requiredText("model") + " (" + model.architecture().preset + ", latent " +
                  std::to_string(model.latentSize()) + ", " + std::to_string(model.vertexCount()) + " vertices)";
    timings = measureNetworkTimings(model.network(), options);
  } else {
    const Architecture architecture =
        Architecture::fromPreset(arguments.text("arch"), static_cast<int>(arguments.integer("latent", 1, 4096)));
    Mesh templateMesh = SyntheticHeadModel().templateMesh();
    for (auto k = subdivisions; k > 0; --k) templateMesh = subdivideMidpoint(templateMesh);
    const auto hierarchyStart = std::chrono::steady_clock::now();
    const MeshHierarchy hierarchy = buildMeshHierarchy(templateMesh, architecture.factors);
    hierarchyMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - hierarchyStart).count();
    torch::manual_seed(1);
    SpiralAutoencoder network(architecture, buildMeshOperators(hierarchy, architecture));
    if (distributed.group) return benchAllReduce(network, distributed);
    description = "fresh " + architecture.preset + " network, latent " + std::to_string(architecture.latentSize) +
                  ", default template" + (subdivisions > 0 ? " subdivided" : std::string()) +
                  " (" + std::to_string(templateMesh.vertexCount()) + " vertices)";
    timings = measureNetworkTimings(network, options);
  }
  const std::string blasCore = openBlasCoreName();
  std::printf("%s; kernels: %s; products: %s; BLAS: %s\n", description.c_str(),
              kernelInstructionsName(kernelInstructions()).c_str(), productKernelsName().c_str(),
              blasCore.empty() ? "not OpenBLAS" : ("OpenBLAS " + blasCore).c_str());
  std::printf("measure                              threads   time\n");
  if (hierarchyMs >= 0) std::printf("build the hierarchy                  %7d   %8.1f ms\n", 1, hierarchyMs);
  std::printf("decode one mesh                      %7d   %8.3f ms\n", 1, timings.decodeOneMs);
  if (timings.threads > 1) {
    std::printf("decode one mesh                      %7d   %8.3f ms\n", timings.threads, timings.decodeOneThreadedMs);
  }
  std::printf("decode a batch of %-4lld (per mesh)     %7d   %8.3f ms\n", static_cast<long long>(options.batchSize),
              timings.threads, timings.decodeBatchMsPerMesh);
  std::printf("training step, batch %-4lld             %7d   %8.3f ms\n", static_cast<long long>(options.batchSize),
              timings.threads, timings.trainStepMs);
  return 0;
}

}  // namespace n3dmm::cli
