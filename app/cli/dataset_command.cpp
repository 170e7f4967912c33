#include <cstdio>
#include <filesystem>
#include <iostream>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "model/data/dataset.h"

namespace n3dmm::cli {
namespace {

const std::vector<OptionSpec> kDatasetOptions = datasetOptionSpecs();

void printSplitBox(const char* name, const MeshSet& set, size_t vertexCount) {
  if (set.count == 0) return;
  const BoundingBox box = boundingBox(set.positions.data(), set.count * vertexCount);
  std::printf("%-10s %6zu meshes, bounding box [%.2f, %.2f] x [%.2f, %.2f] x [%.2f, %.2f]\n", name, set.count,
              box.min[0], box.max[0], box.min[1], box.max[1], box.min[2], box.max[2]);
}

}  // namespace

std::vector<OptionSpec> datasetOptionSpecs() {
  return {
      {"data", "DIR", "dataset folder (Neural3DMM layout or a folder tree of meshes)", ""},
      {"train", "FILE.npy", "explicit training array (N, V, 3), with --test and --template", ""},
      {"test", "FILE.npy", "explicit test array (N, V, 3)", ""},
      {"template", "FILE", "explicit template mesh", ""},
      {"test-every", "K", "folder trees without train/ and test/: every K-th mesh is a test mesh", "10"},
  };
}

// The unit errors are measured in: --units, else the first line of the data folder's units.txt (written by
// n3dmm synth), else none.
std::string dataUnits(const Arguments& arguments) {
  if (arguments.has("units")) return arguments.text("units");
  return arguments.has("data") ? datasetFolderUnits(arguments.text("data")) : "";
}

DatasetSource datasetSourceFrom(const Arguments& arguments) {
  DatasetSource source;
  source.directory = arguments.text("data");
  source.trainNpy = arguments.text("train");
  source.testNpy = arguments.text("test");
  source.templatePath = arguments.text("template");
  source.testEvery = static_cast<int>(arguments.integer("test-every", 2, 1000000));
  if (source.directory.empty() && (source.trainNpy.empty() || source.testNpy.empty() || source.templatePath.empty())) {
    throw UsageError("n3dmm: give --data DIR, or all of --train, --test and --template");
  }
  return source;
}

int runDataset(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "dataset", "Loads and validates a dataset and prints a summary.", kDatasetOptions)) return 0;
  const Arguments arguments("dataset", kDatasetOptions, words);
  const Dataset dataset = loadDataset(datasetSourceFrom(arguments));
  const Mesh& mesh = dataset.templateMesh;
  const Components components = connectedComponents(mesh.vertexCount(), mesh.triangles);
  std::printf("dataset    %s\n", dataset.description.c_str());
  std::printf("template   %zu vertices, %zu faces, %d connected components\n", mesh.vertexCount(),
              mesh.triangleCount(), components.count);
  const BoundingBox box = boundingBox(mesh.positions.data(), mesh.vertexCount());
  std::printf("template bounding box [%.2f, %.2f] x [%.2f, %.2f] x [%.2f, %.2f] (size %.2f x %.2f x %.2f)\n",
              box.min[0], box.max[0], box.min[1], box.max[1], box.min[2], box.max[2], box.max[0] - box.min[0],
              box.max[1] - box.min[1], box.max[2] - box.min[2]);
  printSplitBox("train", dataset.train, mesh.vertexCount());
  printSplitBox("validation", dataset.validation, mesh.vertexCount());
  printSplitBox("test", dataset.test, mesh.vertexCount());
  if (!dataset.attributeNames.empty()) {
    std::printf("attributes %zu:", dataset.attributeNames.size());
    for (const auto& name : dataset.attributeNames) std::printf(" %s", name.c_str());
    std::printf("\n");
  }
  return 0;
}

}  // namespace n3dmm::cli
