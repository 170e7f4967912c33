#include "ui/loaded_model.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>

namespace n3dmm {
namespace {

// A dataset's description with each path cut to its last part: the folders are those of the machine the
// model was trained on, which mean nothing here ("folder /home/a/faces (...)" -> "folder faces (...)").
std::string withoutFolders(const std::string& text) {
  std::string result;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t end = std::min(text.find(' ', start), text.size());
    std::string word = text.substr(start, end - start);
    while (word.size() > 1 && word.back() == '/') word.pop_back();
    if (const size_t slash = word.rfind('/'); slash != std::string::npos && word.size() > 1) word.erase(0, slash + 1);
    result += (start ? " " : "") + word;
    start = end + 1;
  }
  return result;
}

}  // namespace

std::string LoadedModel::units() const {
  const std::string value = model ? metadataValue(model->checkpoint().metadata, "units") : std::string();
  return value.empty() ? "units" : value;
}

std::vector<std::pair<std::string, std::string>> LoadedModel::summary() const {
  std::vector<std::pair<std::string, std::string>> lines;
  if (!model) return lines;
  const Checkpoint& checkpoint = model->checkpoint();
  const Architecture& architecture = model->architecture();
  auto join = [](const std::vector<int>& values) {
    std::string text;
    for (size_t i = 0; i < values.size(); ++i) text += (i ? "," : "") + std::to_string(values[i]);
    return text;
  };
  auto millimetres = [&](const std::string& value) {
    if (value.empty()) return std::string("-");
    char text[64];
    std::snprintf(text, sizeof text, "%.3f %s", std::atof(value.c_str()), units().c_str());
    return std::string(text);
  };
  lines.emplace_back("file", name);
  const std::string convolution =
      architecture.usesSpirals() ? "spiral" : "Chebyshev K=" + std::to_string(architecture.chebOrder);
  lines.emplace_back("network", architecture.preset + " (" + convolution + "), latent " +
                                    std::to_string(architecture.latentSize) + ", " +
                                    std::to_string(parameterCount(*model->network())) + " parameters");
  lines.emplace_back("filters",
                     "[" + join(architecture.encoderFilters) + "] / [" + join(architecture.decoderFilters) + "]");
  lines.emplace_back("vertices", std::to_string(model->vertexCount()));
  lines.emplace_back("levels", std::to_string(checkpoint.hierarchy.levels.size()) + " (x" + join(architecture.factors) +
                                   " fewer vertices)");
  const std::string epochs = metadataValue(checkpoint.metadata, "epochs");
  const std::string best = metadataValue(checkpoint.metadata, "best_epoch");
  if (!epochs.empty()) lines.emplace_back("trained", epochs + " epochs (best " + (best.empty() ? "-" : best) + ")");
  const std::string dataset = metadataValue(checkpoint.metadata, "dataset");
  if (!dataset.empty()) lines.emplace_back("data", withoutFolders(dataset));
  lines.emplace_back("test error",
                     "network " + millimetres(metadataValue(checkpoint.metadata, "test_error_network")) + ", PCA " +
                         millimetres(metadataValue(checkpoint.metadata, "test_error_pca")));
  lines.emplace_back("bundled", std::to_string(checkpoint.sampleMeshes.count) + " test meshes");
  lines.emplace_back("GAN", checkpoint.generator ? "generator included" : "none");
  return lines;
}

}  // namespace n3dmm
