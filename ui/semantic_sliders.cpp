#include "ui/semantic_sliders.h"

#include <algorithm>
#include <cmath>

namespace n3dmm {
namespace {

// Semantic directions need clearly more codes than unknowns (one per attribute plus the intercept).
constexpr size_t kSemanticFitMeshes = 2000;

}  // namespace

void SemanticSliders::refit(MorphableModel* model, const Dataset* dataset) {
  directions_.clear();
  if (!model) return;
  const AutoencoderPart& part = *model->checkpoint().autoencoder;
  if (!part.semanticDirections.empty()) {
    directions_ = part.semanticDirections;
    return;
  }
  if (!dataset || dataset->attributeNames.empty() || dataset->train.attributes.empty()) return;
  const MeshSet& train = dataset->train;
  const size_t names = dataset->attributeNames.size();
  const size_t count = std::min(train.count, kSemanticFitMeshes);
  if (count < 2 * (names + 1)) return;
  const size_t stride = train.count / count;
  std::vector<float> positions, attributes;
  positions.reserve(count * model->vertexCount() * 3);
  for (size_t i = 0; i < count; ++i) {
    const float* mesh = train.mesh(i * stride, model->vertexCount());
    positions.insert(positions.end(), mesh, mesh + model->vertexCount() * 3);
    const float* values = train.attributes.data() + i * stride * names;
    attributes.insert(attributes.end(), values, values + names);
  }
  const std::vector<float> codes = model->encode(positions.data(), count);
  directions_ =
      fitSemanticDirections(codes.data(), count, model->latentSize(), attributes.data(), dataset->attributeNames);
}

float SemanticSliders::value(size_t index) const {
  if (index >= directions_.size()) return 0.0f;
  return readAttribute(latent_.code(), directions_[index]);
}

void SemanticSliders::setValue(size_t index, float value) {
  if (index >= directions_.size() || !std::isfinite(value)) return;
  latent_.editCode(withAttribute(latent_.code(), directions_[index], value));
}

}  // namespace n3dmm
