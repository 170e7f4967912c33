#include <cstdio>
#include <thread>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "model/data/synthetic_heads.h"
#include "model/geometry/mesh_hierarchy.h"
#include "model/nn/mesh_operators.h"
#include "model/nn/network_timings.h"
#include "model/training/morphable_model.h"

namespace n3dmm::cli {
namespace {

const std::vector<OptionSpec> kBenchOptions = {
    {"model", "M.n3dmm", "model to time (default: a fresh network on the default template)", ""},
    {"arch", "NAME", "without --model: preset of the fresh network (simple, large, dilated)", "simple"},
    {"latent", "D", "without --model: latent size", "16"},
    {"threads", "N", "threads for batch decoding and the training step (0: all cores)", "0"},
    {"batch", "B", "batch size of the training step and the batch decode", "16"},
};

}  // namespace

int runBench(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "bench",
                       "Times decoding one mesh (one thread), decoding a batch and one training step (L1, Adam)\n"
                       "of a spiral autoencoder, and prints a table.",
                       kBenchOptions)) {
    return 0;
  }
  const Arguments arguments("bench", kBenchOptions, words);
  const int requestedThreads = static_cast<int>(arguments.integer("threads", 0, 256));
  NetworkTimingOptions options;
  options.threads = requestedThreads > 0 ? requestedThreads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  options.batchSize = arguments.integer("batch", 1, 4096);

  std::string description;
  NetworkTimings timings;
  if (arguments.has("model")) {
    MorphableModel model = MorphableModel::load(arguments.requiredText("model"));
    description = arguments.requiredText("model") + " (" + model.architecture().preset + ", latent " +
                  std::to_string(model.latentSize()) + ", " + std::to_string(model.vertexCount()) + " vertices)";
    timings = measureNetworkTimings(model.network(), options);
  } else {
    const Architecture architecture =
        Architecture::fromPreset(arguments.text("arch"), static_cast<int>(arguments.integer("latent", 1, 4096)));
    const Mesh templateMesh = SyntheticHeadModel().templateMesh();
    const MeshHierarchy hierarchy = buildMeshHierarchy(templateMesh, architecture.factors);
    torch::manual_seed(1);
    SpiralAutoencoder network(architecture, buildMeshOperators(hierarchy, architecture));
    description = "fresh " + architecture.preset + " network, latent " + std::to_string(architecture.latentSize) +
                  ", default template (" + std::to_string(templateMesh.vertexCount()) + " vertices)";
    timings = measureNetworkTimings(network, options);
  }
  std::printf("%s\n", description.c_str());
  std::printf("measure                              threads   time\n");
  std::printf("decode one mesh                      %7d   %8.3f ms\n", 1, timings.decodeOneMs);
  std::printf("decode a batch of %-4lld (per mesh)     %7d   %8.3f ms\n", static_cast<long long>(options.batchSize),
              timings.threads, timings.decodeBatchMsPerMesh);
  std::printf("training step, batch %-4lld             %7d   %8.3f ms\n", static_cast<long long>(options.batchSize),
              timings.threads, timings.trainStepMs);
  return 0;
}

}  // namespace n3dmm::cli
