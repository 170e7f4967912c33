// Commands that use a trained model file: eval, encode, decode.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "app/cli/arguments.h"
#include "app/cli/commands.h"
#include "model/data/dataset.h"
#include "model/geometry/mesh_io.h"
#include "model/training/model_export.h"
#include "model/inference/morphable_model.h"

namespace n3dmm::cli {
namespace {

const std::vector<OptionSpec> kEvalOptions = joinedOptions(
    {{"model", "M.n3dmm", "model file", ""}}, datasetOptionSpecs(), {{"json", "", "print JSON instead of a table", ""}});
const std::vector<OptionSpec> kEncodeOptions = {
    {"model", "M.n3dmm", "model file", ""},
    {"mesh", "FILE", "mesh in the model's topology (.obj, .ply, .off)", ""},
};
const std::vector<OptionSpec> kDecodeOptions = {
    {"model", "M.n3dmm", "model file", ""},
    {"z", "z1,z2,...", "latent code, one value per latent dimension", ""},
    {"out", "FILE", "mesh to write (.obj, .ply, .off)", ""},
};

void requireSameTopology(const Mesh& mesh, const Mesh& templateMesh, const std::string& name) {
  if (mesh.vertexCount() != templateMesh.vertexCount()) {
    throw std::runtime_error(name + ": expected " + std::to_string(templateMesh.vertexCount()) +
                             " vertices (the model's template), got " + std::to_string(mesh.vertexCount()));
  }
  if (mesh.triangles != templateMesh.triangles) {
    throw std::runtime_error(name + ": its faces differ from the model's template (not the same topology)");
  }
}

std::vector<float> parseCode(const std::string& text, int latentSize) {
  std::vector<float> code;
  std::stringstream stream(text);
  std::string item;
  while (std::getline(stream, item, ',')) {
    char* end = nullptr;
    const float value = std::strtof(item.c_str(), &end);
    if (item.empty() || *end != '\0' || !std::isfinite(value)) {
      throw UsageError("n3dmm decode: --z: '" + item + "' is not a finite number");
    }
    code.push_back(value);
  }
  if (static_cast<int>(code.size()) != latentSize) {
    throw UsageError("n3dmm decode: --z: the model's latent size is " + std::to_string(latentSize) + ", got " +
                     std::to_string(code.size()) + " values");
  }
  return code;
}

}  // namespace

int runEval(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "eval",
                       "Mean, std and median per-vertex euclidean error (data units) of the network and of PCA\n"
                       "on a dataset's test split (without a dataset: on the test meshes the model file stores), and\n"
                       "the surface roughness of the meshes and of both reconstructions.",
                       kEvalOptions)) {
    return 0;
  }
  const Arguments arguments("eval", kEvalOptions, words);
  const std::string modelPath = arguments.requiredText("model");
  const Checkpoint checkpoint = loadCheckpoint(modelPath);
  // Without dataset options: the test meshes stored in the model file.
  const bool ownMeshes = !arguments.has("data") && !arguments.has("train") && !arguments.has("test");
  Dataset dataset;
  if (ownMeshes) {
    if (checkpoint.sampleMeshes.count == 0) {
      throw std::runtime_error(modelPath + ": stores no test meshes; name a dataset with --data");
    }
    dataset.templateMesh = checkpoint.templateMesh;
    dataset.test = checkpoint.sampleMeshes;
    dataset.description = "the model file's own test meshes";
  } else {
    dataset = loadDataset(datasetSourceFrom(arguments));
  }
  requireSameTopology(dataset.templateMesh, checkpoint.templateMesh, dataset.description);
  const ModelEvaluation evaluation = evaluateModel(checkpoint, dataset.test);
  const MorphableModel model(checkpoint);
  if (arguments.has("json")) {
    std::printf("{\n  \"model\": \"%s\",\n  \"test_meshes\": %zu,\n  \"latent_size\": %d,\n", modelPath.c_str(),
                dataset.test.count, checkpoint.autoencoder->architecture.latentSize);
    std::printf("  \"network\": {\"mean\": %.6f, \"std\": %.6f, \"median\": %.6f},\n", evaluation.network.mean,
                evaluation.network.std, evaluation.network.median);
    std::printf("  \"pca\": {\"mean\": %.6f, \"std\": %.6f, \"median\": %.6f},\n", evaluation.pca.mean,
                evaluation.pca.std, evaluation.pca.median);
    std::printf("  \"roughness\": {\"ground_truth\": %.6f, \"network\": %.6f, \"pca\": %.6f}\n}\n",
                evaluation.truthRoughness, evaluation.networkRoughness, evaluation.pcaRoughness);
    return 0;
  }
  std::printf("model %s: %s preset, latent %d; %zu test meshes of %s\n", modelPath.c_str(),
              checkpoint.autoencoder->architecture.preset.c_str(), checkpoint.autoencoder->architecture.latentSize,
              dataset.test.count, dataset.description.c_str());
  std::printf("method     mean error   std      median   (per-vertex euclidean distance, data units)\n");
  std::printf("network    %10.4f   %7.4f  %7.4f\n", evaluation.network.mean, evaluation.network.std,
              evaluation.network.median);
  std::printf("PCA        %10.4f   %7.4f  %7.4f\n", evaluation.pca.mean, evaluation.pca.std, evaluation.pca.median);
  const auto ratio = [&](double value) {
    return evaluation.truthRoughness > 0 ? value / evaluation.truthRoughness : 0.0;
  };
  std::printf("roughness (mean uniform-Laplacian length per vertex, data units): ground truth %.4f, network %.4f "
              "(%.3fx), PCA %.4f (%.3fx)\n",
              evaluation.truthRoughness, evaluation.networkRoughness, ratio(evaluation.networkRoughness),
              evaluation.pcaRoughness, ratio(evaluation.pcaRoughness));
  return 0;
}

int runEncode(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "encode", "Prints the latent code of a mesh in the model's topology.", kEncodeOptions)) {
    return 0;
  }
  const Arguments arguments("encode", kEncodeOptions, words);
  MorphableModel model = MorphableModel::load(arguments.requiredText("model"));
  const std::string meshPath = arguments.requiredText("mesh");
  const Mesh mesh = readMesh(meshPath);
  requireSameTopology(mesh, model.checkpoint().templateMesh, meshPath);
  const std::vector<float> code = model.encode(mesh.positions.data(), 1);
  for (size_t i = 0; i < code.size(); ++i) std::printf("%s%.9g", i ? "," : "", static_cast<double>(code[i]));
  std::printf("\n");
  return 0;
}

int runDecode(const std::vector<std::string>& words) {
  if (printHelpIfAsked(words, "decode", "Decodes a latent code and writes the mesh.", kDecodeOptions)) return 0;
  const Arguments arguments("decode", kDecodeOptions, words);
  MorphableModel model = MorphableModel::load(arguments.requiredText("model"));
  const std::vector<float> code = parseCode(arguments.requiredText("z"), model.latentSize());
  const std::string outPath = arguments.requiredText("out");
  Mesh mesh;
  mesh.triangles = model.checkpoint().templateMesh.triangles;
  mesh.positions = model.decode(code.data(), 1);
  writeMesh(outPath, mesh);
  std::printf("wrote %s (%zu vertices)\n", outPath.c_str(), mesh.vertexCount());
  return 0;
}

}  // namespace n3dmm::cli
