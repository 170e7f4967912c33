#include "ui/latent_operations.h"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

#include "model/inference/model_sampling.h"
#include "model/latent/latent_mixture.h"

namespace n3dmm {

void LatentOperations::forgetChoices() {
  interpolation_ = InterpolationState{};
  analogy_ = AnalogyState{};
}

std::string LatentOperations::interpolationMissing() const {
  if (!interpolation_.from) return "choose mesh A";
  if (!interpolation_.to) return "choose mesh B";
  return {};
}

void LatentOperations::setInterpolationAlpha(float alpha, bool recordUndo) {
  interpolation_.alpha = alpha;
  if (!interpolationMissing().empty() || !loaded_.model) return;
  latent_.setCode(interpolateCodes(samples_.code(*interpolation_.from), samples_.code(*interpolation_.to), alpha),
                  recordUndo);
}

void LatentOperations::advanceInterpolation(double seconds) {
  if (!interpolation_.playing || !interpolationMissing().empty()) return;
  const float step = static_cast<float>(seconds / std::max(0.1f, interpolation_.secondsPerCycle)) * 2.0f;
  float alpha = interpolation_.alpha + (playForward_ ? step : -step);
  if (alpha >= 1.0f) alpha = 1.0f, playForward_ = false;
  if (alpha <= 0.0f) alpha = 0.0f, playForward_ = true;
  setInterpolationAlpha(alpha, false);
}

std::string LatentOperations::analogyMissing() const {
  if (!analogy_.a) return "choose mesh A";
  if (!analogy_.b) return "choose mesh B";
  if (!analogy_.c) return "choose mesh C";
  return {};
}

void LatentOperations::applyAnalogy() {
  if (!analogyMissing().empty() || !loaded_.model) return;
  latent_.setCode(analogyCode(samples_.code(*analogy_.a), samples_.code(*analogy_.b), samples_.code(*analogy_.c)));
}

void LatentOperations::sampleFromPrior(float truncation) {
  if (!loaded_.model) return;
  latent_.setCode(latent_.gaussian().sample(latent_.random(), truncation));
}

int64_t LatentOperations::mixtureComponents() const {
  const MorphableModel* model = loaded_.model.get();
  if (!model || !model->checkpoint().autoencoder || !model->checkpoint().autoencoder->latentMixture) return 0;
  return model->checkpoint().autoencoder->latentMixture->components();
}

void LatentOperations::sampleFromMixture(float truncation) {
  if (mixtureComponents() == 0) throw std::runtime_error("this model file has no latent Gaussian mixture");
  const torch::Tensor code = latentCodes(loaded_.model->checkpoint(), SampleSource::AutoencoderMixture, 1,
                                         latent_.random().nextU64(), truncation);
  latent_.setCode(std::vector<float>(code.data_ptr<float>(), code.data_ptr<float>() + code.numel()));
}

bool LatentOperations::hasLatentGan() const {
  const MorphableModel* model = loaded_.model.get();
  return model && model->checkpoint().autoencoder && model->checkpoint().autoencoder->latentGan;
}

void LatentOperations::sampleFromLatentGan(float truncation) {
  if (!hasLatentGan()) throw std::runtime_error("this model file has no latent GAN");
  const torch::Tensor code = latentCodes(loaded_.model->checkpoint(), SampleSource::LatentGan, 1,
                                         latent_.random().nextU64(), truncation);
  latent_.setCode(std::vector<float>(code.data_ptr<float>(), code.data_ptr<float>() + code.numel()));
}

void LatentOperations::sampleFromGenerator(float truncation) {
  if (!loaded_.model || !generator_) throw std::runtime_error("this model file has no GAN generator");
  const uint64_t seed = generatorSeed_++;
  const std::vector<float> mesh = generator_->sample(1, seed, truncation);
  char label[96];
  std::snprintf(label, sizeof label, "GAN sample, seed %llu, truncation %.2f", static_cast<unsigned long long>(seed),
                truncation);
  if (samples_.addGenerated(mesh, label)) {
    // Indices into the split moved: forget the choices that pointed into it.
    for (auto* choice : {&interpolation_.from, &interpolation_.to, &analogy_.a, &analogy_.b, &analogy_.c}) {
      if (*choice && (*choice)->split == SampleSplit::Generated) choice->reset();
    }
  }
  samples_.select(SampleRef{SampleSplit::Generated, samples_.count(SampleSplit::Generated) - 1});
}

}  // namespace n3dmm
